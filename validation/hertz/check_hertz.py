"""Validation: Hertz contact against the analytic sphere-on-plane solution and the m-n table."""

import csv
import math
from pathlib import Path

import pytest

from exurail.mechanics.hertz import hertz_coefficients, hertz_ellipse

HERE = Path(__file__).parent
E, NU = 2.1e11, 0.3
E_STAR = E / (2 * (1 - NU**2))


@pytest.mark.parametrize("radius,force", [(0.01, 100.0), (0.3, 1e5), (0.46, 5e4)])
def test_sphere_on_plane(radius, force):
    """a = b = (3 N R / (4 E*))^(1/3), approach = a^2 / R, p0 = 3 N / (2 pi a^2)."""
    h = hertz_ellipse(force, 1 / radius, 1 / radius, E, NU)
    a = (3 * force * radius / (4 * E_STAR)) ** (1 / 3)
    assert h.a == pytest.approx(a, rel=1e-9) and h.b == pytest.approx(a, rel=1e-9)
    assert h.approach == pytest.approx(a * a / radius, rel=1e-9)
    assert h.p0 == pytest.approx(3 * force / (2 * math.pi * a * a), rel=1e-9)
    assert h.stiffness * h.approach**1.5 == pytest.approx(force, rel=1e-9)


def _rows():
    with open(HERE / "mn_table.csv") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


@pytest.mark.parametrize("row", _rows(), ids=lambda r: f"theta={r['theta_deg']}")
def test_mn_table(row):
    th = float(row["theta_deg"])
    m, n, r, g = hertz_coefficients(th)
    # exact values (4-5 significant digits in the reference)
    assert m == pytest.approx(float(row["m_exact"]), rel=6e-4)
    assert n == pytest.approx(float(row["n_exact"]), rel=6e-4)
    assert r == pytest.approx(float(row["r_exact"]), rel=6e-4)
    # the classic table within its known accuracy of 0.7 %
    assert m == pytest.approx(float(row["m_table"]), rel=7.5e-3)
    assert n == pytest.approx(float(row["n_table"]), rel=7.5e-3)
    # the per-step ellipse (table inversion) agrees with the exact coefficients
    c = math.cos(math.radians(th))
    A, B = 1 - c, 1 + c
    h = hertz_ellipse(1e5, 2 * A, 2 * B, E, NU)
    scale = (3 * 1e5 * (1 - NU**2) / (2 * E * (A + B))) ** (1 / 3)
    assert h.a == pytest.approx(m * scale, rel=1e-6)
    assert h.b == pytest.approx(n * scale, rel=1e-6)


def test_ellipse_orientation_follows_curvatures():
    """The major axis lies along the direction of smaller curvature sum."""
    h = hertz_ellipse(5e4, 1 / 0.46, 1 / 0.3 + 0.5)
    assert h.a > h.b
    h2 = hertz_ellipse(5e4, 1 / 0.46, 0.2)
    assert h2.b > h2.a
