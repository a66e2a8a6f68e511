"""A wheelset released on its flange: exurail's constraint method with multiplier normal forces
against the independent consistent rigid solution (rigid_release.py), and eq. 9's
inadmissibility there. Criteria and tolerances: README.md beside this file."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

from exurail.errors import SimulationError
from exurail.track.irregularities import Irregularities
from exurail.methods import make_method
from exurail.geometry.placement import WheelsetTrack
from exurail.mbs.wheelset import add_wheelset, install_pre_step, simulation_settings

sys.path.insert(0, str(Path(__file__).parent))
from rigid_release import rigid_release  # noqa: E402

W = 1813.0 * 9.81
MU = 1e-3              # practically frictionless (Polach needs mu > 0)


@pytest.fixture(scope="module")
def track():
    return WheelsetTrack()


@pytest.fixture(scope="module")
def lut(track):
    return make_method("lut", track)


def _ideal():
    return Irregularities(-5.0, 0.5, np.zeros(200), np.zeros(200), source="ideal")


def _run(method, y0, t_end, normal_forces="multiplier", step=1e-3):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ws = add_wheelset(mbs, method, _ideal(), speed=5.0, y0=y0, friction=MU,
                      normal_forces=normal_forces)
    rec = []

    def extra(mbs_, t):
        q = mbs_.GetNodeOutput(ws.node, exu.OutputVariableType.Coordinates)
        rec.append((q[0] / 5.0, q[1], ws.last[10], ws.last[24]))
        return True
    install_pre_step(mbs, [ws], extra)
    mbs.Assemble()
    err = None
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(simulation_settings(t_end, step=step))
    except Exception as exc:       # a lift-off stop is part of what is checked
        err = exc.__cause__ if isinstance(exc.__cause__, SimulationError) else exc
    finally:
        exu.config.printToConsole = True
    return np.array(rec), err


def test_released_from_rest_matches_model_md(track):
    """The independent solution itself, at the instant of release (the check of the check)."""
    expect = {6.4e-3: (780, 8940), 7.0e-3: (3920, 8010), 7.5e-3: (5260, 7660),
              8.0e-3: (6250, 7410)}
    for y0, (nl, nr) in expect.items():
        _t, _y, fl, fr = rigid_release(track, y0, t_end=1e-9)
        assert abs(fl[0] - nl) < 60 and abs(fr[0] - nr) < 60, (y0, fl[0], fr[0])


@pytest.mark.parametrize("y0", [7.5e-3, 8.0e-3])
def test_multiplier_normal_forces_follow_the_rigid_solution(track, lut, y0):
    """Until the flange unloads, the LUT wheelset (multiplier normal forces, h = 1 ms) follows the
    rigid solution: lateral position within 0.05 mm, and the normal forces, averaged over 6 ms
    windows (the piecewise-linear table makes the multipliers alternate from step to step),
    within 5 % of the static wheel load W/2 = 8.89 kN."""
    t_r, y_r, nl_r, nr_r = rigid_release(track, y0, t_end=0.06)
    i_unl = int(np.argmax(nl_r < 0)) if np.any(nl_r < 0) else len(t_r) - 1
    t_unl = t_r[i_unl]
    rec, _err = _run(lut, y0, 0.8 * t_unl + 0.012)
    t, y, nl, nr = rec[:, 0], rec[:, 1], rec[:, 2], rec[:, 3]
    keep = t <= 0.8 * t_unl
    y_ref = np.interp(t[keep], t_r, y_r)
    assert np.max(np.abs(y[keep] - y_ref)) < 5e-5
    tol = 0.05 * W / 2
    edges = np.arange(0.0, 0.8 * t_unl, 0.006)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t >= a) & (t < b)
        if sel.sum() < 3:
            continue
        tt = np.linspace(a, b, 50)
        assert abs(nl[sel].mean() - np.interp(tt, t_r, nl_r).mean()) < tol, (a, nl[sel].mean())
        assert abs(nr[sel].mean() - np.interp(tt, t_r, nr_r).mean()) < tol, (a, nr[sel].mean())


def test_the_flange_unloads_where_the_rigid_solution_says(track, lut):
    """Frictionless, the rigid wheelset leaves its flange while it slides down (N_flange < 0 in
    the independent solution at y' = 6.87 mm from y0 = 7.5 mm). The LUT wheelset's flange force
    (6 ms means) crosses zero within 0.15 mm of travel of that point, and the run then stops as
    lift-off (its criterion: the balance's normal force negative on a 30 ms mean, which comes
    some 15 ms, ~0.6 mm of sliding, after the crossing). (First written as "stops within 0.3 mm
    of the crossing", which forgot the 30 ms mean: measured 0.43 mm; replaced by this.)"""
    t_r, y_r, nl_r, _nr = rigid_release(track, 7.5e-3, t_end=0.06)
    assert np.any(nl_r < 0)
    y_unl = y_r[int(np.argmax(nl_r < 0))]
    rec, err = _run(lut, 7.5e-3, 0.2)
    assert isinstance(err, SimulationError) and "lift-off: the left wheel" in str(err), err
    t, y, nl = rec[:, 0], rec[:, 1], rec[:, 2]
    k = 6
    mean = np.convolve(nl, np.ones(k) / k, mode="valid")
    i = int(np.argmax(mean < 0))
    assert mean[i] < 0
    y_cross = y[i + k // 2]
    print(f"flange force crosses zero at y' = {y_cross * 1e3:.3f} mm (rigid {y_unl * 1e3:.3f} mm)")
    assert abs(y_cross - y_unl) < 1.5e-4, (y_cross, y_unl)
    y_stop = float(str(err).split("y' = ")[1].split(" mm")[0]) * 1e-3
    assert y_unl - 1.0e-3 < y_stop < y_unl


def test_eq9_is_inadmissible_on_the_flange(lut):
    """eq. 9 (balance) gives the other wheel a tensile force on the flange (MODEL.md §12: −0.94 kN
    at 7.5 mm): the run stops at once and names the cause; multiplier normal forces are positive
    there."""
    _rec, err = _run(lut, 7.5e-3, 0.01, normal_forces="balance", step=3e-3)
    assert isinstance(err, SimulationError)
    assert "eq. 9 has no admissible solution at y' = 7.500 mm (flange contact)" in str(err)
    rec, err = _run(lut, 7.5e-3, 0.006, step=3e-3)
    assert err is None and np.all(rec[:, 2] > 0) and np.all(rec[:, 3] > 0)
