"""The reference model's track: rigid rails, or masses moving with the wheelset.

:class:`MovingMassTrack` reduces a discretely supported ballasted track to a rail mass per side
(lateral and vertical) and a sleeper mass under it, moving with the wheelset (model key
``reference_track = "moving_mass"``; :data:`TRACK_MODELS`). Re-exported by
:mod:`exurail.methods.reference`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The reference model's track models (model key ``reference_track``).
TRACK_MODELS = ("rigid", "moving_mass")


@dataclass(frozen=True)
class MovingMassTrack:
    """A discretely supported ballasted track reduced to masses moving with the wheelset.

    Per side one rail mass with a lateral and a vertical coordinate (``u``, ``w``; rail roll is
    not modelled) and, vertically, a sleeper mass under it (``s``): rail -- pad -- sleeper --
    ballast -- ground, plus the rail's bending as a spring from the rail to the ground.
    Laterally rail -- fastener -- ground (the sleeper's lateral motion is not modelled).

    **Reduction.** The rail is an Euler-Bernoulli beam (bending stiffness ``EI``, mass ``m'`` per
    metre) on sleepers at spacing ``a``; smeared, the supports are a Winkler foundation of
    modulus ``k_f = k_support / a`` (pad and ballast in series, vertically). Under a point load
    the infinite beam deflects as ``w(x) = w0 e^(-beta|x|) (cos beta x + sin beta|x|)``,
    ``beta = (k_f / (4 EI))^(1/4)``, with the point stiffness ``K = 8 EI beta^3 = 2 k_f /
    beta`` (Hetenyi 1946; Timoshenko, *Strength of Materials* II; Knothe & Grassie, Veh. Syst.
    Dyn. 22 (1993) 209-262, §3). A mass moving with the load (V far below the track's critical
    speed) keeps that shape; Rayleigh's method on it, with ``integral of (w/w0)^2 dx = 3 /
    (2 beta)`` (= L), gives the lumped rail mass ``L m'``, the lumped support ``L k_f`` (and its
    damping ``L c_f``) and, for the strain energy of bending, ``integral EI w''^2 dx = (k_f /
    (2 beta)) w0^2``, a spring ``k_f / (2 beta)`` from the rail to the ground: statically ``L
    k_f + k_f / (2 beta) = 2 k_f / beta``, the beam's point stiffness. Vertically the foundation
    has two layers whose deflections keep the same shape (the sleepers' mass ``m_s / a``, pad
    ``k_p / a``, ballast ``k_b / a`` per metre, all times L). Valid below the track's first
    resonances of the beam itself (the reduction has one shape; pinned-pinned and
    higher modes are outside it).

    **Parameters.** Vertical, per rail seat, from Zhai, Wang & Lin, J. Sound Vib. 270 (2004)
    673-683, as transcribed in DanielCanteroNTNU/TTB-2D (``TrackProp_Zhai_et_al_*.m``): 60 kg/m
    rail (E = 2.059e11 Pa, I = 3.217e-5 m^4, 60.64 kg/m), pad 6.5e7 N/m and 7.5e4 N s/m,
    sleeper spacing 0.6 m, half sleeper 125.5 kg, ballast 1.3775e8 N/m and 5.88e4 N s/m (the
    ballast mass 531.4 kg and the subgrade spring 7.75e7 N/m of that model are not included:
    one layer fewer). Lateral: fastener 1.5e7 N/m and 5e4 N s/m, rail I_z = 5.24e-6 m^4 (Table
    2 of Hindawi Adv. Civ. Eng. 2021, 8847633, and of Huo & Dai, Shock Vib. 2019, 2015465,
    both after Zhai's vehicle-track coupled model), the sleeper held laterally.

    Parameters
    ----------
    rail_E_pa : float
        rail Young's modulus [Pa]
    rail_I_v_m4 : float
        rail second moment of area, vertical bending [m^4]
    rail_I_l_m4 : float
        rail second moment of area, lateral bending [m^4]
    rail_mass_kgpm : float
        rail mass per metre [kg/m]
    spacing_m : float
        sleeper spacing [m]
    pad_k_npm : float
        vertical pad stiffness per rail seat [N/m]
    pad_c_nspm : float
        vertical pad damping per rail seat [N s/m]
    sleeper_kg : float
        half-sleeper mass (per rail) [kg]
    ballast_k_npm : float
        ballast stiffness per rail seat [N/m]
    ballast_c_nspm : float
        ballast damping per rail seat [N s/m]
    lateral_k_npm : float
        lateral fastener stiffness per rail seat [N/m]
    lateral_c_nspm : float
        lateral fastener damping per rail seat [N s/m]
    """

    rail_E_pa: float = 2.059e11
    rail_I_v_m4: float = 3.217e-5
    rail_I_l_m4: float = 5.24e-6
    rail_mass_kgpm: float = 60.64
    spacing_m: float = 0.6
    pad_k_npm: float = 6.5e7
    pad_c_nspm: float = 7.5e4
    sleeper_kg: float = 125.5
    ballast_k_npm: float = 1.3775e8
    ballast_c_nspm: float = 5.88e4
    lateral_k_npm: float = 1.5e7
    lateral_c_nspm: float = 5.0e4

    def foundation(self, direction: str) -> tuple:
        """The smeared support of the rail: Winkler modulus and bending stiffness.

        Parameters
        ----------
        direction : str
            ``"vertical"`` or ``"lateral"``

        Returns
        -------
        tuple of float
            ``(k_f, EI)``: the foundation modulus ``k_f = k_support / a`` [N/m^2] (vertically
            pad and ballast in series) and the rail's bending stiffness ``EI`` [N m^2]
        """
        if direction == "vertical":
            kf = 1.0 / (1.0 / self.pad_k_npm + 1.0 / self.ballast_k_npm) / self.spacing_m
            ei = self.rail_E_pa * self.rail_I_v_m4
        else:
            kf = self.lateral_k_npm / self.spacing_m
            ei = self.rail_E_pa * self.rail_I_l_m4
        return kf, ei

    def beta(self, direction: str) -> float:
        """Decay constant of the beam on its foundation.

        Parameters
        ----------
        direction : str
            ``"vertical"`` or ``"lateral"``

        Returns
        -------
        float
            ``beta = (k_f / (4 EI))^(1/4)`` [1/m]
        """
        kf, ei = self.foundation(direction)
        return (kf / (4.0 * ei)) ** 0.25

    def point_stiffness(self, direction: str) -> float:
        """The beam's static point stiffness.

        Parameters
        ----------
        direction : str
            ``"vertical"`` or ``"lateral"``

        Returns
        -------
        float
            ``2 k_f / beta = 8 EI beta^3`` [N/m]
        """
        return 2.0 * self.foundation(direction)[0] / self.beta(direction)

    def side_matrices(self):
        """Mass, damping and stiffness of one side's coordinates ``(u, w, s)`` [SI units].

        Returns
        -------
        tuple of ndarray
            ``(M, D, K)``, each 3 x 3 [kg, N s/m, N/m]
        """
        a = self.spacing_m
        lv = 1.5 / self.beta("vertical")
        ll = 1.5 / self.beta("lateral")
        kf_v = self.foundation("vertical")[0]
        kf_l = self.foundation("lateral")[0]
        kp, kb = lv * self.pad_k_npm / a, lv * self.ballast_k_npm / a
        cp, cb = lv * self.pad_c_nspm / a, lv * self.ballast_c_nspm / a
        k_bend_v = kf_v / (2.0 * self.beta("vertical"))
        k_lat = ll * kf_l + kf_l / (2.0 * self.beta("lateral"))
        m = np.diag([ll * self.rail_mass_kgpm, lv * self.rail_mass_kgpm, lv * self.sleeper_kg / a])
        d = np.array([[ll * self.lateral_c_nspm / a, 0.0, 0.0],
                      [0.0, cp, -cp], [0.0, -cp, cp + cb]])
        k = np.array([[k_lat, 0.0, 0.0],
                      [0.0, k_bend_v + kp, -kp], [0.0, -kp, kp + kb]])
        return m, d, k

    def matrices(self):
        """Mass, damping and stiffness of both sides' coordinates (block diagonal).

        Returns
        -------
        tuple of ndarray
            ``(M, D, K)``, each 6 x 6 over ``(u_L, w_L, s_L, u_R, w_R, s_R)`` [kg, N s/m, N/m]
        """
        m, d, k = self.side_matrices()
        z = np.zeros((3, 3))
        return tuple(np.block([[x, z], [z, x]]) for x in (m, d, k))

    def describe(self) -> dict:
        """The reduced parameters, for result metadata.

        Returns
        -------
        dict
            lumped masses, stiffnesses and dampers of one side [SI units, in the names]
        """
        m, d, k = self.side_matrices()
        out = {"rail_mass_lateral_kg": m[0, 0], "rail_mass_vertical_kg": m[1, 1],
               "sleeper_mass_kg": m[2, 2], "lateral_stiffness_npm": k[0, 0],
               "lateral_damping_nspm": d[0, 0],
               "vertical_point_stiffness_npm": self.point_stiffness("vertical"),
               "pad_stiffness_npm": -k[1, 2], "pad_damping_nspm": -d[1, 2],
               "bending_stiffness_npm": k[1, 1] + k[1, 2],
               "ballast_stiffness_npm": k[2, 2] + k[1, 2],
               "ballast_damping_nspm": d[2, 2] + d[1, 2]}
        return {key: float(v) for key, v in out.items()}
