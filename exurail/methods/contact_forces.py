"""The wheel-rail contact element of one wheelset: from its state to forces and moments.

For a constraint-based method (``lut``, ``expfit``, ``conicity``) the per-step kernel
:func:`wheelset_kernel`

1. takes the contact geometry at ``(y', ga)`` from the method (``z`` and roll follow it, their
   rates from its derivatives and ``dy'/dt``, ``dga/dt``);
2. solves the vertical and roll balance (:mod:`exurail.mechanics.normal_force`, eq. 9) for the normal
   forces, with the lateral friction forces of the previous step;
3. computes the creepages from rigid-body kinematics (:mod:`exurail.mechanics.creepage`), the Hertz
   ellipse (:mod:`exurail.mechanics.hertz`), Kalker's coefficients and Polach's forces;
4. returns the resultant force and moment on the wheelset about its centre of mass, in the
   track frame (X forward, Y left, Z up), and per side the contact quantities.

Contact frame per side: ``t_x`` = X, ``n`` from the rail into the wheel
(``(0, -sin d_L, cos d_L)`` left, ``(0, sin d_R, cos d_R)`` right), ``t_y = n x t_x``.
Forces are those **on the wheel**.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..mechanics.creepage import contact_frame, creepage_kernel
from ..mechanics.hertz import ellipse_scale, ellipse_shape
from ..errors import InputError
from ..mechanics.kalker import creep_coefficients, kalker_linear_kernel
from .constrained import (CONICITY, I_SECOND, N_GEOMETRY, conicity_flange_force,
                          geometry_kernel, longitudinal_curvature)
from ..mechanics.normal_force import contact_point_terms, share_load, share_load_from
# a second contact point takes part in the load sharing below this normal gap [m] (a farther
# point would let the wheelset tip onto it)
from ..geometry.tables import SHARE_GAP_MAX
from ..mechanics.polach import polach_kernel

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
#: force the element applies through the side (:func:`constraint_lateral_share`), not the
#: normals' own lateral components: the z/roll constraint applies the normal forces laterally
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

#: How the normal forces are obtained (model key ``normal_forces``).
BALANCE, MULTIPLIER = 0, 1
NORMAL_FORCE_MODES = {"balance": BALANCE, "multiplier": MULTIPLIER}

#: Status codes of :func:`wheelset_kernel`.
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
#: A friction clip (:func:`joint_solve`): a converged state with them goes on, counted; the run
#: stops where they fill at least half of the lift-off window (:mod:`exurail.mbs.wheelset`).
JAM_STATUS = (16, 17)
#: Statuses that a Newton iterate may pass through: the force evaluation carries on (no creep
#: force on a wheel whose normal force is <= 0), and only the converged state of a step (the
#: pre-step) is judged.
SOFT_STATUS = (3, 4, 12, 13, 15, 16, 17)
#: Relative singularity criterion of the 2x2 normal-force balance (|det| against the product of
#: the column norms).
SINGULAR_RTOL = 1e-9

#: Material and friction parameter vector: young, poisson, shear, mu0, A, B, ka, ks, creep law.
N_MATERIAL = 9
#: The creep laws (model key ``creep_law``): Polach (1999 / 2005, saturating; the default) or
#: Kalker's linear theory (unsaturated, small creepage only;
#: :func:`~exurail.mechanics.kalker.kalker_linear_kernel`).
CREEP_LAWS = {"polach": 0, "kalker_linear": 1}
KALKER_LINEAR = 1


def material_vector(young=2.1e11, poisson=0.3, shear_modulus=None, friction=0.4,
                    friction_ratio=1.0, friction_decay=0.0, ka=1.0, ks=1.0,
                    creep_law="polach") -> np.ndarray:
    """The material and friction parameter vector of the kernels.

    Parameters
    ----------
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    shear_modulus : float or None
        shear modulus G [Pa] (``None``: ``E / (2 (1 + nu))``)
    friction : float
        friction coefficient mu0 [-]
    friction_ratio : float
        Polach (2005) ``A = mu_inf / mu0`` [-]
    friction_decay : float
        Polach (2005) B [s/m]
    ka, ks : float
        Polach (2005) reduction factors [-]
    creep_law : str
        ``polach`` or ``kalker_linear`` (:data:`CREEP_LAWS`; the Polach parameters above are
        not used by ``kalker_linear``, a friction of 0 still skips the creep forces)

    Returns
    -------
    ndarray
        ``[young, poisson, G, mu0, A, B, ka, ks, law]`` [SI units; law: :data:`CREEP_LAWS`]
    """
    if creep_law not in CREEP_LAWS:
        raise InputError(f"creep_law = {creep_law!r}: expected "
                         f"{' or '.join(CREEP_LAWS)}")
    g = young / (2 * (1 + poisson)) if shear_modulus is None else shear_modulus
    return np.array([young, poisson, g, friction, friction_ratio, friction_decay, ka, ks,
                     CREEP_LAWS[creep_law]], dtype=float)


@njit(cache=True)
def angular_velocity(yaw, roll, spin_rate, roll_rate, yaw_rate):
    """Wheelset angular velocity in the track frame (compiled kernel).

    Spin about the rolled and yawed axle ``(-sin(yaw) cos(roll), cos(yaw) cos(roll), sin(roll))``,
    roll rate about the yawed X, yaw rate about Z.

    Parameters
    ----------
    yaw : float
        yaw angle [rad]
    roll : float
        roll angle [rad], positive: left side up
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    roll_rate : float
        roll rate [rad/s]
    yaw_rate : float
        yaw rate [rad/s]

    Returns
    -------
    wx, wy, wz : float
        angular velocity [rad/s]
    """
    cps, sps = math.cos(yaw), math.sin(yaw)
    cph, sph = math.cos(roll), math.sin(roll)
    return (-spin_rate * sps * cph + roll_rate * cps, spin_rate * cps * cph + roll_rate * sps,
            spin_rate * sph + yaw_rate)


@njit(cache=True)
def creep_force(nf, cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed, material):
    """One contact's tangential forces: creepages, Hertz ellipse, Kalker, Polach (compiled kernel).

    The creep law is ``material[8]`` (:data:`CREEP_LAWS`): Polach's model, or Kalker's linear
    theory (:func:`~exurail.mechanics.kalker.kalker_linear_kernel`, unsaturated).

    Parameters
    ----------
    nf : float
        normal force [N]
    cx : float
        longitudinal curvature sum [1/m]
    ky : float
        lateral curvature sum, wheel + rail [1/m], convex positive
    px, py, pz : float
        contact point relative to the wheelset centre [m]
    nx, ny, nz : float
        unit contact normal, from the rail into the wheel [-]
    vy : float
        absolute lateral velocity of the wheelset centre [m/s]
    vz : float
        vertical velocity of the wheelset centre [m/s]
    wx, wy, wz : float
        angular velocity of the wheelset in the track frame [rad/s]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]

    Returns
    -------
    fx, fy : float
        contact-plane creep forces on the wheel [N]
    xi_x, xi_y : float
        creepages [-]
    phi : float
        spin creepage [1/m]
    a, b : float
        contact semi-axes [m]
    Fx, Fy, Fz : float
        total force on the wheel (normal + friction) in the track frame [N]
    fr_Y, fr_Z : float
        the friction force's track Y and Z components [N]

    References
    ----------
    Hertz: Johnson, *Contact Mechanics* (1985), ch. 4; Kalker (1990), Table E.3; Polach, VSD 33
    (suppl.) 1999, 728-739 and Wear 258 (2005) 992-1000.
    """
    return creep_force_prepared(nf, creep_prepare(cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx,
                                                  wy, wz, speed), speed, material)


@njit(cache=True)
def creep_prepare(cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed):
    """The part of :func:`creep_force` that does not depend on the normal force (compiled).

    A contact whose geometry and velocities stay fixed while its normal force is iterated (the
    joint normal/creep iterations of :func:`contact_kernel_geo` and :func:`two_point_kernel`)
    computes this once and :func:`creep_force_prepared` per iterate: the same values as
    :func:`creep_force`, bit for bit.

    Parameters
    ----------
    cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed : float
        as :func:`creep_force` [1/m, 1/m, m, m, m, -, -, -, m/s, m/s, rad/s, rad/s, rad/s, m/s]

    Returns
    -------
    tuple of float
        creepages ``xi_x, xi_y`` [-], ``phi`` [1/m]; the ellipse's semi-axis coefficients
        ``coef_a, coef_b`` [-] and ``A + B`` [1/m] (:func:`~exurail.mechanics.hertz.ellipse_shape`);
        the normal ``nx, ny, nz`` [-]; the contact frame's ``t_x``, ``t_y`` [-]

    References
    ----------
    Johnson, *Contact Mechanics* (1985), ch. 4 (Hertz); Kalker (1990) (creepages).
    """
    xi_x, xi_y, phi = creepage_kernel(speed, vy, vz, wx, wy, wz, px, py, pz, nx, ny, nz, speed)
    coef_a, coef_b, _r, s, _ok = ellipse_shape(cx, ky)
    tx0, tx1, tx2, ty0, ty1, ty2 = contact_frame(nx, ny, nz)
    return (xi_x, xi_y, phi, coef_a, coef_b, s, nx, ny, nz, tx0, tx1, tx2, ty0, ty1, ty2)


@njit(cache=True)
def creep_force_prepared(nf, pre, speed, material):
    """:func:`creep_force` at the normal force ``nf`` from :func:`creep_prepare`'s ``pre`` (compiled).

    Parameters
    ----------
    nf : float
        normal force [N], > 0
    pre : tuple of float
        :func:`creep_prepare` of the contact [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]

    Returns
    -------
    tuple of float
        as :func:`creep_force` [N, -, 1/m, m]

    References
    ----------
    Hertz: Johnson, *Contact Mechanics* (1985), ch. 4; Kalker (1990), Table E.3; Polach, VSD 33
    (suppl.) 1999, 728-739 and Wear 258 (2005) 992-1000.
    """
    (xi_x, xi_y, phi, coef_a, coef_b, s, nx, ny, nz, tx0, tx1, tx2, ty0, ty1, ty2) = pre
    young, nu, shear = material[0], material[1], material[2]
    c = ellipse_scale(nf, s, young, nu)
    a = coef_a * c
    b = coef_b * c
    c11, c22, c23 = creep_coefficients(a, b, nu)
    if material.size > 8 and material[8] == KALKER_LINEAR:
        # Kalker's linear theory, unsaturated (friction 0: no creep force, as with Polach)
        if material[3] == 0.0:
            fx, fy = 0.0, 0.0
        else:
            fx, fy = kalker_linear_kernel(xi_x, xi_y, phi, a, b, shear, c11, c22, c23)
    else:
        fx, fy, _mu = polach_kernel(xi_x, xi_y, phi, nf, a, b, material[3], material[4],
                                    material[5], speed, shear, c11, c22, c23, material[6],
                                    material[7])
    return (fx, fy, xi_x, xi_y, phi, a, b, nf * nx + fx * tx0 + fy * ty0,
            nf * ny + fx * tx1 + fy * ty1, nf * nz + fx * tx2 + fy * ty2,
            fx * tx1 + fy * ty1, fx * tx2 + fy * ty2)


@njit(cache=True)
def side_force_prepared(nf, pre, speed, material):
    """:func:`creep_force_prepared` for a loaded contact, zeros for ``nf <= 0`` (compiled).

    Parameters
    ----------
    nf : float
        normal force [N]
    pre : tuple of float
        :func:`creep_prepare` of the contact [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]

    Returns
    -------
    tuple of float
        as :func:`creep_force` [N, -, 1/m, m]
    """
    if nf <= 0.0:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return creep_force_prepared(nf, pre, speed, material)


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
def side_force(nf, cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed, material):
    """:func:`creep_force` for a loaded contact, zeros for ``nf <= 0`` (compiled kernel).

    Parameters
    ----------
    nf : float
        normal force [N]
    cx : float
        longitudinal curvature sum [1/m]
    ky : float
        lateral curvature sum, wheel + rail [1/m], convex positive
    px, py, pz : float
        contact point relative to the wheelset centre [m]
    nx, ny, nz : float
        unit contact normal, from the rail into the wheel [-]
    vy : float
        absolute lateral velocity of the wheelset centre [m/s]
    vz : float
        vertical velocity of the wheelset centre [m/s]
    wx, wy, wz : float
        angular velocity of the wheelset in the track frame [rad/s]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]

    Returns
    -------
    tuple of float
        as :func:`creep_force` [N, -, 1/m, m]
    """
    if nf <= 0.0:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return creep_force(nf, cx, ky, px, py, pz, nx, ny, nz, vy, vz, wx, wy, wz, speed, material)




@njit(cache=True)
def two_point_kernel(mode, geo, material, vy, z_rate, wx, wy, wz, cps, sps, speed, load_z,
                     load_mx, prev, out):
    """Contact forces where a wheel has a second contact point (compiled kernel).

    The points of both wheels share the load by the small rigid offset (dz, dphi) of
    :func:`exurail.mechanics.normal_force.share_load`, each with its own Hertz constant (from its
    curvatures), normal and tabulated gap; each point gets its own ellipse, creepages and Polach
    forces. The load shared is ``load_z, load_mx`` minus the friction forces' share (iterated with
    the creep forces, relaxed; ``multiplier``) or eq. 9's right-hand side with the last step's
    friction (``balance``). Fills ``out`` (per side the larger point as the primary, the other in
    ``N2``/``delta2``).

    Parameters
    ----------
    mode : int
        ``BALANCE`` or ``MULTIPLIER``
    geo : ndarray
        the geometry vector [SI units, :data:`~exurail.methods.constrained.GEOMETRY_KEYS`]
    material : ndarray
        material and friction vector [SI units]
    vy : float
        absolute lateral velocity [m/s]
    z_rate : float
        vertical velocity [m/s]
    wx, wy, wz : float
        angular velocity [rad/s]
    cps, sps : float
        cosine and sine of the yaw angle [-]
    speed : float
        forward speed V [m/s]
    load_z : float
        vertical force to be carried [N]
    load_mx : float
        roll moment to be carried [N m]
    prev : ndarray
        the previous step's friction terms [N] (balance) or forces per unit normal force [-]
        (multiplier)
    out : ndarray
        output [SI units, :data:`OUT_KEYS`]

    Returns
    -------
    int
        a status of :data:`STATUS`, or -1 if the sharing has no solution (the caller then falls
        back to one point per wheel, whose balance names the lift-off)

    References
    ----------
    J. Piotrowski & H. Chollet, Vehicle System Dynamics 43 (2005) 455-483 (multi-point contact).
    """
    young, nu = material[0], material[1]
    # the per-point arrays in one allocation (rows of w; nf the points' normal forces)
    w = np.zeros((12, 4))
    K, nzs, lev, gap, px, py, pz, ny = w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]
    dl, rr, ky, nf = w[8], w[9], w[10], w[11]
    sd = np.zeros(4, dtype=np.int64)
    npt = 0
    for side in range(2):
        sgn = 1.0 if side == 0 else -1.0
        b1 = 6 + 5 * side
        b2 = I_SECOND + 7 * side
        for k in range(2):
            if k == 0:
                r, d, cy, cz, kyy, g = geo[b1], geo[b1 + 1], geo[b1 + 2], geo[b1 + 3], \
                    geo[b1 + 4], 0.0
            else:
                if not (geo[b2 + 6] > 0.5 and geo[b2 + 5] < SHARE_GAP_MAX):
                    continue
                r, d, cy, cz, kyy, g = geo[b2], geo[b2 + 1], geo[b2 + 2], geo[b2 + 3], \
                    geo[b2 + 4], max(geo[b2 + 5], 0.0)
            kk, c, lv, ok = contact_point_terms(sgn, d, r, cy, cz, kyy, young, nu)
            if not ok:
                if k == 0:
                    return 5
                continue
            K[npt] = kk
            nzs[npt] = c
            lev[npt] = lv
            gap[npt] = g
            px[npt] = -cy * sps
            py[npt] = cy * cps
            pz[npt] = cz
            ny[npt] = -sgn * math.sin(d)
            dl[npt] = d
            rr[npt] = r
            ky[npt] = kyy
            sd[npt] = side
            npt += 1
    # per point the creepages, the ellipse's shape and the contact frame (they do not change
    # with the normal force; creep_prepare)
    pre = np.zeros((4, 15))
    for i in range(npt):
        pi = creep_prepare(math.cos(dl[i]) / rr[i], ky[i], px[i], py[i], pz[i], 0.0, ny[i],
                           nzs[i], vy, z_rate, wx, wy, wz, speed)
        for j in range(15):
            pre[i, j] = pi[j]
    fzf = 0.0
    mxf = 0.0
    if mode == MULTIPLIER and prev.size >= 6:
        # a start of the friction forces' vertical force and roll moment (a Jacobian's
        # perturbations start from the base point's converged values: the same fixed point)
        fzf, mxf = prev[4], prev[5]
    if mode == BALANCE:
        fz_s = -prev[1] - prev[3] - load_z
        mx_s = -(geo[8] * cps * prev[1] - geo[9] * prev[0]) \
            - (geo[13] * cps * prev[3] - geo[14] * prev[2]) - load_mx
    else:
        fz_s, mx_s = load_z, load_mx
    res = np.zeros((4, 12))
    tol = 1e-9 * (abs(load_z) + abs(load_mx) + 1.0)
    dz = 0.0
    dp = 0.0
    ra0 = ra1 = ga0 = ga1 = rb0 = rb1 = gb0 = gb1 = 0.0
    for it in range(60):
        # the load changes little between iterations: the sharing starts from the last offset
        if it == 0:
            st, dz, dp = share_load(fz_s - fzf, mx_s - mxf, K, nzs, lev, gap, npt, nf)
        else:
            st, dz, dp = share_load_from(fz_s - fzf, mx_s - mxf, K, nzs, lev, gap, npt, nf,
                                         dz, dp)
        if st != 0:
            return -1
        nfz = 0.0
        nmx = 0.0
        for i in range(npt):
            p_ = pre[i]
            rs = side_force_prepared(nf[i], (p_[0], p_[1], p_[2], p_[3], p_[4], p_[5], p_[6],
                                             p_[7], p_[8], p_[9], p_[10], p_[11], p_[12], p_[13],
                                             p_[14]), speed, material)
            for j in range(12):
                res[i, j] = rs[j]
            nfz += rs[11]
            nmx += py[i] * rs[11] - pz[i] * rs[10]
        if mode == BALANCE:
            break
        r0 = nfz - fzf
        r1 = nmx - mxf
        if abs(r0) + abs(r1) < tol:
            break
        # Anderson acceleration of the fixed point (fzf, mxf) = G(fzf, mxf) (depth 2: in two
        # unknowns the secant method, 3-5 iterations instead of 10); after 20 iterations the
        # plain relaxed iteration (the fallback that always contracted)
        if it == 0 or it >= 20:
            a = 1.0 if it < 2 else 0.5
            fzf_n = fzf + a * r0
            mxf_n = mxf + a * r1
        else:
            # columns: differences of the residuals (dr) and of G (dg) of the last iterations
            e00 = r0 - ra0
            e10 = r1 - ra1
            g00 = nfz - ga0
            g10 = nmx - ga1
            gam0 = 0.0
            gam1 = 0.0
            ok = False
            if it >= 2:
                e01 = ra0 - rb0
                e11 = ra1 - rb1
                g01 = ga0 - gb0
                g11 = ga1 - gb1
                det = e00 * e11 - e01 * e10
                if abs(det) > 1e-10 * (e00 * e00 + e10 * e10 + e01 * e01 + e11 * e11):
                    gam0 = (r0 * e11 - e01 * r1) / det
                    gam1 = (e00 * r1 - r0 * e10) / det
                    fzf_n = nfz - gam0 * g00 - gam1 * g01
                    mxf_n = nmx - gam0 * g10 - gam1 * g11
                    ok = True
            if not ok:
                dd = e00 * e00 + e10 * e10
                if dd > 0.0:
                    gam0 = (r0 * e00 + r1 * e10) / dd
                fzf_n = nfz - gam0 * g00
                mxf_n = nmx - gam0 * g10
        rb0, rb1, gb0, gb1 = ra0, ra1, ga0, ga1
        ra0, ra1, ga0, ga1 = r0, r1, nfz, nmx
        fzf = fzf_n
        mxf = mxf_n
    fx_t = 0.0
    fy_t = 0.0
    fz_t = 0.0
    mx_t = 0.0
    my_t = 0.0
    mz_t = 0.0
    for side in range(2):
        base = I_LEFT if side == 0 else I_RIGHT
        tail = I_TAIL + side * N_TAIL
        ip = -1
        i2 = -1
        for i in range(npt):
            if sd[i] == side:
                if ip < 0 or nf[i] > nf[ip]:
                    if ip >= 0:
                        i2 = ip
                    ip = i
                else:
                    i2 = i
        ntot = 0.0
        for i in range(npt):
            if sd[i] != side:
                continue
            fvx, fvy, fvz, fr_y, fr_z = res[i, 7], res[i, 8], res[i, 9], res[i, 10], res[i, 11]
            fx_t += fvx
            fy_t += fvy
            fz_t += fvz
            mx_t += py[i] * fvz - pz[i] * fvy
            my_t += pz[i] * fvx - px[i] * fvz
            mz_t += px[i] * fvy - py[i] * fvx
            out[base + 10] += fr_y
            out[base + 11] += fr_z
            if mode == MULTIPLIER:
                # the lateral force applied through this point (constraint_lateral_share)
                out[tail] += fr_y + constraint_lateral_share(nf[i], nzs[i], lev[i], geo[3],
                                                             geo[2])
            else:
                out[tail] += fvy
            out[tail + 1] += fvz
            out[tail + 5] += py[i] * fr_z - pz[i] * fr_y
            ntot += nf[i]
        if ntot <= 0.0:
            return -1       # a wheel unloaded: the 2x2 balance gives its signed normal force
        out[base] = nf[ip]
        out[base + 8] = dl[ip]
        out[base + 9] = rr[ip]
        out[base + 12] = py[ip]
        out[base + 13] = pz[ip]
        store_contact(out, base, res[ip, 0], res[ip, 1], res[ip, 2], res[ip, 3], res[ip, 4],
                      res[ip, 5], res[ip, 6])
        out[tail + 4] = ntot
        if i2 >= 0:
            out[tail + 2] = nf[i2]
            out[tail + 3] = dl[i2]
    out[0] = fx_t
    out[1] = fy_t
    out[2] = fz_t
    out[3] = mx_t
    out[4] = my_t
    out[5] = mz_t
    for k in range(N_OUT):
        if not math.isfinite(out[k]):
            return 7
    return 0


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
        :func:`creep_prepare` of the contact [SI units]
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]

    Returns
    -------
    tuple of float
        as :func:`creep_force` [N, -, 1/m, m]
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
        :func:`creep_prepare` of both contacts [SI units]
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
        :func:`creep_prepare` of both contacts [SI units]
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
        :func:`creep_prepare` of both contacts [SI units]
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

    Used where the fixed-point iteration of :func:`_contact_kernel_geo` does not converge or
    ends with a wheel that only the creep forces pull onto its rail: :func:`joint_continuation`
    from the frictionless balance. Its status 0 (a solution with
    the full creep forces) is returned as it is. Where the path ends before the full creep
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
        :func:`creep_prepare` of both contacts [SI units]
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


@njit(cache=True)
def wheelset_kernel(kind, table, params, material, y_rel, ga, vy_rel, vga, vy, yaw, yaw_rate,
                    spin_rate, speed, fext_z, mext_x, prev_fric, geo, out):
    """Forces on one wheelset with the normal forces of eq. 9 (the source study's method; compiled).

    See :func:`contact_kernel` (``mode`` = :data:`BALANCE`).

    Parameters
    ----------
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    table : ndarray
        the method's table [SI units of each column]
    params : ndarray
        the method's parameter vector [SI units]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]
    y_rel : float
        lateral position y' relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    vy_rel : float
        dy'/dt [m/s]
    vga : float
        dga/dt [m/s]
    vy : float
        absolute lateral velocity [m/s]
    yaw : float
        yaw angle [rad], positive about Z
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    fext_z : float
        vertical force of everything else on the wheelset, gravity included [N]
    mext_x : float
        roll moment of everything else about the centre of mass [N m]
    prev_fric : ndarray
        lateral friction force vectors of the previous step ``(Y_L, Z_L, Y_R, Z_R)`` [N]
    geo : ndarray
        work array of length ``N_GEOMETRY`` [SI units]
    out : ndarray
        output [SI units, :data:`OUT_KEYS`]

    Returns
    -------
    int
        a status of :data:`STATUS` (0 ok)
    """
    return contact_kernel(BALANCE, kind, table, params, material, y_rel, ga, vy_rel, vga, vy,
                          yaw, yaw_rate, spin_rate, speed, fext_z, mext_x, prev_fric, geo, out)


@njit(cache=True)
def contact_kernel(mode, kind, table, params, material, y_rel, ga, vy_rel, vga, vy, yaw,
                   yaw_rate, spin_rate, speed, load_z, load_mx, prev, geo, out):
    """Forces on one wheelset; fills ``out`` (layout :data:`OUT_KEYS`), returns a status (compiled).

    The normal forces, by ``mode``:

    :data:`BALANCE` (eq. 9)
        ``load_z, load_mx`` are the vertical force and roll moment of everything else on the
        wheelset (gravity included) and ``prev = (Y_L, Z_L, Y_R, Z_R)`` the lateral friction
        force vectors of the previous step, which enter the balance (no iteration). A normal
        force <= 0 gives status 12 / 13 (eq. 9 inadmissible); it is applied as it is (no creep
        force where it is <= 0).
    :data:`MULTIPLIER`
        ``load_z, load_mx`` are the vertical force and roll moment (about the centre of mass,
        track frame) that the contacts carry: the reactions of the z/roll geometry constraint,
        which contain the inertia of the prescribed motion and every force on the wheelset.
        The normal forces and the creep forces are solved together: the creep force of each
        side is written as ``N_s phi_s`` with ``phi_s`` its force per unit normal force, the
        2x2 balance ``sum (N_s (n_s + phi_s))_z = load_z``, ``sum (u_s x N_s (n_s + phi_s))_x =
        load_mx`` is solved for N, the creep forces recomputed at the new N, until N changes by
        less than 1e-9 of the load (``prev`` holds ``phi`` of the last step as the start). No
        lag, so a saturated flange contact (mu tan(delta) > 1) stays stable. Where this
        fixed-point iteration does not converge in 30 iterations (it contracts slowly, or
        cycles, where the creep forces make the 2x2 balance near singular) the equations are
        solved by :func:`joint_solve` (a safeguarded Newton continuation from the frictionless
        balance). A normal force <= 0 gives status 3 / 4 where the frictionless balance has it
        too (no creep force there; the output keeps the signed value, which the pre-step judges
        as lift-off on a 30 ms mean); where only the creep forces would pull a wheel onto its
        rail, or no solution with them exists, a friction clip (status 16 / 17,
        :func:`joint_solve`: the creep forces scaled down so that a solution exists; the output
        ``N_balance`` holds the full balance's signed normal force, :func:`full_balance`, which
        the lift-off mean reads; the run stops where clip steps fill at least half of the
        lift-off window).

    Parameters
    ----------
    mode : int
        ``BALANCE`` (0) or ``MULTIPLIER`` (1)
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    table : ndarray
        the method's table [SI units of each column]
    params : ndarray
        the method's parameter vector [SI units]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]
    y_rel : float
        lateral position y' relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    vy_rel : float
        dy'/dt [m/s]
    vga : float
        dga/dt [m/s]
    vy : float
        absolute lateral velocity [m/s]
    yaw : float
        yaw angle [rad], positive about Z
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    load_z : float
        vertical force [N] (see above)
    load_mx : float
        roll moment about the centre of mass [N m] (see above)
    prev : ndarray
        the previous step's friction vectors [N] (balance) or forces per unit normal force [-]
        (multiplier)
    geo : ndarray
        work array of length ``N_GEOMETRY`` [SI units]
    out : ndarray
        output [SI units, :data:`OUT_KEYS`]: forces [N] and moments [N m] on the wheelset about
        its centre of mass in the track frame, roll [rad], z [m], their rates, per side the
        contact quantities

    Returns
    -------
    int
        a status of :data:`STATUS` (0 ok)

    References
    ----------
    The source study's eq. 9 (balance); Hertz (Johnson 1985, ch. 4), Kalker (1990, Table E.3),
    Polach (VSD 33 suppl. 1999; Wear 258, 2005) per contact.
    """
    st = geometry_kernel(kind, table, params, y_rel, ga, geo)
    if st != 0:
        return st
    return contact_kernel_geo(mode, kind, params, material, vy_rel, vga, vy, yaw, yaw_rate,
                              spin_rate, speed, load_z, load_mx, prev, geo, out)


@njit(cache=True)
def contact_kernel_geo(mode, kind, params, material, vy_rel, vga, vy, yaw, yaw_rate, spin_rate,
                       speed, load_z, load_mx, prev, geo, out):
    """:func:`contact_kernel` after its geometry look-up, from a given geometry (compiled).

    The contact forces of :func:`_contact_kernel_geo` plus, for the conicity method, its flange
    springs (:func:`~exurail.methods.constrained.conicity_flange_force`): a lateral force on the
    wheelset at its centre of mass, ``-f_L + f_R`` along Y, added to ``Fy`` and to each wheel's
    ``force_Y`` (so ``Y_*_N`` include it) and stored in ``flange_left``, ``flange_right``. It
    has no vertical component and no roll or yaw moment (Cooperrider's model: the flange force
    acts on the wheelset's lateral coordinate), so the normal forces and the z/roll constraint
    do not see it. The wheels' positions relative to their rails come from the method's radii,
    ``u = (r - r0) / lambda`` (exact: ``r = r0 + lambda u`` by construction). Because the force
    is evaluated here, the element's finite-difference Jacobian (its y' column) contains its
    stiffness ``-k0`` wherever a flange is in contact.

    Parameters
    ----------
    mode : int
        ``BALANCE`` (0) or ``MULTIPLIER`` (1)
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    params : ndarray
        the method's parameter vector [SI units]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]
    vy_rel : float
        dy'/dt [m/s]
    vga : float
        dga/dt [m/s]
    vy : float
        absolute lateral velocity [m/s]
    yaw : float
        yaw angle [rad], positive about Z
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    load_z : float
        vertical force [N] (:func:`contact_kernel`)
    load_mx : float
        roll moment about the centre of mass [N m] (:func:`contact_kernel`)
    prev : ndarray
        the previous step's friction vectors [N] (balance) or forces per unit normal force [-]
        (multiplier), as :func:`_contact_kernel_geo`
    geo : ndarray
        the geometry of the wheelset's (y', ga) [SI units, ``GEOMETRY_KEYS``]
    out : ndarray
        output [SI units, :data:`OUT_KEYS`]

    Returns
    -------
    int
        a status of :data:`STATUS` (0 ok)
    """
    st = _contact_kernel_geo(mode, kind, params, material, vy_rel, vga, vy, yaw, yaw_rate,
                             spin_rate, speed, load_z, load_mx, prev, geo, out)
    if kind == CONICITY and params[12] > 0.5:
        fl, fr = conicity_flange_force(params, (geo[6] - params[0]) / params[2],
                                       (geo[11] - params[1]) / params[2])
        out[I_FLANGE] = fl
        out[I_FLANGE + 1] = fr
        if fl != 0.0 or fr != 0.0:
            out[1] += fr - fl
            out[I_TAIL] -= fl
            out[I_TAIL + N_TAIL] += fr
    return st


@njit(cache=True)
def _contact_kernel_geo(mode, kind, params, material, vy_rel, vga, vy, yaw, yaw_rate, spin_rate,
                        speed, load_z, load_mx, prev, geo, out):
    """:func:`contact_kernel` after its geometry look-up, from a given geometry, without the
    conicity method's flange springs (compiled).

    ``geo`` holds the geometry of (y', ga) (:func:`~exurail.methods.constrained.geometry_kernel`)
    and is only read. The geometry depends on y' and ga alone, so a Jacobian's yaw and rate
    perturbations reuse it.

    Parameters
    ----------
    mode : int
        ``BALANCE`` (0) or ``MULTIPLIER`` (1)
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY`` (0, 1, 2)
    params : ndarray
        the method's parameter vector [SI units]
    material : ndarray
        material and friction vector [SI units, :func:`material_vector`]
    vy_rel : float
        dy'/dt [m/s]
    vga : float
        dga/dt [m/s]
    vy : float
        absolute lateral velocity [m/s]
    yaw : float
        yaw angle [rad], positive about Z
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    load_z : float
        vertical force [N] (:func:`contact_kernel`)
    load_mx : float
        roll moment about the centre of mass [N m] (:func:`contact_kernel`)
    prev : ndarray
        the previous step's friction vectors [N] (balance) or forces per unit normal force [-]
        (multiplier); with multiplier normal forces two more entries, if present, start the
        two-point iteration: the friction forces' vertical force [N] and roll moment [N m]
    geo : ndarray
        the geometry of the wheelset's (y', ga) [SI units, ``GEOMETRY_KEYS``]
    out : ndarray
        output [SI units, :data:`OUT_KEYS`]

    Returns
    -------
    int
        a status of :data:`STATUS` (0 ok)
    """
    roll, z = geo[0], geo[1]
    roll_rate = geo[2] * vy_rel + geo[4] * vga
    z_rate = geo[3] * vy_rel + geo[5] * vga
    for k in range(N_OUT):
        out[k] = 0.0
    out[6] = roll
    out[7] = z
    out[8] = roll_rate
    out[9] = z_rate
    cps, sps = math.cos(yaw), math.sin(yaw)
    # contact points (yaw applied to the zero-yaw geometry) and normals
    ulx, uly, ulz = -geo[8] * sps, geo[8] * cps, geo[9]
    urx, ury, urz = -geo[13] * sps, geo[13] * cps, geo[14]
    dl, dr = geo[7], geo[12]
    nly, nlz = -math.sin(dl), math.cos(dl)
    nry, nrz = math.sin(dr), math.cos(dr)
    wx, wy, wz = angular_velocity(yaw, roll, spin_rate, roll_rate, yaw_rate)
    kyl, kyr = geo[10], geo[15]
    if not (kyl > 0.0 and kyr > 0.0):
        return 5
    if not (math.isfinite(load_z) and math.isfinite(load_mx)):
        return 7
    if (geo[I_SECOND + 6] > 0.5 and geo[I_SECOND + 5] < SHARE_GAP_MAX) or \
            (geo[I_SECOND + 13] > 0.5 and geo[I_SECOND + 12] < SHARE_GAP_MAX):
        st2 = two_point_kernel(mode, geo, material, vy, z_rate, wx, wy, wz, cps, sps, speed,
                               load_z, load_mx, prev, out)
        if st2 >= 0:
            return st2
        for k in range(10, N_OUT):      # the sharing failed: fall back to one point per wheel
            out[k] = 0.0
    # roll levers of the normals, (u x n)_x = u_y n_z - u_z n_y
    ml = uly * nlz - ulz * nly
    mr = ury * nrz - urz * nry
    status = 0
    f_l = 0.0
    f_r = 0.0
    if mode == BALANCE:
        r1 = -prev[1] - prev[3] - load_z
        r2 = -(uly * prev[1] - ulz * prev[0]) - (ury * prev[3] - urz * prev[2]) - load_mx
        f_l, f_r, ok = solve_2x2(nlz, nrz, ml, mr, r1, r2)
        if not ok:
            return 6
        if f_l <= 0.0:
            status = 12
        elif f_r <= 0.0:
            status = 13
        res_l = side_force(f_l, longitudinal_curvature(kind, params, dl, geo[6], 0), kyl, ulx, uly, ulz, 0.0, nly, nlz, vy,
                           z_rate, wx, wy, wz, speed, material)
        res_r = side_force(f_r, longitudinal_curvature(kind, params, dr, geo[11], 1), kyr, urx, ury, urz, 0.0, nry, nrz, vy,
                           z_rate, wx, wy, wz, speed, material)
    else:
        # friction per unit normal force (track Y, Z) of each side, started from the last step
        ply, plz, pry, prz = prev[0], prev[1], prev[2], prev[3]
        tol = 1e-9 * (abs(load_z) + abs(load_mx) + 1.0)
        res_l = side_force(0.0, 1.0, 1.0, ulx, uly, ulz, 0.0, nly, nlz, vy, z_rate, wx, wy, wz,
                           speed, material)
        res_r = res_l
        # the creepages, the ellipse's shape and the contact frames do not change with N
        pre_l = creep_prepare(longitudinal_curvature(kind, params, dl, geo[6], 0), kyl, ulx, uly,
                              ulz, 0.0, nly, nlz, vy, z_rate, wx, wy, wz, speed)
        pre_r = creep_prepare(longitudinal_curvature(kind, params, dr, geo[11], 1), kyr, urx, ury,
                              urz, 0.0, nry, nrz, vy, z_rate, wx, wy, wz, speed)
        jam = 0          # 16 / 17: a friction clip (joint_solve)
        full_l, full_r = 0.0, 0.0     # a clip's signed normal forces of the full balance
        for it in range(30):
            a11 = nlz + plz
            a12 = nrz + prz
            a21 = uly * a11 - ulz * (nly + ply)
            a22 = ury * a12 - urz * (nry + pry)
            n_l, n_r, ok = solve_2x2(a11, a12, a21, a22, load_z, load_mx)
            if not ok:
                return 6
            res_l = side_force_prepared(n_l, pre_l, speed, material)
            res_r = side_force_prepared(n_r, pre_r, speed, material)
            change = abs(n_l - f_l) + abs(n_r - f_r)     # before f takes the new values
            f_l, f_r = n_l, n_r
            if change < tol:
                break
            if it == 29 and change > 1e-6 * (abs(load_z) + 1.0):
                # the fixed point did not converge (it contracts slowly or cycles where the
                # creep forces turn the 2x2 balance near singular, or has no fixed point):
                # the safeguarded Newton continuation in the friction (joint_continuation)
                jam, s_j, f_l, f_r = joint_solve(load_z, load_mx, nlz, nrz, ml, mr, uly, ulz,
                                                 ury, urz, pre_l, pre_r, speed, material)
                if jam == 6:
                    return 6
                if jam != 0:
                    # no converged balance with the full creep forces: the one they demand at
                    # the clip's state (for the lift-off mean, out N_balance)
                    full_l, full_r = full_balance(f_l, f_r, load_z, load_mx, nlz, nrz, ml,
                                                  mr, uly, ulz, ury, urz, pre_l, pre_r,
                                                  speed, material)
                res_l = scaled_side_force(f_l, s_j, pre_l, speed, material)
                res_r = scaled_side_force(f_r, s_j, pre_r, speed, material)
                break
            # a wheel the constraint pulls onto its rail (n <= 0) has no creep force
            # (side_force): its normal force alone carries its share, so that the forces
            # reported (Q, N) add up to what the constraint applied
            if f_l > 0.0:
                ply, plz = res_l[10] / f_l, res_l[11] / f_l
            else:
                ply, plz = 0.0, 0.0
            if f_r > 0.0:
                pry, prz = res_r[10] / f_r, res_r[11] / f_r
            else:
                pry, prz = 0.0, 0.0
        if jam == 0 and (f_l <= 0.0 or f_r <= 0.0):
            # a wheel pulled onto its rail: a lift-off (3 / 4, signed) only if it is so without
            # friction too; where only the creep forces pull it, a friction clip (16 / 17)
            n0l, n0r, ok0 = solve_2x2(nlz, nrz, ml, mr, load_z, load_mx)
            if ok0 and n0l > 0.0 and n0r > 0.0:
                full_l, full_r = f_l, f_r    # the converged balance with the full creep forces
                jam, s_j, f_l, f_r = joint_solve(load_z, load_mx, nlz, nrz, ml, mr, uly, ulz,
                                                 ury, urz, pre_l, pre_r, speed, material)
                res_l = scaled_side_force(f_l, s_j, pre_l, speed, material)
                res_r = scaled_side_force(f_r, s_j, pre_r, speed, material)
        if f_l <= 0.0:
            status = 3
        elif f_r <= 0.0:
            status = 4
        if jam != 0:
            status = jam
    fx_t = 0.0
    fy_t = 0.0
    fz_t = 0.0
    mx_t = 0.0
    my_t = 0.0
    mz_t = 0.0
    for side in range(2):
        if side == 0:
            ux, uy, uz, nf, base, tail, res, delta = ulx, uly, ulz, f_l, I_LEFT, I_TAIL, res_l, dl
            r = geo[6]
        else:
            ux, uy, uz, nf, base, tail, res, delta = urx, ury, urz, f_r, I_RIGHT, I_TAIL + N_TAIL, \
                res_r, dr
            r = geo[11]
        (fx, fy, xi_x, xi_y, phi, a, b, fvx, fvy, fvz, fr_y, fr_z) = res
        out[base + 8] = delta
        out[base + 9] = r
        out[base + 12] = uy
        out[base + 13] = uz
        # the normal force the constraint applies, negative for the instants where it pulls the
        # wheel onto its rail (an impact's rendering by the integrator; no creep force there):
        # so that the outputs' impulses are those that act on the wheelset
        out[base] = nf
        out[tail + 4] = nf
        if nf <= 0.0:
            ny_s = -math.sin(delta) if side == 0 else math.sin(delta)
            nz_s = math.cos(delta)
            fy_t += nf * ny_s
            fz_t += nf * nz_s
            mx_t += uy * nf * nz_s - uz * nf * ny_s
            my_t += -ux * nf * nz_s
            mz_t += ux * nf * ny_s
            out[tail] = nf * ny_s
            out[tail + 1] = nf * nz_s
        else:
            fx_t += fvx
            fy_t += fvy
            fz_t += fvz
            mx_t += uy * fvz - uz * fvy
            my_t += uz * fvx - ux * fvz
            mz_t += ux * fvy - uy * fvx
            store_contact(out, base, fx, fy, xi_x, xi_y, phi, a, b)
            out[base + 10] = fr_y                    # friction force, track Y
            out[base + 11] = fr_z                    # friction force, track Z
            out[tail] = fvy                          # all contact forces on the wheel, track Y
            out[tail + 1] = fvz                      # ... and Z
            out[tail + 5] = uy * fr_z - uz * fr_y
        if mode == MULTIPLIER:
            # the lateral force the element applies through this wheel: its friction force's
            # plus its share of the z/roll constraint's (constraint_lateral_share)
            lever = ml if side == 0 else mr
            nz_s = nlz if side == 0 else nrz
            fr_lat = fr_y if nf > 0.0 else 0.0
            out[tail] = fr_lat + constraint_lateral_share(nf, nz_s, lever, geo[3], geo[2])
    if status == 16 or status == 17:
        # a friction clip: N_balance (what the lift-off mean reads) is the full balance's
        # signed normal force, not the clip's, so that lift-off judges the creep law's pull
        out[I_TAIL + 4] = full_l
        out[I_TAIL + N_TAIL + 4] = full_r
    out[0] = fx_t
    out[1] = fy_t
    out[2] = fz_t
    out[3] = mx_t
    out[4] = my_t
    out[5] = mz_t
    for k in range(N_OUT):
        if not math.isfinite(out[k]):
            return 7
    return status


@njit(cache=True)
def many_wheelsets(kind, table, params, material, states, prev_fric, out, status):
    """:func:`wheelset_kernel` over several wheelsets in one call (compiled kernel).

    Parameters
    ----------
    kind : int
        ``LUT``, ``EXPFIT`` or ``CONICITY``
    table : ndarray
        the method's table [SI units of each column]
    params : ndarray
        the method's parameter vector [SI units]
    material : ndarray
        material and friction vector [SI units]
    states : ndarray
        ``states[k] = (y_rel, ga, vy_rel, vga, vy, yaw, yaw_rate, spin_rate, speed, fext_z,
        mext_x)`` [SI units: m, m, m/s, m/s, m/s, rad, rad/s, rad/s, m/s, N, N m]
    prev_fric : ndarray
        per wheelset the previous step's friction vectors [N]
    out : ndarray
        per wheelset the output vector [SI units, :data:`OUT_KEYS`]
    status : ndarray of int
        per wheelset the status
    """
    geo = np.empty(N_GEOMETRY)
    for k in range(states.shape[0]):
        s = states[k]
        status[k] = wheelset_kernel(kind, table, params, material, s[0], s[1], s[2], s[3], s[4],
                                    s[5], s[6], s[7], s[8], s[9], s[10], prev_fric[k], geo, out[k])
