"""Shared by the diagnosis tests: one local Dask cluster for the session."""
import pytest


@pytest.fixture(scope="session")
def client():
    from yaw_drake.diagnose.parallel import Runner
    r = Runner(workers=2, progress=False)
    yield r.client
    r.close()
