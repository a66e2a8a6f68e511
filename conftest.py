"""Shared fixtures of tests/ and validation/: the default set-up and its contact search, built
once per test session."""

import numpy as np
import pytest

from exurail.geometry.contact_search import contact_search
from exurail.geometry.placement import WheelsetTrack

DATA = __import__("pathlib").Path(__file__).resolve().parent / "exurail" / "data" / "profiles"


@pytest.fixture(scope="session")
def track():
    return WheelsetTrack()


@pytest.fixture(scope="session")
def sweep(track):
    y = np.linspace(-0.012, 0.012, 1201)
    return y, contact_search(track, y, 0.0)


@pytest.fixture(scope="session")
def data_dir():
    return DATA


@pytest.fixture(scope="session")
def ensemble_3_seeds(tmp_path_factory):
    """The ensemble comparison's contract call (issue 9), run once per session:
    ``exurail compare --seeds 1 2 3 --profile new --set distance_m=60 --out DIR``;
    returns (DIR, the finished process with its stdout and stderr)."""
    import subprocess
    import sys
    out = tmp_path_factory.mktemp("ensemble")
    proc = subprocess.run([sys.executable, "-m", "exurail", "compare", "--seeds", "1", "2", "3",
                           "--profile", "new", "--set", "distance_m=60", "--out", str(out)],
                          capture_output=True, text=True, timeout=900)
    return out, proc
