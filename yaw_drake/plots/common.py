"""What every plot writer shares: matplotlib without a display, and one PNG writer (through
``runtime.outputs``: atomic, and never over a file yaw-drake did not write)."""
from pathlib import Path

import matplotlib

from ..runtime import outputs

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported: plt for the plot writers)


def save(fig, path) -> Path:
    """Write ``fig`` as a PNG at ``path`` (parent directories made), close it, return the path."""
    path = Path(path)
    fig.tight_layout()
    savefig(fig, path, dpi=110)
    return path


def savefig(fig, path, **kwargs) -> Path:
    """``fig.savefig(path, **kwargs)`` through ``runtime.outputs`` (temporary, then rename;
    refused over a file that is not ours), then the figure closed."""
    path = Path(path)
    try:
        with outputs.target(path) as tmp:
            fig.savefig(tmp, **kwargs)
    finally:
        plt.close(fig)
    return path
