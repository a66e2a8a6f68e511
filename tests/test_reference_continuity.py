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
