"""Compiled per-step functions of the reference model's contact element of one wheelset.

Elastic contact, z and roll free: the generalised forces of the online search and the elastic
contact (:mod:`exurail.methods.reference`) on rails shifted by the level and rolled by the cross
level, their Jacobian by forward differences (one search for the velocity columns), and the same
on the moving-mass track (the wheelset's six coordinates and the track node's ``N_TRACK``). Used
by :mod:`exurail.mbs.reference_element` and, in the rail frames, by :mod:`exurail.mbs.curve`;
re-exported by :mod:`exurail.mbs.wheelset`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..methods.contact_forces import I_TAIL, N_TAIL
from ..methods.reference import MAX_CONTACTS as _REF_MAX_CONTACTS, N_COL as _REF_N_COL
from ..methods.reference import (reference_forces, reference_forces_rails, reference_kernel,
                                 reference_search, reference_search_rails)
from ..track.irregularities import CROSS_LEVEL_BASE_M, lookup_kernel
from .element_kernels import _to_generalized, _track_state


# -------------------------------------------------------------------------------------------
# the reference model: elastic contact, z and roll free
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _rails(ix0, idx, ivl, icl, q, speed):
    """The rails' level and cross-level angle at x and their rates: ``(vl, cl / 1.5,
    d vl/dx V, d cl/dx V / 1.5)`` (the reference model's z and roll relative to the rails)."""
    vl, cl, dvl, dcl, _ok = lookup_kernel(ix0, idx, ivl, icl, q[0])
    return (vl, cl / CROSS_LEVEL_BASE_M, dvl * speed, dcl * speed / CROSS_LEVEL_BASE_M)


@njit(cache=True)
def _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                     icl, z_ref, q, q_t, out, extra, res):
    """Generalised elastic contact forces; the rails shifted by the level ``vl`` and rolled by
    the cross level ``cl / 1.5`` (the search sees z and roll relative to them; as for the
    constraint methods the lateral geometry is that of the level track,
    :func:`_constraint_vertical`)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    from_ref = reference_kernel(wheel, nwheel, rail, nrail, sp, alpha, material, q[1] - al, ga,
                                z_ref + q[2] - vl, q[3] - rl, q_t[1], q_t[2] - vvl,
                                q_t[3] - vrl, q[4], q_t[4], -q_t[5], speed, out, extra)
    _to_generalized(q, out, res)
    return from_ref


@njit(cache=True)
def _ref_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl, icl, z_ref,
                              q, q_t, out, extra, res):
    """:func:`_ref_generalized` with the contacts of a previous search at the same positions
    (only the velocities differ)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    from_ref = reference_forces(found, ncont, alpha, material, z_ref + q[2] - vl, q[3] - rl,
                                q_t[1], q_t[2] - vvl, q_t[3] - vrl, q[4], q_t[4], -q_t[5],
                                speed, out, extra)
    _to_generalized(q, out, res)
    return from_ref


@njit(cache=True)
def _ref_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl, icl,
                  z_ref, q, q_t, out, extra, f_q, f_qt, jac):
    base = np.empty(6)
    pert = np.empty(6)
    st = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                          ivl, icl, z_ref, q, q_t, out, extra, base)
    if st != 0 and st != 5 and st != 9:
        return st
    # the contacts at q (the velocity columns reuse them: the search depends on positions only)
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    _s, al, ga, _dal, _dga, _v = _track_state(ix0, idx, ial, iga, q, q_t)
    vl, rl, _vvl, _vrl = _rails(ix0, idx, ivl, icl, q, _v)
    reference_search(wheel, nwheel, rail, nrail, sp, q[1] - al, ga, z_ref + q[2] - vl, q[3] - rl,
                     found, ncont)
    for i in range(6):
        for j in range(6):
            jac[i, j] = 0.0
    qq = q.copy()
    vv = q_t.copy()
    for j in range(6):
        if 1 <= j <= 4:
            h = 1e-8
            qq[j] = q[j] + h
            sp_ = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx,
                                   ial, iga, ivl, icl, z_ref, qq, q_t, out, extra, pert)
            qq[j] = q[j]
            if sp_ != 0 and sp_ != 5 and sp_ != 9:
                return sp_                    # a failed perturbed evaluation: no stale column
            for i in range(6):
                jac[i, j] -= f_q * (pert[i] - base[i]) / h
        h = 1e-6 * max(1.0, abs(q_t[j]))
        vv[j] = q_t[j] + h
        sp_ = _ref_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                        icl, z_ref, q, vv, out, extra, pert)
        vv[j] = q_t[j]
        if sp_ != 0 and sp_ != 5 and sp_ != 9:
            return sp_
        for i in range(6):
            jac[i, j] -= f_qt * (pert[i] - base[i]) / h
    return st


# -- the reference model on a moving-mass track (reference_track = moving_mass) ------------------
#: The track node's coordinates: per side the rail's lateral and vertical displacement and the
#: sleeper's vertical one (u_L, w_L, s_L, u_R, w_R, s_R) [m], track frame (+ left, + up).
N_TRACK = 6
#: Indices of (u_L, w_L, u_R, w_R) among the 12 coordinates (wheelset 6, track 6).
_RAIL_DOF = (6, 7, 9, 10)


@njit(cache=True)
def _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                 found, ncont):
    """The online search with the rails displaced by the track node's coordinates (q[6:12])."""
    _s, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    vl, rl, _vvl, _vrl = _rails(ix0, idx, ivl, icl, q, speed)
    rails = np.array([q[6], q[7], q[9], q[10]])
    return reference_search_rails(wheel, nwheel, rail, nrail, sp, q[1] - al, ga,
                                  z_ref + q[2] - vl, q[3] - rl, rails, found, ncont)


@njit(cache=True)
def _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl, icl,
                               z_ref, q, q_t, out, extra, res):
    """Generalised forces of the wheelset (res[0:6]) and of the track node (res[6:12]: each
    side's contact force on its rail, equal and opposite to that on the wheel; none on the
    sleepers) for the contacts ``found`` at q and the velocities q_t (12 coordinates)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    rails_t = np.array([q_t[6], q_t[7], q_t[9], q_t[10]])
    from_ref = reference_forces_rails(found, ncont, alpha, material, z_ref + q[2] - vl,
                                      q[3] - rl, q_t[1], q_t[2] - vvl, q_t[3] - vrl, q[4],
                                      q_t[4], -q_t[5], speed, rails_t, out, extra)
    _to_generalized(q, out, res)
    for side in range(2):
        tail = I_TAIL + side * N_TAIL
        res[6 + 3 * side] = -out[tail]          # lateral force on the rail (track frame)
        res[7 + 3 * side] = -out[tail + 1]      # vertical
        res[8 + 3 * side] = 0.0
    return from_ref


@njit(cache=True)
def _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                      icl, z_ref, q, q_t, out, extra, res):
    """:func:`_ref_generalized` on the moving-mass track: q, q_t, res have 12 entries (the
    wheelset's six, then the track node's ``N_TRACK``)."""
    st = _track_state(ix0, idx, ial, iga, q, q_t)[0]
    if st != 0:
        return st
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    if _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                    found, ncont) != 0:
        return 8
    return _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                      icl, z_ref, q, q_t, out, extra, res)


@njit(cache=True)
def _reft_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                   icl, z_ref, q, q_t, out, extra, f_q, f_qt, jac):
    """``-(f_q dF/dq + f_qt dF/dq_t)`` of :func:`_reft_generalized` (12 x 12; forward
    differences as :func:`_ref_jacobian`: the wheelset's y, z, roll, yaw and the rails' u, w
    as positions, every velocity that enters; the velocity columns reuse one search)."""
    n = q.size
    base = np.empty(n)
    pert = np.empty(n)
    st = _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                           ivl, icl, z_ref, q, q_t, out, extra, base)
    if st != 0 and st != 5 and st != 9:
        return st
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                 found, ncont)
    for i in range(n):
        for j in range(n):
            jac[i, j] = 0.0
    qq = q.copy()
    vv = q_t.copy()
    for j in range(n):
        if j == 8 or j == 11:
            continue                          # the sleepers carry no contact
        if (1 <= j <= 4) or j >= 6:
            h = 1e-8
            qq[j] = q[j] + h
            sp_ = _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx,
                                    ial, iga, ivl, icl, z_ref, qq, q_t, out, extra, pert)
            qq[j] = q[j]
            if sp_ != 0 and sp_ != 5 and sp_ != 9:
                return sp_
            for i in range(n):
                jac[i, j] -= f_q * (pert[i] - base[i]) / h
        h = 1e-6 * max(1.0, abs(q_t[j]))
        vv[j] = q_t[j] + h
        sp_ = _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                         icl, z_ref, q, vv, out, extra, pert)
        vv[j] = q_t[j]
        if sp_ != 0 and sp_ != 5 and sp_ != 9:
            return sp_
        for i in range(n):
            jac[i, j] -= f_qt * (pert[i] - base[i]) / h
    return st
