"""A run leaves nothing of its model alive: after ``gc.collect()`` the number of live Drake
Diagrams and Blocks does not grow with the number of runs in one process (a Dask worker's
case). Before ``yaw_drake.engine.lifetime`` every run left its Diagram and its ~50 systems
alive. The causes are the instance dict visited twice, and output callbacks held from C++.
Objects are counted. Nothing is timed, and resident memory is not asserted."""
import gc

import numpy as np
import pytest
from pydrake.systems.framework import Diagram, DiagramBuilder

from yaw_drake.engine.blocks import Block
from yaw_drake.engine.compiled import CompiledVectorSystem
from yaw_drake.engine.lifetime import SystemMeta
from yaw_drake.model.config import load_scenario
from yaw_drake.model.simulate import run
from yaw_drake.systems.rod import Scale

RUNS = 12


def _alive():
    """(Diagrams, Blocks and compiled systems) alive after a full collection."""
    gc.collect()
    objs = gc.get_objects()
    return (sum(isinstance(o, Diagram) for o in objs),
            sum(isinstance(o, (Block, CompiledVectorSystem)) for o in objs))


def test_runs_leave_no_diagram_alive():
    sc = load_scenario("ch5_kick_closed_loop")
    run(sc, duration_s=1.0)             # the first run fills the caches meant to be kept
    after_first = _alive()
    for _ in range(RUNS - 1):
        res = run(sc, duration_s=1.0)
    assert np.isfinite(res["rudder_deg"]).all()
    del res
    diagrams, systems = _alive()
    assert diagrams <= after_first[0], f"{diagrams} Diagrams alive after {RUNS} runs"
    assert systems <= after_first[1], f"{systems} Blocks alive after {RUNS} runs"


def _subclasses(cls):
    for c in cls.__subclasses__():
        yield c
        yield from _subclasses(c)


def test_every_system_class_visits_its_dict_once():
    """Cause 1: a Python subclass of a pydrake class without ``__slots__`` has its instance dict
    visited twice by the collector, which then never frees it. Every Block class the model
    imports, and the compiled system, are made by ``SystemMeta``."""
    classes = [Block, CompiledVectorSystem, *_subclasses(Block)]
    assert len(classes) > 20
    bare = [c.__qualname__ for c in classes
            if not isinstance(c, SystemMeta) or "__slots__" not in vars(c)]
    assert not bare
    s = Scale(2.0)
    assert sum(r is s.__dict__ for r in gc.get_referents(s)) == 1


def test_a_block_alone_and_in_a_diagram_is_freed():
    """Causes 1 and 2 together: a Block with ports and an output callback is freed, alone and
    with its Diagram, once nothing of the project's refers to it."""
    before = _alive()
    for _ in range(3):
        Scale(2.0)
        b = DiagramBuilder()
        b.AddSystem(Scale(2.0))
        d = b.Build()
        del b, d
    assert _alive() == before


def test_only_the_diagram_keeps_its_blocks_evaluable():
    """The callbacks hold their Block weakly: with only the Diagram left in Python, the collector
    must not free the Blocks, and their outputs still evaluate."""
    b = DiagramBuilder()
    s = b.AddSystem(Scale(2.5))
    b.ExportInput(s.get_input_port(0), "u")
    b.ExportOutput(s.get_output_port(0), "y")
    d = b.Build()
    del b, s
    gc.collect()
    ctx = d.CreateDefaultContext()
    d.get_input_port(0).FixValue(ctx, [2.0, -1.0])
    assert list(d.get_output_port(0).Eval(ctx)) == pytest.approx([5.0, -2.5])
