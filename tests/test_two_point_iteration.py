"""The two-point contact's joint normal/creep iteration (exurail.methods.contact_forces
.two_point_kernel) ends at its fixed point: the normal forces are share_load's for the load
minus the friction forces' vertical force and roll moment of the result, and the result does
not depend on where the iteration starts (the last step's friction, or none)."""

import math

import numpy as np
import pytest

from exurail.geometry.tables import SHARE_GAP_MAX
from exurail.mechanics.normal_force import contact_point_terms, share_load
from exurail.methods.constrained import I_SECOND, N_GEOMETRY, geometry_kernel
from exurail.methods.contact_forces import (I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_OUT, N_TAIL,
                                            contact_kernel, material_vector)
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track


@pytest.fixture(scope="module")
def lut():
    model = load_model()
    return build_method("lut", build_track(model, "new"), model)


def points(geo, material):
    """share_load's inputs (K, n_z, lever, gap) of the geometry's points, as the kernel takes
    them (per side the tread point, then a second point within SHARE_GAP_MAX)."""
    pts = []
    for side in range(2):
        b1, b2 = 6 + 5 * side, I_SECOND + 7 * side
        sgn = 1.0 if side == 0 else -1.0
        pts.append((sgn,) + tuple(geo[b1:b1 + 5]) + (0.0,))
        if geo[b2 + 6] > 0.5 and geo[b2 + 5] < SHARE_GAP_MAX:
            pts.append((sgn,) + tuple(geo[b2:b2 + 5]) + (max(geo[b2 + 5], 0.0),))
    K, nz, m, g = [], [], [], []
    for sgn, r, d, cy, cz, ky, gap in pts:
        k, c, lv, ok = contact_point_terms(sgn, d, r, cy, cz, ky, material[0], material[1])
        if not ok:          # as the kernel: a second point without a Hertz contact is left out
            continue
        K.append(k), nz.append(c), m.append(lv), g.append(gap)
    return [np.array(v) for v in (K, nz, m, g)]


def test_the_iteration_ends_at_its_fixed_point(lut):
    material = material_vector()
    kind, table, params = lut.kind, lut.table, lut.params
    n_two = n_work = 0
    worst = 0.0
    spread = 0.0
    for y in np.linspace(-0.0078, 0.0078, 157):
        g = np.zeros(N_GEOMETRY)
        if geometry_kernel(kind, table, params, float(y), 0.0, g) != 0:
            continue
        if not ((g[I_SECOND + 6] > 0.5 and g[I_SECOND + 5] < SHARE_GAP_MAX)
                or (g[I_SECOND + 13] > 0.5 and g[I_SECOND + 12] < SHARE_GAP_MAX)):
            continue
        n_two += 1
        load_z, load_mx = 2.0 * 54_546.0, 900.0 * math.copysign(1.0, y)
        # creep from a lateral velocity, a yaw angle and rate, 30 m/s: the friction forces'
        # vertical force and roll moment are some kN, so the iteration has work to do
        args = (MULTIPLIER, kind, table, params, material, float(y), 0.0, 0.05, 0.0, 0.05, -4e-3 * math.copysign(1.0, y),
                0.02, -30.0 / 0.46, 30.0, load_z, load_mx)
        res = []
        for prev in (np.zeros(6), np.array([0.0, 0.0, 0.0, 0.0, 3000.0, -2000.0])):
            out = np.zeros(N_OUT)
            st = contact_kernel(*args, prev, g, out)
            assert st == 0
            res.append(out)
        out = res[0]
        fzf = out[I_LEFT + 11] + out[I_RIGHT + 11]
        mxf = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
        n_work += abs(fzf) + abs(mxf) > 10.0
        K, nz, m, gap = points(g, material)
        nf = np.zeros(K.size)
        assert share_load(load_z - fzf, load_mx - mxf, K, nz, m, gap, K.size, nf)[0] == 0
        # the kernel's normal forces: per side the larger point (N), the other one (N2)
        mine = sorted([out[I_LEFT], out[I_RIGHT], out[I_TAIL + 2], out[I_TAIL + N_TAIL + 2]])
        theirs = sorted(list(nf) + [0.0] * (4 - K.size))
        worst = max(worst, max(abs(a - b) for a, b in zip(mine, theirs)) / load_z)
        spread = max(spread, float(np.max(np.abs(res[0] - res[1])[:6])) / load_z)
    assert n_two > 10 and n_work > n_two // 2
    assert worst < 1e-8
    assert spread < 1e-8
