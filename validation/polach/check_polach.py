"""Validation: Polach's creep force model against its analytic limits and the published shape
of the 2005 dry and wet curves."""

import numpy as np
import pytest

from exurail.mechanics.hertz import hertz_ellipse
from exurail.mechanics.kalker import kalker_coefficients
from exurail.mechanics.polach import POLACH_PRESETS, polach, polach_2005

G, NU = 8.077e10, 0.3
N = 50e3
ELL = hertz_ellipse(N, 1 / 0.46, 1 / 0.3 + 1 / 0.5)   # a tread contact
A, B = ELL.a, ELL.b
C11, C22, C23 = kalker_coefficients(A, B, NU)


@pytest.mark.parametrize("s", [1e-8, 1e-7, 1e-6])
def test_kalker_linear_limit(s):
    fx, _ = polach(s, 0.0, 0.0, N, A, B)
    _, fy = polach(0.0, s, 0.0, N, A, B)
    _, fys = polach(0.0, 0.0, s * 10, N, A, B)
    assert fx == pytest.approx(-G * A * B * C11 * s, rel=1e-4)
    assert fy == pytest.approx(-G * A * B * C22 * s, rel=1e-4)
    assert fys == pytest.approx(-G * (A * B) ** 1.5 * C23 * s * 10, rel=1e-4)


def test_reduced_initial_slope_2005():
    """Polach 2005: the initial slope is Kalker's times (kA + kS) / 2."""
    s = 1e-7
    for name in ("dry", "wet"):
        p = POLACH_PRESETS[name]
        fx, _ = polach_2005(s, 0.0, 0.0, N, A, B, speed=10.0, condition=name)
        assert fx == pytest.approx(-G * A * B * C11 * s * (p.ka + p.ks) / 2, rel=1e-4)


@pytest.mark.parametrize("sx,sy,spin", [(0.5, 0.0, 0.0), (0.0, 0.5, 0.0), (0.3, 0.4, 0.0),
                                        (0.3, -0.4, 2.0), (1.0, 1.0, 0.0)])
def test_saturation_at_mu_n(sx, sy, spin):
    fx, fy = polach(sx, sy, spin, N, A, B, friction=0.4)
    assert np.hypot(fx, fy) == pytest.approx(0.4 * N, rel=2e-3)


def test_forces_oppose_creepage():
    rng = np.random.default_rng(3)
    sx, sy = rng.normal(0, 3e-3, 200), rng.normal(0, 3e-3, 200)
    fx, fy = polach(sx, sy, 0.0, N, A, B)
    assert np.all(fx * sx <= 0) and np.all(fy * sy <= 0)
    assert np.all(fx * sx + fy * sy < 0)


def test_published_shape_of_the_2005_dry_and_wet_curves():
    """Polach (2005), Wear 258, figs. 8-10 and Table 2: with falling friction the adhesion
    curve rises, reaches a maximum and falls towards mu_inf = A mu0 at large slip velocity;
    the wet curve lies far below the dry one and peaks at a larger creepage."""
    s = np.geomspace(1e-4, 1.0, 600)
    speed = 30.0
    curves = {}
    for name in ("dry", "wet"):
        fx, _ = polach_2005(s, 0.0, 0.0, N, A, B, speed=speed, condition=name)
        curves[name] = -fx / N
        p = POLACH_PRESETS[name]
        k = int(np.argmax(curves[name]))
        assert 0 < k < s.size - 1                               # an interior maximum
        assert curves[name][-1] < curves[name][k] - 0.02         # then falling
        far, _ = polach_2005(20.0, 0.0, 0.0, N, A, B, speed=speed, condition=name)
        assert -far / N == pytest.approx(p.A * p.mu0, rel=0.02)  # towards mu_inf
        assert curves[name][k] < p.mu0                           # below the static friction
    assert np.all(curves["wet"] < curves["dry"])
    assert s[np.argmax(curves["wet"])] > s[np.argmax(curves["dry"])]
    assert 0.30 < curves["dry"].max() < 0.55 and 0.10 < curves["wet"].max() < 0.30
