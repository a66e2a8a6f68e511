"""The last state of a run is judged inside the run's try/except (review of issue 12): a bad
final state (the pre-step at ``end_time`` raising, as the reference elements' pre-step does for
a state they cannot evaluate) ends the run ``incomplete`` with the exception's message and the
rows recorded (``.incomplete.csv``), as a stop during the solve does; never "set-up failed" with
the rows thrown away. Checked for the vehicle and the single wheelset, by making the pre-step
raise at the final state alone (called after the solve returned)."""

import json
from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

from exurail.cli import main
from exurail.errors import SimulationError
from exurail.mbs import contact as contact_mod
from exurail.mbs import wheelset as wheelset_mod

ROOT = Path(__file__).resolve().parents[1]
MSG = "the final state is bad (test)"


@pytest.fixture
def bad_final_state(monkeypatch):
    """Every pre-step called after the solve returned (the final state's) raises
    SimulationError."""
    solved = {"done": False}
    solve = exu.MainSystem.SolveDynamic

    def solve_dynamic(mbs, *args, **kw):
        solved["done"] = False
        out = solve(mbs, *args, **kw)
        solved["done"] = True
        return out
    monkeypatch.setattr(exu.MainSystem, "SolveDynamic", solve_dynamic)

    def wrap(orig):
        def pre_step(self, mbs, t):
            if solved["done"]:
                raise SimulationError(MSG)
            return orig(self, mbs, t)
        return pre_step
    for cls in (contact_mod.WheelRailContact, wheelset_mod.WheelsetContact,
                wheelset_mod.ReferenceContact):
        monkeypatch.setattr(cls, "pre_step", wrap(cls.pre_step))


def test_vehicle_bad_final_state_is_incomplete_with_rows(tmp_path, bad_final_state):
    out = tmp_path / "v"
    assert main(["run", str(ROOT / "models" / "manchester_vehicle"), "--method", "lut",
                 "--profile", "new", "--set", "speed_mps=30", "--set", "distance_m=3",
                 "--set", "irregularities=none", "--set", "output_step_s=0.03",
                 "--out", str(out), "--quiet"]) != 0   # the CLI reports the stop
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    assert run["status"] == "incomplete" and run["message"] == MSG
    assert run["failed_iterates"] == 0              # the constraint methods count none
    assert not (out / "new_lut.csv").exists()
    a = np.loadtxt(out / "new_lut.incomplete.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(a) >= 3 and a[-1, 0] < 0.1           # the rows before the final state


def test_wheelset_bad_final_state_is_incomplete_with_rows(tmp_path, bad_final_state):
    out = tmp_path / "w"
    assert main(["run", str(ROOT / "models" / "single_wheelset"), "--method", "lut",
                 "--profile", "new", "--set", "speed_mps=30", "--set", "distance_m=3",
                 "--set", "irregularities=none", "--set", "output_step_s=0.03",
                 "--out", str(out), "--quiet"]) != 0   # the CLI reports the stop
    run = json.loads((out / "summary.json").read_text())["runs"][0]
    assert run["status"] == "incomplete" and run["message"] == MSG
    a = np.loadtxt(out / "new_lut.incomplete.csv", delimiter=",", skiprows=1, ndmin=2)
    assert len(a) >= 3 and a[-1, 0] < 0.1


def test_failed_iterates_reach_summary_json(tmp_path, monkeypatch):
    """The elements' ``failed_iterates`` summed into the run result and summary.json (key
    ``failed_iterates``): a reference element that counts 3 such iterates per pre-step."""
    orig = wheelset_mod.ReferenceContact.pre_step

    def pre_step(self, mbs, t):
        self.failed_iterates += 3
        return orig(self, mbs, t)
    monkeypatch.setattr(wheelset_mod.ReferenceContact, "pre_step", pre_step)
    out = tmp_path / "f"
    assert main(["run", str(ROOT / "models" / "single_wheelset"), "--method", "reference",
                 "--profile", "new", "--set", "speed_mps=30", "--set", "distance_m=0.3",
                 "--set", "irregularities=none", "--out", str(out), "--quiet"]) == 0
    runs = {r["method"]: r for r in json.loads((out / "summary.json").read_text())["runs"]}
    n = runs["reference"]["failed_iterates"]
    assert n >= 3 and n % 3 == 0, n
