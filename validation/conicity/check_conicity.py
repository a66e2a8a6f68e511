"""Validation: equivalent conicity in its analytic limits (pure cone, Klingel's wavelength) and
the rigid contact geometry of a cone on a circular rail."""

import math

import numpy as np
import pytest

from exurail.geometry.conicity import equivalent_conicity, klingel_ode
from exurail.geometry.contact_search import contact_search
from exurail.geometry.profiles import circular_rail, conical_wheel
from exurail.geometry.placement import WheelsetTrack

Y = np.linspace(-0.012, 0.012, 2401)


@pytest.mark.parametrize("method", ["klingel", "harmonic", "regression"])
@pytest.mark.parametrize("lam", [0.05, 0.15, 0.4])
def test_pure_cone_returns_its_conicity(method, lam):
    got = equivalent_conicity(Y, 2 * lam * Y, [0.001, 0.003, 0.006], method)
    assert np.allclose(got, lam, rtol=1e-6)


@pytest.mark.parametrize("b0r0", [0.75 * 0.46, 0.5 * 0.5])
def test_klingel_wavelength(b0r0):
    """Klingel: a cone of conicity lam runs with wavelength 2 pi sqrt(b0 r0 / lam); the
    step-by-step integration of the kinematic equation measures that wavelength."""
    lam = 0.2
    wavelength = 2 * math.pi * math.sqrt(b0r0 / lam)
    got = klingel_ode(Y, 2 * lam * Y, 0.003, b0r0=b0r0)
    assert b0r0 * (2 * math.pi / wavelength) ** 2 == pytest.approx(got, rel=1e-6)
    assert equivalent_conicity(Y, 2 * lam * Y, 0.003, b0r0=b0r0) == pytest.approx(lam, rel=1e-7)


def test_energy_and_step_by_step_klingel_agree_on_s1002(sweep):
    y, r = sweep
    assert equivalent_conicity(y, r["dr_m"], 0.003) == pytest.approx(
        klingel_ode(y, r["dr_m"], 0.003), rel=2e-3)


def test_cone_on_circular_rail():
    """Cone of conicity lam on a circular rail of radius R, no cant: the roll
    phi = delta_r / (2 a) (a: lateral arm of the contact points) moves the contact point by
    -R phi on the rail and r phi on the wheel, so to first order in y
    delta_r = 2 lam y / (1 - lam (R + r) / a), and the contact angle is atan(lam) + phi."""
    lam, radius = 0.05, 0.30
    t = WheelsetTrack(wheel_left=conical_wheel(lam), rail_left=circular_rail(radius),
                      inclination=0.0, require_flange=False, gauge_depth=0.0005)
    y = np.linspace(-0.0005, 0.0005, 11)
    r = contact_search(t, y, 0.0)
    slope = np.polyfit(y, r["dr_m"], 1)[0]
    a, rc = r["cy_left_m"][5], r["r_left_m"][5]
    assert slope == pytest.approx(2 * lam / (1 - lam * (radius + rc) / a), rel=2e-3)
    assert np.allclose(r["delta_left_rad"], np.arctan(lam) + r["roll_rad"], atol=1e-7)
