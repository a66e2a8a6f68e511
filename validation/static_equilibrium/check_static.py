"""Validation: symmetric static equilibrium of a centred wheelset."""

import math

import pytest

from exurail.methods import make_method
from exurail.mechanics.normal_force import normal_forces
from exurail.rigs.contact import rig_forces

M, GRAV = 1813.0, 9.81


@pytest.fixture(scope="module", params=["lut", "expfit", "conicity"])
def method(request, track):
    return make_method(request.param, track)


def test_frictionless_balance_gives_mg_over_2cos(method):
    g = method.geometry(0.0, 0.0)
    dl, dr = float(g["delta_left_rad"]), float(g["delta_right_rad"])
    nl = (0.0, -math.sin(dl), math.cos(dl))
    nr = (0.0, math.sin(dr), math.cos(dr))
    ul = (0.0, float(g["cy_left_m"]), float(g["cz_left_m"]))
    ur = (0.0, float(g["cy_right_m"]), float(g["cz_right_m"]))
    fl, fr = normal_forces(nl, nr, ul, ur, (0.0, 0.0, -M * GRAV))
    assert dl == pytest.approx(dr, abs=1e-12)
    assert fl == pytest.approx(M * GRAV / (2 * math.cos(dl)), rel=1e-12)
    assert fr == pytest.approx(fl, rel=1e-12)
    # the lateral components of the normal forces cancel
    assert fl * nl[1] + fr * nr[1] == pytest.approx(0.0, abs=1e-9 * M * GRAV)


def test_rolling_centred_wheelset_is_symmetric(method):
    """Pure rolling at the centre (spin creepage present): equal normal forces, lateral forces
    and vertical balance."""
    r = rig_forces(method, 0.0, 0.0, 0.0, speed=5.0, wheel_load=M * GRAV / 2)
    assert r["left"]["normal_force_N"] == pytest.approx(r["right"]["normal_force_N"], rel=1e-9)
    assert r["total"]["Fy_N"] == pytest.approx(0.0, abs=1e-6)
    assert r["total"]["Fz_N"] == pytest.approx(M * GRAV, rel=1e-9)
    assert r["left"]["fx_N"] == pytest.approx(r["right"]["fx_N"], rel=1e-9)
    assert r["left"]["spin_1pm"] == pytest.approx(-r["right"]["spin_1pm"], rel=1e-9)
