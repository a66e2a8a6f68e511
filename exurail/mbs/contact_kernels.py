"""The compiled loops of the contact element over N wheelsets (:mod:`exurail.mbs.contact`).

One call per Exudyn evaluation for all wheelsets of a
:class:`~exurail.mbs.contact.WheelRailContact`: the generalised forces (:func:`_forces_all`), their Jacobian (:func:`_jacobian_all`), the z/roll
constraints (:func:`_constraints_all`), the terms of the gap coordinates in the constraint rows
(:func:`gap_matrix`, :func:`_gap_terms`; ``liftoff = "flight"`` and ``flange_compliance =
"hertz"``) and the constraint's geometric stiffness (:func:`_geometric_stiffness`). Each loops
over the wheelsets into preallocated arrays with the single-wheelset kernels of
:mod:`exurail.mbs.element_kernels`. Re-exported by :mod:`exurail.mbs.contact`.
"""

from __future__ import annotations

import math

from numba import njit

from ..methods.constrained import geometry_kernel
from ..methods.contact_forces import I_LEFT, I_RIGHT, I_TAIL, N_TAIL
from ..track.irregularities import lookup_kernel
from .wheelset import (CLAMPED, _constraint_rows, _generalized_cached, _geometry_cached, _hard,
                       _jacobian_work, _vertical_rows)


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
                  status, geo_b, prev_w, key, cache, given, base_res, base_out, base_status,
                  jac_v, block_v):
    """Block-diagonal Jacobian ``-(f_q dQ/dq + f_qt dQ/dq_t)`` of all wheelsets into ``jac``
    (6N x 6N, zero outside the 6 x 6 blocks); work arrays passed in. With ``given`` the force
    kernel's results at this very state (``base_res``, ``base_out``, ``base_status``) are the
    base point (:func:`~exurail.mbs.wheelset._jacobian_work`). ``jac_v``, ``block_v`` (6N x 6N
    and 6 x 6; ``jac``, ``block`` themselves for the usual sum): the rate part
    ``-f_qt dQ/dq_t`` goes into ``jac_v``, the coordinate part stays in ``jac``
    (``integration = linear_implicit`` needs them apart)."""
    n = x_ref.size
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = 0.0
            jac_v[i, j] = 0.0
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
        # bool(): a typed flag, not a literal (numba compiles a callee per literal value)
        st = _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, qa,
                            q_t[o:o + 6], loads[k, 0], loads[k, 1], prev[k], geo, out[k],
                            f_q, f_qt, block, base, pert, pert2, qq, vv, geo_b, prev_w,
                            key[k], cache[k], bool(True), g, block_v)
        status[k] = st
        if st != 0 and first == 0 and _hard(st):
            first = st
        for i in range(6):
            for j in range(6):
                jac[o + i, o + j] = block[i, j]
                jac_v[o + i, o + j] = block_v[i, j]
    return first


@njit(cache=True)
def _forces_step(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t, loads,
                 prev, geo, out, res, qa, status, key, cache, clamped, save, base_res, base_out,
                 base_status):
    """The force user function's call (:meth:`~exurail.mbs.contact.WheelRailContact.force`):
    :func:`_forces_all` at a Newton iterate (``clamp``), then per wheelset its clamped
    evaluations counted (``clamped[k]``, status :data:`~exurail.mbs.wheelset.CLAMPED`) and, with
    ``save``, the results kept as the base point of a Jacobian at the same state (``res``,
    ``out``, ``status`` copied into ``base_res``, ``base_out``, ``base_status``). Returns the
    first hard status (0: none)."""
    first = _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                        loads, prev, geo, out, res, qa, status, key, cache, bool(True))
    _count_clamped(status, clamped)
    if save:
        for i in range(res.size):
            base_res[i] = res[i]
        for k in range(out.shape[0]):
            base_status[k] = status[k]
            for i in range(out.shape[1]):
                base_out[k, i] = out[k, i]
    return first


@njit(cache=True)
def _jacobian_step(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                   loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2, qa, qq, vv,
                   status, geo_b, prev_w, key, cache, given, base_res, base_out, base_status,
                   stiffness, geo_s, clamped, jac_v, block_v):
    """The Jacobian user function's call (:meth:`~exurail.mbs.contact.WheelRailContact.jacobian`):
    :func:`_jacobian_all`, with ``stiffness`` the constraint's geometric stiffness added
    (:func:`_geometric_stiffness`, into ``jac``), then the clamped evaluations counted as
    :func:`_forces_step`; ``jac_v``, ``block_v`` as :func:`_jacobian_all`'s (``jac``,
    ``block`` for the sum Exudyn asks for). Returns the first hard status (0: none)."""
    first = _jacobian_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q,
                          q_t, loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2,
                          qa, qq, vv, status, geo_b, prev_w, key, cache, given, base_res,
                          base_out, base_status, jac_v, block_v)
    if stiffness:
        _geometric_stiffness(kind, table, params, ix0, idx, ial, iga, x_ref, q, loads, f_q, jac,
                             geo_s)
    _count_clamped(status, clamped)
    return first


@njit(cache=True)
def _converged_forces(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                      loads, prev, geo, out, res, qa, status, key, cache, qs, trk):
    """The pre-step's evaluation at the converged state
    (:meth:`~exurail.mbs.contact.WheelRailContact.pre_step`): :func:`_forces_all` without
    clamping, and per wheelset k for its checks its coordinates with the absolute x into
    ``qs[k]`` (N x 6) and the alignment and its slope there into ``trk[k]`` (N x 2; the
    look-up :meth:`~exurail.mbs.wheelset.WheelsetContact._check_state` makes). Returns the
    first hard status (0: none)."""
    first = _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, q, q_t,
                        loads, prev, geo, out, res, qa, status, key, cache, bool(False))
    for k in range(x_ref.size):
        for i in range(6):
            qs[k, i] = q[6 * k + i]
        qs[k, 0] += x_ref[k]
        al, _ga, dal, _dga, _ok = lookup_kernel(ix0, idx, ial, iga, qs[k, 0])
        trk[k, 0] = al
        trk[k, 1] = dal
    return first


@njit(cache=True)
def _linear_step_parts(res, k, d, q, v, f, c, cj, qr, s, off):
    """``integration = linear_implicit``'s affine parts
    (:meth:`~exurail.mbs.contact.WheelRailContact._linearise`): the contact object's force
    ``f = res + k q + d v`` (``res`` the forces at ``q``, ``v``; ``k``, ``d`` the stiffness and
    damping, 6N x 6N) and the z/roll rows ``s = -cj``, ``off = cj qr - c`` (``c``, ``cj`` the
    rows and their Jacobian at ``qr``, reference + displacement), so that ``s qr + off = -c``
    at the state and ``s q + off = 0`` is the linearised ``c = 0``."""
    n = q.size
    for i in range(n):
        acc = res[i]
        for j in range(n):
            acc += k[i, j] * q[j] + d[i, j] * v[j]
        f[i] = acc
    for i in range(c.size):
        acc = 0.0
        for j in range(qr.size):
            s[i, j] = -cj[i, j]
            acc += cj[i, j] * qr[j]
        off[i] = acc - c[i]


@njit(cache=True)
def _carry_friction(multiplier, out, prev):
    """What the converged state passes on to the next step's kernels, per wheelset k into
    ``prev[k, :4]`` (as :meth:`~exurail.mbs.wheelset.WheelsetContact._after_evaluation` per
    wheelset): with ``multiplier`` normal forces the friction forces per unit normal force
    (0 where a wheel's normal force is not positive), else (``balance``) the friction forces
    themselves."""
    for k in range(out.shape[0]):
        o = out[k]
        if multiplier:
            nf = o[I_LEFT]
            prev[k, 0] = o[I_LEFT + 10] / nf if nf > 0 else 0.0
            prev[k, 1] = o[I_LEFT + 11] / nf if nf > 0 else 0.0
            nf = o[I_RIGHT]
            prev[k, 2] = o[I_RIGHT + 10] / nf if nf > 0 else 0.0
            prev[k, 3] = o[I_RIGHT + 11] / nf if nf > 0 else 0.0
        else:
            prev[k, 0] = o[I_LEFT + 10]
            prev[k, 1] = o[I_LEFT + 11]
            prev[k, 2] = o[I_RIGHT + 10]
            prev[k, 3] = o[I_RIGHT + 11]


@njit(cache=True)
def _carry_sharing(out, prev):
    """With ``multiplier`` normal forces: per wheelset k the converged friction forces'
    vertical force and roll moment into ``prev[k, 4:6]`` (the start of the next step's
    two-point sharing)."""
    for k in range(out.shape[0]):
        prev[k, 4] = out[k, I_LEFT + 11] + out[k, I_RIGHT + 11]
        prev[k, 5] = out[k, I_TAIL + 5] + out[k, I_TAIL + N_TAIL + 5]


@njit(cache=True)
def _count_clamped(status, clamped):
    """``clamped[k] += 1`` for each wheelset k whose status is
    :data:`~exurail.mbs.wheelset.CLAMPED` (a Newton iterate evaluated at the range's edge)."""
    for k in range(status.size):
        if status[k] == CLAMPED:
            clamped[k] += 1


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
        st = _geometry_cached(kind, table, params, qk[1] - al, ga, key[k], cache[k], geo,
                              bool(True))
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


def direct_entry(dispatcher, args):
    """The compiled overload of ``dispatcher`` for exactly the types of ``args``, or ``dispatcher``.

    The overload's entry point is called without numba's dispatch: the dispatcher types every
    argument of every call to choose an overload (about 3 us for the 20-40 arguments of the
    element's kernels); the overload's ``entry_point`` unboxes them by its signature without
    checking them. So the caller must hand it arguments of the
    same types on every call: the element does so only for arguments whose types are fixed
    (its own arrays, float64 arrays converted from Exudyn's lists, Python floats and bools).
    The overload is looked up by the types numba itself would give ``args``; an argument it
    cannot type, or no overload of exactly those types (one compiled for convertible types),
    gives the dispatcher (the call stays correct, only not faster). With a second overload
    (another signature) each caller keeps its own. A cached overload (``cache=True``) has its
    entry point as a compiled one.

    Parameters
    ----------
    dispatcher : numba.core.registry.CPUDispatcher
        an ``@njit`` function already called with ``args`` (so compiled or loaded for them)
    args : tuple
        the arguments of that call

    Returns
    -------
    callable
        the overload's entry point, or ``dispatcher``
    """
    try:
        sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    except Exception:  # pragma: no cover - an argument numba cannot type
        return dispatcher
    cres = dispatcher.overloads.get(sig)
    entry = getattr(cres, "entry_point", None)
    return dispatcher if entry is None else entry
