"""One contact's creep forces: the material vector, creepages, Hertz ellipse, Kalker, Polach.

:func:`creep_force` takes a contact point (position, normal, curvatures) of a wheelset with its
velocities to the tangential forces of the creep law (Polach's, or Kalker's linear theory),
split into the part that does not depend on the normal force (:func:`creep_prepare`, computed
once where the normal force is iterated) and the rest (:func:`creep_force_prepared`); the
``side_*`` variants give zeros for an unloaded contact. :func:`material_vector` packs the
material and friction parameters the kernels read; :func:`angular_velocity` is the wheelset's
angular velocity in the track frame. Re-exported by :mod:`exurail.methods.contact_forces`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from ..mechanics.creepage import contact_frame, creepage_kernel
from ..mechanics.hertz import ellipse_scale, ellipse_shape
from ..mechanics.kalker import creep_coefficients, kalker_linear_kernel
from ..mechanics.polach import polach_kernel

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
    joint normal/creep iterations of :func:`~exurail.methods.contact_forces.contact_kernel_geo` and
    :func:`~exurail.methods.two_point_contact.two_point_kernel`)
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

