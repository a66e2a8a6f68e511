"""Eigen-analysis of a linear second-order system ``M q_tt + D(V) q_t + K(V) q = 0`` and the
linear critical speed (issue 13, deliverable 1).

:class:`SecondOrderSystem` gives a model with ``matrices(speed) -> (M, D, K)`` its first-order
state matrix, its eigenvalues and its kinematic mode (the quasi-linear wheelset
:class:`~exurail.methods.linear_wheelset.LinearWheelset`, the rigid bogie
:class:`~exurail.methods.rigid_bogie.RigidBogie` and the linear vehicle
:class:`~exurail.vehicle.modes.LinearVehicle` share it). :func:`critical_speed` is where the
real part of the followed eigenvalue crosses zero from below, found by ``brentq`` in the first
bracket of a speed scan (the scan only brackets; the root is refined to 1e-6 m/s);
:func:`root_locus` is that eigenvalue's damping ratio and frequency over speed. Pure (numpy,
scipy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import InputError


def forward_speed(speed) -> float:
    """A model's forward speed as a float, refused unless a positive finite number.

    Parameters
    ----------
    speed : float
        forward speed V [m/s]

    Returns
    -------
    float
        ``V`` [m/s]

    Raises
    ------
    InputError
        if ``speed`` is not a positive number
    """
    v = float(speed)
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"speed = {speed!r} m/s must be positive")
    return v


class SecondOrderSystem:
    """Eigen-analysis of ``M q_tt + D q_t + K q = 0``, the model giving ``matrices(V)``.

    A base class: the model defines ``matrices(speed)``, the mass, damping and stiffness
    matrices at a forward speed; this class adds the first-order state matrix of ``(q, q_t)``,
    its eigenvalues and the kinematic (least damped oscillatory) mode.
    """

    def state_matrix(self, speed: float) -> np.ndarray:
        """The first-order matrix of the state ``(q, q_t)``.

        Parameters
        ----------
        speed : float
            forward speed V at which M, D and K are taken [m/s]

        Returns
        -------
        numpy.ndarray
            ``[[0, I], [-M^-1 K, -M^-1 D]]`` [1/s, 1/s^2]
        """
        M, D, K = self.matrices(speed)
        n = M.shape[0]
        Mi = np.linalg.inv(M)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ D]])

    def eigenvalues(self, speed: float) -> np.ndarray:
        """The eigenvalues, sorted by decreasing real part.

        Parameters
        ----------
        speed : float
            forward speed V of the state matrix [m/s]

        Returns
        -------
        numpy.ndarray
            complex eigenvalues [1/s]
        """
        ev = np.linalg.eigvals(self.state_matrix(speed))
        return ev[np.argsort(-ev.real)]

    def kinematic_eigenvalue(self, speed: float) -> complex:
        """The least damped oscillatory eigenvalue (the largest real part if none oscillates).

        Oscillatory: imaginary part above ``1e-9`` of the largest ``|lambda|`` (and of 1 1/s).

        Parameters
        ----------
        speed : float
            forward speed V at which the oscillatory eigenvalues are compared [m/s]

        Returns
        -------
        complex
            the eigenvalue [1/s] (imaginary part > 0 where it oscillates)
        """
        ev = self.eigenvalues(speed)
        osc = ev[ev.imag > 1e-9 * max(1.0, float(np.max(np.abs(ev))))]
        return complex(osc[0] if osc.size else ev[0])

    def damping_ratio(self, speed: float) -> float:
        """``-Re / |lambda|`` of :meth:`kinematic_eigenvalue` (positive: decaying).

        Parameters
        ----------
        speed : float
            forward speed V of the kinematic eigenvalue [m/s]

        Returns
        -------
        float
            the damping ratio [-]; 0 for a zero eigenvalue
        """
        lam = self.kinematic_eigenvalue(speed)
        return -lam.real / abs(lam) if abs(lam) > 0 else 0.0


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


def critical_speed(model: SecondOrderSystem, v_min: float = 0.5, v_max: float = 150.0,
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


def root_locus(model: SecondOrderSystem, speeds, eigenvalue=None) -> dict:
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
