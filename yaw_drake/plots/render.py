"""Rendered diagrams (Graphviz); the Meshcat replay is in ``plots/replay.py``."""
import logging
import shutil
import subprocess
from pathlib import Path

from ..model.build import build
from ..model.config import Scenario
from ..runtime import outputs

log = logging.getLogger(__name__)


def render_diagram(sc: Scenario, out_dir: Path, stem: str, fused: bool, max_depth: int = 1):
    """Write ``stem.dot`` and, where Graphviz is installed, ``stem.svg`` and ``stem.png``."""
    out_dir = Path(out_dir)
    model = build(sc, fused=fused)
    dot = model.diagram.GetGraphvizString(max_depth=max_depth)
    files = [outputs.write_text(out_dir, f"{stem}.dot", dot)]
    if shutil.which("dot"):
        for fmt in ("svg", "png"):
            with outputs.target(out_dir / f"{stem}.{fmt}") as tmp:
                subprocess.run(["dot", f"-T{fmt}", "-o", str(tmp)], input=dot.encode(),
                               check=True)
            files.append(out_dir / f"{stem}.{fmt}")
    else:
        log.warning("graphviz 'dot' not found: wrote the .dot text only")
    return files
