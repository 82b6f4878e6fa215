"""Shared fixtures of the Python tests: coarse runs made once per session, in pytest's temporary
folders. The tests import the `celldry` built in build/python (PYTHONPATH, set by CTest)."""
import pytest

import celldry


@pytest.fixture(scope="session")
def dried_run(tmp_path_factory):
    """A coarse apple dried to X/X0 = 0.5 (after its fresh state) with a trajectory every 500 steps."""
    out = tmp_path_factory.mktemp("dried-run")
    return celldry.run("apple", moisture=0.5, resolution="coarse", out=out, threads=1, dump_every=500)


@pytest.fixture(scope="session")
def coarse_series(tmp_path_factory):
    """A coarse potato series: the fresh state and X/X0 = 0.5."""
    out = tmp_path_factory.mktemp("series")
    return celldry.series("potato", states=[1, 0.5], resolution="coarse", out=out, threads=1)
