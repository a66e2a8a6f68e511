"""Compiled per-step functions of the constraint methods' contact element of one wheelset.

The generalised forces on (x, y, z, roll, yaw, spin) from the contact kernel of
:mod:`exurail.methods.contact_forces` (with the geometry cache of a Newton iterate and the range
clamp), their Jacobian by one-sided differences, and the z/roll constraint ``z = z(y', ga)``,
``roll = roll(y', ga)`` with its Jacobian (level and cross level included). Used by
:class:`~exurail.mbs.wheelset_element.WheelsetContact` and, for all wheelsets in one call, by
the element over N wheelsets (:mod:`exurail.mbs.contact`); re-exported by
:mod:`exurail.mbs.wheelset`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..methods.constrained import geometry_kernel
from ..methods.contact_forces import (I_FLANGE, I_LEFT, I_RIGHT, I_TAIL, MULTIPLIER, N_TAIL,
                                      contact_kernel, contact_kernel_geo)
from ..track.irregularities import CROSS_LEVEL_BASE_M, lookup_kernel

HALF_PI = 0.5 * math.pi


# -------------------------------------------------------------------------------------------
# compiled per-step functions
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _to_generalized(q, out, res):
    """Force and torque (track frame, ``out[0:6]``) -> generalised forces of (x, y, z, roll,
    yaw, spin): ``Q = G^T tau`` with the columns of G ``X, Rx(a) Y, Rx(a) Ry(b) Z`` for
    ``a = pi/2 + roll``, ``b = yaw``."""
    a = HALF_PI + q[3]
    ca, sa = math.cos(a), math.sin(a)
    cb, sb = math.cos(q[4]), math.sin(q[4])
    tx, ty, tz = out[3], out[4], out[5]
    res[0] = out[0]
    res[1] = out[1]
    res[2] = out[2]
    res[3] = tx
    res[4] = ty * ca + tz * sa
    res[5] = tx * sb - ty * sa * cb + tz * ca * cb


@njit(cache=True)
def _track_state(ix0, idx, ial, iga, q, q_t):
    """Irregularities at the wheelset's x and its forward speed: (status, al, ga, dal/dx,
    dga/dx, speed); status 10 beyond the irregularity data, 11 for a speed <= 0. ``q[0]`` is the
    absolute x (the node's reference x plus its displacement), as in every kernel here."""
    al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, q[0])
    if not ok:
        return 10, 0.0, 0.0, 0.0, 0.0, 0.0
    if q_t[0] <= 0.0:
        return 11, 0.0, 0.0, 0.0, 0.0, 0.0
    return 0, al, ga, dal, dga, q_t[0]


@njit(cache=True)
def _generalized(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                 load_mx, prev, geo, out, res):
    """Generalised contact forces on (x, y, z, roll, yaw, spin) into ``res``; returns the
    kernel's status (10: beyond the irregularity data, 11: forward speed <= 0).

    With :data:`MULTIPLIER` normal forces the z/roll constraint carries the contacts' vertical
    force and roll moment (its multipliers are ``load_z, load_mx``) and, through its Jacobian,
    the lateral force of the normal forces, ``-(dz/dy' F_z + droll/dy' M_x)``: the element
    applies no z and roll force, and in y only the friction forces' lateral component plus the
    part of that constraint force which belongs to the friction forces, ``dz/dy' F_z,fric +
    droll/dy' M_x,fric`` (so the normal forces enter once, through the constraint, and the
    friction forces once, here), plus the conicity method's flange springs (lateral, at the
    centre of mass: ``flange_right - flange_left``, :func:`~exurail.methods.contact_forces.contact_kernel_geo`)."""
    # bool(): a typed flag, not a literal (numba compiles a callee per literal value)
    return _generalized_at(bool(True), mode, kind, table, params, material, ix0, idx, ial, iga,
                           q, q_t, load_z, load_mx, prev, geo, out, res)


@njit(cache=True)
def _generalized_at(lookup, mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                    load_z, load_mx, prev, geo, out, res):
    """:func:`_generalized`; with ``lookup`` False ``geo`` already holds the geometry of this
    ``q``'s (y', ga) and is not looked up again (a Jacobian's yaw and rate columns)."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    y_rel = q[1] - al
    vy_rel = q_t[1] - dal * speed
    vga = dga * speed
    if lookup:
        st = contact_kernel(mode, kind, table, params, material, y_rel, ga, vy_rel, vga, q_t[1],
                            q[4], q_t[4], -q_t[5], speed, load_z, load_mx, prev, geo, out)
    else:
        st = contact_kernel_geo(mode, kind, params, material, vy_rel, vga, q_t[1], q[4], q_t[4],
                                -q_t[5], speed, load_z, load_mx, prev, geo, out)
    if _hard(st):
        return st
    _to_generalized(q, out, res)
    if mode == MULTIPLIER:
        fy = out[I_LEFT + 10] + out[I_RIGHT + 10]
        fz = out[I_LEFT + 11] + out[I_RIGHT + 11]
        mx = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
        res[1] = fy + geo[3] * fz + geo[2] * mx + out[I_FLANGE + 1] - out[I_FLANGE]
        res[2] = 0.0
        res[3] = 0.0
    return st


@njit(cache=True)
def _geometry_cached(kind, table, params, y_rel, ga, key, cache, geo, clamp):
    """The geometry of (y', ga) into ``geo``, from ``cache`` when ``key = (1, y', ga)`` holds
    exactly these values, else looked up (and a successful look-up stored): the force, the
    constraint, the Jacobian's base point and the pre-step of a Newton iterate share one
    look-up. With ``clamp`` (a Newton iterate) :func:`_geometry_clamped` (not stored). Returns
    the look-up's status (negative: clamped)."""
    if key[0] == 1.0 and key[1] == y_rel and key[2] == ga:
        for i in range(geo.size):
            geo[i] = cache[i]
        return 0
    if clamp:
        st = _geometry_clamped(kind, table, params, y_rel, ga, geo)
    else:
        st = geometry_kernel(kind, table, params, y_rel, ga, geo)
    if st == 0:
        for i in range(geo.size):
            cache[i] = geo[i]
        key[0] = 1.0
        key[1] = y_rel
        key[2] = ga
    return st


@njit(cache=True)
def _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                        load_mx, prev, geo, out, res, key, cache, clamp):
    """:func:`_generalized` with the geometry from :func:`_geometry_cached` (the same result);
    with ``clamp``, outside the range as :func:`_generalized_clamped`."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    sg = _geometry_cached(kind, table, params, q[1] - al, ga, key, cache, geo, clamp)
    if sg > 0:
        return sg
    st = _generalized_at(bool(False), mode, kind, table, params, material, ix0, idx, ial, iga,
                         q, q_t, load_z, load_mx, prev, geo, out, res)
    if sg < 0 and not _hard(st):
        return CLAMPED
    return st


@njit(cache=True)
def _hard(st):
    return (st != 0 and st != 3 and st != 4 and st != 12 and st != 13 and st != 14 and st != 15
            and st != 16 and st != 17)


#: status of an evaluation at a Newton iterate outside the method's range, evaluated at the
#: range's edge (:func:`_geometry_clamped`; soft: judged at the converged state)
CLAMPED = 15


@njit(cache=True)
def _geometry_clamped(kind, table, params, y_rel, ga, geo):
    """The geometry of (y', ga) into ``geo``; outside the method's range (status 1 or 2), the
    geometry at the range's edge instead: ga moved towards 0 (at y' = 0) until in range, then
    y' towards 0 (at that ga), by bisection to 1e-12 of the distance. For a Newton iterate
    only: the converged state is judged unclamped (the pre-step). Returns 0, ``-st`` (clamped;
    st the unclamped status 1 or 2) or another look-up status."""
    st = geometry_kernel(kind, table, params, y_rel, ga, geo)
    if st != 1 and st != 2:
        return st
    if geometry_kernel(kind, table, params, 0.0, 0.0, geo) != 0:
        return st                                  # no point in range to move to
    g = ga
    if geometry_kernel(kind, table, params, 0.0, ga, geo) != 0:
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if geometry_kernel(kind, table, params, 0.0, mid * ga, geo) == 0:
                lo = mid
            else:
                hi = mid
        g = lo * ga
    y = y_rel
    if geometry_kernel(kind, table, params, y_rel, g, geo) != 0:
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if geometry_kernel(kind, table, params, mid * y_rel, g, geo) == 0:
                lo = mid
            else:
                hi = mid
        y = lo * y_rel
    if geometry_kernel(kind, table, params, y, g, geo) != 0:
        return st
    return -st


@njit(cache=True)
def _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                         load_z, load_mx, prev, geo, out, res):
    """:func:`_generalized` with the geometry of :func:`_geometry_clamped`: status
    :data:`CLAMPED` where the iterate is outside the range (unless the kernel fails hard)."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    sg = _geometry_clamped(kind, table, params, q[1] - al, ga, geo)
    if sg > 0:
        return sg
    st = _generalized_at(bool(False), mode, kind, table, params, material, ix0, idx, ial, iga,
                         q, q_t, load_z, load_mx, prev, geo, out, res)
    if sg < 0 and not _hard(st):
        return CLAMPED
    return st


@njit(cache=True)
def _jacobian(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
              load_mx, prev, geo, out, f_q, f_qt, jac):
    """``jac = -(f_q dQ/dq + f_qt dQ/dq_t)`` by one-sided differences (the multipliers held).

    Every perturbed evaluation's status is checked: one that fails is replaced by the
    difference on the other side, and the status returned if both fail. For y (the only
    coordinate whose perturbation can cross a contact-point switch of the LUT, where the
    geometry jumps) both sides are evaluated and the smaller difference taken, so no 1/h spike
    from a switch enters the Jacobian."""
    return _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                          load_z, load_mx, prev, geo, out, f_q, f_qt, jac, np.empty(6),
                          np.empty(6), np.empty(6), q.copy(), q_t.copy(), np.empty(geo.size),
                          np.empty(6), np.zeros(3), np.empty(geo.size), bool(False), np.int64(-1),
                          jac)


@njit(cache=True)
def _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                   load_mx, prev, geo, out, f_q, f_qt, jac, base, pert, pert2, qq, vv, geo_b,
                   prev_w, key, cache, clamp, given, jac_v):
    """:func:`_jacobian` with its work arrays passed in (no allocation): ``base, pert, pert2``
    of length 6, ``qq``, ``vv`` copies of ``q``, ``q_t``, ``geo_b`` of ``geo``'s length,
    ``prev_w`` of length 6, ``key`` (3) and ``cache`` (``geo``'s length) the geometry cache of
    :func:`_generalized_cached` (``key[0] = 0``: empty); ``clamp`` True: a Newton iterate
    outside the method's range is evaluated at the range's edge (:func:`_geometry_clamped`,
    status :data:`CLAMPED`), in the base point and the y' columns. ``given >= 0``: the caller
    has evaluated the base point at this very state (its forces in ``base``, its outputs in
    ``out``, ``given`` its status: the force user function's call just before), so it is not
    evaluated again; only its geometry is taken (from the cache). ``jac_v`` (6 x 6; ``jac``
    itself for the usual sum): the rate columns ``-f_qt dQ/dq_t`` go there instead of into ``jac``
    (``integration = linear_implicit`` needs the stiffness and damping parts apart).

    The geometry depends on y' and ga only: the yaw and rate columns reuse the base point's
    (``geo_b``, no look-up). With multiplier normal forces the perturbed evaluations start
    the joint normal/creep iteration from the base point's converged forces per unit normal
    force, or of the two-point sharing from its friction forces' vertical force and roll moment
    (``prev_w``): the same fixed point, reached in fewer iterations."""
    if given >= 0:
        st = given
        _s, al, ga, _dal, _dga, _v = _track_state(ix0, idx, ial, iga, q, q_t)
        sg = _geometry_cached(kind, table, params, q[1] - al, ga, key, cache, geo, clamp)
        if _s != 0 or sg > 0:
            return _s if _s != 0 else sg
    else:
        st = _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, q,
                                 q_t, load_z, load_mx, prev, geo, out, base, key, cache, clamp)
    if _hard(st):
        return st
    for i in range(geo.size):
        geo_b[i] = geo[i]
    for i in range(4):
        prev_w[i] = prev[i]
    prev_w[4] = 0.0
    prev_w[5] = 0.0
    if mode == MULTIPLIER:
        prev_w[4] = out[I_LEFT + 11] + out[I_RIGHT + 11]
        prev_w[5] = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
        if out[I_LEFT] > 0.0:
            prev_w[0] = out[I_LEFT + 10] / out[I_LEFT]
            prev_w[1] = out[I_LEFT + 11] / out[I_LEFT]
        if out[I_RIGHT] > 0.0:
            prev_w[2] = out[I_RIGHT + 10] / out[I_RIGHT]
            prev_w[3] = out[I_RIGHT + 11] / out[I_RIGHT]
    jv = jac_v
    for i in range(6):
        for j in range(6):
            jac[i, j] = 0.0
            jv[i, j] = 0.0
    for j in range(6):
        if j != 0 and j != 2 and j != 3 and j != 5:      # forces do not depend on x, z, roll, spin
            h = 1e-7
            qq[j] = q[j] + h
            look = j == 1                                  # yaw: the base point's geometry
            if look and clamp:
                s1 = _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial,
                                          iga, qq, q_t, load_z, load_mx, prev_w, geo, out, pert)
            else:
                s1 = _generalized_at(look, mode, kind, table, params, material, ix0, idx, ial,
                                     iga, qq, q_t, load_z, load_mx, prev_w,
                                     geo if look else geo_b, out, pert)
            use = 1
            if _hard(s1) or j == 1:
                qq[j] = q[j] - h
                if look and clamp:
                    s2 = _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial,
                                              iga, qq, q_t, load_z, load_mx, prev_w, geo, out,
                                              pert2)
                else:
                    s2 = _generalized_at(look, mode, kind, table, params, material, ix0, idx,
                                         ial, iga, qq, q_t, load_z, load_mx, prev_w,
                                         geo if look else geo_b, out, pert2)
                if _hard(s2):
                    if _hard(s1):
                        return s1
                else:
                    d1 = 0.0
                    d2 = 0.0
                    for i in range(6):
                        d1 += (pert[i] - base[i]) ** 2
                        d2 += (pert2[i] - base[i]) ** 2
                    if _hard(s1) or d2 < d1:
                        use = -1
            qq[j] = q[j]
            for i in range(6):
                if use == 1:
                    jac[i, j] -= f_q * (pert[i] - base[i]) / h
                else:
                    jac[i, j] -= f_q * (base[i] - pert2[i]) / h
        if j != 0 and j != 2 and j != 3:                   # z_t, roll_t follow the geometry
            h = 1e-6 * max(1.0, abs(q_t[j]))
            vv[j] = q_t[j] + h
            s1 = _generalized_at(bool(False), mode, kind, table, params, material, ix0, idx, ial,
                                 iga, q, vv, load_z, load_mx, prev_w, geo_b, out, pert)
            sgn = 1.0
            if _hard(s1):
                vv[j] = q_t[j] - h
                sgn = -1.0
                s1 = _generalized_at(bool(False), mode, kind, table, params, material, ix0, idx,
                                     ial, iga, q, vv, load_z, load_mx, prev_w, geo_b, out, pert)
                if _hard(s1):
                    return s1
            vv[j] = q_t[j]
            for i in range(6):
                jv[i, j] -= f_qt * sgn * (pert[i] - base[i]) / h
    return 0


@njit(cache=True)
def _constraint(kind, table, params, ix0, idx, ial, iga, q, geo, c, jac):
    """z and roll constraints ``c = [z - z(y', ga), roll - roll(y', ga)]`` and their Jacobian;
    ``q`` includes the reference coordinates. Returns a status."""
    al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, q[0])
    if not ok:
        return 10
    st = geometry_kernel(kind, table, params, q[1] - al, ga, geo)
    if st != 0:
        return st
    _constraint_rows(q, geo, dal, dga, c, jac)
    return 0


@njit(cache=True)
def _constraint_rows(q, geo, dal, dga, c, jac):
    """:func:`_constraint`'s residuals and Jacobian from the geometry ``geo`` at ``q``."""
    c[0] = q[2] - geo[1]
    c[1] = q[3] - HALF_PI - geo[0]
    for j in range(6):
        jac[0, j] = 0.0
        jac[1, j] = 0.0
    jac[0, 0] = -(-geo[3] * dal + geo[5] * dga)
    jac[0, 1] = -geo[3]
    jac[0, 2] = 1.0
    jac[1, 0] = -(-geo[2] * dal + geo[4] * dga)
    jac[1, 1] = -geo[2]
    jac[1, 3] = 1.0


@njit(cache=True)
def _constraint_vertical(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, jac):
    """:func:`_constraint` on rails shifted by the level and rolled by the cross level:
    ``c = [z - vl(x) - z(y', ga), roll - cl(x) / 1.5 - roll(y', ga)]`` (``ivl``, ``icl`` on the
    grid of ``ial``, :meth:`~exurail.track.irregularities.Irregularities.vertical_arrays`).
    The contact geometry in y' is that of the level track: the lateral shift ``r0 cl / 1.5`` of
    the axle and the lateral component of gravity on the rolled track are not modelled."""
    st = _constraint(kind, table, params, ix0, idx, ial, iga, q, geo, c, jac)
    if st != 0:
        return st
    return _vertical_rows(ix0, idx, ivl, icl, q, c, jac)


@njit(cache=True)
def _vertical_rows(ix0, idx, ivl, icl, q, c, jac):
    """The level and cross-level terms of :func:`_constraint_vertical` added to ``c``, ``jac``."""
    vl, cl, dvl, dcl, ok = lookup_kernel(ix0, idx, ivl, icl, q[0])
    if not ok:
        return 10
    c[0] -= vl
    c[1] -= cl / CROSS_LEVEL_BASE_M
    jac[0, 0] -= dvl
    jac[1, 0] -= dcl / CROSS_LEVEL_BASE_M
    return 0
