"""The contact kernel's per-point preparation (perf11): ``creep_prepare`` once per contact point
and ``creep_force_prepared`` per normal-force iterate give one contact's creep forces as the
formulas do at that normal force (creepages, Hertz ellipse, Kalker, Polach), and the load
sharing's Newton start meets the balance it solves."""

from __future__ import annotations

import math

import numpy as np

from exurail.mechanics.creepage import contact_frame, creepage_kernel
from exurail.mechanics.hertz import G_TAB, M_TAB, N_COEF_TAB, LOG_RHO_STEP, N_TAB
from exurail.mechanics.kalker import creep_coefficients
from exurail.mechanics.normal_force import share_load
from exurail.mechanics.polach import polach_kernel
from exurail.methods.contact_forces import (creep_force, creep_force_prepared, creep_prepare,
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


def test_prepared_creep_force_equals_the_formulas_at_every_normal_force():
    rng = np.random.default_rng(11)
    mat = material_vector(friction=0.4, friction_ratio=0.4, friction_decay=0.6, ka=1.0, ks=0.4)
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
            np.testing.assert_array_equal(got, creep_force(nf, cx, ky, px, py, pz, nx, ny, nz,
                                                           vy, vz, wx, wy, wz, speed, mat))
            xi_x, xi_y, phi = creepage_kernel(speed, vy, vz, wx, wy, wz, px, py, pz, nx, ny, nz,
                                              speed)
            a, b = _semi_axes(nf, cx, ky, young, nu)
            c11, c22, c23 = creep_coefficients(a, b, nu)
            fx, fy, _mu = polach_kernel(xi_x, xi_y, phi, nf, a, b, mat[3], mat[4], mat[5], speed,
                                        shear, c11, c22, c23, mat[6], mat[7])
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
