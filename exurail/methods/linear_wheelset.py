"""The quasi-linear wheelset on lateral and yaw restraints: its matrices and the large-creep
closed form of its critical speed (issue 13, deliverable 1).

:class:`LinearWheelset` assembles ``M q_tt + (C/V + C_s + G) q_t + K q = 0`` in ``q = (y, psi)``
from its coefficients (the model, its terms and how a contact method's geometry gives them are
described in :mod:`exurail.methods.stability`;
:func:`~exurail.methods.quasi_linear.linear_model_of_method` builds one from a method); its
eigen-analysis is that of :class:`~exurail.methods.eigen_analysis.SecondOrderSystem`.
:func:`large_creep_critical_speed` is the closed form of the same model without spin and
gravitational stiffness as the creep coefficients grow without bound; :func:`with_conicity`
the same model with another conicity. Pure (numpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from .eigen_analysis import SecondOrderSystem, forward_speed


@dataclass(frozen=True)
class LinearWheelset(SecondOrderSystem):
    """The quasi-linear wheelset on lateral and yaw restraints (:mod:`exurail.methods.stability`).

    Coordinates ``q = (y, psi)``: ``y`` lateral [m], positive to the left; ``psi`` yaw [rad],
    positive nose to the left. Creep coefficients per wheel. Built by
    :func:`linear_model_of_method` from a contact method, or directly for a cone.

    Parameters
    ----------
    mass : float
        wheelset mass m [kg], > 0
    inertia_yaw : float
        yaw moment of inertia I_z [kg m^2], > 0
    f11 : float
        longitudinal creep coefficient per wheel, ``G a b C11`` [N], > 0
    f22 : float
        lateral creep coefficient per wheel, ``G a b C22`` [N], > 0
    conicity : float
        (equivalent) conicity lambda [-], >= 0
    r0 : float
        nominal rolling radius [m], > 0
    b0 : float
        lateral semi-spacing of the nominal contact points [m], > 0
    ky : float
        lateral restraint stiffness to ground [N/m], >= 0
    kpsi : float
        yaw restraint stiffness to ground [N m/rad], >= 0
    cy : float
        lateral restraint damping [N s/m], >= 0
    cpsi : float
        yaw restraint damping [N m s/rad], >= 0
    gravitational_stiffness : float
        k_g, the lateral stiffness of the normal forces' resultant [N/m] (finite; may be negative)
    roll_slope : float
        rho, the describing slope of the constrained roll ``roll(y')`` [rad/m] (finite)
    inertia_roll : float
        roll moment of inertia I_x [kg m^2], >= 0 (enters as ``I_x rho^2``)
    inertia_spin : float
        spin moment of inertia I_spin [kg m^2], >= 0 (the gyroscopic coupling)
    roll_rate : bool
        keep the ``r0 rho y_t / V`` term of the lateral creepage
    f23 : float
        Kalker's lateral-spin coefficient per wheel, ``G (ab)^1.5 C23`` [N m] (0: no spin)
    spin_slope : float
        describing slope of the cone spin ``sin(d_R)/r_R - sin(d_L)/r_L`` over y' [1/m^2]
    info : dict
        how the model was derived (amplitude, Hertz ellipse, Kalker's coefficients, ...); not
        compared

    Raises
    ------
    InputError
        if a parameter is out of the ranges above

    References
    ----------
    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).

    K. Knothe, F. Böhm, History of stability of railway and road vehicles, *Vehicle System
    Dynamics* 31 (1999) 283-323.

    S. Iwnicki (ed.), *Handbook of Railway Vehicle Dynamics*, CRC Press, Boca Raton, 2006.
    """

    mass: float
    inertia_yaw: float
    f11: float
    f22: float
    conicity: float
    r0: float
    b0: float
    ky: float = 0.0
    kpsi: float = 0.0
    cy: float = 0.0
    cpsi: float = 0.0
    gravitational_stiffness: float = 0.0     #: k_g [N/m]
    roll_slope: float = 0.0                  #: rho = droll/dy' (describing slope) [rad/m]
    inertia_roll: float = 0.0
    inertia_spin: float = 0.0
    roll_rate: bool = True                   #: the r0 rho y_t / V term of the lateral creepage
    f23: float = 0.0                         #: Kalker's spin coefficient G (ab)^1.5 C23 [N m]
    spin_slope: float = 0.0                  #: slope of sin(d_R)/r_R - sin(d_L)/r_L [1/m^2]
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        for k in ("mass", "inertia_yaw", "f11", "f22", "r0", "b0"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"linear wheelset: {k} = {v!r} must be a positive number")
        for k in ("conicity", "ky", "kpsi", "cy", "cpsi", "inertia_roll", "inertia_spin"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"linear wheelset: {k} = {v!r} must be a number >= 0")
        for k in ("gravitational_stiffness", "roll_slope"):
            if not math.isfinite(getattr(self, k)):
                raise InputError(f"linear wheelset: {k} = {getattr(self, k)!r} must be finite")

    @property
    def sigma(self) -> float:
        """The roll coefficient sigma of ``roll = sigma lambda y' / b0`` (0 without conicity)."""
        return self.roll_slope * self.b0 / self.conicity if self.conicity > 0 else 0.0

    def matrices(self, speed: float):
        """The matrices ``(M, D, K)`` of ``M q_tt + D q_t + K q = 0`` at a speed.

        ``D`` is the creep damping over ``V`` plus the restraint dampers plus the gyroscopic term
        (and the spin creepage's yaw-rate term); ``K`` the restraints, the gravitational stiffness,
        the creep coupling and the spin creepage's lateral stiffness ``f23 * spin_slope``.

        Parameters
        ----------
        speed : float
            forward speed V [m/s], > 0

        Returns
        -------
        M : ndarray
            mass matrix, 2 x 2 [kg, kg m^2]
        D : ndarray
            damping matrix, 2 x 2 [N s/m, N s, N m s/rad]
        K : ndarray
            stiffness matrix, 2 x 2 [N/m, N, N m/rad]

        Raises
        ------
        InputError
            if ``speed`` is not a positive number
        """
        v = forward_speed(speed)
        rho = self.roll_slope
        M = np.diag([self.mass + self.inertia_roll * rho * rho, self.inertia_yaw])
        roll_term = 1.0 + (self.r0 * rho if self.roll_rate else 0.0)
        gyro = self.inertia_spin * v / self.r0 * rho
        C, Kc = wheelset_creep_matrices(self.f11, self.f22, self.conicity, self.r0, self.b0, v,
                                        lateral_rate=roll_term)
        D = C + np.array([[self.cy, -gyro], [gyro, self.cpsi]])
        K = Kc + np.array([[self.ky + self.gravitational_stiffness, 0.0], [0.0, self.kpsi]])
        # lateral spin force -f23 (phi_L + phi_R), phi = (omega . n) / V: the cone spin
        # (sin d_R / r_R - sin d_L / r_L) and the yaw rate 2 psi_t / V
        K[0, 0] += self.f23 * self.spin_slope
        D[0, 1] += 2.0 * self.f23 / v
        return M, D, K


def wheelset_creep_matrices(f11, f22, conicity, r0, b0, speed, lateral_rate=1.0):
    """The linear creep forces of one wheelset as damping and stiffness in its own ``(y, psi)``.

    Two wheels, linear creep without spin: the lateral creep force
    ``-2 f22 (lateral_rate y_t / V - psi)`` and the yaw creep moment
    ``-2 f11 b0 (b0 psi_t / V + lambda y / r0)`` (the longitudinal creepages of the rolling-radius
    difference ``2 lambda y`` and of the yaw rate), written as ``-C q_t - K q``. Shared by
    :class:`LinearWheelset` and :class:`~exurail.methods.rigid_bogie.RigidBogie` (which carries
    each of its wheelsets' matrices to the frame).

    Parameters
    ----------
    f11 : float
        longitudinal creep coefficient per wheel [N]
    f22 : float
        lateral creep coefficient per wheel [N]
    conicity : float
        (equivalent) conicity lambda [-]
    r0 : float
        nominal rolling radius [m]
    b0 : float
        lateral semi-spacing of the contact points [m]
    speed : float
        forward speed V [m/s], > 0 (not checked here: the callers pass
        :func:`~exurail.methods.eigen_analysis.forward_speed`'s)
    lateral_rate : float
        factor on ``y_t / V`` in the lateral creepage [-] (``1 + r0 rho`` with the roll rate)

    Returns
    -------
    C : ndarray
        creep damping, 2 x 2 [N s/m, N m s/rad]
    K : ndarray
        creep stiffness, 2 x 2 [N, N] (``K[0, 1] = -2 f22``, ``K[1, 0] = 2 f11 b0 lambda / r0``)

    References
    ----------
    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).
    """
    C = np.array([[2.0 * f22 * lateral_rate / speed, 0.0], [0.0, 2.0 * f11 * b0 ** 2 / speed]])
    K = np.array([[0.0, -2.0 * f22], [2.0 * f11 * b0 * conicity / r0, 0.0]])
    return C, K


def check_closed_form_inputs(conicity, r0, b0) -> None:
    """Refuse inputs without a kinematic oscillation, for the large-creep closed forms.

    Parameters
    ----------
    conicity : float
        conicity lambda [-], must be > 0
    r0 : float
        nominal rolling radius [m], must be > 0
    b0 : float
        lateral semi-spacing of the contact points [m], must be > 0

    Raises
    ------
    InputError
        if any of the three is not positive
    """
    if not (conicity > 0 and r0 > 0 and b0 > 0):
        raise InputError(f"conicity = {conicity!r}, r0 = {r0!r} m, b0 = {b0!r} m: the closed "
                         "form needs all three positive (a conicity of 0 has no kinematic "
                         "oscillation)")


def large_creep_critical_speed(mass, inertia_yaw, ky, kpsi, conicity, r0, b0, gamma) -> float:
    """Critical speed of the restrained wheelset in the large-creep limit.

    ``V_c^2 = (r0 b0 / lambda) (gamma k_psi + b0^2 k_y) / (gamma I_z + b0^2 m)``: the two-degree-
    of-freedom wheelset ``m y_tt + 2 f22 (y_t / V - psi) + k_y y = 0``,
    ``I_z psi_tt + 2 f11 b0 (b0 psi_t / V + lambda y / r0) + k_psi psi = 0`` as the creep
    coefficients grow without bound at a fixed ratio gamma (no spin, no gravitational stiffness).

    Parameters
    ----------
    mass : float
        wheelset mass m [kg]
    inertia_yaw : float
        yaw moment of inertia I_z [kg m^2]
    ky : float
        lateral stiffness to ground [N/m]
    kpsi : float
        yaw stiffness to ground [N m/rad]
    conicity : float
        conicity lambda [-], > 0
    r0 : float
        nominal rolling radius [m]
    b0 : float
        lateral semi-spacing of the contact points [m]
    gamma : float
        creep coefficient ratio ``f22 / f11`` [-]

    Returns
    -------
    float
        the critical speed V_c [m/s]

    References
    ----------
    The closed form as derived in MODEL.md §19 for the restrained-wheelset model of
    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).
    """
    check_closed_form_inputs(conicity, r0, b0)
    return math.sqrt(r0 * b0 / conicity * (gamma * kpsi + b0 ** 2 * ky)
                     / (gamma * inertia_yaw + b0 ** 2 * mass))


def with_conicity(model: LinearWheelset, conicity: float) -> LinearWheelset:
    """The same model with another conicity (for a root locus over lambda_e).

    Parameters
    ----------
    model : LinearWheelset
        the linear model
    conicity : float
        the conicity to use instead [-]

    Returns
    -------
    LinearWheelset
        a copy with ``conicity`` replaced (the other coefficients, ``info`` included, unchanged)

    Notes
    -----
    Only lambda changes: the roll slope ``rho``, the gravitational stiffness ``k_g`` and the
    cone spin's slope stay those of the model's own amplitude, although on a real profile they
    vary with lambda_e (a cone's rho is ``sigma lambda / b0``); the root locus and the map over
    conicity are therefore sensitivities to lambda alone, not models of other profiles (their
    figures say so; review of 2026-12-16).
    """
    return replace(model, conicity=float(conicity))
