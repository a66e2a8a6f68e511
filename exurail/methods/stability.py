"""Linear critical speed of a wheelset on lateral and yaw springs (issue 13, deliverable 1).

The quasi-linearised wheelset, coordinates ``q = (y, psi)``, state ``(y, psi, y_t, psi_t)``:

    M q_tt + (C/V + C_s + G) q_t + K q = 0

    M   = diag(m + I_x rho^2, I_z)
    C   = diag(2 f22 (1 + r0 rho), 2 f11 b0^2)                 (creep damping, / V)
    C_s = diag(c_y, c_psi)                                    (suspension dampers)
    G   = I_spin (V / r0) rho [[0, -1], [1, 0]]                 (gyroscopic, roll rate x spin)
    K   = [[k_y + k_g, -2 f22], [2 f11 b0 lambda / r0, k_psi]]

with, per wheel, Kalker's linear creep coefficients ``f11 = G a b C11``, ``f22 = G a b C22``
(the Hertz ellipses the contact method uses at y' = 0: its curvatures there, the load ``W``
(weight plus axle load) of the centred wheelset shared among its contact points as the
non-linear method shares it, ``W / (2 cos delta(0))`` per wheel with one point each, summed
over a wheel's points where the LUT has a loaded second point (:func:`centre_contact_points`;
review of 2026-12-16); :mod:`exurail.mechanics.hertz`, :mod:`exurail.mechanics.kalker`). The contact is linearised at an
amplitude ``A`` of the lateral motion (default 3 mm, EN 15302 / UIC 518 practice), each
non-linear function of the method's own geometry at ``ga = 0`` replaced by its describing
(first-harmonic) slope at that amplitude, never by its tangent at y' = 0:

* ``lambda = lambda_e(A)``: the equivalent conicity of the method's ``r_L - r_R`` (Klingel,
  :func:`exurail.geometry.conicity.equivalent_conicity`; a cone returns its lambda);
* ``k_g``: the gravitational stiffness, the harmonic slope of ``W dz/dy'`` (by virtual work the
  lateral resultant of the normal forces of a constrained method is ``-W dz/dy'``: the slope of
  the contact angles enters here);
* ``rho``: the harmonic slope of the wheelset roll ``roll(y')``. **The lateral-creepage roll-rate
  term**: the contact point lies ``r0`` below the axle, so the roll rate ``rho y_t`` adds
  ``r0 rho y_t / V`` to the lateral creepage; for a method that rolls the wheelset by
  ``sigma Delta r / (2 b0)`` (``rho = sigma lambda / b0``) this is issue 13's
  ``sigma r0 lambda / b0`` on the ``y_t / V`` term. It is linearised (``roll_rate=False`` drops
  it). The roll inertia ``I_x rho^2`` (the constrained roll follows y) and the gyroscopic
  coupling of that roll rate with the spin ``V / r0`` are kept; both vanish with ``rho``.

* the spin creepage, with Kalker's linear ``f23 = G (ab)^1.5 C23`` (``spin=False`` drops it):
  the lateral spin force ``-f23 (phi_L + phi_R)`` with ``phi = (omega . n) / V``, i.e. the cone
  spin ``sin(d_R)/r_R - sin(d_L)/r_L`` (its describing slope at A, a negative lateral stiffness
  where the contact angles grow outwards; zero at a contact angle of 0) and the yaw rate
  ``2 psi_t / V`` (about 0.1 % of the lateral force at 5 Hz and 48 m/s). exurail's Polach law
  (like Polach's) scales the spin force by ``|s_yC| / s_C``, which no linear model has, and
  applies no spin moment; neither is the spin moment (f33) here.

**Two contact points at y' = 0** (review of 2026-12-16; the LUT of new S1002 on 60E1 1/40 has a
second point at a gap of 8.5 um that carries 15.6 of 54.5 kN in the Manchester vehicle): the
creep coefficients f11, f22, f23 are summed over every loaded point (above); the other
quantities stay as they are, and why: ``k_g`` and ``rho`` are the describing slopes of the
table's z(y') and roll(y'), which in the LUT's two-point band are already the quasi-elastic
values of the shared load (virtual-work consistent, MODEL.md §12; at the table's nominal load);
``lambda_e`` is the equivalent conicity of the primary points' rolling-radius difference, the
quantity EN 15302 defines and the one the issue's numbers (0.177 at 3 mm) are; the cone spin is
that of the primary points. Measured once (Manchester vehicle load, points shared as here at each
y', radii and spins weighted by each point's f11 resp. f23): the weighted Delta r changes
lambda_e(3 mm) by -0.27 % for new S1002 (second points at |y'| <= 0.46 mm and from 4.6 mm) and
by +3.05 % for worn S1002 (whose centre has one point per wheel, so its f11, f22 are unchanged,
but which has second points at 2.5 <= |y'| <= 3.4 mm, where a 3 mm oscillation spends its
peaks); the spin slope by -0.32 % (new) and -5.2 % (worn).
Not done: a worn V_c with the weighted Delta r would lie about 1.5 % lower (V_c ~ lambda^-1/2).

Not linearised (small for the cases here): the tilt of the contact plane (cos delta0 >= 0.996
on the tread); the variation of the normal forces and ellipses during the oscillation (second
order); Polach's combined-creepage coefficient ``c_jj`` (which makes the simulated creep forces
non-linear even at small creepage: ``validation/critical_speed`` measures its effect on the
Exudyn runs).

The critical speed is where the real part of the least damped oscillatory eigenvalue (the
kinematic mode) crosses zero from below, found by ``brentq`` in the first bracket of a speed
scan (the scan only brackets; the root is refined to 1e-6 m/s). Without any lateral or yaw
restoring force (a free wheelset without gravitational stiffness) it is unstable at every speed:
the answer is 0 with a note. This module is pure (numpy, scipy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError

#: default amplitude of the quasi-linearisation [m] (EN 15302: lambda_e at 3 mm)
DEFAULT_AMPLITUDE = 0.003
#: the amplitudes of the curve over A [m]
CURVE_AMPLITUDES = tuple(np.round(np.arange(1.0, 5.01, 0.5), 3) * 1e-3)


class _Eigen:
    """Eigen-analysis of ``M q_tt + D q_t + K q = 0`` with ``matrices(V) -> (M, D, K)``."""

    def state_matrix(self, speed: float) -> np.ndarray:
        """The first-order matrix of the state ``(q, q_t)``."""
        M, D, K = self.matrices(speed)
        n = M.shape[0]
        Mi = np.linalg.inv(M)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ D]])

    def eigenvalues(self, speed: float) -> np.ndarray:
        """The eigenvalues [1/s], sorted by decreasing real part."""
        ev = np.linalg.eigvals(self.state_matrix(speed))
        return ev[np.argsort(-ev.real)]

    def kinematic_eigenvalue(self, speed: float) -> complex:
        """The least damped oscillatory eigenvalue (imaginary part > 0); the eigenvalue of
        largest real part if none oscillates."""
        ev = self.eigenvalues(speed)
        osc = ev[ev.imag > 1e-9 * max(1.0, float(np.max(np.abs(ev))))]
        return complex(osc[0] if osc.size else ev[0])

    def damping_ratio(self, speed: float) -> float:
        """``-Re / |lambda|`` of :meth:`kinematic_eigenvalue` (positive: decaying)."""
        lam = self.kinematic_eigenvalue(speed)
        return -lam.real / abs(lam) if abs(lam) > 0 else 0.0


@dataclass(frozen=True)
class LinearWheelset(_Eigen):
    """The quasi-linear wheelset on lateral and yaw restraints (the module docstring's model).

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
        v = float(speed)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"speed = {speed!r} m/s must be positive")
        rho = self.roll_slope
        M = np.diag([self.mass + self.inertia_roll * rho * rho, self.inertia_yaw])
        roll_term = 1.0 + (self.r0 * rho if self.roll_rate else 0.0)
        gyro = self.inertia_spin * v / self.r0 * rho
        D = np.array([[self.cy + 2.0 * self.f22 * roll_term / v, -gyro],
                      [gyro, self.cpsi + 2.0 * self.f11 * self.b0 ** 2 / v]])
        K = np.array([[self.ky + self.gravitational_stiffness, -2.0 * self.f22],
                      [2.0 * self.f11 * self.b0 * self.conicity / self.r0, self.kpsi]])
        # lateral spin force -f23 (phi_L + phi_R), phi = (omega . n) / V: the cone spin
        # (sin d_R / r_R - sin d_L / r_L) and the yaw rate 2 psi_t / V
        K[0, 0] += self.f23 * self.spin_slope
        D[0, 1] += 2.0 * self.f23 / v
        return M, D, K



@dataclass(frozen=True)
class RigidBogie(_Eigen):
    """Two conical wheelsets in a rigid frame on lateral and yaw springs to ground (MODEL.md §19).

    Semi-wheelbase ``a``, linear creep, no spin, no gravitational stiffness; with the wheelsets at
    ``y_i = y + x_i psi``, ``x_i = +-a``::

        M y_tt + 4 f22 (y_t / V - psi) + k_y y = 0
        J psi_tt + 4 (f11 b0^2 + f22 a^2) psi_t / V + 4 f11 b0 lambda y / r0 + k_psi psi = 0

    Parameters
    ----------
    mass : float
        M = m_frame + 2 m_ws [kg]
    inertia_yaw : float
        J = I_frame + 2 I_ws + 2 m_ws a^2 [kg m^2]
    f11 : float
        longitudinal creep coefficient per wheel [N]
    f22 : float
        lateral creep coefficient per wheel [N]
    conicity : float
        conicity lambda [-]
    r0 : float
        nominal rolling radius [m]
    b0 : float
        lateral semi-spacing of the contact points [m]
    a : float
        semi-wheelbase [m]
    ky : float
        lateral stiffness of the bogie to ground [N/m]
    kpsi : float
        yaw stiffness of the bogie to ground [N m/rad]

    References
    ----------
    A.H. Wickens, The dynamic stability of railway vehicle wheelsets and bogies having profiled
    wheels, *International Journal of Solids and Structures* 1 (1965) 319-341.

    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).
    """

    mass: float
    inertia_yaw: float
    f11: float
    f22: float
    conicity: float
    r0: float
    b0: float
    a: float
    ky: float = 0.0
    kpsi: float = 0.0

    def matrices(self, speed: float):
        """The matrices ``(M, D, K)`` of ``M q_tt + D q_t + K q = 0``, ``q = (y, psi)``, at a speed.

        Parameters
        ----------
        speed : float
            forward speed V [m/s], > 0

        Returns
        -------
        M : ndarray
            mass matrix, 2 x 2 [kg, kg m^2]
        D : ndarray
            damping matrix (creep damping over V), 2 x 2 [N s/m, N m s/rad]
        K : ndarray
            stiffness matrix, 2 x 2 [N/m, N, N m/rad]

        Raises
        ------
        InputError
            if ``speed`` is not a positive number
        """
        v = float(speed)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"speed = {speed!r} m/s must be positive")
        M = np.diag([self.mass, self.inertia_yaw])
        D = np.diag([4.0 * self.f22 / v, 4.0 * (self.f11 * self.b0 ** 2
                                                + self.f22 * self.a ** 2) / v])
        K = np.array([[self.ky, -4.0 * self.f22],
                      [4.0 * self.f11 * self.b0 * self.conicity / self.r0, self.kpsi]])
        return M, D, K


def rigid_bogie_large_creep_speed(mass, inertia_yaw, ky, kpsi, conicity, r0, b0, a,
                                  gamma) -> float:
    """Critical speed of the rigid bogie on lateral and yaw springs, in the large-creep limit.

    ``V_c^2 = (r0 s / (b0 lambda)) (gamma k_psi + s k_y) / (gamma J + s M)``,
    ``s = gamma a^2 + b0^2`` (the :class:`RigidBogie` as the creep coefficients grow without bound
    at a fixed ratio gamma).

    Parameters
    ----------
    mass : float
        M = m_frame + 2 m_ws [kg]
    inertia_yaw : float
        J = I_frame + 2 I_ws + 2 m_ws a^2 [kg m^2]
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
    a : float
        semi-wheelbase [m]
    gamma : float
        creep coefficient ratio ``f22 / f11`` [-]

    Returns
    -------
    float
        the critical speed V_c [m/s]

    References
    ----------
    The closed form as derived in MODEL.md §19 for the rigid-bogie model of A.H. Wickens, The
    dynamic stability of railway vehicle wheelsets and bogies having profiled wheels,
    *International Journal of Solids and Structures* 1 (1965) 319-341; see also
    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).
    """
    if not (conicity > 0 and r0 > 0 and b0 > 0):
        raise InputError(f"conicity = {conicity!r}, r0 = {r0!r} m, b0 = {b0!r} m: the closed "
                         "form needs all three positive (a conicity of 0 has no kinematic "
                         "oscillation)")
    s = gamma * a * a + b0 * b0
    return math.sqrt(r0 * s / (b0 * conicity) * (gamma * kpsi + s * ky)
                     / (gamma * inertia_yaw + s * mass))


@dataclass(frozen=True)
class CriticalSpeed:
    """Result of :func:`critical_speed`.

    Parameters
    ----------
    speed : float or None
        the critical speed [m/s]; 0: unstable at every speed scanned; None: stable over the
        whole scan
    frequency : float or None
        frequency of the kinematic mode at the critical speed [Hz]; None where ``speed`` is 0 or
        None
    note : str
        why there is no critical speed (empty when there is one)
    scan_mps : tuple
        the scanned range ``(v_min, v_max)`` [m/s]
    """

    speed: float | None
    frequency: float | None
    note: str
    scan_mps: tuple = ()


def critical_speed(model: LinearWheelset, v_min: float = 0.5, v_max: float = 150.0,
                   n_scan: int = 300, eigenvalue=None) -> CriticalSpeed:
    """The linear critical speed: where the kinematic mode's real part crosses zero from below.

    The kinematic eigenvalue's real part is evaluated on ``n_scan`` speeds spaced geometrically
    over ``v_min ... v_max``; the first sign change from negative to non-negative brackets the root,
    which ``brentq`` refines to 1e-6 m/s. If the mode already grows at ``v_min`` the answer is 0
    with a note naming the restoring stiffnesses.

    Parameters
    ----------
    model : LinearWheelset
        the linear model (or any model with ``kinematic_eigenvalue``, e.g. :class:`RigidBogie`)
    v_min : float
        lowest speed of the scan [m/s], > 0
    v_max : float
        highest speed of the scan [m/s], > ``v_min``
    n_scan : int
        number of scanned speeds
    eigenvalue : callable or None
        ``speed -> complex``, the eigenvalue followed; None: ``model.kinematic_eigenvalue``
        (a vehicle's all-mode search passes
        :meth:`exurail.vehicle.modes.LinearVehicle.least_damped_eigenvalue`)

    Returns
    -------
    CriticalSpeed
        the speed [m/s] and frequency [Hz] of the kinematic mode there, or the reason there is none

    Raises
    ------
    InputError
        unless ``0 < v_min < v_max``

    References
    ----------
    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).

    K. Knothe, F. Böhm, History of stability of railway and road vehicles, *Vehicle System
    Dynamics* 31 (1999) 283-323.
    """
    if not (0 < v_min < v_max):
        raise InputError(f"critical speed: need 0 < v_min < v_max (got {v_min}, {v_max})")
    eig = model.kinematic_eigenvalue if eigenvalue is None else eigenvalue
    speeds = np.geomspace(v_min, v_max, n_scan)
    re = np.array([eig(v).real for v in speeds])
    scan = (float(v_min), float(v_max))
    if re[0] >= 0 and eigenvalue is not None:
        return CriticalSpeed(0.0, None, f"the followed mode grows at every speed scanned from "
                             f"{v_min:g} m/s", scan)
    if re[0] >= 0:
        kg = getattr(model, "gravitational_stiffness", 0.0)
        ks = getattr(model, "f23", 0.0) * getattr(model, "spin_slope", 0.0)
        return CriticalSpeed(0.0, None, (
            f"unstable at every speed from {v_min:g} m/s (the kinematic mode grows at every "
            f"speed scanned): a wheelset without enough lateral and yaw restoring force is; "
            f"here k_psi = {model.kpsi:g} Nm/rad and the net lateral stiffness k_y + k_g + "
            f"f23 x (spin slope) = {model.ky:g} + {kg:.4g} + {ks:.4g} = {model.ky + kg + ks:.4g} "
            "N/m"), scan)
    up = np.nonzero((re[:-1] < 0) & (re[1:] >= 0))[0]
    if up.size == 0:
        return CriticalSpeed(None, None, f"stable over {v_min:g} ... {v_max:g} m/s", scan)
    i = int(up[0])
    vc = brentq(lambda v: eig(v).real, speeds[i], speeds[i + 1], xtol=1e-6, rtol=1e-12)
    f = abs(eig(vc).imag) / (2 * math.pi)
    return CriticalSpeed(float(vc), float(f), "", scan)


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
    if not (conicity > 0 and r0 > 0 and b0 > 0):
        raise InputError(f"conicity = {conicity!r}, r0 = {r0!r} m, b0 = {b0!r} m: the closed "
                         "form needs all three positive (a conicity of 0 has no kinematic "
                         "oscillation)")
    return math.sqrt(r0 * b0 / conicity * (gamma * kpsi + b0 ** 2 * ky)
                     / (gamma * inertia_yaw + b0 ** 2 * mass))


# -------------------------------------------------------------------------------------------
# the quasi-linear model of a contact method
# -------------------------------------------------------------------------------------------
def describing_slope(y, f, amplitude: float, n: int = 2048) -> float:
    """First-harmonic (describing-function) slope of ``f(y)`` at an amplitude.

    ``(1 / (pi A)) int_0^2pi f(A sin t) sin t dt``, by the midpoint rule over ``n`` points with
    ``f`` interpolated linearly in the samples; only the odd part of ``f`` contributes, and a
    linear ``f`` gives its slope.

    Parameters
    ----------
    y : ndarray
        sample points, increasing [m]
    f : ndarray
        the function at ``y`` [U], in any unit U
    amplitude : float
        amplitude A [m]
    n : int
        number of quadrature points

    Returns
    -------
    float
        the describing slope [U/m]

    Raises
    ------
    InputError
        if ``+-amplitude`` lies beyond the sampled range

    References
    ----------
    A. Gelb, W.E. Vander Velde, *Multiple-Input Describing Functions and Nonlinear System
    Design*, McGraw-Hill, New York, 1968.
    """
    a = float(amplitude)
    t = (np.arange(n) + 0.5) * (2 * math.pi / n)
    s = np.sin(t)
    yy = a * s
    if yy.min() < y[0] - 1e-12 or yy.max() > y[-1] + 1e-12:
        raise InputError(f"describing slope: amplitude {a * 1e3:g} mm beyond the sampled "
                         f"geometry ({y[0] * 1e3:g} ... {y[-1] * 1e3:g} mm)")
    return float(np.mean(np.interp(yy, y, f) * s) * 2.0 / a)


def centre_contact_points(method, weight: float, young: float, poisson: float, y: float = 0.0):
    """The loaded contact points of a method's centred wheelset (``y' = 0, ga = 0``).

    Every primary point and each wheel's second point where the method has one within reach
    (``has2`` = 1, normal gap below :data:`~exurail.geometry.tables.SHARE_GAP_MAX`, positive
    curvature sum: the selection of the non-linear method's
    :func:`exurail.methods.contact_forces.two_point_kernel`), the weight ``W`` shared among them
    by the same :func:`exurail.mechanics.normal_force.share_load` (MODEL.md §12: Hertz constants
    from each point's own curvatures, its tabulated gap, no roll moment). With one point per
    wheel this is eq. 9's mapping (``W / (2 cos delta)`` per wheel on a symmetric wheelset).

    Parameters
    ----------
    method : ContactMethod
        a constrained contact method with ``geometry``
    weight : float
        the vertical load both wheels carry together, W [N]
    young : float
        Young's modulus E [Pa]
    poisson : float
        Poisson's ratio nu [-]
    y : float
        the lateral position y' [m] (0: centred; others for the measurement of the README)

    Returns
    -------
    list of dict
        per loaded point ``side`` (0 left, 1 right), ``point`` (1 primary, 2 second),
        ``normal_force_N``, ``delta_rad``, ``r_m``, ``curv_y_1pm``, ``gap_m``

    Raises
    ------
    InputError
        where the sharing has no solution
    """
    from ..geometry.tables import SHARE_GAP_MAX
    from ..mechanics.normal_force import contact_point_terms, share_load

    g = method.geometry(float(y), 0.0)
    pts = []
    for side, s in ((0, "left"), (1, "right")):
        sgn = 1.0 if side == 0 else -1.0
        cand = [(1, "", 0.0)]
        if float(g[f"has2_{s}"]) > 0.5 and float(g[f"gap2_{s}_m"]) < SHARE_GAP_MAX:
            cand.append((2, "2", max(float(g[f"gap2_{s}_m"]), 0.0)))
        for k, t, gap in cand:
            d, r = float(g[f"delta{t}_{s}_rad"]), float(g[f"r{t}_{s}_m"])
            cy, cz = float(g[f"cy{t}_{s}_m"]), float(g[f"cz{t}_{s}_m"])
            ky = float(g[f"curv_y{t}_{s}_1pm"])
            kk, nz, lev, ok = contact_point_terms(sgn, d, r, cy, cz, ky, young, poisson)
            if not ok:
                if k == 1:
                    raise InputError(f"{method.name}: the centred wheelset's {s} contact has no "
                                     f"Hertz stiffness (lateral curvature sum {ky:g} 1/m)")
                continue
            pts.append({"side": side, "point": k, "K": kk, "nz": nz, "lever": lev, "gap_m": gap,
                        "delta_rad": d, "r_m": r, "curv_y_1pm": ky})
    n = len(pts)
    out = np.zeros(n)
    st, _dz, _dp = share_load(float(weight), 0.0, np.array([p["K"] for p in pts]),
                              np.array([p["nz"] for p in pts]),
                              np.array([p["lever"] for p in pts]),
                              np.array([p["gap_m"] for p in pts]), n, out)
    if st != 0:
        raise InputError(f"{method.name}: the centred wheelset's load {weight:g} N cannot be "
                         f"shared among its contact points (share_load status {st})")
    res = []
    for p, nf in zip(pts, out):
        if nf > 0.0:
            res.append({k: p[k] for k in ("side", "point", "delta_rad", "r_m", "curv_y_1pm",
                                          "gap_m")} | {"normal_force_N": float(nf)})
    return res


def creep_coefficients_at_centre(method, weight: float, young: float, poisson: float):
    """Kalker's linear creep coefficients per wheel of a method's centred wheelset.

    For the Hertz ellipses the method uses at ``y' = 0, ga = 0``: every loaded contact point of
    :func:`centre_contact_points` (the LUT's second point too where it carries load: new S1002
    on 60E1 1/40 has one at a gap of 8.5 um; review of 2026-12-16, before which the primary point
    carried the whole ``W / (2 cos delta)``), each with its own contact angle, rolling radius,
    curvature sums and share of the load; ``f11 = G a b C11``, ``f22 = G a b C22``,
    ``f23 = G (ab)^1.5 C23`` with ``G = E / (2 (1 + nu))``, summed over a wheel's points (the
    points' creepages are equal to first order at the centre: the same wheelset motion), each
    the mean of both wheels.

    Parameters
    ----------
    method : ContactMethod
        a constrained contact method with ``geometry``
    weight : float
        the vertical load both wheels carry together, W [N]
    young : float
        Young's modulus E [Pa]
    poisson : float
        Poisson's ratio nu [-]

    Returns
    -------
    f11 : float
        longitudinal creep coefficient per wheel [N] (mean of both wheels)
    f22 : float
        lateral creep coefficient per wheel [N] (mean of both wheels)
    gamma : float
        ``f22 / f11`` [-]
    details : dict
        ``normal_force_N``, ``a_m``, ``b_m``, ``C11``, ``C22``, ``C23`` of the left wheel's
        primary point, ``f23_Nm``, the mean lateral-spin coefficient [N m], ``contact_points``
        (the number of loaded points) and ``points`` (per point ``side``, ``point``,
        ``normal_force_N``, ``a_m``, ``b_m``, ``f11_N``, ``f22_N``)

    References
    ----------
    J.J. Kalker, *Three-dimensional elastic bodies in rolling contact*, Kluwer, Dordrecht, 1990,
    Table E.3. K.L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985, ch. 4.
    J. Piotrowski & H. Chollet, Vehicle System Dynamics 43 (2005) 455-483 (multi-point contact).
    """
    from ..mechanics.hertz import hertz_ellipse
    from ..mechanics.kalker import kalker_coefficients
    from .constrained import longitudinal_curvature

    G = young / (2.0 * (1.0 + poisson))
    f = np.zeros((2, 3))
    det, points = None, []
    for p in centre_contact_points(method, weight, young, poisson):
        side, delta, r = p["side"], p["delta_rad"], p["r_m"]
        kx = (float(longitudinal_curvature(method.kind, method.params, delta, r, side))
              if p["point"] == 1 else math.cos(delta) / r)
        e = hertz_ellipse(p["normal_force_N"], kx, p["curv_y_1pm"], young, poisson)
        c11, c22, c23 = kalker_coefficients(e.a, e.b, poisson)
        fi = (G * e.a * e.b * c11, G * e.a * e.b * c22, G * (e.a * e.b) ** 1.5 * c23)
        f[side] += fi
        points.append({"side": side, "point": p["point"], "normal_force_N": p["normal_force_N"],
                       "a_m": float(e.a), "b_m": float(e.b), "f11_N": float(fi[0]),
                       "f22_N": float(fi[1])})
        if det is None and side == 0 and p["point"] == 1:
            det = {"normal_force_N": p["normal_force_N"], "a_m": float(e.a), "b_m": float(e.b),
                   "C11": float(c11), "C22": float(c22), "C23": float(c23)}
    f11, f22, f23 = (0.5 * (f[0, c] + f[1, c]) for c in range(3))
    det = dict(det or {}, f23_Nm=float(f23), contact_points=len(points), points=points)
    return float(f11), float(f22), float(f22 / f11), det


def linear_model_of_method(method, mass: float, inertia_yaw: float, weight: float, *,
                           ky=0.0, kpsi=0.0, cy=0.0, cpsi=0.0, inertia_roll=0.0,
                           inertia_spin=0.0, amplitude: float = DEFAULT_AMPLITUDE,
                           young: float = 2.1e11, poisson: float = 0.3,
                           roll_rate: bool = True, spin: bool = True) -> LinearWheelset:
    """The quasi-linear wheelset of a constrained contact method at an amplitude.

    Each non-linear function of the method's geometry at ``ga = 0`` is replaced by its describing
    slope at ``amplitude`` (module docstring): the equivalent conicity (Klingel, of
    ``r_L - r_R``), the gravitational stiffness ``W d(dz/dy')``, the roll slope and the cone spin's
    slope; the creep coefficients are those of the centred wheelset
    (:func:`creep_coefficients_at_centre`). ``r0`` is the mean nominal rolling radius of the track's
    two sides, ``b0`` the track's.

    Parameters
    ----------
    method : ContactMethod
        a constrained contact method with ``geometry`` (``lut``, ``expfit``, ``conicity``)
    mass : float
        wheelset mass [kg]
    inertia_yaw : float
        yaw moment of inertia [kg m^2]
    weight : float
        the vertical load the contacts carry, wheelset weight plus axle load, W [N], > 0
    ky : float
        lateral restraint stiffness [N/m]
    kpsi : float
        yaw restraint stiffness [N m/rad]
    cy : float
        lateral restraint damping [N s/m]
    cpsi : float
        yaw restraint damping [N m s/rad]
    inertia_roll : float
        roll moment of inertia [kg m^2]
    inertia_spin : float
        spin moment of inertia [kg m^2]
    amplitude : float
        amplitude A of the quasi-linearisation [m], 0 < A <= 7 mm
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    roll_rate : bool
        keep the roll-rate term of the lateral creepage
    spin : bool
        keep the spin creepage (``f23``, the cone spin and the yaw rate)

    Returns
    -------
    LinearWheelset
        the model; its ``info`` holds the derived quantities (conicity, gamma, f11_N, f22_N,
        gravitational_stiffness_Npm, roll_slope_radpm, sigma, spin_slope_1pm2, the ellipse, ...)

    Raises
    ------
    InputError
        for a method without geometry or not constrained, an amplitude outside (0, 7 mm] or a
        weight that is not positive

    References
    ----------
    EN 15302:2008+A1, Railway applications - Method for determining the equivalent conicity.

    A.H. Wickens, *Fundamentals of Rail Vehicle Dynamics: Guidance and Stability*, Swets &
    Zeitlinger, Lisse, 2003 (the linear wheelset on lateral and yaw restraints).

    A. Gelb, W.E. Vander Velde, *Multiple-Input Describing Functions and Nonlinear System
    Design*, McGraw-Hill, New York, 1968.
    """
    from ..geometry.conicity import equivalent_conicity

    from .registry import spec_of

    if not callable(getattr(method, "geometry", None)) or not spec_of(method).constrained:
        raise InputError(f"the linear critical speed needs a constrained contact method with a "
                         f"geometry (lut, expfit, conicity); {getattr(method, 'name', method)!r} "
                         "has none")
    a = float(amplitude)
    if not (math.isfinite(a) and 0.0 < a <= 0.007):
        raise InputError(f"amplitude = {amplitude!r} m: expected 0 < A <= 7 mm (EN 15302)")
    if not (math.isfinite(weight) and weight > 0):
        raise InputError(f"weight = {weight!r} N must be positive")
    track = method.track
    ymax = min(2.0 * a + 1e-3, 0.012)
    y = np.linspace(-ymax, ymax, 1201)
    g = method.geometry(y, 0.0)
    r0 = 0.5 * (track.r0_left + track.r0_right)
    b0 = track.b0
    lam = float(equivalent_conicity(y, g["r_left_m"] - g["r_right_m"], a, "klingel",
                                    b0r0=b0 * r0))
    kg = weight * describing_slope(y, g["dz_dy"], a)
    rho = describing_slope(y, g["roll_rad"], a)
    cone_spin = (np.sin(g["delta_right_rad"]) / g["r_right_m"]
                 - np.sin(g["delta_left_rad"]) / g["r_left_m"])
    spin_slope = describing_slope(y, cone_spin, a)
    f11, f22, gamma, det = creep_coefficients_at_centre(method, weight, young, poisson)
    info = dict(det, amplitude_m=a, conicity=lam, gamma=gamma, f11_N=f11, f22_N=f22,
                gravitational_stiffness_Npm=kg, roll_slope_radpm=rho,
                sigma=rho * b0 / lam if lam > 0 else 0.0, weight_N=weight, method=method.name,
                spin_slope_1pm2=spin_slope, spin=bool(spin))
    return LinearWheelset(mass=mass, inertia_yaw=inertia_yaw, f11=f11, f22=f22, conicity=lam,
                          r0=r0, b0=b0, ky=ky, kpsi=kpsi, cy=cy, cpsi=cpsi,
                          gravitational_stiffness=kg, roll_slope=rho, inertia_roll=inertia_roll,
                          inertia_spin=inertia_spin, roll_rate=roll_rate,
                          f23=det["f23_Nm"] if spin else 0.0,
                          spin_slope=spin_slope if spin else 0.0, info=info)


def root_locus(model: LinearWheelset, speeds, eigenvalue=None) -> dict:
    """Damping ratio and frequency over speed of the mode the linear critical speed follows.

    By default the eigenvalue of ``linear_mps``: a linear vehicle's least damped of all modes
    (:meth:`exurail.vehicle.modes.LinearVehicle.least_damped_eigenvalue`, as
    :func:`exurail.scenarios.modes.vehicle_critical_speed_of`), a wheelset's kinematic mode
    (:meth:`LinearWheelset.kinematic_eigenvalue`, as :func:`critical_speed`); before the review
    of 2026-12-16 a vehicle's root locus and map followed the hunting candidates instead, so
    their zero crossing could differ from ``linear_mps`` (worn S1002, Polach 2005 wet: 35.2
    against 19.7 m/s).

    Parameters
    ----------
    model : LinearWheelset or LinearVehicle
        the linear model
    speeds : array_like
        the speeds [m/s], each > 0
    eigenvalue : callable or None
        ``speed -> complex``, the eigenvalue followed; None: the model's
        ``least_damped_eigenvalue`` where it has one, else its ``kinematic_eigenvalue``

    Returns
    -------
    dict
        ``speed_mps`` [m/s], ``damping_ratio`` ``-Re / |lambda|`` [-] (positive: decaying),
        ``frequency_Hz`` ``|Im| / (2 pi)`` [Hz] and ``real_1ps`` the real part [1/s], arrays over
        ``speeds``
    """
    v = np.asarray(speeds, dtype=float)
    eig = eigenvalue or getattr(model, "least_damped_eigenvalue", None) \
        or model.kinematic_eigenvalue
    lam = np.array([complex(eig(s)) for s in v])
    return {"speed_mps": v, "damping_ratio": -lam.real / np.abs(lam),
            "frequency_Hz": np.abs(lam.imag) / (2 * math.pi), "real_1ps": lam.real}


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
