"""What every plot writer shares: matplotlib without a display, and one PNG writer."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported: plt for the plot writers)


def save(fig, path) -> Path:
    """Write ``fig`` as a PNG at ``path`` (parent directories made), close it, return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
