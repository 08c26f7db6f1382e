"""Rendered diagrams (Graphviz) and Meshcat replays."""
import shutil
import subprocess
import sys
from pathlib import Path

from pydrake.geometry import StartMeshcat

from ..build import build
from ..config import Scenario
from ..simulate import collect, make_simulator


def render_diagram(sc: Scenario, out_dir: Path, stem: str, fused: bool, max_depth: int = 1):
    """Write ``stem.dot`` and, where Graphviz is installed, ``stem.svg`` and ``stem.png``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    model = build(sc, fused=fused)
    dot = model.diagram.GetGraphvizString(max_depth=max_depth)
    files = [out_dir / f"{stem}.dot"]
    files[0].write_text(dot)
    if shutil.which("dot"):
        for fmt in ("svg", "png"):
            target = out_dir / f"{stem}.{fmt}"
            subprocess.run(["dot", f"-T{fmt}", "-o", str(target)], input=dot.encode(), check=True)
            files.append(target)
    else:
        print("graphviz 'dot' not found: wrote the .dot text only", file=sys.stderr)
    return files


def replay_html(sc: Scenario, html_path: Path):
    """Simulate with Meshcat recording and save a self-contained offline HTML replay."""
    meshcat = StartMeshcat()
    model = build(sc, meshcat=meshcat)
    sim = make_simulator(model)
    meshcat.StartRecording(set_visualizations_while_recording=False)
    sim.AdvanceTo(sc.simulation.duration_s)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    html_path = Path(html_path)
    html_path.parent.mkdir(parents=True, exist_ok=True)
    html_path.write_text(meshcat.StaticHtml())
    ig = sim.get_integrator()
    return collect(model, sim.get_context(), ig.get_num_steps_taken(),
                   ig.get_num_derivative_evaluations())
