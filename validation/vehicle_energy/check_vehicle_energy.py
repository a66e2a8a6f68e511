"""Manchester vehicle 1, frictionless and undamped, keeps its total mechanical energy to 1 % of
the disturbance energy over 10 s (generalized-alpha, spectral radius 1). Criteria, the energy's
terms, why the constraints do no work, and the measured values: README.md."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import energy as E  # noqa: E402

#: the tolerance: 1 % of the energy that can move (README)
TOL = 0.01
DURATION = 10.0
SPEED = 5.0


def _first_jump_m(profile):
    """|y'| of the LUT's contact jump nearest to the centre at ga = 0 [m]."""
    model = E.energy_model()
    t = E.build_method("lut", E.build_track(model, profile), model).contact_table
    ig = int(np.argmin(np.abs(t.ga)))
    ys = [abs(t.y[i]) for s in ("left", "right") for i in np.flatnonzero(
        np.asarray(t.data[f"jump_{s}"])[ig][:-1])]
    return min(ys)


def test_bump_stop_energy_is_the_integral_of_its_force_table():
    bump = E.energy_model().vehicle.secondary.bump_stop
    h = 1e-7
    for u in np.concatenate([np.linspace(-0.07, 0.07, 53), [0.0251, 0.0449, 0.0651]]):
        f = (E.bump_stop_energy(bump, u + h) - E.bump_stop_energy(bump, u - h)) / (2 * h)
        assert f == pytest.approx(bump.force(u), rel=1e-5, abs=1e-3), u
    # and against the ramps the connector evaluates (compiled): the same law
    for u in (0.027, 0.043, 0.063, 0.07):
        ramps = sum(s * max(0.0, u - d) for d, s in bump.ramps())
        assert ramps == pytest.approx(bump.force(u), rel=1e-9)
    assert E.bump_stop_energy(bump, 0.025) == 0.0
    assert E.bump_stop_energy(bump, 0.030) == pytest.approx(0.5 * 600.0 * 0.005)


@pytest.mark.parametrize("method, profile", [("conicity", "new"), ("conicity", "worn"),
                                             ("lut", "worn")])
def test_the_vehicle_keeps_its_energy(method, profile):
    r = E.energy_run(method, profile, speed=SPEED, duration=DURATION)
    assert r["status"] == "complete", r["status"]
    assert r["t"][-1] == pytest.approx(DURATION)
    d_e, e_move = E.drift(r)
    # the disturbance is what it is meant to be: ~65 J above the static equilibrium
    assert 50.0 < e_move < 80.0, e_move
    if method == "lut":
        # the wheelsets stay on one side of the LUT's contact jumps (README)
        assert r["y_max_m"] < _first_jump_m(profile) - 2e-4, r["y_max_m"]
    assert d_e <= TOL * e_move, (f"{profile}/{method}: max |E - E0| = {d_e:.4f} J = "
                                 f"{100 * d_e / e_move:.3f} % of E_move {e_move:.2f} J")


def test_the_check_sees_the_primary_dampers():
    """Put the primary suspension's own lateral and vertical dampers back (2 and 4 kN s/m per
    axlebox): the energy they take must show far beyond the tolerance."""
    r = E.energy_run("conicity", "worn", speed=SPEED, duration=3.0,
                     extra_damping=(2000.0, 4000.0))
    d_e, e_move = E.drift(r)
    assert d_e > 5 * TOL * e_move, (d_e, e_move)


@pytest.mark.xfail(strict=True, reason=(
    "the reference on new wheels is not conservative (README): frictionless and undamped its "
    "energy changes by 1.90 J in 1 s and at most 3.22 J (4.9 %) over 10 s against E_move 65 J; "
    "measured (nonpotential.py) it is the work of the non-potential part of its elastic force "
    "(the shares' gradient the larger part, K_H's the smaller) and of its normal forces' spin "
    "torque; the conservative kernel of branch refcons-conservative keeps 0.76 % over 10 s but "
    "is not merged (README); the worn reference keeps 0.22 % over 10 s"))
def test_the_reference_keeps_its_energy_new():
    r = E.energy_run("reference", "new", speed=SPEED, duration=1.0)
    assert r["status"] == "complete", r["status"]
    d_e, e_move = E.drift(r)
    assert d_e <= TOL * e_move, (d_e, e_move)
