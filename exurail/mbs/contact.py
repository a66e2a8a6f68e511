"""One wheel-rail contact element over N wheelsets (issue 10, deliverable 3).

:func:`create_wheel_rail_contact` adds N wheelsets (nodes and rigid bodies as
:func:`exurail.mbs.wheelset.add_wheelset`) and, for all of them together:

* one ``ObjectGenericODE2`` over all wheelset nodes, with one force and one Jacobian user
  function per evaluation; each calls one compiled kernel (:func:`_forces_all`,
  :func:`_jacobian_all`) that loops over the wheelsets into preallocated arrays (no allocation
  inside, no Python callable);
* one ``ObjectConnectorCoordinateVector`` on the element's coordinates
  (``MarkerObjectODE2Coordinates``) carrying, per wheelset, the z/roll geometry constraint
  ``z = z(y', ga)``, ``roll = roll(y', ga)`` (2 rows per wheelset): one constraint and one
  constraint-Jacobian call per evaluation, one compiled kernel (:func:`_constraints_all`);
* per wheelset ``dx/dt = V`` as a velocity-level ``CoordinateConstraint`` with a constant
  offset, no Python (``x = x0 + V t`` up to round-off);
* one pre-step per system, owned by the adapter (:func:`pre_step_hooks`): with ``balance``
  normal forces it first writes each wheelset's eq. 9 loads (gravity plus the connectors
  registered by :meth:`WheelRailContact.add_connector_load`, from their own Exudyn outputs)
  into the load array the kernels read; it evaluates all
  wheelsets at the converged state in one kernel call, then runs the per-wheelset checks of
  :class:`~exurail.mbs.wheelset.WheelsetContact` (lift-off, flange climb); user hooks are
  appended (``contact.hooks.append(f)``, ``f(mbs, t)``; returning False stops), never replaced.

The numerics per wheelset are those of :func:`~exurail.mbs.wheelset.add_wheelset` (the same
kernels: :func:`~exurail.mbs.wheelset._generalized`, ``_jacobian_work``,
``_constraint_vertical``); the per-wheelset state (multipliers, lagged friction, outputs
``last``) lives in views of one array per element, so
:class:`~exurail.mbs.wheelset.WheelsetContact`'s checks and messages apply unchanged
(``contact.wheelsets[k]``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

import exudyn as exu
from exudyn.itemInterface import (CoordinateConstraint, MarkerNodeCoordinate,
                                  MarkerNodeCoordinates, MarkerObjectODE2Coordinates,
                                  NodeGenericODE2, NodePointGround,
                                  ObjectConnectorCoordinateVector, ObjectGenericODE2)

from ..errors import InputError
from ..methods.constrained import CONICITY, N_GEOMETRY, geometry_kernel
from ..methods.registry import spec_of
from ..methods.contact_forces import (I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_OUT, N_TAIL,
                                      SOFT_STATUS)
from ..vehicle.wheelset import WheelsetParameters
from ..track.irregularities import lookup_kernel
from ..methods.constrained import longitudinal_curvature
from ..methods.contact_forces import (angular_velocity, constraint_lateral_share, side_force,
                                      store_contact)
from ..methods.reference import HUNT_CROSSLEY_ALPHA
from ..mechanics.hertz import stiffness_kernel
from .wheelset import (CLAMPED, LIFTOFF_MODES, _constraint_rows, _create_wheelset,
                       _generalized_cached, _geometry_cached, _hard, _jacobian_work,
                       _to_generalized, _track_state, _vertical_rows, state_time)
from .user_functions import exudyn_user_function


# -------------------------------------------------------------------------------------------
# compiled loops over wheelsets
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t, loads,
                prev, geo, out, res, qa, status, key, cache, clamp):
    """Generalised contact forces of all wheelsets into ``res`` (6 per wheelset); ``q``, ``q_t``
    the element's coordinates (displacements), ``x_ref`` the nodes' reference x, ``loads[k]``
    the (z, roll) loads, ``prev[k]`` the lagged friction, ``out[k]`` the outputs; ``status[k]``
    each wheelset's kernel status. Returns the first hard status (0: none)."""
    first = 0
    for k in range(x_ref.size):
        o = 6 * k
        for i in range(6):
            qa[i] = q[o + i]
        qa[0] += x_ref[k]
        st = _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, qa,
                                 q_t[o:o + 6], loads[k, 0], loads[k, 1], prev[k], geo, out[k],
                                 res[o:o + 6], key[k], cache[k], clamp)
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
    return first


@njit(cache=True)
def _jacobian_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                  loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2, qa, qq, vv,
                  status, geo_b, prev_w, key, cache, given, base_res, base_out, base_status):
    """Block-diagonal Jacobian ``-(f_q dQ/dq + f_qt dQ/dq_t)`` of all wheelsets into ``jac``
    (6N x 6N, zero outside the 6 x 6 blocks); work arrays passed in. With ``given`` the force
    kernel's results at this very state (``base_res``, ``base_out``, ``base_status``) are the
    base point (:func:`~exurail.mbs.wheelset._jacobian_work`)."""
    n = x_ref.size
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = 0.0
    first = 0
    for k in range(n):
        o = 6 * k
        for i in range(6):
            qa[i] = q[o + i]
            vv[i] = q_t[o + i]
        qa[0] += x_ref[k]
        for i in range(6):
            qq[i] = qa[i]
        g = -1
        if given:
            g = base_status[k]
            for i in range(6):
                base[i] = base_res[o + i]
            for i in range(out.shape[1]):
                out[k, i] = base_out[k, i]
        st = _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, qa,
                            q_t[o:o + 6], loads[k, 0], loads[k, 1], prev[k], geo, out[k],
                            f_q, f_qt, block, base, pert, pert2, qq, vv, geo_b, prev_w,
                            key[k], cache[k], True, g)
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
        for i in range(6):
            for j in range(6):
                jac[o + i, o + j] = block[i, j]
    return first


@njit(cache=True)
def _constraints_all(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, cj, c2, cj2,
                     last_q, key, cache, clamped):
    """Per wheelset k, rows 2k, 2k+1: ``z - z(y', ga)``, ``roll - roll(y', ga)`` and their
    Jacobian (2N x 6N, zero outside its 2 x 6 blocks); ``q`` reference + displacement (the
    element's coordinates). Returns ``(status, k)`` of the first failure (0, -1: none).
    ``last_q`` (length 6N + 1; its last entry 1 where ``c, cj`` are valid for it): a call at
    the same ``q`` as the last successful one returns at once (Exudyn asks for the constraint
    and its Jacobian at the same state; they depend on ``q`` only)."""
    n = q.size // 6
    if last_q[6 * n] == 1.0:
        same = True
        for i in range(6 * n):
            if q[i] != last_q[i]:
                same = False
                break
        if same:
            return 0, -1
    last_q[6 * n] = 0.0
    for i in range(2 * n):
        for j in range(6 * n):
            cj[i, j] = 0.0
    for k in range(n):
        o = 6 * k
        # _constraint_vertical with the geometry shared with the force evaluation at this q
        qk = q[o:o + 6]
        al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, qk[0])
        if not ok:
            return 10, k
        st = _geometry_cached(kind, table, params, qk[1] - al, ga, key[k], cache[k], geo, True)
        if st > 0:
            return st, k
        if st < 0:
            clamped[k] += 1     # a Newton iterate beyond the range: its edge's geometry
        _constraint_rows(qk, geo, dal, dga, c2, cj2)
        st = _vertical_rows(ix0, idx, ivl, icl, qk, c2, cj2)
        if st != 0:
            return st, k
        for m in range(2):
            c[2 * k + m] = c2[m]
            for j in range(6):
                cj[2 * k + m, o + j] = cj2[m, j]
    for i in range(6 * n):
        last_q[i] = q[i]
    last_q[6 * n] = 1.0
    return 0, -1


@njit(cache=True)
def gap_matrix(delta_l, uly, ulz, delta_r, ury, urz):
    """The linearised gap matrix ``G`` of the two contact points and its inverse ``A``.

    ``gap_i = n_iz dz + m_i droll`` (MODEL.md §12, "Two contact points": the approach is its
    negative) for a rigid offset ``(dz, droll)`` of the wheelset from the contact geometry at
    fixed y', with ``m_i = (u_i x n_i)_x`` the roll lever of contact i's normal (``u_i`` the
    contact point from the centre of mass, yaw applied). ``G`` is the transpose of eq. 9's
    matrix ``B`` (``B (N_L, N_R) = (F_z, M_x)``).

    Parameters
    ----------
    delta_l, delta_r : float
        contact angles [rad]
    uly, ulz, ury, urz : float
        contact points relative to the centre of mass (track Y, Z) [m]

    Returns
    -------
    tuple of float
        ``(nlz, ml, nrz, mr, a11, a12, a21, a22, ok)``: the rows of ``G`` and ``A = G^-1``
        (``ok`` 0.0 where ``G`` is singular)
    """
    nly, nlz = -math.sin(delta_l), math.cos(delta_l)
    nry, nrz = math.sin(delta_r), math.cos(delta_r)
    ml = uly * nlz - ulz * nly
    mr = ury * nrz - urz * nry
    det = nlz * mr - ml * nrz
    if not abs(det) > 1e-12:
        return nlz, ml, nrz, mr, 0.0, 0.0, 0.0, 0.0, 0.0
    return nlz, ml, nrz, mr, mr / det, -ml / det, -nrz / det, nlz / det, 1.0


@njit(cache=True)
def _gap_terms(cache, q, c6, cj6, c, cj, released):
    """The z/roll rows with the gap coordinates (``liftoff = "flight"``): per wheelset k
    ``(dz, droll) - A s_k = 0`` (``A`` of :func:`gap_matrix` at the geometry in
    ``cache[k]``, ``s_k`` the gap node's two coordinates ``q[6N + 2k : 6N + 2k + 2]``) into
    ``c`` (2N) and ``cj`` (2N x 8N), from the rows ``c6``, ``cj6`` without them. ``s = 0``
    gives the rows unchanged. The derivative of ``A`` in y' times ``s`` is left out of the
    Jacobian (a gap of a millimetre times the geometry's change). A wheelset with both
    wheels held (``released[k]`` 0) gets its rows without the gap terms (its s is held at 0:
    the same residuals; the gap coordinates decoupled, so that its Newton iterates are
    those without gap nodes)."""
    n = c6.size // 2
    for i in range(2 * n):
        c[i] = c6[i]
        for j in range(8 * n):
            cj[i, j] = cj6[i, j] if j < 6 * n else 0.0
    for k in range(n):
        if released[k] == 0:
            continue
        g = cache[k]
        cy = math.cos(q[6 * k + 4])
        _nlz, _ml, _nrz, _mr, a11, a12, a21, a22, ok = gap_matrix(g[7], g[8] * cy, g[9],
                                                                  g[12], g[13] * cy, g[14])
        if ok == 0.0:
            a11, a12, a21, a22 = 0.0, 0.0, 0.0, 0.0
        s0, s1 = q[6 * n + 2 * k], q[6 * n + 2 * k + 1]
        c[2 * k] -= a11 * s0 + a12 * s1
        c[2 * k + 1] -= a21 * s0 + a22 * s1
        o = 6 * n + 2 * k
        cj[2 * k, o] = -a11
        cj[2 * k, o + 1] = -a12
        cj[2 * k + 1, o] = -a21
        cj[2 * k + 1, o + 1] = -a22


# -------------------------------------------------------------------------------------------
# flange_compliance = "hertz": an elastic normal law on the gap coordinates
# -------------------------------------------------------------------------------------------
#: the words of the model key ``flange_compliance``
FLANGE_COMPLIANCE_MODES = ("off", "hertz")


@njit(cache=True)
def _side_stiffness(kind, params, material, geo, side):
    """The Hertz constant ``K_H`` [N/m^1.5] of one wheel's contact at the geometry ``geo``
    (the curvatures its creep forces use: :func:`longitudinal_curvature`, the lateral sum of
    the table), or -1.0 where the contact is not Hertzian (a curvature sum <= 0 or an ellipse
    beyond the Hertz table)."""
    o = 0 if side == 0 else 5
    cx = longitudinal_curvature(kind, params, geo[7 + o], geo[6 + o], side)
    ky = geo[10 + o]
    if not (cx > 0.0 and ky > 0.0):
        return -1.0
    kh, _mx, _my, ok = stiffness_kernel(cx, ky, material[0], material[1])
    if not ok:
        return -1.0
    return kh


@njit(cache=True)
def _compliant_at(kind, params, material, vy_rel, vga, vy, yaw, yaw_rate, spin_rate, speed,
                  geo, s0, s1, sd0, sd1, alpha, q, out, res, fs):
    """The contact forces of one wheelset with an elastic normal law on its gap coordinates
    (``flange_compliance = "hertz"``), from the geometry ``geo`` of its (y', ga).

    Per wheel ``N_i = K_H,i (-s_i)^1.5 (1 - 1.5 alpha ds_i/dt)`` for ``s_i < 0`` (clamped at
    0), Hertz constant from the wheel's curvatures (:func:`_side_stiffness`), Hunt-Crossley
    damping as the reference model's (the approach rate is ``-ds_i/dt``); its creep forces
    from that ``N_i`` (one point per wheel: the LUT's second point is not used). The
    wheelset's creepages see the elastic offset ``(dz, droll) = A s`` of the z/roll rows and
    its rate (``A`` of :func:`gap_matrix`), not only the rigid geometry's rates.

    Into ``res`` (6) the generalised forces the element applies (as with multiplier normal
    forces: friction in y plus its share of the constraint's lateral force, nothing in z and
    roll; :func:`~exurail.mbs.wheelset._generalized`) and into ``fs`` (2) those on the gap
    coordinates, ``N + B^-1 Phi`` (``Phi`` the friction forces' vertical force and roll moment,
    ``B^-1 = A^T``): with the gap coordinates' mass negligible the z/roll constraint's reaction
    is then ``B N + Phi``, the contacts' whole vertical force and roll moment. Returns a status
    (0; 5 non-Hertzian; 6 singular gap matrix; 7 not finite)."""
    roll = geo[0]
    roll_rate = geo[2] * vy_rel + geo[4] * vga
    z_rate = geo[3] * vy_rel + geo[5] * vga
    for k in range(N_OUT):
        out[k] = 0.0
    cps, sps = math.cos(yaw), math.sin(yaw)
    ulx, uly, ulz = -geo[8] * sps, geo[8] * cps, geo[9]
    urx, ury, urz = -geo[13] * sps, geo[13] * cps, geo[14]
    dl, dr = geo[7], geo[12]
    nlz, ml, nrz, mr, a11, a12, a21, a22, ok = gap_matrix(dl, uly, ulz, dr, ury, urz)
    if ok == 0.0:
        return 6
    roll += a21 * s0 + a22 * s1
    roll_rate += a21 * sd0 + a22 * sd1
    z_rate += a11 * sd0 + a12 * sd1
    out[6] = roll
    out[7] = geo[1] + a11 * s0 + a12 * s1
    out[8] = roll_rate
    out[9] = z_rate
    wx, wy, wz = angular_velocity(yaw, roll, spin_rate, roll_rate, yaw_rate)
    fx_t, fy_t, fz_t, mx_t, my_t, mz_t = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for side in range(2):
        if side == 0:
            ux, uy, uz, delta, r, ky, s, sd = ulx, uly, ulz, dl, geo[6], geo[10], s0, sd0
            base, tail, nz_s, lever = I_LEFT, I_TAIL, nlz, ml
            ny = -math.sin(delta)
        else:
            ux, uy, uz, delta, r, ky, s, sd = urx, ury, urz, dr, geo[11], geo[15], s1, sd1
            base, tail, nz_s, lever = I_RIGHT, I_TAIL + N_TAIL, nrz, mr
            ny = math.sin(delta)
        kh = _side_stiffness(kind, params, material, geo, side)
        if kh < 0.0:
            return 5
        nf = 0.0
        if s < 0.0:
            nf = kh * (-s) ** 1.5 * (1.0 - 1.5 * alpha * sd)
            if nf < 0.0:
                nf = 0.0
        cx = longitudinal_curvature(kind, params, delta, r, side)
        (fx, fy, xi_x, xi_y, phi, a, b, fvx, fvy, fvz, fr_y,
         fr_z) = side_force(nf, cx, ky, ux, uy, uz, 0.0, ny, nz_s, vy, z_rate, wx, wy, wz,
                            speed, material)
        out[base + 8] = delta
        out[base + 9] = r
        out[base + 12] = uy
        out[base + 13] = uz
        out[base] = nf
        out[tail + 4] = nf
        if nf > 0.0:
            fx_t += fvx
            fy_t += fvy
            fz_t += fvz
            mx_t += uy * fvz - uz * fvy
            my_t += uz * fvx - ux * fvz
            mz_t += ux * fvy - uy * fvx
            store_contact(out, base, fx, fy, xi_x, xi_y, phi, a, b)
            out[base + 10] = fr_y
            out[base + 11] = fr_z
            out[tail + 1] = fvz
            out[tail + 5] = uy * fr_z - uz * fr_y
        out[tail] = (fr_y if nf > 0.0 else 0.0) + constraint_lateral_share(nf, nz_s, lever,
                                                                           geo[3], geo[2])
    out[0] = fx_t
    out[1] = fy_t
    out[2] = fz_t
    out[3] = mx_t
    out[4] = my_t
    out[5] = mz_t
    for k in range(N_OUT):
        if not math.isfinite(out[k]):
            return 7
    _to_generalized(q, out, res)
    fy = out[I_LEFT + 10] + out[I_RIGHT + 10]
    fz = out[I_LEFT + 11] + out[I_RIGHT + 11]
    mx = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
    res[1] = fy + geo[3] * fz + geo[2] * mx
    res[2] = 0.0
    res[3] = 0.0
    fs[0] = out[I_LEFT] + a11 * fz + a21 * mx
    fs[1] = out[I_RIGHT] + a12 * fz + a22 * mx
    return 0


@njit(cache=True)
def _compliant_one(kind, table, params, material, ix0, idx, ial, iga, q, q_t, s0, s1, sd0, sd1,
                   alpha, geo, out, res, fs, key, cache, clamp):
    """:func:`_compliant_at` of one wheelset at ``q`` (absolute x), with its track state and
    the cached geometry (:func:`~exurail.mbs.wheelset._geometry_cached`; ``clamp``: a Newton
    iterate outside the range at the range's edge, status CLAMPED)."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    sg = _geometry_cached(kind, table, params, q[1] - al, ga, key, cache, geo, clamp)
    if sg > 0:
        return sg
    st = _compliant_at(kind, params, material, q_t[1] - dal * speed, dga * speed, q_t[1], q[4],
                       q_t[4], -q_t[5], speed, geo, s0, s1, sd0, sd1, alpha, q, out, res, fs)
    if sg < 0 and not _hard(st):
        return CLAMPED
    return st


@njit(cache=True)
def _gap_matrix_slope(kind, table, params, ix0, idx, ial, iga, q, h, geo):
    """``dA/dy'`` of :func:`gap_matrix` at wheelset state ``q`` (absolute x) by central
    differences over ``+-h`` [m] (four entries ``a11' a12' a21' a22'`` [1/m, 1/m^2 ...]);
    NaN where a look-up fails. The flight design's item (3): ``(dA/dy') s`` is left out of
    the rows' Jacobian, so their reaction misses the lateral force ``R^T (dA/dy') s``."""
    out = np.full(4, np.nan)
    al, ga, _dal, _dga, ok = lookup_kernel(ix0, idx, ial, iga, q[0])
    if not ok:
        return out
    cy = math.cos(q[4])
    y = q[1] - al
    if geometry_kernel(kind, table, params, y + h, ga, geo) != 0:
        return out
    _1, _2, _3, _4, p11, p12, p21, p22, okp = gap_matrix(geo[7], geo[8] * cy, geo[9], geo[12],
                                                       geo[13] * cy, geo[14])
    if geometry_kernel(kind, table, params, y - h, ga, geo) != 0:
        return out
    _1, _2, _3, _4, m11, m12, m21, m22, okm = gap_matrix(geo[7], geo[8] * cy, geo[9], geo[12],
                                                       geo[13] * cy, geo[14])
    if okp == 0.0 or okm == 0.0:
        return out
    out[0] = (p11 - m11) / (2.0 * h)
    out[1] = (p12 - m12) / (2.0 * h)
    out[2] = (p21 - m21) / (2.0 * h)
    out[3] = (p22 - m22) / (2.0 * h)
    return out


@njit(cache=True)
def _gap_slope_terms(kind, table, params, ix0, idx, ial, iga, q, cj, geo, h):
    """``flange_compliance = "hertz"``: the rows' derivative in y' (and x, through ``al(x)``)
    of their gap term, ``-(dA/dy') s``, into the constraint Jacobian ``cj`` (2N x 8N, ``q``
    reference + displacement, gap coordinates after the wheelsets'): the flight design's
    item (3). With it the rows' reaction carries the lateral force ``R^T (dA/dy') s`` that
    the elastic offset ``A s`` of a contact whose normal turns with y' implies (largest over
    the flange root, where the contact angle turns from the tread's to the flank's).
    Central differences over ``+-h`` (:func:`_gap_matrix_slope`); left out where a look-up
    fails."""
    n = q.size // 8
    for k in range(n):
        o = 6 * k
        qk = q[o:o + 6]
        _al, _ga, dal, _dga, ok = lookup_kernel(ix0, idx, ial, iga, qk[0])
        if not ok:
            continue
        da = _gap_matrix_slope(kind, table, params, ix0, idx, ial, iga, qk, h, geo)
        if not (math.isfinite(da[0]) and math.isfinite(da[1]) and math.isfinite(da[2])
                and math.isfinite(da[3])):
            continue
        s0, s1 = q[6 * n + 2 * k], q[6 * n + 2 * k + 1]
        t0 = da[0] * s0 + da[1] * s1
        t1 = da[2] * s0 + da[3] * s1
        cj[2 * k, o + 1] -= t0
        cj[2 * k + 1, o + 1] -= t1
        cj[2 * k, o] += dal * t0
        cj[2 * k + 1, o] += dal * t1


@njit(cache=True)
def _compliant_all(kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t, alpha,
                   geo, out, res, qa, fs, status, key, cache, clamp):
    """:func:`_compliant_one` of all wheelsets: ``res[6k:6k+6]`` the wheelset's generalised
    forces, ``res[6N+2k:6N+2k+2]`` its gap coordinates'. Returns the first hard status."""
    n = x_ref.size
    first = 0
    for k in range(n):
        o = 6 * k
        g = 6 * n + 2 * k
        for i in range(6):
            qa[i] = q[o + i]
        qa[0] += x_ref[k]
        st = _compliant_one(kind, table, params, material, ix0, idx, ial, iga, qa, q_t[o:o + 6],
                            q[g], q[g + 1], q_t[g], q_t[g + 1], alpha, geo, out[k],
                            res[o:o + 6], fs, key[k], cache[k], clamp)
        res[g] = fs[0]
        res[g + 1] = fs[1]
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
    return first


@njit(cache=True)
def _compliant_jacobian(kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                        alpha, geo, out, res, base, qa, qq, vv, fs, status, key, cache, f_q, f_qt,
                        jac):
    """``jac = -(f_q dQ/dq + f_qt dQ/dq_t)`` of :func:`_compliant_all` (8N x 8N; per wheelset
    the 8 x 8 block of its node and gap coordinates) by forward differences (backward where
    the forward evaluation fails): the columns y, yaw, s_L, s_R and the rates y, yaw, spin,
    s_L, s_R (the forces do not depend on x, z, roll, spin and, along the geometry, on the
    rates of x, z and roll). Returns the first hard status."""
    n = x_ref.size
    m = 8 * n
    for i in range(m):
        for j in range(m):
            jac[i, j] = 0.0
    first = _compliant_all(kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                           alpha, geo, out, base, qa, fs, status, key, cache, True)
    if first != 0:
        return first
    for i in range(m):
        qq[i] = q[i]
        vv[i] = q_t[i]
    for k in range(n):
        rows = np.empty(8, dtype=np.int64)
        for i in range(6):
            rows[i] = 6 * k + i
        rows[6] = 6 * n + 2 * k
        rows[7] = 6 * n + 2 * k + 1
        for c in range(8):
            j = rows[c]
            for lev in range(2):
                if lev == 0 and not (c == 1 or c == 4 or c >= 6):
                    continue
                if lev == 1 and not (c == 1 or c == 4 or c == 5 or c >= 6):
                    continue
                if lev == 0:
                    h = 1e-9 if c >= 6 else 1e-7
                    x0 = qq[j]
                else:
                    h = 1e-6 * max(1.0, abs(q_t[j])) if c < 6 else 1e-6
                    x0 = vv[j]
                sgn = 1.0
                for attempt in range(2):
                    if lev == 0:
                        qq[j] = x0 + sgn * h
                    else:
                        vv[j] = x0 + sgn * h
                    st = _compliant_all(kind, table, params, material, ix0, idx, ial, iga,
                                        x_ref, qq, vv, alpha, geo, out, res, qa, fs, status,
                                        key, cache, True)
                    if not _hard(st):
                        break
                    sgn = -1.0
                if lev == 0:
                    qq[j] = x0
                else:
                    vv[j] = x0
                if _hard(st):
                    return st
                fac = f_q if lev == 0 else f_qt
                for ci in range(8):
                    i = rows[ci]
                    jac[i, j] -= fac * sgn * (res[i] - base[i]) / h
    # the forces at q itself last, so that out and status are those of q
    _compliant_all(kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t, alpha, geo,
                   out, res, qa, fs, status, key, cache, True)
    return 0


#: ``liftoff = "flight"``: the mass of each gap coordinate, as a share of the wheelset's mass
#: (the released wheel's normal force is zero up to this mass times the gap's acceleration)
GAP_MASS_SHARE = 1e-4
#: ``liftoff = "flight"``: the smallest ``1 + (B^-1 phi)`` of the one-wheel normal/creep
#: equation (below it the creep force's vertical part would carry the wheel: the one-wheel
#: Painleve case; the creep forces are scaled down to it and the step counted, ``flight_clips``)
FLIGHT_DEN_MIN = 0.1

#: ``flange_compliance = "hertz"``: half-width of the central difference of the gap matrix in
#: y' [m] (:func:`_gap_matrix_slope`: the rows' ``(dA/dy') s`` term and its diagnostic)
GAP_SLOPE_DY_M = 1e-6

#: half-width of the central difference of the geometry's slopes in y' [m]
#: (:func:`_geometric_stiffness`)
GEOMETRIC_STIFFNESS_DY_M = 1e-6


@njit(cache=True)
def _geometric_stiffness(kind, table, params, ix0, idx, ial, iga, x_ref, q, loads, f_q, jac,
                         geo):
    """Add the z/roll constraint's geometric stiffness to the element's Jacobian ``jac``.

    The constraint's reactions on wheelset k are ``C_q^T lam`` with ``C_y = (-dz/dy',
    -droll/dy')``; their derivative in y, ``-(lam_z z'' + lam_roll roll'')``, is not in the
    Jacobian Exudyn builds for a user-function constraint (it takes ``C_q`` only). Without it
    modified Newton converges linearly wherever the contact geometry is curved. ``loads`` are
    the last converged multipliers' negatives (multiplier normal forces), ``z''``, ``roll''``
    the central differences of the geometry's slopes over :data:`GEOMETRIC_STIFFNESS_DY_M`.
    A Jacobian term only: the converged solution is unchanged. Where a look-up fails (outside
    the range) the term is left out."""
    h = GEOMETRIC_STIFFNESS_DY_M
    for k in range(x_ref.size):
        o = 6 * k
        al, ga, _dal, _dga, ok = lookup_kernel(ix0, idx, ial, iga, q[o] + x_ref[k])
        if not ok:
            continue
        y = q[o + 1] - al
        if geometry_kernel(kind, table, params, y + h, ga, geo) != 0:
            continue
        dz, dr = geo[3], geo[2]
        if geometry_kernel(kind, table, params, y - h, ga, geo) != 0:
            continue
        zpp = (dz - geo[3]) / (2.0 * h)
        rpp = (dr - geo[2]) / (2.0 * h)
        jac[o + 1, o + 1] += f_q * (loads[k, 0] * zpp + loads[k, 1] * rpp)


@njit(cache=True)
def _connector_loads(base, ws, sign, f, p, c, loads):
    """``loads[k]`` = ``base[k]`` + the vertical force and roll moment about ``c[k]`` (track X)
    of the connector forces ``sign[j] f[j]`` acting at ``p[j]`` on wheelset ``ws[j]``."""
    for k in range(loads.shape[0]):
        loads[k, 0] = base[k, 0]
        loads[k, 1] = base[k, 1]
    for j in range(ws.size):
        k = ws[j]
        loads[k, 0] += sign[j] * f[j, 2]
        loads[k, 1] += sign[j] * ((p[j, 1] - c[k, 1]) * f[j, 2] - (p[j, 2] - c[k, 2]) * f[j, 1])


#: ``balance``: passes of the t = 0 fixed point of eq. 9's lagged friction, and its tolerance [N]
START_PASSES = 50
START_TOL_N = 1e-6


# -------------------------------------------------------------------------------------------
class _PreStep:
    """The one pre-step user function of a system: every contact element's pre-step, then
    the user hooks in the order appended."""

    def __init__(self):
        self.contacts = []
        self.hooks = []

    def __call__(self, mbs, t):
        for c in self.contacts:
            c.pre_step(mbs, t)
        ok = True
        for h in self.hooks:
            if h(mbs, t) is False:
                ok = False
        return ok


def pre_step_hooks(mbs) -> _PreStep:
    """The pre-step dispatcher of ``mbs``, created and installed on first use.

    Kept in ``mbs.variables["exurail_pre_step"]``: append user hooks ``f(mbs, t)`` to its
    ``hooks`` list rather than calling ``mbs.SetPreStepUserFunction``, which would replace it.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system

    Returns
    -------
    _PreStep
        the dispatcher (``.contacts``, ``.hooks``)
    """
    d = mbs.variables.get("exurail_pre_step")
    if not isinstance(d, _PreStep):
        d = _PreStep()
        mbs.variables["exurail_pre_step"] = d
        mbs.SetPreStepUserFunction(d)
    return d


class WheelRailContact:
    """The contact element over N wheelsets and the items it created.

    ``wheelsets[k]`` is wheelset k's :class:`~exurail.mbs.wheelset.WheelsetContact` (node,
    body, state, checks; its ``last`` holds its outputs at the last converged state).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system the element is added to
    wheelsets : list of WheelsetContact
        the wheelsets (created by :func:`create_wheel_rail_contact`)
    grounds : int
        the ground node of the z/roll constraint
    speed : float
        forward speed V [m/s]
    liftoff : str
        ``"stop"`` or ``"flight"`` (per wheelset a gap node and two gap constraints, released
        at a lift-off and held again at the landing: :meth:`_flight_loads`; multiplier normal
        forces only)
    flange_compliance : str
        ``"off"`` or ``"hertz"`` (per wheelset a gap node whose constraints never act: both
        wheels' normal forces from a Hertz law on it, :func:`_compliant_at`; lut and expfit,
        multiplier normal forces, ``liftoff = "stop"``)
    """

    #: add the z/roll constraint's geometric stiffness to the Jacobian (multiplier normal
    #: forces; :func:`_geometric_stiffness`: fewer Newton iterations, the same solution)
    geometric_stiffness = True
    #: flange_compliance = "hertz": the rows' (dA/dy') s term in their Jacobian
    #: (:func:`_gap_slope_terms`; False only to measure its effect)
    gap_slope = False

    def __init__(self, mbs, wheelsets, grounds, speed, liftoff="stop", flange_compliance="off"):
        self.wheelsets = wheelsets
        n = len(wheelsets)
        self.n = n
        if liftoff not in LIFTOFF_MODES:
            raise InputError(f"liftoff = {liftoff!r}: expected one of {', '.join(LIFTOFF_MODES)}")
        if liftoff == "flight" and wheelsets[0].mode != MULTIPLIER:
            raise InputError("liftoff = 'flight' needs normal_forces = 'multiplier' (eq. 9's "
                             "balance has no constraint reaction to release)")
        if flange_compliance not in FLANGE_COMPLIANCE_MODES:
            raise InputError(f"flange_compliance = {flange_compliance!r}: expected one of "
                             f"{', '.join(FLANGE_COMPLIANCE_MODES)}")
        if flange_compliance == "hertz":
            if wheelsets[0].mode != MULTIPLIER:
                raise InputError("flange_compliance = 'hertz' needs normal_forces = "
                                 "'multiplier' (the gap coordinates' reaction is the z/roll "
                                 "constraint's)")
            if liftoff == "flight":
                raise InputError("flange_compliance = 'hertz' with liftoff = 'flight': the "
                                 "elastic contact flies and lands by itself; use liftoff = stop")
            if wheelsets[0]._kargs[0] == CONICITY:
                raise InputError("flange_compliance = 'hertz' is for the lut and expfit "
                                 "methods (the conicity method's flange is a spring already)")
        self.liftoff = liftoff
        self.flight = liftoff == "flight"
        #: flange_compliance = "hertz": both wheels' normal forces from an elastic law on the
        #: gap coordinates, all the time (_compliant_at); the gap constraints never act
        self.compliant = flange_compliance == "hertz"
        self.flange_compliance = flange_compliance
        self.gapped = self.flight or self.compliant
        self.compliance_alpha = HUNT_CROSSLEY_ALPHA
        for c in wheelsets:
            c.liftoff = liftoff
        c0 = wheelsets[0]
        self.mode = c0.mode
        self.speed = float(speed)
        self._kargs = c0._kargs
        self._irr = c0._irr
        self._vert = c0._vert           # level and cross level (on the grid of _irr)
        self.material = c0.material
        self.x_ref = np.array([c.x_ref for c in wheelsets])
        # one array per element for the state that survives a step; the wheelsets' own
        # arrays become views of it
        self.loads = np.zeros((n, 2))
        # per wheelset the start of the joint normal/creep iteration: the wheelset's 4 entries
        # (forces per unit normal force, or the lagged friction) and, with multiplier normal
        # forces, the last converged friction forces' vertical force and roll moment, which
        # start the two-point sharing (the same fixed point, in fewer iterations)
        self.prev = np.zeros((n, 6))
        self.out = np.zeros((n, N_OUT))
        self.lam = np.zeros((n, 2))
        for k, c in enumerate(wheelsets):
            self.lam[k] = c._lam
            c._lam = self.lam[k]
            self.prev[k, :4] = c.prev
            c.prev = self.prev[k, :4]
            c._out = self.out[k]
        np.negative(self.lam, out=self.loads)    # the t = 0 loads (initial-acceleration solve)
        # balance (eq. 9): per wheelset the non-contact forces the element knows without
        # Exudyn (gravity and axle load: fz, 0) and the connectors on the wheelset whose forces
        # enter eq. 9 (add_connector_load: (object, marker, sign) each), read from Exudyn's
        # outputs into ``loads`` in the pre-step, never in the force evaluation
        self.base_loads = np.array([[-(c.params.mass * c.params.gravity + c.params.axle_load),
                                     0.0] for c in wheelsets])
        self.connector_loads = [[] for _ in wheelsets]
        self._conn_items = []
        self._conn_c = np.zeros((n, 3))
        self._loads_read = False
        if self.mode != MULTIPLIER:
            self.loads[:] = self.base_loads
        self.status = np.zeros(n, dtype=np.int64)
        self._geo = np.empty(N_GEOMETRY)
        self._geo_b = np.empty(N_GEOMETRY)
        self._geo_s = np.empty(N_GEOMETRY)
        # per wheelset the geometry of the last (y', ga) looked up: key (valid, y', ga)
        self._key = np.zeros((n, 3))
        self._cache = np.zeros((n, N_GEOMETRY))
        #: per wheelset, evaluations at Newton iterates outside the method's range (y' or ga),
        #: made at the range's edge so that Newton and the step reduction can go on; the
        #: converged state is judged unclamped in the pre-step (leaving the range stops there)
        self.range_clamps = np.zeros(n, dtype=np.int64)
        self._prev_w = np.empty(6)
        nc = 8 * n if self.gapped else 6 * n      # the element's coordinates (gap nodes: +2)
        self._res = np.zeros(nc)
        self._jac = np.zeros((nc, nc))
        self._block = np.zeros((6, 6))
        self._w = [np.empty(6) for _ in range(6)]
        self._c = np.zeros(2 * n)
        self._cj = np.zeros((2 * n, 6 * n))
        self._c_out = np.zeros(2 * n)             # with the gap terms (flight)
        self._cj_out = np.zeros((2 * n, nc))
        self._c2 = np.zeros(2)
        self._cj2 = np.zeros((2, 6))
        self._last_q = np.zeros(6 * n + 1)
        self._q_list = None             # the q (a list) that _c, _cj belong to, else None
        # the last force evaluation (q, q_t lists; None: invalid) and its results, the base
        # point of a Jacobian at the same state
        self._base_q = None
        self._base_res = np.zeros(nc)
        self._base_out = np.zeros((n, N_OUT))
        self._base_status = np.zeros(n, dtype=np.int64)
        self._qa = np.zeros(6)
        self.calls = 0
        self.jacobian_calls = 0
        self.nodes = [c.node for c in wheelsets]
        # liftoff = "flight": per wheelset a gap node s = (s_L, s_R) (the linearised normal
        # gaps of its wheels), held at s = 0 by two coordinate constraints that the pre-step
        # releases at a lift-off and holds again at the landing (_flight_*)
        self.gap_nodes, self.gap_constraints = [], []
        self.fs = np.zeros((n, 2))          # generalised forces on the gap coordinates [N]
        self.flight_clips = 0               # pre-steps with a one-wheel Painleve clip
        self._ramp = [[None, None] for _ in range(n)]
        #: one wheel released: per step the relative difference between the load the
        #: constraint carried over it and the held wheel's contact force set for it at its
        #: start (:meth:`_flight_loads`; the gap forces' check; large where the other loads
        #: change within the step: it lags by one step as every multiplier load)
        self.flight_carry_errors = []
        self._target = [None] * n
        self._released = np.zeros(n, dtype=np.int64)     # per wheelset: a wheel released
        self._t_flight = None
        self._gap_idx = None
        if self.gapped:
            m_g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=grounds, coordinate=0))
            for c in wheelsets:
                g = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0, 0.0],
                                                initialCoordinates=[0.0, 0.0],
                                                initialCoordinates_t=[0.0, 0.0],
                                                numberOfODE2Coordinates=2))
                mu = GAP_MASS_SHARE * c.params.mass
                mbs.AddObject(ObjectGenericODE2(nodeNumbers=[g], massMatrix=exu.MatrixContainer(
                    np.eye(2) * mu)))
                self.gap_nodes.append(g)
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes + self.gap_nodes, massMatrix=exu.MatrixContainer(),
            forceUserFunction=self.force, jacobianUserFunction=self.jacobian))
        m_all = mbs.AddMarker(MarkerObjectODE2Coordinates(objectNumber=self.contact_object))
        m_ground = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=grounds))
        self.constraint_object = mbs.AddObject(ObjectConnectorCoordinateVector(
            markerNumbers=[m_all, m_ground], scalingMarker0=np.zeros((2 * n, 1)),
            constraintUserFunction=self.constraint, jacobianUserFunction=self.constraint_jacobian))
        for c in wheelsets:
            c.contact_object = self.contact_object
            c.zroll_constraint = self.constraint_object
        # the gap constraints after the z/roll constraint (their multipliers last: with every
        # wheel held the gap coordinates are decoupled, _gap_terms, and the wheelsets' Newton
        # system is eliminated in the same order as without them)
        for g in self.gap_nodes:
            cons = []
            for side in range(2):
                m_s = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=side))
                cons.append(mbs.AddObject(CoordinateConstraint(
                    markerNumbers=[m_g, m_s], activeConnector=not self.compliant)))
            self.gap_constraints.append(cons)
        if self.compliant:
            self._released[:] = 1             # the gap terms in every row (_gap_terms)
            self._fs2 = np.zeros(2)
            self._cq = np.zeros(8 * n)
            self._cv = np.zeros(8 * n)
            self._cqq = np.zeros(8 * n)
            self._cvv = np.zeros(8 * n)
            self._cbase = np.zeros(8 * n)
            #: per wheelset and side: steps with the wheel unloaded (N = 0), all steps, the
            #: largest normal force [N] and approach (-s) [m] at a converged state
            self.compliance_stats = [{"steps": 0, "unloaded_steps": [0, 0],
                                      "max_N": [0.0, 0.0], "max_approach_m": [0.0, 0.0],
                                      "missing_lateral_N": []}
                                     for _ in range(n)]
            self._static_gaps(mbs)
        self.hooks = pre_step_hooks(mbs).hooks
        pre_step_hooks(mbs).contacts.append(self)
        self._started = False
        self._ode2 = None

    # -- loads ----------------------------------------------------------------------------
    def add_connector_load(self, mbs, k, connector, marker):
        """Let a connector's force on wheelset ``k`` enter its eq. 9 (``balance`` normal forces).

        In the pre-step of every step (and before the first, for the initial-acceleration solve)
        the connector's own output, ``GetObjectOutput(connector, Force)``, at the converged state
        of the last step is applied at its marker's position (``GetMarkerOutput(marker,
        Position)``): its vertical component and its roll moment about the wheelset's centre of
        mass (track frame X) are added to the wheelset's gravity in the element's load array,
        which the compiled kernel reads. The suspension law is Exudyn's alone; the lag is one
        step. With ``multiplier`` normal forces nothing is needed (the constraint reactions
        carry every force) and the call is refused.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        k : int
            the wheelset's index in :attr:`wheelsets`
        connector : int
            an ``ObjectConnectorCartesianSpringDamper`` (Exudyn applies ``+f`` at marker 0 and
            ``-f`` at marker 1, with ``f`` its ``Force`` output, global frame)
        marker : int
            the connector's marker on the wheelset's body

        Raises
        ------
        InputError
            with ``multiplier`` normal forces, for another connector type, or a marker that is
            not the connector's or not on the wheelset's body
        """
        if self.mode == MULTIPLIER:
            raise InputError("add_connector_load: with normal_forces = 'multiplier' the z/roll "
                             "constraint reactions already carry every force on the wheelset")
        if not 0 <= int(k) < self.n:
            raise InputError(f"add_connector_load: wheelset {k!r}: expected 0 ... {self.n - 1}")
        obj = mbs.GetObject(int(connector))
        if obj.get("objectType") != "ConnectorCartesianSpringDamper":
            raise InputError(f"add_connector_load: object {connector} is a "
                             f"{obj.get('objectType')!r}: only ConnectorCartesianSpringDamper "
                             "(its Force output is the force on its markers) is read")
        markers = [int(m) for m in obj["markerNumbers"]]
        if int(marker) not in markers:
            raise InputError(f"add_connector_load: marker {marker} is not one of connector "
                             f"{connector}'s markers {markers}")
        body = mbs.GetMarker(int(marker)).get("bodyNumber", -1)
        if int(body) != int(self.wheelsets[k].body):
            raise InputError(f"add_connector_load: marker {marker} is on body {body}, not on "
                             f"wheelset {k}'s body {self.wheelsets[k].body}")
        sign = 1.0 if markers.index(int(marker)) == 0 else -1.0
        self.connector_loads[int(k)].append((int(connector), int(marker), sign))
        # flat arrays for the compiled sum (the outputs are copied into them in the pre-step)
        items = [(kk, o, m, sg) for kk, conns in enumerate(self.connector_loads)
                 for o, m, sg in conns]
        self._conn_items = [(o, m) for _kk, o, m, _sg in items]
        self._conn_ws = np.array([kk for kk, _o, _m, _sg in items], dtype=np.int64)
        self._conn_sign = np.array([sg for _kk, _o, _m, sg in items])
        self._conn_f = np.zeros((len(items), 3))
        self._conn_p = np.zeros((len(items), 3))
        self._conn_nodes = sorted({kk for kk, _o, _m, _sg in items})

    def _read_connector_loads(self, mbs):
        """``loads[k]`` = gravity and axle load + the registered connectors' vertical force and
        roll moment about the centre of mass, from Exudyn's outputs at the current state."""
        if not self._conn_items:
            self.loads[:] = self.base_loads
            return
        force = exu.OutputVariableType.Force
        pos = exu.OutputVariableType.Position
        f, p, c = self._conn_f, self._conn_p, self._conn_c
        for j, (obj, marker) in enumerate(self._conn_items):
            f[j] = mbs.GetObjectOutput(obj, force)
            p[j] = mbs.GetMarkerOutput(marker, pos)
        for k in self._conn_nodes:
            c[k] = mbs.GetNodeOutput(self.nodes[k], pos)
        _connector_loads(self.base_loads, self._conn_ws, self._conn_sign, f, p, c, self.loads)

    def _start_balance(self, mbs, q, v):
        """Before the first step (``balance``): the loads from the connectors at the initial
        state, and eq. 9's lagged friction made consistent with the friction it gives there.

        There is no previous step at t = 0; a zero lagged friction would give the first
        evaluation (the initial-acceleration solve and the first sample) a vertical contact
        force off by the friction's vertical share (1.3 % of the wheel load, worn profile,
        conicity method, measured). The friction of the initial state is iterated to its fixed
        point instead (a few passes on the tread; at most :data:`START_PASSES`, and not past a
        status other than 0, which the pre-step judges)."""
        self._read_connector_loads(mbs)
        o, prev = self.out, self.prev
        for _ in range(START_PASSES):
            _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                        self.loads, prev, self._geo, o, self._res, self._qa, self.status,
                        self._key, self._cache, False)
            if np.any(self.status != 0):
                return
            change = 0.0
            for k in range(self.n):
                for j, i in enumerate((I_LEFT + 10, I_LEFT + 11, I_RIGHT + 10, I_RIGHT + 11)):
                    change = max(change, abs(o[k, i] - prev[k, j]))
                    prev[k, j] = o[k, i]
            if change <= START_TOL_N:
                return

    def _update_loads(self, mbs, t):
        if self.mode == MULTIPLIER:
            np.negative(self.lam, out=self.loads)
        else:
            self._read_connector_loads(mbs)

    def _count_clamped(self):
        for k in range(self.n):
            if self.status[k] == CLAMPED:
                self.range_clamps[k] += 1

    def _fail(self, t, q_disp, status_array):
        for k, c in enumerate(self.wheelsets):
            st = int(status_array[k])
            if st != 0 and st not in SOFT_STATUS:
                qa = np.array(q_disp[6 * k:6 * k + 6], dtype=float)
                qa[0] += c.x_ref
                c.fail(st, t, qa)

    # -- Exudyn user functions ------------------------------------------------------------
    @exudyn_user_function("force", coordinates="the element's coordinates (displacements; per "
                          "wheelset x, y, z [m], roll, yaw, spin [rad])")
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: the generalised contact forces on all wheelsets (one kernel call).

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per wheelset
        """
        self.calls += 1
        # Exudyn hands lists: one numpy conversion each (numba would reflect a list)
        qn, qn_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._base_q = None
        if self.compliant:
            st = _compliant_all(*self._kargs, self.material, *self._irr, self.x_ref, qn, qn_t,
                                self.compliance_alpha, self._geo, self.out, self._res, self._qa,
                                self._fs2, self.status, self._key, self._cache, True)
            self._count_clamped()
            if st != 0:
                self._fail(t, qn, self.status)
            return self._res
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, qn, qn_t)   # before the first pre-step (t = 0); then lagged
        st = _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, qn,
                         qn_t, self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                         self.status, self._key, self._cache, True)
        self._count_clamped()
        if st != 0:
            self._fail(t, qn, self.status)
        # the base point of a Jacobian at the same state (Exudyn asks for one right after)
        if type(q) is list and type(q_t) is list:
            np.copyto(self._base_res, self._res)
            np.copyto(self._base_out, self.out)
            np.copyto(self._base_status, self.status)
            self._base_q = (list(q), list(q_t))
        return self._res

    @exudyn_user_function("jacobian")
    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (block diagonal, one kernel call).

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, (6 N) x (6 N)
        """
        self.jacobian_calls += 1
        if self.compliant:
            qn, qn_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
            st = _compliant_jacobian(*self._kargs, self.material, *self._irr, self.x_ref, qn,
                                     qn_t, self.compliance_alpha, self._geo, self.out,
                                     self._res, self._cbase, self._qa, self._cqq, self._cvv,
                                     self._fs2, self.status, self._key, self._cache,
                                     float(f_q), float(f_qt), self._jac)
            if self.geometric_stiffness:
                _geometric_stiffness(*self._kargs, *self._irr, self.x_ref, qn, self.loads,
                                     float(f_q), self._jac, self._geo_s)
            self._count_clamped()
            if st != 0:
                self._fail(t, qn, self.status)
            return self._jac
        w = self._w
        b = self._base_q
        given = b is not None and q == b[0] and q_t == b[1]
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, q_t)
        st = _jacobian_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q,
                           q_t, self.loads, self.prev, self._geo, self.out, float(f_q),
                           float(f_qt), self._jac, self._block, w[0], w[1], w[2], w[3], w[4],
                           w[5], self.status, self._geo_b, self._prev_w, self._key, self._cache,
                           given, self._base_res, self._base_out, self._base_status)
        if self.mode == MULTIPLIER and self.geometric_stiffness:
            _geometric_stiffness(*self._kargs, *self._irr, self.x_ref, q, self.loads,
                                 float(f_q), self._jac, self._geo_s)
        self._count_clamped()
        if st != 0:
            self._fail(t, q, self.status)
        return self._jac

    def _evaluate_constraints(self, t, q):
        """Fill the residuals ``_c`` and their Jacobian ``_cj`` at ``q`` (one compiled call for
        both user functions; the geometry is shared through the element's cache)."""
        # Exudyn asks for the residuals and their Jacobian (the reaction forces of every
        # residual evaluation) at the same q several times per iteration: the same list
        # returns at once, without the kernel's dispatch (they depend on q only)
        if type(q) is list and q == self._q_list:
            return
        self._q_list = None
        qn = np.asarray(q, dtype=float)
        st, k = _constraints_all(*self._kargs, *self._irr, *self._vert,
                                 qn[:6 * self.n] if self.gapped else qn, self._geo,
                                 self._c, self._cj, self._c2, self._cj2, self._last_q,
                                 self._key, self._cache, self.range_clamps)
        if st != 0:
            self.wheelsets[k].fail(st, t, np.asarray(q[6 * k:6 * k + 6]))
        if self.gapped:
            _gap_terms(self._cache, qn, self._c, self._cj, self._c_out, self._cj_out,
                       self._released)
            if self.compliant and self.gap_slope:
                _gap_slope_terms(*self._kargs, *self._irr, qn, self._cj_out, self._geo_s,
                                 GAP_SLOPE_DY_M)
        if type(q) is list:
            self._q_list = list(q)

    @exudyn_user_function("constraint")
    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn constraint user function: per wheelset ``z - z(y', ga)`` and ``roll - roll(y', ga)``.

        Returns
        -------
        ndarray
            2 residuals per wheelset [m, rad]
        """
        self._evaluate_constraints(t, q)
        return self._c_out if self.gapped else self._c

    @exudyn_user_function("constraint")
    def constraint_jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn Jacobian user function of :meth:`constraint`.

        Returns
        -------
        ndarray
            (2 N) x (6 N) Jacobian of the residuals
        """
        self._evaluate_constraints(t, q)
        return self._cj_out if self.gapped else self._cj

    def coordinates(self, mbs):
        """The element's coordinates and rates (displacements, 6 per wheelset).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system

        Returns
        -------
        q : ndarray
            per wheelset x, y, z [m], roll, yaw, spin [rad] (displacements)
        v : ndarray
            their rates [m/s, rad/s]
        """
        # the nodes' entries of the system's coordinate vectors (two calls instead of 2 N
        # node outputs and their concatenation; the indices exist once the system is assembled)
        if self._ode2 is None:
            self._ode2 = np.concatenate([np.arange(6) + mbs.GetNodeODE2Index(n)
                                         for n in self.nodes])
        sd = mbs.systemData
        return sd.GetODE2Coordinates()[self._ode2], sd.GetODE2Coordinates_t()[self._ode2]

    @exudyn_user_function("pre_step")
    def pre_step(self, mbs, t):
        """All wheelsets at the converged state of the last step (one kernel call), then their checks.

        The per-wheelset bookkeeping and checks are those of
        :meth:`~exurail.mbs.wheelset.WheelsetContact.pre_step`.

        Returns
        -------
        bool
            True to go on
        """
        self._base_q = None             # the loads change: no force evaluation is a base point
        q, v = self.coordinates(mbs)
        if self.mode == MULTIPLIER:
            lam = mbs.GetObjectOutput(self.constraint_object, exu.OutputVariableType.Force)
            lam = np.asarray(lam, dtype=float).reshape(self.n, 2)
            # exactly zero multipliers are not a solved state (before the first solve, after a
            # repeated step): keep the last converged ones
            if self._started:
                for k in range(self.n):
                    if not (lam[k, 0] == 0.0 and lam[k, 1] == 0.0):
                        self.lam[k] = lam[k]
            self._started = True
            for c in self.wheelsets:       # so that a wheelset's own pre_step reads them too
                c._started = True
        if self.mode != MULTIPLIER and not self._loads_read:
            self._start_balance(mbs, q, v)
        self._update_loads(mbs, t)
        q, v = self._kernel_state(q, v)
        self._loads_read = True
        if self.compliant:
            return self._compliant_pre_step(mbs, t, q, v)
        if self.flight:
            ts = state_time(mbs)
            self._flight_state = (q, v)
            gaps, gap_rates = self._gap_state(mbs)
            self._flight_landings(mbs, ts, q, v, gaps, gap_rates)
            self._flight_loads(q, v)
        _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                    self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                    self.status, self._key, self._cache, False)
        for k, c in enumerate(self.wheelsets):
            qa = q[6 * k:6 * k + 6].copy()
            qa[0] += c.x_ref
            c._after_evaluation(t, qa, v[6 * k:6 * k + 6], int(self.status[k]))
        if self.flight:
            self._flight_releases(mbs, ts, q, v)
        if self.mode == MULTIPLIER:
            o = self.out
            self.prev[:, 4] = o[:, I_LEFT + 11] + o[:, I_RIGHT + 11]
            self.prev[:, 5] = o[:, I_TAIL + 5] + o[:, I_TAIL + N_TAIL + 5]
        return True

    # -- flange_compliance = "hertz" ------------------------------------------------------
    def _compliant_pre_step(self, mbs, t, q, v):
        """The pre-step with the elastic normal law: the contact at the converged state (the
        gap coordinates' too), the wheelsets' checks on it (lift-off never holds: N >= 0; the
        flange-climb and Nadal criteria as with the rigid contact), the statistics."""
        gaps, rates = self._gap_state(mbs)
        n6 = 6 * self.n
        self._cq[:n6], self._cq[n6:] = q, gaps.ravel()
        self._cv[:n6], self._cv[n6:] = v, rates.ravel()
        _compliant_all(*self._kargs, self.material, *self._irr, self.x_ref, self._cq, self._cv,
                       self.compliance_alpha, self._geo, self.out, self._res, self._qa,
                       self._fs2, self.status, self._key, self._cache, False)
        for k, c in enumerate(self.wheelsets):
            qa = q[6 * k:6 * k + 6].copy()
            qa[0] += c.x_ref
            c._after_evaluation(t, qa, v[6 * k:6 * k + 6], int(self.status[k]))
            st = self.compliance_stats[k]
            st["steps"] += 1
            for side, base in ((0, I_LEFT), (1, I_RIGHT)):
                nf = float(self.out[k, base])
                if not nf > 0.0:
                    st["unloaded_steps"][side] += 1
                st["max_N"][side] = max(st["max_N"][side], nf)
                st["max_approach_m"][side] = max(st["max_approach_m"][side],
                                                 -float(gaps[k, side]))
            # the lateral force of the rows' (dA/dy') s term, R^T (dA/dy') s (R = B N + Phi
            # the reaction's vertical force and roll moment; applied with gap_slope, else the
            # force the rows' reaction misses)
            o = self.out[k]
            nlz, ml, nrz, mr, *_r = self._gap_rows(k)
            fz = o[I_LEFT + 11] + o[I_RIGHT + 11]
            fm = o[I_TAIL + 5] + o[I_TAIL + N_TAIL + 5]
            r_z = nlz * o[I_LEFT] + nrz * o[I_RIGHT] + fz
            r_m = ml * o[I_LEFT] + mr * o[I_RIGHT] + fm
            da = _gap_matrix_slope(*self._kargs, *self._irr, qa, GAP_SLOPE_DY_M, self._geo_s)
            s0, s1 = float(gaps[k, 0]), float(gaps[k, 1])
            st["missing_lateral_N"].append(float(r_z * (da[0] * s0 + da[1] * s1)
                                                 + r_m * (da[2] * s0 + da[3] * s1)))
        return True

    def compliance_report(self):
        """The compliant contact's pre-step statistics (``flange_compliance = "hertz"``).

        Returns
        -------
        list of dict or None
            per wheelset ``steps``, per side ``unloaded_steps``, ``max_N`` [N],
            ``max_approach_m`` [m], and per step ``missing_lateral_N`` [N]; None when off
        """
        return self.compliance_stats if self.compliant else None

    def _static_gaps(self, mbs):
        """Start each wheelset at its static elastic approach: the t = 0 loads' frictionless
        normal forces ``N = B^-1 F`` (the geometry from the rigid kernel at the initial state)
        give ``s_i = -(N_i / K_H,i)^(2/3)``;
        the gap node starts there and the wheelset's z and roll by ``A s`` below the rigid
        geometry, so that the rows hold at t = 0 and the first step carries the load."""
        n = self.n
        q = np.zeros(6 * n)
        v = np.zeros(6 * n)
        for k, c in enumerate(self.wheelsets):
            nd = mbs.GetNode(c.node)
            q[6 * k:6 * k + 6] = nd["initialCoordinates"]
            v[6 * k:6 * k + 6] = nd["initialVelocities"]
        loads = -self.lam
        _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v, loads,
                    self.prev, self._geo, self.out, self._res, self._qa, self.status,
                    self._key, self._cache, False)
        for k, c in enumerate(self.wheelsets):
            g = self._cache[k]
            cy = math.cos(q[6 * k + 4])
            _a, _b, _c, _d, a11, a12, a21, a22, ok = gap_matrix(g[7], g[8] * cy, g[9], g[12],
                                                                 g[13] * cy, g[14])
            if ok == 0.0:
                continue
            # the frictionless share of the t = 0 load, N = B^-1 F = A^T F
            n0 = (a11 * loads[k, 0] + a21 * loads[k, 1], a12 * loads[k, 0] + a22 * loads[k, 1])
            s = [0.0, 0.0]
            for side in range(2):
                kh = _side_stiffness(self._kargs[0], self._kargs[2], self.material, g, side)
                if kh > 0.0 and n0[side] > 0.0:
                    s[side] = -(n0[side] / kh) ** (2.0 / 3.0)
            qn = list(q[6 * k:6 * k + 6])
            qn[2] += a11 * s[0] + a12 * s[1]
            qn[3] += a21 * s[0] + a22 * s[1]
            mbs.SetNodeParameter(c.node, "initialCoordinates", qn)
            mbs.SetNodeParameter(self.gap_nodes[k], "initialCoordinates", s)
        self._key[:] = 0.0          # the geometry cache of the initial state: looked up again

    # -- flights (liftoff = "flight") -----------------------------------------------------
    def _gap_state(self, mbs):
        """The gap nodes' coordinates and rates, ``(n, 2)`` each [m, m/s]."""
        if self._gap_idx is None:
            self._gap_idx = np.concatenate([np.arange(2) + mbs.GetNodeODE2Index(g)
                                            for g in self.gap_nodes])
        sd = mbs.systemData
        return (sd.GetODE2Coordinates()[self._gap_idx].reshape(self.n, 2),
                sd.GetODE2Coordinates_t()[self._gap_idx].reshape(self.n, 2))

    def _gap_rows(self, k):
        """:func:`gap_matrix` of wheelset k from its outputs at the last evaluation."""
        o = self.out[k]
        return gap_matrix(o[I_LEFT + 8], o[I_LEFT + 12], o[I_LEFT + 13], o[I_RIGHT + 8],
                          o[I_RIGHT + 12], o[I_RIGHT + 13])

    def _flight_landings(self, mbs, ts, q, v, gaps, gap_rates):
        """Flight time and gap of the released wheels since the last state; a released wheel
        whose gap has closed (``s <= 0``) lands: its gap constraint holds it again, from the
        gap it reached (a penetration of at most one step's approach: the constraint's offset
        starts there and is ramped to zero over the lift-off window, so that the landing's
        impact is the approach velocity's, not a position jump's); its landing speed (the gap
        rate) is recorded. The ramps of earlier landings go on."""
        dt = ts - self._t_flight if self._t_flight is not None else 0.0
        dt = max(dt, 0.0)
        self._t_flight = ts
        window = self.wheelsets[0].liftoff_window
        for k, c in enumerate(self.wheelsets):
            for side in range(2):
                item = self.gap_constraints[k][side]
                if c.released[side]:
                    nz = math.cos(self.out[k, (I_LEFT if side == 0 else I_RIGHT) + 8])
                    c.fly(side, dt, max(float(gaps[k, side]), 0.0) / max(nz, 1e-3))
                    if ts <= c._t_release[side]:
                        continue                 # the release's own state (a repeated step)
                    if gaps[k, side] > 0.0:
                        c._clip_release = -1     # the gap opened: a flight, not a clip's stop
                    else:
                        qa = q[6 * k:6 * k + 6].copy()
                        qa[0] += c.x_ref
                        c.land(side, ts, qa)
                        rec = c.flights["left" if side == 0 else "right"]
                        rec["landings"] = rec.get("landings", 0) + 1
                        rec["max_landing_speed_mps"] = max(rec.get("max_landing_speed_mps", 0.0),
                                                           -float(gap_rates[k, side]))
                        self._ramp[k][side] = (ts, float(gaps[k, side]))
                        mbs.SetObjectParameter(item, "offset", float(gaps[k, side]))
                        mbs.SetObjectParameter(item, "activeConnector", True)
                    continue
                ramp = self._ramp[k][side]
                if ramp is not None:
                    f = max(0.0, 1.0 - (ts - ramp[0]) / window)
                    mbs.SetObjectParameter(item, "offset", ramp[1] * f)
                    if f == 0.0:
                        self._ramp[k][side] = None

    def _flight_releases(self, mbs, ts, q, v):
        """Release the gap constraint of every wheel the lift-off criterion marked
        (:meth:`~exurail.mbs.wheelset.WheelsetContact._judge_release`), then the loads and
        gap forces of the coming step (:meth:`_flight_loads`)."""
        any_new = False
        for k, c in enumerate(self.wheelsets):
            for side in range(2):
                if c._release_now[side] and not c.released[side]:
                    item = self.gap_constraints[k][side]
                    mbs.SetObjectParameter(item, "activeConnector", False)
                    mbs.SetObjectParameter(item, "offset", 0.0)
                    self._ramp[k][side] = None
                    c.release(side, ts)
                    any_new = True
                c._release_now[side] = False
        if any_new:
            self._flight_loads(q, v)

    def _flight_loads(self, q, v):
        """The loads the kernel reads and the gap forces, for wheelsets with a released wheel.

        One wheel released (say L), the other (R) held: the z/roll constraint's two rows act
        on the wheelset only in the direction of R's normal, ``(n_Rz, m_R)`` in (z, roll), so
        R's normal force is the R component of the frictionless mapping of what it carried,
        ``r = (B^-1 F)_R`` (``F`` the lagged multipliers' negatives, ``B`` eq. 9's matrix),
        less the share of R's own creep force: ``N_R (1 + (B^-1 phi_R(N_R))_R) = r``, solved by
        fixed point (``phi_R`` R's friction force's vertical force and roll moment per unit
        normal force, from the kernel at the trial load; the one-wheel joint normal/creep
        solve). The kernel then reads the load ``N_R (n_R + phi_R)`` (exactly R's contact
        force: its balance gives ``N_L = 0``, no creep force on L, and R's normal and creep
        forces), and the gap coordinate s_L gets the generalised force ``(B^-1 N_R
        phi_R)_L``, the part of R's creep force that the constraint's R direction cannot carry,
        so that at the converged state the constraint's reaction is R's whole contact force
        (the friction enters the lateral balance as with both wheels held). Both released: no
        load, no gap force (free flight). Where ``1 + (B^-1 phi_R)_R`` falls below
        :data:`FLIGHT_DEN_MIN` (R's creep force would carry the wheel) it is held there (the
        creep force's share scaled down) and counted in :attr:`flight_clips`."""
        self.fs[:] = 0.0
        for k, c in enumerate(self.wheelsets):
            rel = c.released
            r = 1 if (rel[0] or rel[1]) else 0
            if r != self._released[k]:
                self._released[k] = r
                self._q_list = None          # the rows change with it at the same q
            tgt = self._target[k]
            if tgt is not None and tgt[0] == (rel[0], rel[1]) and tgt[2] != self._t_flight:
                # what the constraint carried over the step against the load this method set
                # for it (one wheel held: its whole contact force, friction included)
                err = math.hypot(self.loads[k, 0] - tgt[1][0], self.loads[k, 1] - tgt[1][1])
                self.flight_carry_errors.append(err / (abs(tgt[1][0]) + abs(tgt[1][1]) + 1.0))
            self._target[k] = None
            if not (rel[0] or rel[1]):
                continue
            if rel[0] and rel[1]:
                self.loads[k] = 0.0
                continue
            held = 1 if rel[0] else 0
            base = I_LEFT if held == 0 else I_RIGHT
            tail = I_TAIL + held * N_TAIL
            fz, fm = float(self.loads[k, 0]), float(self.loads[k, 1])
            self._eval_one()
            nlz, ml, nrz, mr, a11, a12, a21, a22, ok = self._gap_rows(k)
            if ok == 0.0:
                continue
            # B^-1 = A^T: (B^-1 x)_L = a11 x0 + a21 x1, (B^-1 x)_R = a12 x0 + a22 x1
            col = (a11, a21) if held == 0 else (a12, a22)
            oth = (a12, a22) if held == 0 else (a11, a21)
            nz_h, m_h = (nlz, ml) if held == 0 else (nrz, mr)
            r = col[0] * fz + col[1] * fm
            n_h = r
            phi = (0.0, 0.0)
            clipped = False
            for _ in range(30):
                self.loads[k, 0] = n_h * nz_h + n_h * phi[0]
                self.loads[k, 1] = n_h * m_h + n_h * phi[1]
                self._eval_one()
                o = self.out[k]
                nf = o[base]
                phi = (o[base + 11] / nf, o[tail + 5] / nf) if nf > 0.0 else (0.0, 0.0)
                den = 1.0 + col[0] * phi[0] + col[1] * phi[1]
                clipped = den < FLIGHT_DEN_MIN
                new = r / max(den, FLIGHT_DEN_MIN)
                if abs(new - n_h) <= 1e-9 * (abs(r) + 1.0):
                    n_h = new
                    break
                n_h = new
            if clipped:
                self.flight_clips += 1
                d = col[0] * phi[0] + col[1] * phi[1]
                sc = (FLIGHT_DEN_MIN - 1.0) / d if d != 0.0 else 1.0
                phi = (sc * phi[0], sc * phi[1])
            self.loads[k, 0] = n_h * (nz_h + phi[0])
            self.loads[k, 1] = n_h * (m_h + phi[1])
            self.fs[k, 1 - held] = n_h * (oth[0] * phi[0] + oth[1] * phi[1])
            self._target[k] = ((rel[0], rel[1]), self.loads[k].copy(), self._t_flight)
        n6 = 6 * self.n
        self._res[n6:] = self.fs.ravel()
        self._base_res[n6:] = self._res[n6:]

    def _eval_one(self):
        """The kernel at the current loads, into ``out`` (the pre-step's evaluation)."""
        q, v = self._flight_state
        _forces_all(self.mode, *self._kargs, self.material, *self._irr, self.x_ref, q, v,
                    self.loads, self.prev, self._geo, self.out, self._res, self._qa,
                    self.status, self._key, self._cache, False)

    def _kernel_state(self, q, v):
        """The coordinates and rates the kernels evaluate (here the nodes'; a curved track's
        element, :mod:`exurail.mbs.curve`, gives those in the canted rail frames)."""
        return q, v

    @property
    def status_code(self):
        """The worst status of the wheelsets (:data:`~exurail.methods.contact_forces.STATUS`; 0 ok).
        """
        return max((c.status for c in self.wheelsets), default=0)


def create_wheel_rail_contact(mbs, method, irregularities, speed: float,
                              params: WheelsetParameters = WheelsetParameters(), x0=None,
                              y0=0.0, yaw0=0.0, spin_rate0=None, friction: float = 0.4,
                              young: float = 2.1e11, poisson: float = 0.3,
                              polach: dict | None = None, normal_forces: str = "multiplier",
                              liftoff_window: float = 0.03, static_load=0.0,
                              liftoff: str = "stop",
                              flange_compliance: str = "off") -> WheelRailContact:
    """Add N wheelsets with one contact element over all of them to ``mbs``.

    The other arguments as :func:`exurail.mbs.wheelset.add_wheelset` (``external_force_z`` and
    ``external_moment_x`` are not offered: with ``multiplier`` normal forces the constraint
    reactions carry every force). The method must constrain z and roll (``lut``, ``expfit``,
    ``conicity``). No pre-step needs installing: the element owns the system's
    (:func:`pre_step_hooks`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    method : ContactMethod
        a constraint-based contact method
    irregularities : Irregularities
        alignment and gauge over x [m], covering every wheelset's run
    speed : float
        forward speed V [m/s]
    params : WheelsetParameters
        mass and inertias (the same for every wheelset)
    x0 : sequence of float or None
        the wheelsets' start positions along the track, absolute x [m] (one wheelset per entry;
        default: one wheelset at the first x of the irregularity data)
    y0 : float or sequence of float
        initial lateral positions [m], absolute, positive to the left (scalar: all alike)
    yaw0 : float or sequence of float
        initial yaw angles [rad]
    spin_rate0 : float or sequence of float or None
        initial spin rates [rad/s] (default ``V / r0``)
    friction : float
        friction coefficient mu0 [-]
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    polach : dict or None
        optional Polach (2005) parameters
    normal_forces : str
        ``"multiplier"`` or ``"balance"``
    liftoff_window : float
        averaging window of the lift-off judgement [s]
    liftoff : str
        ``"stop"`` (a lift-off stops the run) or ``"flight"`` (the wheel's contact constraint
        is released until its gap closes: :meth:`WheelRailContact._flight_loads`; model key
        ``liftoff``, whose default is ``flight``; this function's default stays ``stop`` for
        the vehicles, whose flights are not covered)
    static_load : float or sequence of float
        the vertical load each wheelset carries at t = 0 beyond its weight (a preloaded
        suspension's) [N]; it sets only the t = 0 multipliers, so the first evaluation
        carries the static load
    flange_compliance : str
        ``"off"`` (the rigid normal contact) or ``"hertz"`` (model key ``flange_compliance``:
        both wheels' normal forces from a Hertz law with Hunt-Crossley damping on the gap
        coordinates, :func:`_compliant_at`; lut and expfit, multiplier normal forces,
        ``liftoff = "stop"``)

    Returns
    -------
    WheelRailContact
        the element; ``.wheelsets[k]`` per wheelset
    """
    if not spec_of(method).constrained:
        raise InputError("create_wheel_rail_contact: the reference method leaves z and roll "
                         "free; use exurail.mbs.wheelset.add_reference_wheelset")
    xs = [None] if x0 is None else [float(v) for v in np.atleast_1d(x0)]
    n = len(xs)
    if n == 0:
        raise InputError("create_wheel_rail_contact: x0 is empty (one entry per wheelset)")

    def per(name, v):
        a = [v] * n if np.ndim(v) == 0 else list(v)
        if len(a) != n:
            raise InputError(f"create_wheel_rail_contact: {name} has {len(a)} entries, x0 {n}")
        return a
    ys, yaws, spins = per("y0", y0), per("yaw0", yaw0), per("spin_rate0", spin_rate0)
    loads = per("static_load", static_load)
    wheelsets, grounds = [], []
    for k in range(n):
        c, g = _create_wheelset(mbs, method, irregularities, speed, params, float(ys[k]),
                                float(yaws[k]), spins[k], friction, young, poisson, polach,
                                None, None, normal_forces, liftoff_window, xs[k],
                                x_constraint="velocity", static_load=float(loads[k]))
        wheelsets.append(c)
        grounds.append(g)
    return WheelRailContact(mbs, wheelsets, grounds[0], speed, liftoff=liftoff,
                            flange_compliance=flange_compliance)
