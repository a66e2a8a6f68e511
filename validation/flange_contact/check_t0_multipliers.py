"""The t = 0 normal forces of a wheelset started on its flange: consistent with its creep forces.

With ``normal_forces = "multiplier"`` the normal forces of a step come from the z/roll
constraint's multipliers of the step before; at t = 0 from the consistent initial-acceleration
solve with friction (``exurail.mbs.wheelset._initial_loads``: the rigid wheelset released
laterally at rest, its normal forces solved together with the start's creep forces by the
kernel's joint normal/creep solve). Checked here against Newton's laws written out elsewhere
(``flange_rigid.rigid_balance_along``: y'' and both normal forces from the lateral, vertical and
roll balance on the LUT table's OWN geometry, with the run's OWN friction forces of that sample
applied as given forces; it does not call the kernel's normal-force path).

Criteria (README.md of this folder), from 7.5 mm new and 9 mm worn, no irregularities,
h = 0.1 ms, LUT and expfit, per wheel (N_s + N2_s):

1. the t = 0 sample equals the rigid balance with that sample's friction within 1 % of W
   (the wheel-set weight m g, 178 N);
2. it continues into the first step: the change from t = 0 to the first step (0.1 ms) equals
   the rigid balance's change over it (with each sample's own friction) within 1 % of W.

Budget, stated before measuring: (1) is algebraic, no integration: the secant solve's and the
kernel's joint iteration's tolerances (1e-9 of the load), the table's geometric consistency
(the constraint applies the normals' lateral resultant as ``-(z' F_z + roll' M_x)`` where the
rigid balance sums ``N n_y`` with the table's contact angles; for the LUT within 1 % of
max |W dz/dy'| on the tread, not known at the flange), no gyroscopic moment (no yaw rate) and
no curvature terms (y'_t = 0 at t = 0); 1 % of W as in ``check_lut_rigid_balance.py``.
(2) the integrator's first-order lag of the multipliers over one step, h dN/dt = 0.1 ms x
0.3-1.7 kN/ms = 30-170 N, plus the first step's start. Before (the frictionless release's
multipliers at t = 0) the t = 0 sample was off by about -650 N (LUT) on the flange wheel."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import exurail.mbs.simulate as simulate_module
from exurail.methods.contact_forces import N_OUT, OUT_KEYS
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "reference_model"))
from flange_rigid import rigid_balance_along  # noqa: E402

K = {name: i for i, name in enumerate(OUT_KEYS)}
W = 1813.0 * 9.81
TOL = 0.01 * W
STEP = 1e-4


def _first_rows(method_name, profile, y0, monkeypatch):
    """The t = 0 sample and the first step's of a run from the flange (every step recorded);
    returns the rows (t, q, v, the kernel outputs), the track and the method."""
    rows = {}
    columns = simulate_module._columns

    def keep(arr, *a, **k):
        rows["arr"] = arr.copy()
        return columns(arr, *a, **k)
    monkeypatch.setattr(simulate_module, "_columns", keep)
    # the shortest run the model file admits (0.1 m, 20 ms): only its first two rows are used
    model = load_model().set(["irregularities=none", "distance_m=0.1", f"y0_m={y0}",
                              f"step_s={STEP}", f"output_step_s={STEP}"])
    track = build_track(model, profile)
    method = build_method(method_name, track, model)
    r = simulate_module.simulate(model, track, method, irregularities_for(model), profile,
                                 progress=False)
    assert r.status == "complete", r.message
    a = rows["arr"]
    assert a[0, 0] == 0.0 and abs(a[1, 0] - STEP) < 1e-12
    return a[:2], track, method


@pytest.mark.parametrize("method_name", ["lut", "expfit"])
@pytest.mark.parametrize("profile,y0", [("new", 0.0075), ("worn", 0.009)])
def test_t0_normal_forces_are_the_rigid_balance_with_the_start_friction(method_name, profile,
                                                                         y0, monkeypatch):
    a, track, method = _first_rows(method_name, profile, y0, monkeypatch)
    o = a[:, 13:13 + N_OUT]
    found = {}
    for j in range(2):
        # each sample on its own, so that the balance's y' grid has a node at the sample's y'
        run = {"q": a[j:j + 1, 1:7], "v": a[j:j + 1, 7:13], "out": o[j:j + 1], "track": track}
        b = rigid_balance_along(run, geometry=lambda ys: method.geometry(ys, 0.0))
        for side in ("left", "right"):
            n = float(o[j, K[f"N_{side}"]] + o[j, K[f"N2_{side}"]])
            found[side, j] = (n, float(b[f"N_{side}"][0]))
    t0 = {s: found[s, 0][0] - found[s, 0][1] for s in ("left", "right")}
    step = {s: (found[s, 1][0] - found[s, 0][0]) - (found[s, 1][1] - found[s, 0][1])
            for s in ("left", "right")}
    print(f"{profile} {method_name}: t = 0 model - rigid balance [N] {t0}; first step's change, "
          f"model - rigid [N] {step}; samples (model, rigid) {found}")
    assert o[0, K["delta_left"]] > 0.5, "the start is not a flange contact"
    assert all(abs(v) <= TOL for v in t0.values()), (
        f"{profile} {method_name}: t = 0 normal forces - rigid balance with the start's friction "
        f"{t0} N, more than 1 % of W ({TOL:.0f} N)")
    assert all(abs(v) <= TOL for v in step.values()), (
        f"{profile} {method_name}: the change from t = 0 to the first step differs from the "
        f"rigid balance's by {step} N, more than 1 % of W ({TOL:.0f} N)")
