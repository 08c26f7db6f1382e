"""Fixtures every test directory shares (the shared helper functions are in tests/helpers.py)."""
import logging

import pytest

from yaw_drake import cli


@pytest.fixture(scope="session")
def static_sweep_result():
    from yaw_drake.studies.validate import run_static_sweep
    return run_static_sweep()


@pytest.fixture(autouse=True)
def restore_logging(monkeypatch):
    """The logging state ``cli.main`` sets (levels, its stderr handler, Dask's variable) put
    back after every test, and its stderr handler taken off before each (a module-scoped
    fixture calling ``cli.main`` adds one before this runs): a handler left on the root logger
    writes a later test's log lines into the stream that test watches."""
    monkeypatch.delenv("DASK_LOGGING__DISTRIBUTED", raising=False)   # restored after the test
    root, ours = logging.getLogger(), logging.getLogger("yaw_drake")
    saved = ([h for h in root.handlers if not isinstance(h, cli._StderrHandler)], root.level,
             ours.level)
    root.handlers[:] = saved[0]
    yield
    root.handlers[:] = saved[0]
    root.setLevel(saved[1])
    ours.setLevel(saved[2])
