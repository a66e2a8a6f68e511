"""The reference model's normal force is a continuous function of the wheelset's position
(issue 13): where the online search's deepest wheel sample changes (every 0.1 mm of the contact
point's travel along the wheel) the Hertz stiffness must not step. A step of 0.4 % of the wheel
load there (236 N at 56 kN: the wheel's curvature taken at the sample) made the Jacobian's
finite difference over 1e-8 m a stiffness 10^3 too large, and Newton diverged in the vehicle's
run at 46.25 m/s on new S1002 (t = 0.1365 s, y -3 m)."""

import numpy as np
import pytest

from exurail.methods import make_method
from exurail.methods.contact_forces import I_TAIL, N_OUT, N_TAIL, material_vector
from exurail.methods.reference import EXTRA_KEYS, reference_kernel

#: the scan's fine step [m] (the Jacobian's position step is 1e-8 m) and its coarse secant [m]
FINE = 1e-8
COARSE = 1e-5


def _normal_forces(ref, ys, z, roll, speed=46.25):
    args = ref.kernel_args()
    mat = material_vector()
    out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
    r0 = ref.track.left.r0
    n = np.empty((ys.size, 2))
    for i, y in enumerate(ys):
        st = reference_kernel(*args, mat, y, 0.0, z, roll, 0.0, 0.0, 0.0, 0.0, 0.0,
                              speed / r0, speed, out, extra)
        assert st == 0, (y, st)
        n[i] = out[I_TAIL + 4], out[I_TAIL + N_TAIL + 4]
    return n


@pytest.mark.parametrize("y0", [-1.3e-3, 0.4e-3, 3.0e-3])
def test_normal_force_has_no_steps_where_the_deepest_sample_changes(track, y0):
    """Over 0.3 mm of lateral travel (the contact points cross several 0.1 mm wheel samples)
    no 1e-8 m step of y changes a wheel's normal force by more than three times the steepest
    slope of the force (its secants over 10 um) allows: a continuous, piecewise smooth force.
    z and roll fixed at the rigid contact geometry of y0, 70 um deeper (about the static
    penetration of a 54.5 kN wheel)."""
    ref = make_method("reference", track)
    g = ref.geometry(np.array([y0]), 0.0)
    z, roll = float(g["z_m"][0]) - 7e-5, float(g["roll_rad"][0])
    ys = y0 + np.arange(-1.5e-4, 1.5e-4, FINE)
    n = _normal_forces(ref, ys, z, roll)
    assert np.all(n > 1e4)                               # both wheels loaded throughout
    step = int(round(COARSE / FINE))
    slope = np.max(np.abs(n[step:] - n[:-step]), axis=0) / COARSE
    jump = np.max(np.abs(np.diff(n, axis=0)), axis=0)
    assert np.all(jump <= 3.0 * slope * FINE), (jump, slope * FINE)


#: the largest change of a wheel's normal force allowed over 0.01 mm of lateral travel (and the
#: equivalent roll and height changes below) [N]: twice the steepest change a continuous Hertz
#: force has there, (3/2) (N/d) tan(delta) 0.01 mm = 1.35 kN at N = 90 kN, d = 70 um,
#: tan(delta) = 0.07 (new S1002's tread), and the wheel load's change per 0.5 ms solver step
#: away from the tread-minimum swaps in the 46.25 m/s hunting run (3 kN, y moving <= 0.014 mm
#: a step); the swap's step was 27-34 kN
SWAP_STEP_MAX = 3.0e3
#: where the right wheel's two tread minima (S -7.7 and +2.0 mm) of new S1002 on 60E1 1/40
#: have equal depth at the state below (the main-code search switched its main point there) [m]
Y_SWAP = -0.2315e-3


def _wheel_loads(ref, ys, zs, rolls):
    """Both wheels' total normal forces (all contacts) along a path of states [N]."""
    args = ref.kernel_args()
    mat = material_vector()
    out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
    speed = 46.25
    r0 = ref.track.left.r0
    n = np.empty((ys.size, 2))
    for i in range(ys.size):
        st = reference_kernel(*args, mat, ys[i], 0.0, zs[i], rolls[i], 0.0, 0.0, 0.0, 0.0, 0.0,
                              speed / r0, speed, out, extra)
        assert st in (0, 9), (ys[i], zs[i], rolls[i], st)
        n[i] = out[I_TAIL + 4], out[I_TAIL + N_TAIL + 4]
    return n


def _largest_change(n, window):
    return np.max(np.abs(n[window:] - n[:-window]), axis=0)


def test_wheel_load_is_continuous_where_the_tread_minima_swap(track):
    """New S1002 on 60E1 1/40 has two shallow tread minima of the gap inside one penetrated
    region; where they exchange being the deepest the load must move between them continuously
    (a discrete main point gave a wheel's normal force a 34 kN step at 70 um: the 188 Hz Hertz
    mode rang, Q 25-87 kN in the 46.25 m/s run). z and roll fixed at the rigid geometry of the
    centred wheelset, 70 um deeper (the static penetration): no 0.01 mm of lateral travel,
    sampled every 1 um over +-0.6 mm (both wheels cross their swap at +-0.23 mm), changes a
    wheel's normal force by more than SWAP_STEP_MAX; nor, at the right wheel's swap, does a
    roll change of 1e-6 rad (tread points move <= 0.8 um vertically, as 0.01 mm of y moves
    them along tan delta) with the height following the wheel's mid tread (sampled every
    1e-7 rad over +-4e-4 rad, the minima's relative depth +-3.9 um: the swap crossed), nor a
    height change of 0.7 um (sampled every 0.01 um, from out of contact to 100 um: the barrier
    between the minima emerges at 4 um)."""
    ref = make_method("reference", track)
    g = ref.geometry(np.array([0.0]), 0.0)
    z0, roll0 = float(g["z_m"][0]) - 7e-5, float(g["roll_rad"][0])
    ys = np.arange(-0.6e-3, 0.6e-3, 1e-6)
    n = _wheel_loads(ref, ys, np.full(ys.size, z0), np.full(ys.size, roll0))
    assert np.all(n > 3e4)
    assert np.all(_largest_change(n, 10) <= SWAP_STEP_MAX), _largest_change(n, 10)
    # roll, the right wheel's height kept: its side frame rolls by -roll; mid tread 0.75 m out
    eta_mid = track.right.b - 2.85e-3
    dr = np.arange(-4e-4, 4e-4, 1e-7)
    n = _wheel_loads(ref, np.full(dr.size, Y_SWAP), z0 + eta_mid * dr, roll0 + dr)
    assert np.all(n[:, 1] > 3e4)
    assert _largest_change(n, 10)[1] <= SWAP_STEP_MAX, _largest_change(n, 10)
    # height: from 20 um clear to 100 um deep
    zs = z0 + 7e-5 + np.arange(2e-5, -1e-4, -1e-8)
    n = _wheel_loads(ref, np.full(zs.size, Y_SWAP), zs, np.full(zs.size, roll0))
    assert n[0, 1] == 0.0 and n[-1, 1] > 5e4
    assert _largest_change(n, 70)[1] <= SWAP_STEP_MAX, _largest_change(n, 70)
