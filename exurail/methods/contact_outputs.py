"""The contact kernels' output vector and status codes, and the stores into it.

The layout :data:`OUT_KEYS` of the vector every contact kernel fills (the resultant force and
moment on the wheelset, z and roll with their rates, per side the contact quantities, then the
per-side tails and the conicity method's flange forces) with its offsets, the status codes
:data:`STATUS` the kernels return, and the two compiled stores the kernels share: one contact's
creep forces, creepages and semi-axes (:func:`store_contact`), and the resultants with the
finiteness check of the whole vector (:func:`store_resultants`). Re-exported by
:mod:`exurail.methods.contact_forces`.
"""

from __future__ import annotations

import math

from numba import njit

#: Per-side output quantities, in order.
SIDE_KEYS = ("N", "fx", "fy", "creep_x", "creep_y", "spin", "a", "b", "delta", "r",
             "friction_Y", "friction_Z", "contact_y", "contact_z")
N_SIDE = len(SIDE_KEYS)
#: Layout of the kernel's output vector.
#: Per-side quantities appended after both sides (so the older offsets stay): the resultant of
#: all the side's contact forces on the wheel in the track frame (Y, Z), the normal force and
#: contact angle of the side's second contact point (0 where there is none), and the normal
#: force of the balance before clamping at zero (negative: the constraint pulls the wheel onto
#: its rail; with two points the side's sum), and the roll moment about the centre of mass of
#: the side's friction forces. With ``multiplier`` normal forces ``force_Y`` is the lateral
#: force the element applies through the side
#: (:func:`~exurail.methods.normal_balance.constraint_lateral_share`), not the normals' own
#: lateral components: the z/roll constraint applies the normal forces laterally
#: through the geometry's slopes ``dz/dy'``, ``droll/dy'``.
TAIL_SIDE_KEYS = ("force_Y", "force_Z", "N2", "delta2", "N_balance", "friction_Mx")
#: Appended after the tails (so the older offsets stay): per wheel the conicity method's flange
#: spring force on the rail, positive pushing it outward [N] (0 for the other methods and with
#: ``conicity_flange = none``; :func:`~exurail.methods.constrained.conicity_flange_force`); it
#: is part of the wheel's ``force_Y`` and of ``Fy``.
FLANGE_KEYS = ("flange_left", "flange_right")
OUT_KEYS = (("Fx", "Fy", "Fz", "Mx", "My", "Mz", "roll", "z", "roll_rate", "z_rate")
            + tuple(f"{k}_left" for k in SIDE_KEYS) + tuple(f"{k}_right" for k in SIDE_KEYS)
            + tuple(f"{k}_{s}" for s in ("left", "right") for k in TAIL_SIDE_KEYS)
            + FLANGE_KEYS)
N_OUT = len(OUT_KEYS)
#: index of ``flange_left`` (``flange_right`` follows)
I_FLANGE = N_OUT - 2
I_LEFT = 10
I_RIGHT = 10 + N_SIDE
#: start of the tail block of a side: ``I_TAIL + side * len(TAIL_SIDE_KEYS)``
I_TAIL = 10 + 2 * N_SIDE
N_TAIL = len(TAIL_SIDE_KEYS)

#: Status codes of :func:`~exurail.methods.contact_forces.wheelset_kernel`.
STATUS = {0: "ok", 1: "lateral position outside the contact method's range",
          2: "gauge irregularity outside the contact method's range",
          3: "the left wheel lifts off (its normal force from the full balance, constraint "
             "reactions included, is <= 0; the reference model: it has had no contact over "
             "reference_max_flight_s, the opt-in stop on a flight)",
          4: "the right wheel lifts off (its normal force from the full balance, constraint "
             "reactions included, is <= 0; the reference model: it has had no contact over "
             "reference_max_flight_s, the opt-in stop on a flight)",
          5: "non-Hertzian contact (lateral curvature sum <= 0)",
          6: "singular vertical and roll balance",
          7: "non-finite value in the contact computation",
          12: "eq. 9 has no admissible solution: the quasi-static vertical and roll balance "
              "gives the left wheel a normal force <= 0",
          13: "eq. 9 has no admissible solution: the quasi-static vertical and roll balance "
              "gives the right wheel a normal force <= 0",
          15: "a Newton iterate outside the contact method's range (y' or ga): evaluated at the "
              "range's edge, judged at the converged state",
          16: "a friction clip: the joint normal/creep equations have no admissible solution "
              "with the creep law's forces (their path from the frictionless balance, both "
              "wheels loaded, unloads a wheel or folds before it gets there: the rigid "
              "contact's Painleve-type case, where a creep force turns the 2x2 vertical/roll "
              "balance near singular); both creep forces scaled down by the largest factor s "
              "for which the balance has a solution (a regularisation that keeps the wheelset "
              "on its rail, not sticking), the left wheel carrying the smaller normal force; "
              "the lift-off mean reads the full balance's signed normal force; the run stops "
              "('friction clip: no admissible normal forces ...') where clip steps fill at "
              "least half of the lift-off window",
          17: "a friction clip: the joint normal/creep equations have no admissible solution "
              "with the creep law's forces (their path from the frictionless balance, both "
              "wheels loaded, unloads a wheel or folds before it gets there: the rigid "
              "contact's Painleve-type case, where a creep force turns the 2x2 vertical/roll "
              "balance near singular); both creep forces scaled down by the largest factor s "
              "for which the balance has a solution (a regularisation that keeps the wheelset "
              "on its rail, not sticking), the right wheel carrying the smaller normal force; "
              "the lift-off mean reads the full balance's signed normal force; the run stops "
              "('friction clip: no admissible normal forces ...') where clip steps fill at "
              "least half of the lift-off window",
          20: "the run stopped on a criterion of the pre-step without a status of its own "
              "(exurail.mbs.wheelset: flange climb, Y/Q above Nadal's limit, friction-clip steps filling "
              "half of the lift-off window, both wheels lifting off)"}
#: A friction clip (:func:`~exurail.methods.joint_normal_creep.joint_solve`): a converged state
#: with them goes on, counted; the run stops where they fill at least half of the lift-off
#: window (:mod:`exurail.mbs.wheelset`).
JAM_STATUS = (16, 17)
#: Statuses that a Newton iterate may pass through: the force evaluation carries on (no creep
#: force on a wheel whose normal force is <= 0), and only the converged state of a step (the
#: pre-step) is judged.
SOFT_STATUS = (3, 4, 12, 13, 15, 16, 17)


@njit(cache=True)
def store_contact(out, base, fx, fy, xi_x, xi_y, phi, a, b):
    """Write one contact's creep forces, creepages and semi-axes into a side's outputs (compiled).

    Parameters
    ----------
    out : ndarray
        the output vector [SI units, :data:`OUT_KEYS`]
    base : int
        the side's first index (``I_LEFT`` or ``I_RIGHT``)
    fx, fy : float
        creep forces on the wheel [N]
    xi_x, xi_y : float
        creepages [-]
    phi : float
        spin creepage [1/m]
    a, b : float
        contact semi-axes [m]
    """
    out[base + 1] = fx
    out[base + 2] = fy
    out[base + 3] = xi_x
    out[base + 4] = xi_y
    out[base + 5] = phi
    out[base + 6] = a
    out[base + 7] = b


@njit(cache=True)
def store_resultants(out, fx, fy, fz, mx, my, mz):
    """Write the resultant force and moment into ``out`` and check the whole vector (compiled).

    The tail that every kernel filling :data:`OUT_KEYS` ends with (one contact point per wheel,
    two points, the compliant contact of :mod:`exurail.mbs.compliant_contact`): the resultant on
    the wheelset about its centre of mass in the track frame in ``out[0:6]``, then every entry
    of ``out`` checked to be finite (the caller returns status 7 where one is not).

    Parameters
    ----------
    out : ndarray
        the output vector [SI units, :data:`OUT_KEYS`]
    fx, fy, fz : float
        resultant force on the wheelset, track X, Y, Z [N]
    mx, my, mz : float
        resultant moment about the centre of mass, track X, Y, Z [N m]

    Returns
    -------
    bool
        True where every entry of ``out`` is finite
    """
    out[0] = fx
    out[1] = fy
    out[2] = fz
    out[3] = mx
    out[4] = my
    out[5] = mz
    for k in range(N_OUT):
        if not math.isfinite(out[k]):
            return False
    return True
