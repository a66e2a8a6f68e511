"""The rigid bogie: two conical wheelsets in a rigid frame on lateral and yaw springs to ground
(MODEL.md §19), its matrices and the large-creep closed form of its critical speed.

Linear creep, no spin, no gravitational stiffness; its eigen-analysis is
:class:`~exurail.methods.eigen_analysis.SecondOrderSystem`'s, which ``validation/critical_speed``
checks against the closed form :func:`rigid_bogie_large_creep_speed`. Pure (numpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .eigen_analysis import SecondOrderSystem, forward_speed
from .linear_wheelset import check_closed_form_inputs, wheelset_creep_matrices


@dataclass(frozen=True)
class RigidBogie(SecondOrderSystem):
    """Two conical wheelsets in a rigid frame on lateral and yaw springs to ground (MODEL.md §19).

    Semi-wheelbase ``a``, linear creep, no spin, no gravitational stiffness; with the wheelsets at
    ``y_i = y + x_i psi``, ``x_i = +-a`` (each wheelset's creep forces
    :func:`~exurail.methods.linear_wheelset.wheelset_creep_matrices` carried to the frame,
    ``sum T_i^T C T_i``, ``T_i = [[1, x_i], [0, 1]]``)::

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
        M, D, K : ndarray
            the 2 x 2 mass [kg, kg m^2], damping (creep damping over V, diagonal) [N s/m,
            N m s/rad] and stiffness [N/m, N, N m/rad] matrices

        Raises
        ------
        InputError
            if ``speed`` is not a positive number
            (:func:`~exurail.methods.eigen_analysis.forward_speed`)
        """
        v = forward_speed(speed)
        M = np.diag([self.mass, self.inertia_yaw])
        C, Kc = wheelset_creep_matrices(self.f11, self.f22, self.conicity, self.r0, self.b0, v)
        D = np.zeros((2, 2))
        K = np.diag([self.ky, self.kpsi])
        for x in (self.a, -self.a):
            T = np.array([[1.0, x], [0.0, 1.0]])     # the wheelset's (y_i, psi_i) = T (y, psi)
            D += T.T @ C @ T
            K += T.T @ Kc @ T
        return M, D, K


def rigid_bogie_large_creep_speed(mass, inertia_yaw, ky, kpsi, conicity, r0, b0, a,
                                  gamma) -> float:
    """Critical speed of the rigid bogie on lateral and yaw springs, in the large-creep limit.

    ``V_c^2 = (r0 s / (b0 lambda)) (gamma k_psi + s k_y) / (gamma J + s M)``,
    ``s = gamma a^2 + b0^2`` (the :class:`RigidBogie` as the creep coefficients grow without bound
    at a fixed ratio gamma).

    Parameters
    ----------
    mass, inertia_yaw : float
        the bogie's mass M [kg] and yaw inertia J [kg m^2], as in :class:`RigidBogie`
    ky : float
        lateral stiffness to ground [N/m]
    kpsi : float
        yaw stiffness to ground [N m/rad]
    conicity : float
        conicity lambda [-], > 0
    r0, b0, a : float
        the rolling radius, the contact points' lateral semi-spacing and the semi-wheelbase
        [m], as in :class:`RigidBogie`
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
    check_closed_form_inputs(conicity, r0, b0)
    s = gamma * a * a + b0 * b0
    return math.sqrt(r0 * s / (b0 * conicity) * (gamma * kpsi + s * ky)
                     / (gamma * inertia_yaw + s * mass))
