"""Load sharing among several contact points (exurail.mechanics.normal_force.share_load): eq. 9 with one
point per wheel, continuity where a second point comes into contact, failures reported by
status (never NaN), and the wrapper's input checks."""

import math

import numpy as np
import pytest

from exurail.errors import InputError, LiftOffError
from exurail.mechanics.normal_force import (SHARE_BAD_INPUT, SHARE_MOMENT, SHARE_NO_LOAD, SHARE_OK,
                                            contact_point_terms, normal_force_kernel, share_load,
                                            shared_normal_forces)

W = 1813.0 * 9.81
E, NU = 2.1e11, 0.3


def point(side, delta, cy, cz, ky, r=0.46):
    k, nz, m, ok = contact_point_terms(side, delta, r, cy, cz, ky, E, NU)
    assert ok
    return k, nz, m


def eq9(pl, pr, fz, mx):
    """Eq. 9 (normal_force_kernel) for one point per wheel: returns (f_L, f_R, ok)."""
    (dl, cyl, czl), (dr, cyr, czr) = pl, pr
    nl = (0.0, -math.sin(dl), math.cos(dl))
    nr = (0.0, math.sin(dr), math.cos(dr))
    zero = (0.0, 0.0, 0.0)
    # the kernel's right-hand side is -(F_ext)_z, -(M_ext)_x: the load carried is (fz, mx)
    return normal_force_kernel(nl, nr, (0.0, cyl, czl), (0.0, cyr, czr), zero, zero, -fz, -mx)


def test_one_point_per_wheel_is_eq9():
    rng = np.random.default_rng(7)
    worst, n_ok, n_lift = 0.0, 0, 0
    for _ in range(3000):
        pl = (rng.uniform(-0.05, 1.25), rng.uniform(0.70, 0.76), -rng.uniform(0.44, 0.48))
        pr = (rng.uniform(-0.05, 1.25), -rng.uniform(0.70, 0.76), -rng.uniform(0.44, 0.48))
        kl, nzl, ml = point(1.0, *pl, rng.uniform(0.5, 130.0))
        kr, nzr, mr = point(-1.0, *pr, rng.uniform(0.5, 130.0))
        fz = W * rng.uniform(0.3, 4.0)
        mx = W * rng.uniform(-0.4, 0.4)
        fl, fr, ok = eq9(pl, pr, fz, mx)
        assert ok
        out = np.full(2, np.nan)
        st, dz, dphi = share_load(fz, mx, np.array([kl, kr]), np.array([nzl, nzr]),
                                  np.array([ml, mr]), np.zeros(2), 2, out)
        assert np.all(np.isfinite(out)) and math.isfinite(dz) and math.isfinite(dphi)
        if fl > 0 and fr > 0:
            assert st == SHARE_OK
            worst = max(worst, abs(out[0] - fl) / abs(fl), abs(out[1] - fr) / abs(fr))
            # the offset is the Hertz approach of each point along its normal
            for k, nz, m, f in ((kl, nzl, ml, fl), (kr, nzr, mr, fr)):
                assert -(nz * dz + m * dphi) == pytest.approx((f / k) ** (2 / 3), rel=1e-8)
            n_ok += 1
        else:
            # eq. 9 needs a tensile force: a wheel lifts off, reported as such
            assert st == SHARE_MOMENT and np.all(out == 0.0)
            n_lift += 1
    assert worst < 1e-9
    assert n_ok > 1000 and n_lift > 100


def three_points(g2):
    """Left tread, right tread and a left flange-root point at normal gap g2 (new S1002-like
    data from the contact search at y' = 4.95 mm)."""
    pts = [point(1.0, 0.125, 0.7326, -0.4610, 4.0), point(-1.0, 0.02, -0.7420, -0.4575, 0.6),
           point(1.0, 0.297, 0.7216, -0.4632, 47.5)]
    k, nz, m = (np.array(v) for v in zip(*pts))
    return k, nz, m, np.array([0.0, 0.0, g2])


def test_balance_is_met_with_several_points():
    k, nz, m, g = three_points(2e-6)
    out = np.zeros(3)
    st, dz, dphi = share_load(W, 300.0, k, nz, m, g, 3, out)
    assert st == SHARE_OK and np.all(out > 0)
    assert np.dot(out, nz) == pytest.approx(W, rel=1e-11)
    assert np.dot(out, m) == pytest.approx(300.0, abs=1e-10 * W)
    p = -(nz * dz + m * dphi) - g
    assert out == pytest.approx(k * p ** 1.5, rel=1e-12)


def test_continuous_where_the_second_point_comes_into_contact():
    k, nz, m, _ = three_points(0.0)
    # one point per wheel: the approach the second point would need to touch
    two = np.zeros(2)
    st, dz1, dp1 = share_load(W, 0.0, k[:2], nz[:2], m[:2], np.zeros(2), 2, two)
    assert st == SHARE_OK
    g_onset = -(nz[2] * dz1 + m[2] * dp1)
    assert 5e-6 < g_onset < 5e-5
    gaps = np.linspace(1.5 * g_onset, 0.0, 3001)
    forces = []
    for g2 in gaps:
        out = np.zeros(3)
        st, _, _ = share_load(W, 0.0, k, nz, m, np.array([0.0, 0.0, g2]), 3, out)
        assert st == SHARE_OK
        forces.append(out.copy())
    forces = np.array(forces)
    far = gaps > g_onset
    # beyond the onset the second point is unloaded and the others are eq. 9's
    assert np.all(forces[far, 2] == 0.0)
    assert np.max(np.abs(forces[far, :2] - two)) < 1e-9 * W
    # just inside it the second point takes load at once and smoothly: 0 < N2 <= K2 eps^1.5
    # (its approach is at most the gap closed, eps = g_onset - g2, as the wheelset rises)
    for eps in (1e-9, 1e-8, 1e-7, 1e-6):
        out = np.zeros(3)
        share_load(W, 0.0, k, nz, m, np.array([0.0, 0.0, g_onset - eps]), 3, out)
        assert 0.0 < out[2] <= k[2] * eps ** 1.5 * (1 + 1e-9)
    # no step anywhere: the largest change between neighbouring gaps (1.5 g_onset / 3000
    # apart) is what the Hertz stiffness of the loaded points allows, far below a step
    steps = np.max(np.abs(np.diff(forces, axis=0)), axis=1)
    dN_dg = 1.5 * W / g_onset            # order of the points' stiffness K p^0.5
    assert steps.max() < 3 * dN_dg * (gaps[0] - gaps[1])
    # at g2 = 0 the flange-root point carries a large share
    assert forces[-1, 2] > 0.3 * W / 2


def test_failures_are_statuses_not_nans():
    k, nz, m, g = three_points(0.0)
    out = np.full(3, np.nan)
    assert share_load(0.0, 0.0, k, nz, m, g, 3, out)[0] == SHARE_NO_LOAD
    assert np.all(out == 0.0)
    assert share_load(-W, 0.0, k, nz, m, g, 3, out)[0] == SHARE_NO_LOAD
    # a roll moment beyond the steepest lever: no compressive solution
    assert share_load(W, 2.0 * W, k, nz, m, g, 3, out)[0] == SHARE_MOMENT
    assert np.all(out == 0.0)
    bad = k.copy()
    bad[1] = np.nan
    assert share_load(W, 0.0, bad, nz, m, g, 3, out)[0] == SHARE_BAD_INPUT
    assert share_load(W, 0.0, k, nz, m, g, 4, out)[0] == SHARE_BAD_INPUT
    assert share_load(W, 0.0, -k, nz, m, g, 3, out)[0] == SHARE_BAD_INPUT
    assert np.all(np.isfinite(out))


def test_symmetric_two_point_contact_on_both_wheels():
    tread_l = point(1.0, 0.024, 0.7468, -0.4603, 0.75)
    flange_l = point(1.0, 0.062, 0.7364, -0.4606, 7.9)
    tread_r = point(-1.0, 0.024, -0.7468, -0.4603, 0.75)
    flange_r = point(-1.0, 0.062, -0.7364, -0.4606, 7.9)
    k, nz, m = (np.array(v) for v in zip(tread_l, tread_r, flange_l, flange_r))
    out = np.zeros(4)
    st, dz, dphi = share_load(W, 0.0, k, nz, m, np.array([0.0, 0.0, 8e-6, 8e-6]), 4, out)
    assert st == SHARE_OK
    assert dphi == pytest.approx(0.0, abs=1e-15)
    assert out[0] == pytest.approx(out[1], rel=1e-12) and out[2] == pytest.approx(out[3],
                                                                                 rel=1e-12)
    assert out[2] > 0


def test_wrapper_checks_its_input():
    k, nz, m, g = three_points(1e-6)
    n, dz, dphi = shared_normal_forces(W, 0.0, k, nz, m, g)
    assert n.shape == (3,) and np.dot(n, nz) == pytest.approx(W)
    with pytest.raises(InputError, match="same length"):
        shared_normal_forces(W, 0.0, k, nz, m, g[:2])
    with pytest.raises(InputError, match="same length"):
        shared_normal_forces(W, 0.0, np.ones(5), np.ones(5), np.ones(5), np.zeros(5))
    with pytest.raises(InputError, match="'lever'"):
        shared_normal_forces(W, 0.0, k, nz, [0.7, np.nan, 0.6], g)
    with pytest.raises(InputError, match="stiffness must be positive"):
        shared_normal_forces(W, 0.0, -k, nz, m, g)
    with pytest.raises(InputError, match="normal_z"):
        shared_normal_forces(W, 0.0, k, [0.99, 0.0, 0.95], m, g)
    with pytest.raises(InputError, match="gap"):
        shared_normal_forces(W, 0.0, k, nz, m, [0.0, -1e-6, 0.0])
    with pytest.raises(InputError, match="vertical_force"):
        shared_normal_forces(float("nan"), 0.0, k, nz, m, g)
    with pytest.raises(LiftOffError, match="lifts off"):
        shared_normal_forces(-1.0, 0.0, k, nz, m, g)
    with pytest.raises(LiftOffError, match="roll moment cannot be carried"):
        shared_normal_forces(W, 3.0 * W, k, nz, m, g)


def test_started_from_an_offset_it_finds_share_loads_solution():
    """share_load_from (the warm start of the two-point creep iteration) gives share_load's
    forces and offset from starts near the solution, far from it, with no point in contact
    (its cold start then) and non-finite; and its failures as share_load's."""
    from exurail.mechanics.normal_force import share_load_from
    rng = np.random.default_rng(11)
    for g2 in (0.0, 2e-6, 8e-6):
        k, nz, m, g = three_points(g2)
        for _ in range(200):
            fz = W * rng.uniform(0.5, 3.0)
            mx = W * rng.uniform(-0.05, 0.05)
            cold = np.zeros(3)
            st, dz, dphi = share_load(fz, mx, k, nz, m, g, 3, cold)
            assert st == SHARE_OK
            for dz0, dp0 in ((dz * 1.01, dphi * 0.99 + 1e-7), (dz * 3.0, -dphi), (1e-3, 0.0),
                             (dz * 0.2, 5e-3), (math.nan, 0.0)):
                warm = np.full(3, np.nan)
                st2, dz2, dp2 = share_load_from(fz, mx, k, nz, m, g, 3, warm, dz0, dp0)
                assert st2 == SHARE_OK
                assert warm == pytest.approx(cold, rel=1e-9, abs=1e-9 * fz)
                assert dz2 == pytest.approx(dz, rel=1e-9)
    k, nz, m, g = three_points(0.0)
    out = np.zeros(3)
    assert share_load_from(-W, 0.0, k, nz, m, g, 3, out, -1e-4, 0.0)[0] == SHARE_NO_LOAD
    assert share_load_from(W, 2.0 * W, k, nz, m, g, 3, out, -1e-4, 0.0)[0] == SHARE_MOMENT
    assert np.all(out == 0.0)
