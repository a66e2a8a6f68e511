"""The 2x2 vertical and roll balance of a wheelset's normal forces, and its lateral reaction.

How the normal forces are obtained (:data:`NORMAL_FORCE_MODES`: eq. 9's balance or the z/roll
constraint's multipliers), the 2x2 linear solve with its relative singularity criterion
(:func:`solve_2x2`, :data:`SINGULAR_RTOL`) and one contact point's share of the lateral force
that the z/roll constraint applies (:func:`constraint_lateral_share`). Re-exported by
:mod:`exurail.methods.contact_forces`.
"""

from __future__ import annotations

import math

from numba import njit

#: How the normal forces are obtained (model key ``normal_forces``).
BALANCE, MULTIPLIER = 0, 1
NORMAL_FORCE_MODES = {"balance": BALANCE, "multiplier": MULTIPLIER}

#: Relative singularity criterion of the 2x2 normal-force balance (|det| against the product of
#: the column norms).
SINGULAR_RTOL = 1e-9


@njit(cache=True)
def constraint_lateral_share(nf, nz, lever, dz_dy, droll_dy):
    """One contact point's share of the lateral force that the z/roll constraint applies (compiled).

    With ``multiplier`` normal forces the z/roll constraint ``z = z(y')``, ``roll = roll(y')``
    carries the contacts' vertical force ``F_z`` and roll moment ``M_x`` (its multipliers) and,
    through its Jacobian, the lateral generalised force ``-(dz/dy' F_z + droll/dy' M_x)`` (virtual
    work: the constraint's reaction does no work along the constraint manifold). The part of
    ``F_z``, ``M_x`` that the normal forces carry is ``sum_i N_i (n_iz, m_i)`` (the 2x2 balance,
    ``m_i = (u_i x n_i)_x``), so point i's share of the lateral force is
    ``-N_i (n_iz dz/dy' + m_i droll/dy')``; the friction forces' share of ``F_z``, ``M_x`` is
    given back by the element (:func:`exurail.mbs.wheelset._generalized`), so the shares of all
    points plus the friction forces' lateral components add up to the applied lateral force
    exactly. Where the geometry closes each contact (rigid contact, ``n_y + n_z dz/dy' +
    m droll/dy' = 0`` per point: the LUT's single-point tread, the consistent tables of expfit
    and ``rolled`` conicity) the share is the normal's own lateral component ``N n_y``.

    Parameters
    ----------
    nf : float
        normal force [N] (signed: negative where the constraint pulls the wheel onto its rail)
    nz : float
        vertical component of the unit normal [-]
    lever : float
        roll lever ``(u x n)_x`` about the centre of mass, as in the balance [m]
    dz_dy : float
        the geometry's ``dz/dy'`` [-]
    droll_dy : float
        the geometry's ``droll/dy'`` [rad/m]

    Returns
    -------
    float
        the lateral force on the wheel, track Y [N]
    """
    return -nf * (nz * dz_dy + lever * droll_dy)


@njit(cache=True)
def solve_2x2(a11, a12, a21, a22, r1, r2):
    """``(x1, x2, ok)`` of a 2x2 linear system (compiled kernel).

    ``ok`` is False where |det| is below :data:`SINGULAR_RTOL` times the product of the column
    norms (a relative criterion).

    Parameters
    ----------
    a11, a12, a21, a22 : float
        matrix entries [any unit]
    r1, r2 : float
        right-hand side [any unit]

    Returns
    -------
    x1, x2 : float
        the solution [unit of r / unit of a] (0 when singular)
    ok : bool
        False for a singular system
    """
    det = a11 * a22 - a12 * a21
    scale = math.sqrt(a11 * a11 + a21 * a21) * math.sqrt(a12 * a12 + a22 * a22)
    if not (abs(det) > SINGULAR_RTOL * scale):
        return 0.0, 0.0, False
    return (r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det, True
