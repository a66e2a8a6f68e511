"""The compiled calls of the curved-track contact element, CurvedWheelRailContact.

Per wheelset the state into its canted rail frame, the tangent-track kernels of
:mod:`exurail.mbs.contact_kernels` there, and their forces, Jacobian and z/roll rows rotated back
into the frame F with F's fictitious loads added (:func:`_curve_forces`, :func:`forces_to_frame`,
:func:`_curve_jacobian`, :func:`jacobian_to_frame`, :func:`_curve_constraints`). Re-exported by
:mod:`exurail.mbs.curve`.
"""

from __future__ import annotations


import numpy as np
from numba import njit

from .contact_kernels import _constraints_all, _forces_all, _jacobian_all
from .curve_frame import OFF_GRID, _frame_to_rail
from .fictitious_loads import _fictitious


@njit(cache=True)
def _to_frame_rows(jac, o, ncol, rk):
    """Rows o..o+5 of ``jac``, derivatives of the rail-frame generalised quantities, into F's:
    ``M^T`` times them, M the position map (x_c, y_c, z_c) of (X, Y, Z) without its station
    terms (:func:`_frame_to_rail`)."""
    c, sn, cd, sd = rk[0], rk[1], rk[7], rk[8]
    for j in range(ncol):
        r0, r1, r2 = jac[o, j], jac[o + 1, j], jac[o + 2, j]
        jac[o + 1, j] = sd * r0 + cd * (c * r1 - sn * r2)
        jac[o + 2, j] = sn * r1 + c * r2


@njit(cache=True)
def _to_frame_cols(jac, o, nrow, rk):
    """Columns o..o+5 of ``jac`` (derivatives by the rail-frame coordinates) times M."""
    c, sn, cd, sd = rk[0], rk[1], rk[7], rk[8]
    for i in range(nrow):
        c0, c1, c2 = jac[i, o], jac[i, o + 1], jac[i, o + 2]
        jac[i, o + 1] = sd * c0 + cd * (c * c1 - sn * c2)
        jac[i, o + 2] = sn * c1 + c * c2


@njit(cache=True)
def _curve_forces(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, z_ref, q, q_t,
                  loads, prev, geo, out, res, qa, status, key, cache, clamp, cx0, cdx, ck, cphi,
                  inertia, qc, vc, rot, res_c, fict, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._forces_all` in each wheelset's canted rail frame, the forces
    carried back into F (``M^T`` of :func:`_to_frame_rows`; F's x component is the x
    constraint's) and F's fictitious loads added (``fict`` False: without them)."""
    # bool(): a typed flag, not a literal (numba compiles a callee per literal value)
    if _frame_to_rail(q, q_t, x_ref, z_ref, bool(False), cx0, cdx, ck, cphi, shared, s_c, v_f,
                      plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc,
                      rot) >= 0:
        return OFF_GRID
    first = _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, qc, vc,
                        loads, prev, geo, out, res_c, qa, status, key, cache, clamp)
    forces_to_frame(res_c, res, rot, q, q_t, inertia, fict)
    return first


@njit(cache=True)
def forces_to_frame(res_c, res, rot, q, q_t, inertia, fict):
    """The frame hook's way back for the forces (shared by every contact model's element).

    The generalised forces ``res_c`` in the wheelsets' canted rail frames (6 per wheelset, as
    the tangent-track kernels return them at :func:`_frame_to_rail`'s coordinates) into F's
    (``M^T``, :func:`_to_frame_rows`; F's x component is the x constraint's), and F's
    fictitious loads on every wheelset added (compiled).

    Parameters
    ----------
    res_c : ndarray
        generalised forces in the rail frames [N, N m], 6 per wheelset
    res : ndarray
        output: the generalised forces in F [N, N m]
    rot : ndarray
        the rail frames of :func:`_frame_to_rail` (``N_ROT`` columns per wheelset)
    q, q_t : ndarray
        the element's coordinates (displacements) and rates in F [m, rad, m/s, rad/s]
    inertia : ndarray
        the wheelset's mass and inertias (roll, yaw, axle) [kg, kg m^2]
    fict : bool
        add F's fictitious loads (False: without them)
    """
    for k in range(rot.shape[0]):
        o = 6 * k
        c, sn, cd, sd = rot[k, 0], rot[k, 1], rot[k, 7], rot[k, 8]
        for i in range(6):
            res[o + i] = res_c[o + i]
        res[o + 1] = sd * res_c[o] + cd * (c * res_c[o + 1] - sn * res_c[o + 2])
        res[o + 2] = sn * res_c[o + 1] + c * res_c[o + 2]
        if fict:
            qk = q[o:o + 6].copy()
            _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, q_t[o:o + 6],
                        rot[k], res[o:o + 6])


@njit(cache=True)
def _curve_jacobian(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, z_ref, q,
                    q_t, loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2, qa, qq,
                    vv, status, geo_b, prev_w, key, cache, cx0, cdx, ck, cphi, inertia, qc, vc,
                    rot, jac_c, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._jacobian_all` in the rail frames, ``M^T J_c M`` (M the
    position map of :func:`_to_frame_rows`, used for the rates too: an iteration matrix), plus
    the fictitious loads' Jacobian by differences; :data:`~exurail.mbs.curve_frame.OFF_GRID`
    (nothing evaluated) where a wheelset's contact lies outside the layout's grid."""
    if _frame_to_rail(q, q_t, x_ref, z_ref, bool(False), cx0, cdx, ck, cphi, shared, s_c, v_f,
                      plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc,
                      rot) >= 0:
        return OFF_GRID
    first = _jacobian_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, qc, vc,
                          loads, prev, geo, out, f_q, f_qt, jac_c, block, base, pert, pert2, qa,
                          qq, vv, status, geo_b, prev_w, key, cache,
                          # never a reused base point: the curved element's residual is in the
                          # moving frame with the fictitious loads (the arrays are not read)
                          bool(False), q, out, status, jac_c, block)
    jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt)
    return first


@njit(cache=True)
def jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt):
    """The frame hook's way back for the Jacobian (shared by every contact model's element).

    ``M^T J_c M`` of the rail-frame Jacobian ``jac_c`` (M the position map of
    :func:`_to_frame_rows`, used for the rates too: an iteration matrix) plus the fictitious
    loads' ``-(f_q dF/dq + f_qt dF/dq_t)`` by one-sided differences (compiled).

    Parameters
    ----------
    jac_c : ndarray
        the Jacobian in the rail frames' coordinates, (6 N) x (6 N)
    jac : ndarray
        output: the Jacobian in F's coordinates, (6 N) x (6 N)
    rot : ndarray
        the rail frames of :func:`_frame_to_rail`
    q, q_t : ndarray
        the element's coordinates (displacements) and rates in F
    inertia : ndarray
        the wheelset's mass and inertias (roll, yaw, axle) [kg, kg m^2]
    f_q : float
        factor of the stiffness part [-]
    f_qt : float
        factor of the damping part [s]
    """
    n = rot.shape[0]
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = jac_c[i, j]
    for k in range(n):
        _to_frame_rows(jac, 6 * k, 6 * n, rot[k])
    for k in range(n):
        _to_frame_cols(jac, 6 * k, 6 * n, rot[k])
    for k in range(n):
        o = 6 * k
        # fictitious loads: -(f_q dF/dq + f_qt dF/dq_t), one-sided differences
        qk = q[o:o + 6].copy()
        vk = q_t[o:o + 6].copy()
        rk = rot[k]
        f0 = np.zeros(6)
        _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f0)
        for j in range(6):
            if f_q != 0.0 and j != 0:
                h = 1e-7
                qk[j] += h
                f1 = np.zeros(6)
                _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f1)
                qk[j] -= h
                for i in range(6):
                    jac[o + i, o + j] -= f_q * (f1[i] - f0[i]) / h
            if f_qt != 0.0:
                h = 1e-6 * max(1.0, abs(vk[j]))
                vk[j] += h
                f1 = np.zeros(6)
                _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f1)
                vk[j] -= h
                for i in range(6):
                    jac[o + i, o + j] -= f_qt * (f1[i] - f0[i]) / h


@njit(cache=True)
def _curve_constraints(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, cj, c2, cj2,
                       last_q, key, cache, clamped, x_ref, z_ref, cx0, cdx, ck, cphi, qc, vc, rot,
                       cj_c, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._constraints_all` in the rail frames: the residuals of the
    rail-frame coordinates and their Jacobian ``dc/dq_c dq_c/dq`` (the station column with the
    cant rate's and the local heading's terms); ``(OFF_GRID, k)`` (nothing evaluated) where
    wheelset k's contact lies outside the layout's grid."""
    k_off = _frame_to_rail(q, q, x_ref, z_ref, bool(True), cx0, cdx, ck, cphi, shared, s_c, v_f,
                           plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc,
                           rot)
    if k_off >= 0:
        return OFF_GRID, k_off
    # vc is not used (the constraint is on positions); the cache of _constraints_all compares
    # the rail-frame coordinates, which are a function of q (and of s_c: the shared frame's
    # station, which moves with q's stations)
    st, kk = _constraints_all(kind, table, params, ix0, idx, ial, iga, ivl, icl, qc, geo, c,
                              cj_c, c2, cj2, last_q, key, cache, clamped)
    if st != 0:
        return st, kk
    n = x_ref.size
    for i in range(2 * n):
        for j in range(6 * n):
            cj[i, j] = cj_c[i, j]
    for k in range(n):
        o = 6 * k
        cs, sn, dphi, hc, yc = rot[k, 0], rot[k, 1], rot[k, 2], rot[k, 5], rot[k, 6]
        cd, sd, kap = rot[k, 7], rot[k, 8], rot[k, 3]
        for m in range(2):
            r = 2 * k + m
            jx, jy, jz = cj_c[r, o], cj_c[r, o + 1], cj_c[r, o + 2]
            jr, jw = cj_c[r, o + 3], cj_c[r, o + 4]
            # dq_c/dq: y_c = c y_l + s z, z_c = -s y_l + c z, y_l = cos(dtheta) Y + ...,
            # x_c = X + sin(dtheta) Y; station: d y_c/ds = phi' z_c, ..., d yaw_c/dX = -kappa c
            cj[r, o + 1] = jx * sd + cd * (jy * cs - jz * sn)
            cj[r, o + 2] = jy * sn + jz * cs
            cj[r, o] = jx + jy * dphi * hc - jz * dphi * yc - jr * dphi
            if shared:
                cj[r, o] -= jw * kap * cs
    return 0, -1
