"""The joint normal/creep equations of one wheelset where the fixed-point iteration fails.

The two normal forces and the creep forces solved together (:func:`joint_solve`): a
safeguarded Newton at a friction scale ``s`` (:func:`joint_newton`), followed by continuation
from the frictionless balance (``s = 0``) to the creep law's forces (``s = 1``,
:func:`joint_continuation`); where the path ends before, a friction clip (the creep forces
scaled down, :func:`scaled_side_force`) and the full balance's signed normal forces
(:func:`full_balance`) for the lift-off mean. Re-exported by
:mod:`exurail.methods.contact_forces`.
"""

from __future__ import annotations

import math

from numba import njit

from .creep_forces import creep_force_prepared, side_force_prepared
from .normal_balance import solve_2x2

#: The joint normal/creep continuation (:func:`joint_continuation`): Newton iterations per
#: friction scale, the smallest step of the scale before a failure brackets the path's end, and
#: the tolerance on the scale to which that end is then bisected.
JOINT_NEWTON_MAX = 40
JOINT_DS_MIN = 1.0 / 64.0
JOINT_S_TOL = 1e-9


@njit(cache=True)
def scaled_side_force(nf, s, pre, speed, material):
    """:func:`side_force_prepared` with the creep forces scaled by ``s`` (compiled kernel).

    ``s = 1``: the creep forces of the creep law; ``0 <= s < 1``: contacts that stick within
    their friction cones (:func:`joint_solve`). The normal force's components are not scaled.

    Parameters
    ----------
    nf : float
        normal force [N]
    s : float
        scale of the creep forces [-], 0 ... 1
    pre : tuple of float
        :func:`~exurail.methods.creep_forces.creep_prepare` of the contact [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units,
        :func:`~exurail.methods.creep_forces.material_vector`]

    Returns
    -------
    tuple of float
        as :func:`~exurail.methods.creep_forces.creep_force` [N, -, 1/m, m]
    """
    r = side_force_prepared(nf, pre, speed, material)
    if s == 1.0 or nf <= 0.0:
        return r
    nx, ny, nz = pre[6], pre[7], pre[8]
    return (s * r[0], s * r[1], r[2], r[3], r[4], r[5], r[6],
            nf * nx + s * (r[7] - nf * nx), nf * ny + s * (r[8] - nf * ny),
            nf * nz + s * (r[9] - nf * nz), s * r[10], s * r[11])


@njit(cache=True)
def _wheel_zm(nf, s, pre, nz, lever, uy, uz, speed, material):
    """Vertical force [N] and roll moment about the centre of mass [N m] of one wheel's contact
    at the normal force ``nf`` with its creep forces scaled by ``s`` (none at ``nf <= 0``)."""
    if nf <= 0.0:
        return nf * nz, nf * lever
    r = creep_force_prepared(nf, pre, speed, material)
    return nf * nz + s * r[11], nf * lever + s * (uy * r[11] - uz * r[10])


@njit(cache=True)
def _joint_residual(s, nl, nr, lz, lmx, b, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l, pre_r,
                    speed, material):
    zl, xl = _wheel_zm(nl, s, pre_l, nlz, ml, uly, ulz, speed, material)
    zr, xr = _wheel_zm(nr, s, pre_r, nrz, mr, ury, urz, speed, material)
    return zl + zr - lz, (xl + xr - lmx) / b


@njit(cache=True)
def _joint_column(n, s, pre, nz, lever, uy, uz, speed, material, z0, x0, h, b):
    """d(vertical force, roll moment / b)/dN of one wheel: exact where it is pulled
    (``n <= 0``: no creep force), a forward difference on the loaded side otherwise."""
    if n <= 0.0:
        return nz, lever / b
    z1, x1 = _wheel_zm(n + h, s, pre, nz, lever, uy, uz, speed, material)
    return (z1 - z0) / h, (x1 - x0) / (h * b)


@njit(cache=True)
def joint_newton(s, nl, nr, lz, lmx, b, tol, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l,
                 pre_r, speed, material):
    """Safeguarded Newton on the joint normal/creep equations at the friction scale ``s`` (compiled).

    The unknowns are the two normal forces; the equations are the vertical force and the roll
    moment (divided by ``b``) the contacts must carry, each wheel's contact force
    ``N (n + s phi(N))`` (``phi`` its creep force per unit normal force; no creep force at
    ``N <= 0``, where the constraint pulls the wheel onto its rail). Each step is damped by
    backtracking until the residual's norm falls (Armijo, factor 1e-4): the norm never grows,
    and the iteration stops (False) where no step lowers it, a stationary point of the
    residual's norm that is not a solution (the fold of a Painleve-type case), or where the
    Jacobian is singular.

    Parameters
    ----------
    s : float
        scale of the creep forces [-]
    nl, nr : float
        start of the normal forces [N]
    lz, lmx : float
        vertical force [N] and roll moment [N m] the contacts carry
    b : float
        length that scales the roll moment in the residual's norm [m]
    tol : float
        tolerance of the residual's norm [N]
    nlz, nrz : float
        vertical components of the normals [-]
    ml, mr : float
        roll levers of the normals [m]
    uly, ulz, ury, urz : float
        contact points relative to the centre of mass [m]
    pre_l, pre_r : tuple of float
        :func:`~exurail.methods.creep_forces.creep_prepare` of both contacts [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units]

    Returns
    -------
    ok : bool
        True: the residual's norm is below ``tol`` [N]
    nl, nr : float
        the normal forces [N] (of the last accepted iterate when not ok)
    """
    r0, r1 = _joint_residual(s, nl, nr, lz, lmx, b, nlz, nrz, ml, mr, uly, ulz, ury, urz,
                             pre_l, pre_r, speed, material)
    nrm = math.sqrt(r0 * r0 + r1 * r1)
    scale = abs(lz) + abs(lmx) / b + 1.0
    for _it in range(JOINT_NEWTON_MAX):
        if nrm < tol:
            return True, nl, nr
        zl, xl = _wheel_zm(nl, s, pre_l, nlz, ml, uly, ulz, speed, material)
        zr, xr = _wheel_zm(nr, s, pre_r, nrz, mr, ury, urz, speed, material)
        hl = 1e-7 * (abs(nl) + 1e-3 * scale)
        hr = 1e-7 * (abs(nr) + 1e-3 * scale)
        a11, a21 = _joint_column(nl, s, pre_l, nlz, ml, uly, ulz, speed, material, zl, xl, hl, b)
        a12, a22 = _joint_column(nr, s, pre_r, nrz, mr, ury, urz, speed, material, zr, xr, hr, b)
        dl, dr, ok = solve_2x2(a11, a12, a21, a22, -r0, -r1)
        if not ok:
            return False, nl, nr
        t = 1.0
        accepted = False
        for _k in range(40):
            tl, tr = nl + t * dl, nr + t * dr
            q0, q1 = _joint_residual(s, tl, tr, lz, lmx, b, nlz, nrz, ml, mr, uly, ulz, ury,
                                     urz, pre_l, pre_r, speed, material)
            tn = math.sqrt(q0 * q0 + q1 * q1)
            if tn <= (1.0 - 1e-4 * t) * nrm:
                nl, nr, r0, r1, nrm = tl, tr, q0, q1, tn
                accepted = True
                break
            t *= 0.5
        if not accepted:
            return nrm < tol, nl, nr
    return nrm < tol, nl, nr


@njit(cache=True)
def joint_continuation(lz, lmx, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l, pre_r, speed,
                       material, b):
    """The joint normal/creep equations by continuation in the friction (compiled kernel).

    The equations ``N_L (n_L + s phi_L(N_L)) + N_R (n_R + s phi_R(N_R)) = (load_z, load_mx)``
    (vertical force and roll moment; no creep force on a wheel at ``N <= 0``) are followed from
    the frictionless balance (``s = 0``, linear) to the creep law's forces (``s = 1``), each
    step of ``s`` by :func:`joint_newton` from the last solution (steps 0.25, halved on a
    failure down to :data:`JOINT_DS_MIN`, doubled after a success up to 0.5; a failure at that
    smallest step brackets the path's end, which is then bisected to :data:`JOINT_S_TOL` in
    ``s``, so that the clipped forces are smooth in the load to that tolerance). Where the
    frictionless balance loads both wheels, the path must keep them loaded. It ends before
    ``s = 1`` where a wheel unloads on the way (the creep forces unload it) or the path folds
    (no solution nearby: the rigid contact's Painleve-type inconsistency): :func:`joint_solve`
    takes the state there (a friction clip).

    Parameters
    ----------
    lz, lmx : float
        vertical force [N] and roll moment [N m] the contacts carry
    nlz, nrz : float
        vertical components of the normals [-]
    ml, mr : float
        roll levers of the normals [m]
    uly, ulz, ury, urz : float
        contact points relative to the centre of mass [m]
    pre_l, pre_r : tuple of float
        :func:`~exurail.methods.creep_forces.creep_prepare` of both contacts [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units]
    b : float
        length that scales the roll moment in the residual's norm [m]

    Returns
    -------
    status : int
        0: a solution with the full creep forces (the caller judges its signs: 3 / 4); 16 / 17:
        the path ended at ``s < 1``, the left / right wheel with the smaller normal force there;
        6: the frictionless balance is singular
    s : float
        the friction scale reached [-] (1 unless the path ended before)
    nl, nr : float
        the normal forces [N]
    """
    nl, nr, ok = solve_2x2(nlz, nrz, ml, mr, lz, lmx)
    if not ok:
        return 6, 0.0, 0.0, 0.0
    tol = 1e-9 * (abs(lz) + abs(lmx) + 1.0)
    # both wheels loaded without friction: the path must keep them loaded (a wheel that only
    # the creep forces would pull onto its rail is unloaded by them: joint_solve)
    admissible = nl > 0.0 and nr > 0.0
    s = 0.0
    ds = 0.25
    s_hi = 2.0                  # the smallest scale known to fail (none yet: > 1)
    while s < 1.0:
        if s_hi <= 1.0:
            if s_hi - s <= JOINT_S_TOL:
                break
            st = 0.5 * (s + s_hi)
        else:
            st = min(1.0, s + ds)
        ok, tl, tr = joint_newton(st, nl, nr, lz, lmx, b, tol, nlz, nrz, ml, mr, uly, ulz, ury,
                                  urz, pre_l, pre_r, speed, material)
        if ok and admissible and not (tl > 0.0 and tr > 0.0):
            ok = False
        if ok:
            s = st
            nl, nr = tl, tr
            ds = min(2.0 * ds, 0.5)
        elif s_hi > 1.0 and ds > JOINT_DS_MIN:
            ds *= 0.5
        else:
            s_hi = st
    if s >= 1.0:
        return 0, 1.0, nl, nr
    return (16 if nl <= nr else 17), s, nl, nr


@njit(cache=True)
def full_balance(nl, nr, lz, lmx, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l, pre_r, speed,
                 material):
    """The signed normal forces of the full balance at a friction clip (compiled kernel).

    The joint normal/creep equations with the creep law's forces (``s = 1``) solved on the
    branch where the clip's less loaded wheel (normal force ``min(nl, nr)``) is pulled onto its
    rail (``N <= 0``, no creep force on it) by :func:`joint_newton` from the clip's state with
    that wheel at ``-1e-3`` of the load. Where no such solution is found (the rigid contact's
    Painleve-type case: none on that branch either), the clip's own ``nl, nr`` (the
    frictionless path's end, with their signs) are returned. What the lift-off mean reads in a
    clip step (output ``N_balance``).

    Parameters
    ----------
    nl, nr : float
        the clip's normal forces [N]
    lz, lmx : float
        vertical force [N] and roll moment [N m] the contacts carry
    nlz, nrz : float
        vertical components of the normals [-]
    ml, mr : float
        roll levers of the normals [m]
    uly, ulz, ury, urz : float
        contact points relative to the centre of mass [m]
    pre_l, pre_r : tuple of float
        :func:`~exurail.methods.creep_forces.creep_prepare` of both contacts [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units]

    Returns
    -------
    tuple of float
        the signed normal forces (left, right) [N]
    """
    tol = 1e-9 * (abs(lz) + abs(lmx) + 1.0)
    pull = -1e-3 * abs(lz)
    left = nl <= nr
    sl, sr = (pull, nr) if left else (nl, pull)
    ok, fl, fr = joint_newton(1.0, sl, sr, lz, lmx, abs(uly) + abs(ury), tol, nlz, nrz, ml, mr,
                              uly, ulz, ury, urz, pre_l, pre_r, speed, material)
    if ok and math.isfinite(fl) and math.isfinite(fr) and (fl if left else fr) <= 0.0:
        return fl, fr
    return nl, nr


@njit(cache=True)
def joint_solve(lz, lmx, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l, pre_r, speed, material):
    """The joint normal/creep equations where the fixed-point iteration fails (compiled kernel).

    Used where the fixed-point iteration of
    :func:`~exurail.methods.contact_forces._contact_kernel_geo` does not converge or ends with
    a wheel that only the creep forces pull onto its rail: :func:`joint_continuation` from the
    frictionless balance. Its status 0 (a solution with the full creep forces) is returned as
    it is. Where the path ends before the full creep
    forces (the normal forces with them are not admissible: a wheel unloads on the way, or the
    path folds: the rigid contact's Painleve-type case) the state is that of the path's end:
    the creep forces of both contacts scaled down by the largest factor ``s`` reached (a
    friction clip: a regularisation that keeps the wheelset on its rail, not sticking), and
    normal forces that carry the load with them. It is continuous where the creep law's solution
    ceases to exist (``s`` -> 1 there), which a rule that unloads a wheel at once is not (it
    jumps at a fold, and the one-step-lagged load then cycles between both states). The
    lift-off mean reads :func:`full_balance` there; the run stops where clip steps fill at least
    half of the lift-off window (:mod:`exurail.mbs.wheelset`).

    Parameters
    ----------
    lz, lmx : float
        vertical force [N] and roll moment [N m] the contacts carry
    nlz, nrz : float
        vertical components of the normals [-]
    ml, mr : float
        roll levers of the normals [m]
    uly, ulz, ury, urz : float
        contact points relative to the centre of mass [m]
    pre_l, pre_r : tuple of float
        :func:`~exurail.methods.creep_forces.creep_prepare` of both contacts [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units]

    Returns
    -------
    status : int
        0 (solved), 16 / 17 (a friction clip; the left / right wheel carries the smaller normal
        force),
        6 (singular frictionless balance)
    s : float
        the scale of the creep forces [-] (1 when solved)
    nl, nr : float
        the normal forces [N]
    """
    return joint_continuation(lz, lmx, nlz, nrz, ml, mr, uly, ulz, ury, urz, pre_l, pre_r,
                              speed, material, abs(uly) + abs(ury))
