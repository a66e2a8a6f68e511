"""The reference model's online contact search on the sampled profiles (compiled kernels).

Per side the vertical gap between the rolled wheel profile and its rail is sampled
(:func:`side_gap`); every local minimum with penetration is a contact, and a penetrated region
with several minima is shared between them continuously (:func:`side_contacts`, the module
docstring of :mod:`exurail.methods.reference`). :func:`reference_search` runs it on both sides
(rigid rails), :func:`reference_search_rails` with each rail displaced (the moving-mass track).
Re-exported by :mod:`exurail.methods.reference`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: Minimum lateral separation of two contact points on one wheel [m] (the search before the
#: shared penetration; kept for reference, no longer used by the search).
SEPARATION = 1.5e-3
#: Contact points per side the search reports (the deepest and the largest others).
MAX_CONTACTS = 4
#: Shares of the penetrated region a contact point keeps (further shares join the last).
N_TERMS = 3
#: Columns of a contact row of :func:`side_contacts`.
N_COL = 11 + 3 * N_TERMS
#: Local gap minima per side the search follows.
MAX_MINIMA = 64
#: Penetration beyond which the wheel is taken as falling through the rail [m].
MAX_PENETRATION = 1.0e-3
#: Rail displacements (u_L, w_L, u_R, w_R) of rigid rails: all zero.
_RAILS_AT_REST = np.zeros(4)


@njit(cache=True)
def _rail_at(rail, k, nr, q0, dq, q):
    """Rail height, slope and second derivative at side-frame q (linear on the grid)."""
    t = (q - q0) / dq
    if t < 0.0 or t >= nr - 1:
        return -1e30, 0.0, 0.0, False
    i = int(t)
    f = t - i
    return (rail[k, 0, i] + f * (rail[k, 0, i + 1] - rail[k, 0, i]),
            rail[k, 1, i] + f * (rail[k, 1, i + 1] - rail[k, 1, i]),
            rail[k, 2, i] + f * (rail[k, 2, i + 1] - rail[k, 2, i]), True)


@njit(cache=True)
def _find(parent, c):
    """Root of component c (union-find with path halving)."""
    while parent[c] != c:
        parent[c] = parent[parent[c]]
        c = parent[c]
    return c


@njit(cache=True)
def _edge_left(s_w, pen, lo, level, hs):
    """Wheel coordinate where the penetration falls to ``level`` left of sample lo (linear)."""
    if lo > 0 and pen[lo - 1] > -1e29 and pen[lo] > pen[lo - 1]:
        f = (pen[lo] - level) / (pen[lo] - pen[lo - 1])
        return s_w[lo] - hs * min(max(f, 0.0), 1.0)
    return s_w[lo]


@njit(cache=True)
def _edge_right(s_w, pen, hi, level, hs, nw):
    """Wheel coordinate where the penetration falls to ``level`` right of sample hi (linear)."""
    if hi < nw - 1 and pen[hi + 1] > -1e29 and pen[hi] > pen[hi + 1]:
        f = (pen[hi] - level) / (pen[hi] - pen[hi + 1])
        return s_w[hi] + hs * min(max(f, 0.0), 1.0)
    return s_w[hi]


@njit(cache=True)
def _add_term(terms, nt, m, w, level, width):
    """Append a share (weight, level, width) to minimum m's terms (the last slot absorbs any
    beyond N_TERMS)."""
    if w <= 0.0:
        return
    t = nt[m]
    if t < N_TERMS:
        terms[m, t, 0] = w
        terms[m, t, 1] = level
        terms[m, t, 2] = width
        nt[m] = t + 1
    else:
        terms[m, N_TERMS - 1, 0] += w


@njit(cache=True)
def side_gap(wheel, nwheel, rail, nrail, sp, k, o, z, phi):
    """The smallest vertical gap of one side's wheel over its rail and where it is (compiled).

    The gap sampling of :func:`side_contacts` (same arguments, no contact forces): the point of
    the wheel that would touch the rail first if the wheel dropped vertically from where it is.
    Negative: the wheel penetrates there (in contact).

    Parameters
    ----------
    wheel, nwheel, rail, nrail, sp : ndarray
        as :func:`side_contacts` [SI units]
    k : int
        side, 0 left, 1 right
    o : float
        the side's lateral offset ``+-y - ga/2`` [m]
    z : float
        axle height [m]
    phi : float
        the side's roll [rad]

    Returns
    -------
    tuple
        ``(gap, s)``: the smallest vertical gap [m] and the wheel profile coordinate s of its
        sample [m]; ``(1e30, nan)`` if no wheel sample is over the rail
    """
    b, r0, q0, dq = sp[k, 0], sp[k, 1], sp[k, 2], sp[k, 3]
    c, s = math.cos(phi), math.sin(phi)
    best_g = 1e30
    best_s = np.nan
    for i in range(nwheel[k]):
        eta = b + wheel[k, 0, i]
        zeta = -(r0 + wheel[k, 1, i])
        q = o + eta * c - zeta * s
        zr, _s1, _s2, ok = _rail_at(rail, k, nrail[k], q0, dq, q)
        if ok:
            g = z + eta * s + zeta * c - zr
            if g < best_g:
                best_g = g
                best_s = wheel[k, 0, i]
    return best_g, best_s


@njit(cache=True)
def side_contacts(wheel, nwheel, rail, nrail, sp, k, o, z, phi, res):
    """The contacts of one side by the online gap search (compiled kernel).

    Every local minimum of the sampled vertical gap with penetration is a contact point. The
    penetrated region around a minimum is shared continuously (see the module docstring of
    :mod:`exurail.methods.reference`): the
    gap is flooded from its deepest point up; where two penetrated sub-patches join at a
    barrier of penetration ``l`` (their prominences above it ``a`` and ``b``), each one's
    minima carry on with the share ``a/(a+b)`` (resp. ``b/(a+b)``) and stop, with the rest,
    at the penetration counted from the barrier. A minimum's normal force is then the sum of
    its shares' Hertz forces, ``sum_t w_t K_H(ky_t) d_t^1.5`` with ``d_t`` its penetration
    above the share's level. That is the elder (persistence) rule made continuous: a minimum
    that emerges inside a penetrated patch starts at zero force; two minima of equal depth in
    one patch carry equal shares; a patch that separates into two at a zero barrier gives each
    its full depth.

    ``res[j] = (found, penetration_vertical, S, q, slope, curv_wheel, curv_rail, r, eta, zeta,
    curv_interpenetration, then per share t < N_TERMS: weight, vertical penetration above the
    share's level, the share's curvature sum of the interpenetration)``; row 0 is the deepest
    minimum, the others follow by their weight.

    Parameters
    ----------
    wheel : ndarray
        sampled wheel profiles, (2, 4, n): per side s, z(s), z'(s), z''(s) [m, m, -, 1/m]
    nwheel : ndarray of int
        number of valid wheel samples per side
    rail : ndarray
        sampled rail heights on the side-frame grid, (2, 3, n): z, z', z'' [m, -, 1/m]
    nrail : ndarray of int
        number of valid rail samples per side
    sp : ndarray
        side parameters, (2, 4): b, r0, q_grid0, grid step [m]
    k : int
        side, 0 left, 1 right
    o : float
        the side's lateral offset ``+-y - ga/2`` [m]
    z : float
        axle height [m]
    phi : float
        the side's roll [rad] (``-roll`` on the right)
    res : ndarray
        output, (MAX_CONTACTS, N_COL) [SI units, as above]

    Returns
    -------
    int
        the number of contacts (0 ... MAX_CONTACTS), or -1 if the wheel is off the rail
    """
    b, r0, q0, dq = sp[k, 0], sp[k, 1], sp[k, 2], sp[k, 3]
    nw = nwheel[k]
    nr = nrail[k]
    c, s = math.cos(phi), math.sin(phi)
    g_all = np.empty(nw)
    any_on = False
    best_g = 1e30
    npen = 0
    for i in range(nw):
        eta = b + wheel[k, 0, i]
        zeta = -(r0 + wheel[k, 1, i])
        q = o + eta * c - zeta * s
        zr, _s1, _s2, ok = _rail_at(rail, k, nr, q0, dq, q)
        if ok:
            any_on = True
            g = z + eta * s + zeta * c - zr
        else:
            g = 1e30
        g_all[i] = g
        if g < best_g:
            best_g = g
        if g < 0.0:
            npen += 1
    for j in range(res.shape[0]):
        for m in range(res.shape[1]):
            res[j, m] = 0.0
    if not any_on:
        return -1
    if best_g >= 0.0:
        return 0
    hs = wheel[k, 0, 1] - wheel[k, 0, 0]
    s_w = wheel[k, 0, :nw]
    pen = -g_all
    # flood the penetrated samples from the deepest up
    idx = np.empty(npen, dtype=np.int64)
    m = 0
    for i in range(nw):
        if g_all[i] < 0.0:
            idx[m] = i
            m += 1
    order = idx[np.argsort(g_all[idx], kind="mergesort")]
    comp = np.full(nw, -1, dtype=np.int64)
    parent = np.arange(nw)
    c_lo = np.empty(nw, dtype=np.int64)
    c_hi = np.empty(nw, dtype=np.int64)
    c_p = np.empty(nw)
    ncomp = 0
    m_i = np.empty(MAX_MINIMA, dtype=np.int64)
    m_c = np.empty(MAX_MINIMA, dtype=np.int64)
    m_s = np.empty(MAX_MINIMA)
    nt = np.zeros(MAX_MINIMA, dtype=np.int64)
    terms = np.zeros((MAX_MINIMA, N_TERMS, 3))
    nm = 0
    for i in order:
        lc = _find(parent, comp[i - 1]) if i > 0 and comp[i - 1] >= 0 else -1
        rc = _find(parent, comp[i + 1]) if i < nw - 1 and comp[i + 1] >= 0 else -1
        if lc < 0 and rc < 0:                     # a new minimum
            cn = ncomp
            ncomp += 1
            c_lo[cn] = i
            c_hi[cn] = i
            c_p[cn] = pen[i]
            comp[i] = cn
            if nm < MAX_MINIMA:
                m_i[nm] = i
                m_c[nm] = cn
                m_s[nm] = 1.0
                nm += 1
        elif lc >= 0 and rc >= 0:                 # a barrier: two sub-patches join
            level = pen[i]
            a = c_p[lc] - level
            bb = c_p[rc] - level
            lam = a / (a + bb) if a + bb > 0.0 else 0.5
            wl = s_w[i] - _edge_left(s_w, pen, c_lo[lc], level, hs)
            wr = _edge_right(s_w, pen, c_hi[rc], level, hs, nw) - s_w[i]
            for mm in range(nm):
                rt = _find(parent, m_c[mm])
                if rt == lc:
                    _add_term(terms, nt, mm, m_s[mm] * (1.0 - lam), level, wl)
                    m_s[mm] *= lam
                elif rt == rc:
                    _add_term(terms, nt, mm, m_s[mm] * lam, level, wr)
                    m_s[mm] *= 1.0 - lam
            parent[rc] = lc
            c_hi[lc] = c_hi[rc]
            c_p[lc] = max(c_p[lc], c_p[rc])
            comp[i] = lc
        else:                                     # the patch grows
            cc = lc if lc >= 0 else rc
            c_lo[cc] = min(c_lo[cc], i)
            c_hi[cc] = max(c_hi[cc], i)
            comp[i] = cc
    # the rest of each minimum's share reaches the patch's edge (level 0)
    size = np.zeros(nm)
    for mm in range(nm):
        rt = _find(parent, m_c[mm])
        w0 = (_edge_right(s_w, pen, c_hi[rt], 0.0, hs, nw)
              - _edge_left(s_w, pen, c_lo[rt], 0.0, hs))
        _add_term(terms, nt, mm, m_s[mm], 0.0, w0)
        for t in range(nt[mm]):
            dd = pen[m_i[mm]] - terms[mm, t, 1]
            if dd > 0.0:
                size[mm] += terms[mm, t, 0] * dd ** 1.5
    # the contacts: the deepest minimum first, then the others by their size
    picks = np.full(MAX_CONTACTS, -1, dtype=np.int64)
    deepest = 0
    for mm in range(nm):
        if pen[m_i[mm]] > pen[m_i[deepest]]:
            deepest = mm
    picks[0] = deepest
    used = np.zeros(nm, dtype=np.bool_)
    used[deepest] = True
    for j in range(1, MAX_CONTACTS):
        bst = -1
        for mm in range(nm):
            if not used[mm] and size[mm] > 0.0 and (bst < 0 or size[mm] > size[bst]):
                bst = mm
        if bst < 0:
            break
        picks[j] = bst
        used[bst] = True
    n = 0
    for j in range(MAX_CONTACTS):
        mm = picks[j]
        if mm < 0:
            continue
        i = m_i[mm]
        # parabolic refinement on (i-1, i, i+1)
        sw = wheel[k, 0, i]
        f0, f1, f2 = wheel[k, 1, i], wheel[k, 2, i], wheel[k, 3, i]
        if 0 < i < nw - 1:
            gs = np.empty(3)
            for mq in range(3):
                eta = b + wheel[k, 0, i - 1 + mq]
                zeta = -(r0 + wheel[k, 1, i - 1 + mq])
                q = o + eta * c - zeta * s
                zr, _a, _b, ok = _rail_at(rail, k, nr, q0, dq, q)
                gs[mq] = z + eta * s + zeta * c - zr if ok else 1e30
            den = gs[0] - 2.0 * gs[1] + gs[2]
            if den > 0.0 and gs[0] < 1e29 and gs[2] < 1e29:
                t = 0.5 * (gs[0] - gs[2]) / den
                if t > 1.0:
                    t = 1.0
                if t < -1.0:
                    t = -1.0
                h = hs
                sw = sw + t * h
                # z'' linear between the sample and its neighbour towards the refined point
                # (not the sample's own value): the Hertz stiffness is then continuous where the
                # deepest sample changes, instead of a force step there that a finite-difference
                # Jacobian turns into a stiffness 10^3 too large (issue 13: Newton diverged)
                f2n = wheel[k, 3, i + 1] if t >= 0.0 else wheel[k, 3, i - 1]
                f2t = f2 + abs(t) * (f2n - f2)
                f0 = f0 + t * h * f1
                f1 = f1 + t * h * 0.5 * (f2 + f2t)
                f2 = f2t
        eta = b + sw
        zeta = -(r0 + f0)
        q = o + eta * c - zeta * s
        zr, r1, r2, ok = _rail_at(rail, k, nr, q0, dq, q)
        if not ok:
            continue
        g = z + eta * s + zeta * c - zr
        if g >= 0.0:
            continue
        res[n, 0] = 1.0
        res[n, 1] = -g
        res[n, 2] = sw
        res[n, 3] = q
        res[n, 4] = r1
        res[n, 5] = -f2 / (1.0 + f1 * f1) ** 1.5
        res[n, 6] = -r2 / (1.0 + r1 * r1) ** 1.5
        res[n, 7] = r0 + f0
        res[n, 8] = eta
        res[n, 9] = zeta
        # curvature sum of the interpenetration of each share: the width of its penetrated
        # patch at the share's level (interpolated zero crossings of the sampled gap) fitted by
        # a parabola in the contact plane, ky_i = 8 d_n / w^2. It equals the local curvature sum
        # of a Hertzian contact and stays finite in a conformal one (the S1002 throat arc R13 on
        # the 60E1 gauge corner R13, where the local sum is zero).
        cosd = 1.0 / math.sqrt(1.0 + r1 * r1)
        stretch = math.sqrt(1.0 + f1 * f1)
        for t in range(nt[mm]):
            depth = -g - terms[mm, t, 1]
            if depth <= 0.0:
                continue
            width = terms[mm, t, 2] * stretch
            res[n, 11 + 3 * t] = terms[mm, t, 0]
            res[n, 12 + 3 * t] = depth
            res[n, 13 + 3 * t] = 8.0 * depth * cosd / (width * width) if width > 0.0 else 0.0
            if terms[mm, t, 1] == 0.0:
                res[n, 10] = res[n, 13 + 3 * t]
        n += 1
    return n


@njit(cache=True)
def reference_search(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll, found, ncont):
    """The online search of both sides, positions only (compiled kernel).

    Rigid rails: :func:`reference_search_rails` with the rails at rest.

    Parameters
    ----------
    wheel : ndarray
        sampled wheel profiles, (2, 4, n): per side s, z(s), z'(s), z''(s) [m, m, -, 1/m]
    nwheel : ndarray of int
        number of valid wheel samples per side
    rail : ndarray
        sampled rail heights on the side-frame grid, (2, 3, n): z, z', z'' [m, -, 1/m]
    nrail : ndarray of int
        number of valid rail samples per side
    sp : ndarray
        side parameters, (2, 4): b, r0, q_grid0, grid step [m]
    y_rel : float
        lateral position relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    found : ndarray
        output per side, as ``res`` of :func:`side_contacts`, (2, MAX_CONTACTS, N_COL) [SI
        units]
    ncont : ndarray of int
        output: the number of contacts per side

    Returns
    -------
    int
        0, or 8 (a wheel off the rail)
    """
    return reference_search_rails(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll,
                                  _RAILS_AT_REST, found, ncont)


@njit(cache=True)
def reference_search_rails(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll, rails, found,
                           ncont):
    """:func:`reference_search` with each rail displaced (the moving-mass track).

    Each side's search sees the wheelset relative to its own rail: ``y_rel - u_s`` and ``z -
    w_s`` (the profiles translate rigidly; rail roll is not modelled). With all four zero this
    is the rigid search, bit for bit.

    Parameters
    ----------
    wheel, nwheel, rail, nrail, sp : ndarray
        as :func:`reference_search` [SI units]
    y_rel : float
        lateral position relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    rails : ndarray
        (u_L, w_L, u_R, w_R): lateral (+ to the left, track frame) and vertical (+ up)
        displacement of the left and right rail [m]
    found : ndarray
        output per side, (2, MAX_CONTACTS, N_COL) [SI units]
    ncont : ndarray of int
        output: the number of contacts per side

    Returns
    -------
    int
        0, or 8 (a wheel off the rail)
    """
    for side in range(2):
        sgn = 1.0 if side == 0 else -1.0
        o = sgn * (y_rel - rails[2 * side]) - 0.5 * ga
        n = side_contacts(wheel, nwheel, rail, nrail, sp, side, o, z - rails[2 * side + 1],
                          sgn * roll, found[side])
        if n < 0:
            return 8
        ncont[side] = n
    return 0
