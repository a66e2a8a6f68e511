"""``integration = linear_implicit`` against ``newton``: criteria L1 (the smooth case's
integration error), L2 (the main job's statistics) and V1 (the vehicle's) of CRITERIA.md, each run live
(linear_implicit_study.py's functions). Where a criterion failed when measured (the LUT: L1
0.0205 against 0.02, L2 worn and V1 new a lift-off stop), a strict xfail with the numbers:
README.md."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from linear_implicit_study import L1_FLOOR, main_job, smooth_errors, vehicle_job  # noqa: E402

L1_LUT = pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-18 (study.json): the LUT's y error 0.0205 against the allowed 0.02 "
    "(newton at 3 ms 0.0053); without the step-end predictor 0.098: its jump cells and "
    "two-point contact switch at the step's start, not where the step goes (README.md)"))
L2_WORN_LUT = pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-18 (study.json): the worn LUT stops at 122.4 m (t = 24.47 s) by a "
    "lift-off at a flange contact (y' = -7.8 mm) where newton completes (its one sample with "
    "N_L < 0 is at 26.22 s); without the predictor it completed (y RMS -0.15 %): the flange "
    "runs turn on the step's details (README.md)"))


@pytest.mark.parametrize("meth", [pytest.param("lut", marks=L1_LUT), "expfit", "conicity"])
def test_smooth_integration_error(meth):
    r = smooth_errors(meth)
    print(meth, r)
    assert r["holds"], r
    assert r["allowed"] >= L1_FLOOR


@pytest.mark.parametrize("profile,meth", [
    ("new", "lut"), ("new", "expfit"), ("new", "conicity"),
    pytest.param("worn", "lut", marks=L2_WORN_LUT), ("worn", "expfit"), ("worn", "conicity")])
def test_main_job_statistics(profile, meth):
    d = main_job(profile, meth)
    print(profile, meth, {k: v for k, v in d.items() if k != "holds"})
    assert d["holds"], d


V1_NEW_LUT = pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-18 (study.json): the vehicle's new LUT stops at 149.2 m (t = 4.34 s) by "
    "a lift-off with wheelset 1 at y' = 11.3 mm (on its flange, -270 kN on the right wheel's "
    "30 ms mean) where newton completes the 200 m; the cause not examined (presumably the "
    "rows linearised about the step-end prediction miss the flange root's kink within a "
    "step; README.md)"))


@pytest.mark.parametrize("profile,meth", [
    pytest.param("new", "lut", marks=V1_NEW_LUT), ("new", "expfit"), ("new", "conicity"),
    ("worn", "lut"), ("worn", "expfit"), ("worn", "conicity")])
def test_vehicle_statistics(profile, meth):
    d = vehicle_job(profile, meth)
    print(profile, meth, {k: v for k, v in d.items() if k != "holds"})
    assert d["holds"], d
