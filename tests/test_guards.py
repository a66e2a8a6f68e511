"""Guards of issue 8, item 7: the relative singularity criterion of the 2x2 normal-force balance,
the finite-difference Jacobian's handling of failed perturbed evaluations and of LUT contact
jumps, and the flange-climb judgement (docs/normal_forces.md, "A run stops"; the README's
"When a run stops")."""

import math

import numpy as np
import pytest

import exurail.mbs.wheelset as W
from exurail.errors import SimulationError
from exurail.mechanics.normal_force import normal_force_kernel
from exurail.methods.contact_forces import (I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_OUT,
                                            material_vector, solve_2x2)
from exurail.methods.constrained import N_GEOMETRY, geometry_kernel
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import from_spec
from exurail.vehicle.wheelset import WheelsetParameters

PAR = WheelsetParameters()


# -- (a) the 2x2 singularity criterion is relative ---------------------------------------------

def _nearly_singular(eps):
    """A 2x2 balance whose |det| / (product of the column norms) is about eps / 2."""
    return 1.0, 1.0, 1.0, 1.0 + eps


@pytest.mark.parametrize("eps, singular", [(1e-11, True), (1e-6, False)])
def test_solve_2x2_flags_the_same_system_at_any_scale(eps, singular):
    """The wheelset kernels' solve_2x2: the same nearly singular system scaled by 1e6 and
    1e-6 (any units) is flagged exactly as the unscaled one."""
    a = _nearly_singular(eps)
    for s in (1.0, 1e6, 1e-6):
        *_x, ok = solve_2x2(*(s * v for v in a), 1.0, 2.0)
        assert (not ok) == singular, (eps, s)


@pytest.mark.parametrize("eps, singular", [(1e-11, True), (1e-6, False)])
def test_public_normal_force_kernel_flags_the_same_system_at_any_scale(eps, singular):
    """mechanics.normal_force.normal_force_kernel (eq. 9 on 3-tuples): the normals and arms
    of a nearly singular balance (a11 = n_L,z, a21 = (u_L x n_L)_x, ...), all entries scaled
    by 1e6 and 1e-6, are flagged as the unscaled one (an absolute |det| < 1e-12 flags none of
    the eps = 1e-11 systems but the 1e-6-scaled one)."""
    a11, a12, a21, a22 = _nearly_singular(eps)
    for s in (1.0, 1e6, 1e-6):
        # n = (0, 0, s a1j) and u = (0, a2j / a1j, 0): (u x n)_x = u_y n_z = s a2j
        nl, nr = (0.0, 0.0, s * a11), (0.0, 0.0, s * a12)
        ul, ur = (0.0, a21 / a11, 0.0), (0.0, a22 / a12, 0.0)
        *_f, ok = normal_force_kernel(nl, nr, ul, ur, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                      -1.0, 0.0)
        assert (not ok) == singular, (eps, s)


# -- (b) the finite-difference Jacobian ----------------------------------------------------------

@pytest.fixture(scope="module")
def contact():
    """A LUT wheelset contact element on ideal track (new S1002), no Exudyn system: the
    compiled force and Jacobian kernels are called directly."""
    model = load_model()
    method = build_method("lut", build_track(model, "new"), model)
    irr = from_spec("none", 50.0)
    return W.WheelsetContact(method, irr, PAR, 5.0, material_vector())


def _state(y):
    q = np.array([1.0, y, 0.0, 0.0, 0.0, 0.0])
    q_t = np.array([5.0, 0.0, 0.0, 0.0, 0.0, 5.0 / 0.46])
    return q, q_t


def _force(e, q, q_t):
    res = np.zeros(6)
    st = W._generalized(MULTIPLIER, *e._kargs, e.material, *e._irr, q, q_t, PAR.mass * 9.81,
                        0.0, np.zeros(4), np.empty(N_GEOMETRY), np.zeros(N_OUT), res)
    return st, res


def _jacobian(e, q, q_t, stale=np.nan):
    """The Jacobian (f_q = 1, f_qt = 0) with its perturbation work arrays pre-filled with
    ``stale``: a column taken from a failed evaluation would carry it."""
    jac = np.zeros((6, 6))
    pert, pert2 = np.full(6, stale), np.full(6, stale)
    st = W._jacobian_work(MULTIPLIER, *e._kargs, e.material, *e._irr, q, q_t, PAR.mass * 9.81,
                          0.0, np.zeros(4), np.empty(N_GEOMETRY), np.zeros(N_OUT), 1.0, 0.0,
                          jac, np.empty(6), pert, pert2, q.copy(), q_t.copy(),
                          np.empty(N_GEOMETRY), np.empty(6), np.zeros(3),
                          np.empty(N_GEOMETRY), False, np.int64(-1), jac)
    return st, jac


def test_jacobian_checks_the_status_of_a_perturbed_evaluation(contact):
    """At the table's last y' the forward perturbation of y leaves the LUT's range (a failed
    evaluation, status 1): the y column is the backward difference, finite, not the failed
    evaluation's (stale) contents."""
    e = contact
    y0, dy = float(e.method.params[0]), float(e.method.params[1])
    y_max = y0 + (e.method.table.shape[1] - 1) * dy
    q, q_t = _state(y_max)
    st0, f0 = _force(e, q, q_t)
    assert st0 == 0 or not W._hard(st0), st0
    qp = q.copy()
    qp[1] += 1e-7
    assert W._hard(_force(e, qp, q_t)[0])            # the forward evaluation fails
    st, jac = _jacobian(e, q, q_t)
    assert not W._hard(st), st
    assert np.all(np.isfinite(jac))
    qm = q.copy()
    qm[1] -= 1e-7
    backward = -(f0 - _force(e, qm, q_t)[1]) / 1e-7
    assert np.allclose(jac[:, 1], backward, rtol=1e-6, atol=1e-6 * np.max(np.abs(backward)))


def _jump(e, lo, hi):
    """A contact-point jump of the LUT (new S1002's at y' ~ 0.2 mm): the y' where the left
    contact angle jumps, bisected to 1e-12 m."""
    g = np.empty(N_GEOMETRY)

    def delta(y):
        assert geometry_kernel(e.method.kind, e.method.table, e.method.params, y, 0.0, g) == 0
        return g[7]

    ys = np.linspace(lo, hi, 2001)
    d = np.array([delta(float(y)) for y in ys])
    i = int(np.argmax(np.abs(np.diff(d))))
    a, b = float(ys[i]), float(ys[i + 1])
    da = delta(a)
    jump = abs(delta(b) - da)
    for _ in range(60):
        m = 0.5 * (a + b)
        if abs(delta(m) - da) < 0.5 * jump:
            a = m
        else:
            b = m
    return a, jump


def test_jacobian_does_not_difference_across_a_lut_jump(contact):
    """Just below a contact-point jump of the LUT (4e-8 m: the forward perturbation, 1e-7 m,
    crosses it) the y column stays of the size it has 1 um below the jump; a difference across
    the jump would be (force jump) / 1e-7, a spike of some 1e9 N/m."""
    e = contact
    y_j, jump = _jump(e, 0.0001, 0.0004)
    assert jump > 0.01, jump                           # a real jump of the contact angle
    q, q_t = _state(y_j - 4e-8)
    qp = q.copy()
    qp[1] += 1e-7
    f_lo, f_hi = _force(e, q, q_t)[1], _force(e, qp, q_t)[1]
    spike = np.max(np.abs(f_hi - f_lo)) / 1e-7
    _st, jac = _jacobian(e, q, q_t)
    _st, ref = _jacobian(e, *_state(y_j - 1e-6))
    size = np.max(np.abs(ref[:, 1]))
    print(f"jump at y' = {y_j * 1e3:.6f} mm ({jump:.3f} rad): column {np.max(np.abs(jac[:, 1])):.3g}"
          f", 1 um below {size:.3g}, a difference across it {spike:.3g} N/m")
    assert spike > 100 * size                          # the check can see a spike
    assert np.max(np.abs(jac[:, 1])) <= 10 * size


# -- (c) the flange-climb judgement --------------------------------------------------------------

def _judge(e, series):
    """Feed ``_check_state`` a synthetic series of converged states: each row (t, y', vy',
    lift_left, Y_left, Q_left, delta_left) [s, m, m/s, m, N, N, rad] (the left wheel; the
    right wheel on its tread). Returns the SimulationError's message or None."""
    e._t_last = None
    e.nadal_m = [0.0, 0.0]
    ys, lift0 = e._steep[0]
    o = e._out
    for t, y, vy, lift, yl, ql, dl in series:
        o[:] = 0.0
        o[6] = 0.0                                     # roll
        o[7] = lift0 + lift                            # z: the left wheel's lift (roll 0)
        o[I_LEFT + 8], o[I_RIGHT + 8] = dl, 0.05
        o[I_TAIL], o[I_TAIL + 1] = -yl, ql             # on the wheel: Y = -(Y on the rail)
        q = np.array([5.0 * t, y, 0.0, 0.0, 0.0, 0.0])
        q_t = np.array([5.0, vy, 0.0, 0.0, 0.0, 0.0])
        try:
            e._check_state(t, q, q_t)
        except SimulationError as err:
            return str(err)
    return None


def _nadal_series(e, metres, above=True, gap_at=None):
    """Y/Q of the left wheel 5 % above (or below) its Nadal limit at the steepest flange
    angle, on the flange, for ``metres`` at 5 m/s in 3 ms steps; ``gap_at`` [m]: one step
    below the limit there."""
    lim = W.nadal_limit(e._steep_angle[0], float(e.material[3]))
    q = 10e3
    rows = []
    n = int(round(metres / (5.0 * 0.003)))
    for k in range(n + 1):
        t = 0.003 * k
        ratio = lim * (1.05 if above else 0.95)
        if gap_at is not None and abs(5.0 * t - gap_at) < 0.5 * 5.0 * 0.003:
            ratio = 0.5 * lim
        rows.append((t, 0.0065, 0.0, 0.0, ratio * q, q, 1.0))
    return rows


def test_flange_climb_by_nadal_over_two_metres(contact):
    """Y/Q above Nadal's limit stops the run once it has lasted more than 2 m of travel, not
    before; below the limit, or interrupted, it does not."""
    e = contact
    assert _judge(e, _nadal_series(e, 1.9)) is None
    msg = _judge(e, _nadal_series(e, 2.1))
    assert msg is not None and "flange climb" in msg and "Nadal" in msg, msg
    assert _judge(e, _nadal_series(e, 3.0, above=False)) is None
    assert _judge(e, _nadal_series(e, 3.0, gap_at=1.5)) is None    # 1.5 m + 1.5 m


def test_flange_climb_by_lift_beyond_the_steepest_angle(contact):
    """Beyond the flange's steepest angle with y' increasing and the wheel lifted by more than
    5 mm: flange climb; lifted 4.9 mm, or y' decreasing, or not beyond the steepest angle: none."""
    e = contact
    ys = e._steep[0][0]

    def series(y, vy, lift):
        return [(0.003 * k, y, vy, lift, 0.0, 10e3, 0.9) for k in range(3)]

    msg = _judge(e, series(ys + 0.003, 0.01, 0.0051))
    assert msg is not None and "flange climb" in msg and "lifted by 5.10 mm" in msg, msg
    assert _judge(e, series(ys + 0.003, 0.01, 0.0049)) is None
    assert _judge(e, series(ys + 0.003, -0.01, 0.0051)) is None
    assert _judge(e, series(ys - 0.0005, 0.01, 0.0051)) is None


def test_steepest_flange_is_the_fits_steepest_point_on_both_sides():
    """The exponential fit follows the search's flank to its steepest angle and falls beyond
    (2026-12-17; before, it held its flange angle beyond its domain, a plateau, whose start was
    found): the flange's steepest point, from which the climb's lift is measured, is the fit's
    ``u_peak`` on both sides (mirror images, the 25 um grid), not the range's end on the right
    (-15 mm, where no contact lifts); its angle is the search's steepest, 1.2248 rad."""
    model = load_model()
    m = build_method("expfit", build_track(model, "new"), model)
    (yl, zl), (yr, zr) = W.steepest_flange(m)
    assert yl > 0 and yr < 0
    assert yr == pytest.approx(-yl, abs=3e-5)            # the 25 um grid
    assert zr == pytest.approx(zl, abs=1e-6)
    assert abs(yl - m.fit.left.flange[0]) <= 3e-5
    al, ar = W.steepest_flange_angle(m, ((yl, zl), (yr, zr)))
    assert al == pytest.approx(1.2248, abs=2e-4) and ar == pytest.approx(al, abs=1e-6)


# -- (e) both wheelset builders refuse an unknown Polach option ----------------------------------

@pytest.mark.parametrize("name", ["conicity", "reference"])
def test_an_unknown_polach_option_is_refused_by_both_builders(name):
    """add_wheelset and add_reference_wheelset share one material vector
    (exurail.mbs.wheelset._material): a misspelt Polach option is refused, naming it, by the
    constraint methods' builder and by the reference's (which before 2026-12-17 ignored it)."""
    import exudyn as exu
    from exurail.errors import InputError
    model = load_model().set(["irregularities=none"])
    track = build_track(model, "new")
    method = build_method(name, track, model)
    mbs = exu.SystemContainer().AddSystem()
    with pytest.raises(InputError, match="unknown Polach parameter.*kaa"):
        W.add_wheelset(mbs, method, from_spec("none", length=10.0), 30.0, polach={"kaa": 1.0})
