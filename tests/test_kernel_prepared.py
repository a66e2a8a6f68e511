"""The contact kernel's per-point preparation (perf11): ``creep_prepare`` once per contact point
and ``creep_force_prepared`` per normal-force iterate give one contact's creep forces as the
formulas do at that normal force (creepages, Hertz ellipse, Kalker, Polach), and the load
sharing's Newton start meets the balance it solves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exurail.mechanics.creepage import contact_frame, creepage_kernel
from exurail.mechanics.hertz import G_TAB, M_TAB, N_COEF_TAB, LOG_RHO_STEP, N_TAB
from exurail.mechanics.kalker import creep_coefficients
from exurail.mechanics.normal_force import share_load
from exurail.mechanics.polach import polach_kernel
from exurail.methods.contact_forces import (KALKER_LINEAR, creep_force_prepared, creep_prepare,
                                            material_vector)


def _semi_axes(nf, cx, ky, young, nu):
    """Hertz semi-axes written out from the module's formulas and tables (not its kernels)."""
    a_c, b_c = 0.5 * cx, 0.5 * ky
    rho = max(a_c, b_c) / min(a_c, b_c)
    t = min(math.log(rho) / LOG_RHO_STEP, N_TAB - 1.000001)
    i = int(t)
    f = t - i
    m = M_TAB[i] + f * (M_TAB[i + 1] - M_TAB[i])
    n = N_COEF_TAB[i] + f * (N_COEF_TAB[i + 1] - N_COEF_TAB[i])
    assert G_TAB[i] <= 1.0
    c = (3.0 * nf * (1.0 - nu * nu) / (2.0 * young * (a_c + b_c))) ** (1.0 / 3.0)
    return (m * c, n * c) if a_c <= b_c else (n * c, m * c)


@pytest.mark.parametrize("creep_law", ["polach", "kalker_linear"])
def test_prepared_creep_force_equals_the_formulas_at_every_normal_force(creep_law):
    """Against the formulas written out (not against ``creep_force``, which calls it): Polach
    (1999/2005) and Kalker's linear theory, ``-G a b C11 xi_x``, ``-G a b (C22 xi_y +
    sqrt(a b) C23 phi)``."""
    rng = np.random.default_rng(11)
    mat = material_vector(friction=0.4, friction_ratio=0.4, friction_decay=0.6, ka=1.0, ks=0.4,
                          creep_law=creep_law)
    assert (mat[8] == KALKER_LINEAR) == (creep_law == "kalker_linear")
    young, nu, shear = mat[0], mat[1], mat[2]
    for _ in range(200):
        delta = rng.uniform(-0.05, 1.2)
        side = rng.choice([1.0, -1.0])
        nx, ny, nz = 0.0, -side * math.sin(delta), math.cos(delta)
        cx = math.cos(delta) / rng.uniform(0.42, 0.5)
        ky = rng.uniform(0.5, 80.0)
        px, py, pz = rng.uniform(-0.01, 0.01), side * rng.uniform(0.7, 0.8), rng.uniform(-0.5, -0.4)
        vy, vz = rng.uniform(-0.1, 0.1), rng.uniform(-0.05, 0.05)
        speed = rng.uniform(1.0, 50.0)
        wx, wy, wz = rng.uniform(-0.5, 0.5), speed / 0.46 * rng.uniform(0.99, 1.01), \
            rng.uniform(-0.5, 0.5)
        pre = creep_prepare(cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed)
        for nf in rng.uniform(100.0, 1.2e5, 4):
            got = creep_force_prepared(nf, pre, speed, mat)
            xi_x, xi_y, phi = creepage_kernel(speed, vy, vz, wx, wy, wz, px, py, pz, nx, ny, nz,
                                              speed)
            a, b = _semi_axes(nf, cx, ky, young, nu)
            c11, c22, c23 = creep_coefficients(a, b, nu)
            if creep_law == "kalker_linear":
                fx = -shear * a * b * c11 * xi_x
                fy = -shear * a * b * (c22 * xi_y + math.sqrt(a * b) * c23 * phi)
            else:
                fx, fy, _mu = polach_kernel(xi_x, xi_y, phi, nf, a, b, mat[3], mat[4], mat[5],
                                            speed, shear, c11, c22, c23, mat[6], mat[7])
            tx0, tx1, tx2, ty0, ty1, ty2 = contact_frame(nx, ny, nz)
            want = (fx, fy, xi_x, xi_y, phi, a, b, nf * nx + fx * tx0 + fy * ty0,
                    nf * ny + fx * tx1 + fy * ty1, nf * nz + fx * tx2 + fy * ty2,
                    fx * tx1 + fy * ty1, fx * tx2 + fy * ty2)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * nf)


def test_share_load_meets_its_balance_from_the_newton_start():
    """Tread and flange of both wheels with gaps: the forces carry (fz, mx) to 1e-9."""
    rng = np.random.default_rng(12)
    for _ in range(200):
        n = int(rng.integers(2, 5))
        K = rng.uniform(5e10, 2e11, 4)
        nz = rng.uniform(0.3, 1.0, 4)
        m = np.array([0.75, 0.7, -0.75, -0.7]) * rng.uniform(0.9, 1.1, 4)
        g = np.where(rng.random(4) < 0.5, 0.0, rng.uniform(0.0, 5e-5, 4))
        g[0] = 0.0
        fz = rng.uniform(2e4, 1.5e5)
        lo, hi = (m[:n] / nz[:n]).min(), (m[:n] / nz[:n]).max()
        mx = fz * rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
        out = np.zeros(4)
        st, dz, dphi = share_load(fz, mx, K, nz, m, g, n, out)
        assert st == 0, (st, fz, mx)
        assert abs(np.sum(out[:n] * nz[:n]) - fz) <= 1e-9 * fz
        assert abs(np.sum(out[:n] * m[:n]) - mx) <= 1e-9 * fz * np.abs(m[:n]).max()
        p = -(nz[:n] * dz + m[:n] * dphi) - g[:n]
        np.testing.assert_allclose(out[:n], K[:n] * np.clip(p, 0.0, None) ** 1.5, rtol=1e-12)


def test_share_load_newton_start_is_the_vertical_root(monkeypatch):
    """The start of share_load's damped Newton iteration (its Newton's method from above on
    h(t) = sum K nz <nz t - g>^1.5 - fz) is the root a bisection finds, to its 1e-6 of t; run in
    share_load's Python body with the damped iteration replaced by one that records its start."""
    from exurail.mechanics import normal_force as nfm
    starts = []

    def record(fz, mx, K, nz, m, g, n, out_N, x0, x1, p_ref, lev):
        starts.append((x0, x1))
        return 0, x0, x1
    monkeypatch.setattr(nfm, "_share_newton", record)
    rng = np.random.default_rng(13)
    for _ in range(200):
        n = int(rng.integers(2, 5))
        K = rng.uniform(5e10, 2e11, 4)
        nz = rng.uniform(0.3, 1.0, 4)
        m = np.array([0.75, 0.7, -0.75, -0.7]) * rng.uniform(0.9, 1.1, 4)
        g = np.where(rng.random(4) < 0.5, 0.0, rng.uniform(0.0, 5e-5, 4))
        g[0] = 0.0
        fz = rng.uniform(2e4, 1.5e5)
        lo, hi = (m[:n] / nz[:n]).min(), (m[:n] / nz[:n]).max()
        mx = fz * rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
        starts.clear()
        assert nfm.share_load.py_func(fz, mx, K, nz, m, g, n, np.zeros(4))[0] == 0
        (x0, x1), = starts

        def h(t):
            p = np.clip(nz[:n] * t - g[:n], 0.0, None)
            return float(np.sum(K[:n] * nz[:n] * p ** 1.5)) - fz
        a, b = 0.0, 1e-2
        assert h(a) < 0.0 < h(b)
        for _ in range(200):
            c = 0.5 * (a + b)
            a, b = (c, b) if h(c) < 0.0 else (a, c)
        assert x1 == 0.0
        assert abs(-x0 - b) <= 2e-6 * b, (-x0, b)
        assert -x0 >= a * (1.0 - 1e-12)                  # from above: not below the root
