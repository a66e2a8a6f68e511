"""Polach's model against Kalker's linear theory (``creep_law = kalker_linear``) at small
creepage: equal for pure longitudinal and pure lateral creepage, different under combined
creepage by Polach's blended coefficient ``c_jj`` (README.md beside this file)."""

from __future__ import annotations

import math

import pytest

from exurail.mechanics.kalker import kalker_coefficients, kalker_linear_kernel
from exurail.mechanics.polach import polach_kernel

YOUNG, NU = 2.1e11, 0.3
G = YOUNG / (2 * (1 + NU))
#: a wheel load and ellipse of the S1002 / 60E1 tread (b/a about 2, as MODEL.md section 19)
Q = 54.5e3
A_SEMI, B_SEMI = 0.0055, 0.0110
MU = 0.4


def _c():
    return kalker_coefficients(A_SEMI, B_SEMI, NU)


def _polach(sx, sy, phi=0.0):
    c11, c22, c23 = _c()
    fx, fy, _mu = polach_kernel(sx, sy, phi, Q, A_SEMI, B_SEMI, MU, 1.0, 0.0, 30.0, G, c11, c22,
                                c23, 1.0, 1.0)
    return fx, fy


def _kalker(sx, sy, phi=0.0):
    c11, c22, c23 = _c()
    return kalker_linear_kernel(sx, sy, phi, A_SEMI, B_SEMI, G, c11, c22, c23)


@pytest.mark.parametrize("s", [1e-6, 1e-5])
def test_polach_and_kalker_linear_agree_for_pure_creepage(s):
    """At small pure longitudinal or pure lateral creepage Polach's force is Kalker's linear one
    (Polach's saturation is second order in its eps, below 1e-4 here)."""
    px, py = _polach(s, 0.0)
    kx, ky = _kalker(s, 0.0)
    assert py == 0.0 and ky == 0.0
    assert px == pytest.approx(kx, rel=1e-4)
    px, py = _polach(0.0, s)
    kx, ky = _kalker(0.0, s)
    assert px == 0.0 and kx == 0.0
    assert py == pytest.approx(ky, rel=1e-4)


@pytest.mark.parametrize("sx, sy", [(9e-6, 3e-6), (1e-6, 1e-6), (-2e-6, 7e-6)])
def test_polach_and_kalker_linear_differ_under_combined_creepage_by_cjj(sx, sy):
    """Under combined small creepage Polach uses one coefficient for both directions,
    ``c_jj = sqrt((c11 s_x/s)^2 + (c22 s_y/s)^2)`` (computed here from Kalker's coefficients):
    its longitudinal force is Kalker's times ``c_jj / c11`` and its lateral ``c_jj / c22``."""
    c11, c22, _c23 = _c()
    s = math.hypot(sx, sy)
    cjj = math.sqrt((c11 * sx / s) ** 2 + (c22 * sy / s) ** 2)
    px, py = _polach(sx, sy)
    kx, ky = _kalker(sx, sy)
    assert px / kx == pytest.approx(cjj / c11, rel=1e-4)
    assert py / ky == pytest.approx(cjj / c22, rel=1e-4)
    # and the blend is a difference that matters (c11 / c22 = 1.26 for this ellipse)
    assert abs(cjj / c11 - 1.0) > 0.01 or abs(cjj / c22 - 1.0) > 0.01
