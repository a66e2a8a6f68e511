"""The reference contact model ("online elastic"), the stand-in for a commercial code.

At every evaluation the contact points are searched **online** on the real profiles for the
wheelset's current lateral position, height and roll (yaw is neglected in the geometry, as in the
offline search): on each side the vertical gap between the rolled wheel profile and the rail is
sampled every 0.1 mm, and every local gap minimum with penetration is a contact — so a wheel can
touch at its tread and its flange at once. A penetrated region with several minima is shared
between them continuously (:func:`side_contacts`): a region separated from the others by a gap
is its own patch with its full penetration; inside one penetrated region, where sub-patches join
at a penetrated barrier, each keeps a share of the part below the barrier in proportion to its
prominence above it (so a minimum emerging inside a patch starts at zero force, and where two
minima of one patch exchange being the deepest, as new S1002's two tread minima on 60E1 1/40 do,
the load moves between them continuously instead of stepping by half the wheel load). Each
contact is elastic:

* normal force Hertzian in the penetration along the normal, with Hunt-Crossley damping,
  ``N = K_H d^(3/2) (1 + 3/2 alpha d_dot)`` (summed over the contact's shares), ``K_H`` from the local curvatures
  (:func:`exurail.mechanics.hertz.stiffness_kernel`); ``d = -gap cos(delta)``;
* creepages from the rigid-body kinematics at the contact point, the Hertz ellipse from ``N``,
  Kalker's coefficients and Polach's forces, exactly as for the constraint methods.

``z`` and roll are free coordinates: the normal forces follow from the penetrations, not from
the vertical and roll balance, so the model shows what the constraint methods cannot (force
peaks at contact jumps, two-point contact, unloading). The per-evaluation work is a compiled
kernel (:func:`reference_kernel`), like the constraint methods' contact element.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .contact_forces import (I_TAIL, N_OUT, N_TAIL, OUT_KEYS, angular_velocity, creep_force,
                             store_contact)
from ..errors import InputError
from ..mechanics.hertz import stiffness_kernel
from ..geometry.placement import RAIL_GRID_STEP, WheelsetTrack

#: Wheel sampling of the online search [m].
ONLINE_STEP = 1e-4
#: Hunt-Crossley damping coefficient [s/m] (light damping: about 1 % of critical for the
#: vertical wheelset mode on Hertzian springs).
HUNT_CROSSLEY_ALPHA = 0.5
#: Minimum lateral separation of two contact points on one wheel [m] (the search before the
#: shared penetration; kept for reference, no longer used by the search).
SEPARATION = 1.5e-3
#: Contact points per side the search reports (the deepest and the largest others).
MAX_CONTACTS = 4
#: Shares of the penetrated region a contact point keeps (further shares join the last).
N_TERMS = 3
#: Columns of a contact row of :func:`side_contacts`.
N_COL = 11 + 3 * N_TERMS
#: Local gap minima per side the search follows.
MAX_MINIMA = 64
#: Penetration beyond which the wheel is taken as falling through the rail [m].
MAX_PENETRATION = 1.0e-3
#: Extra per-side outputs of the reference model: second contact point.
#: Rail displacements (u_L, w_L, u_R, w_R) of rigid rails: all zero.
_RAILS_AT_REST = np.zeros(4)
EXTRA_KEYS = ("N2_left", "delta2_left", "N2_right", "delta2_right", "d_left", "d_right",
              "n_contacts_left", "n_contacts_right")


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


class ReferenceModel:
    """The reference contact model (online elastic search on sampled profiles).

    Sampled profiles of both sides for the online search (side frames of
    :mod:`exurail.geometry.placement`); Hertzian normal forces with Hunt-Crossley damping.

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    alpha : float
        Hunt-Crossley damping coefficient [s/m], >= 0
    rails : str
        the track: ``rigid`` (rails fixed) or ``moving_mass`` (:class:`MovingMassTrack`;
        model key ``reference_track``)
    max_flight : float
        opt-in stop on a flight [s] (model key ``reference_max_flight_s``): a wheel without
        any contact for this long stops the run; 0 (the default): no stop, the model flies
        and lands (only derailment stops it, :class:`exurail.mbs.wheelset.ReferenceContact`)

    References
    ----------
    K.H. Hunt & F.R.E. Crossley, "Coefficient of restitution interpreted as damping in
    vibroimpact", J. Appl. Mech. 42 (1975) 440-445; K.L. Johnson, *Contact Mechanics* (1985), ch. 4.
    """

    name = "reference"

    def __init__(self, track: WheelsetTrack, alpha: float = HUNT_CROSSLEY_ALPHA,
                 rails: str = "rigid", max_flight: float = 0.0):
        if not (math.isfinite(alpha) and alpha >= 0):
            raise InputError(f"reference: damping alpha = {alpha!r} s/m must be >= 0")
        if rails not in TRACK_MODELS:
            raise InputError(f"reference: reference_track = {rails!r}: expected one of "
                             f"{', '.join(TRACK_MODELS)}")
        self.track = track
        self.alpha = float(alpha)
        if not (math.isfinite(max_flight) and max_flight >= 0):
            raise InputError(f"reference: max_flight = {max_flight!r} s must be >= 0 (0: off)")
        #: opt-in stop on a flight longer than this [s]; 0: off (flights are simulated)
        self.max_flight = float(max_flight)
        #: ``rigid`` (rails fixed) or ``moving_mass`` (:class:`MovingMassTrack`)
        self.rails = rails
        self.moving_track = MovingMassTrack() if rails == "moving_mass" else None
        wheel, rail = [], []
        for side in (track.left, track.right):
            w = side.wheel
            n = int(math.floor((w.y_max - w.y_min) / ONLINE_STEP)) + 1
            s = w.y_min + ONLINE_STEP * np.arange(n)
            wheel.append(np.stack([s, w.height(s), w.height(s, 1), w.height(s, 2)]))
            q = side.q_grid0 + RAIL_GRID_STEP * np.arange(side.z_grid.size)
            rail.append(np.stack([side.z_grid, side.rail_z(q, 1), side.rail_z(q, 2)]))
        nw = max(a.shape[1] for a in wheel)
        nr = max(a.shape[1] for a in rail)
        self.wheel = np.full((2, 4, nw), np.nan)
        self.rail = np.full((2, 3, nr), np.nan)
        self.nwheel = np.array([a.shape[1] for a in wheel], dtype=np.int64)
        self.nrail = np.array([a.shape[1] for a in rail], dtype=np.int64)
        for k in range(2):
            self.wheel[k, :, :self.nwheel[k]] = wheel[k]
            self.rail[k, :, :self.nrail[k]] = rail[k]
        sides = (track.left, track.right)
        self.side_params = np.array([[s.b, s.r0, s.q_grid0, RAIL_GRID_STEP] for s in sides])

    def describe(self) -> dict:
        """The model's sampling and damping, for result metadata.

        Returns
        -------
        dict
            ``method``, ``online_step_m`` [m], ``hunt_crossley_alpha_s_per_m`` [s/m]; with a
            moving-mass track also ``reference_track`` and ``moving_track`` (its parameters)
        """
        out = {"method": "reference", "online_step_m": ONLINE_STEP,
               "hunt_crossley_alpha_s_per_m": self.alpha}
        if self.moving_track is not None:
            out["reference_track"] = self.rails
            out["moving_track"] = self.moving_track.describe()
        return out

    def geometry(self, y, ga=0.0) -> dict:
        """The contact geometry at ``(y', ga)`` in the rigid limit (the methods' contract).

        That is where the online search of the elastic model sits at vanishing penetration (the main
        contact of each side; the simulation itself searches online at the current z and roll, with
        every penetrating point). Derivatives by central differences.

        Parameters
        ----------
        y : float or array_like
            lateral position y' relative to the track centre line [m], positive to the left
        ga : float or array_like
            gauge irregularity [m]

        Returns
        -------
        dict of ndarray
            keyed by :data:`exurail.methods.constrained.GEOMETRY_KEYS` plus ``dr_m`` (units in the
            names); the second-point block is zero
        """
        from ..geometry.contact_search import contact_search
        from .constrained import GEOMETRY_KEYS
        y, ga = np.broadcast_arrays(np.asarray(y, dtype=float), np.asarray(ga, dtype=float))
        h = 1e-6
        c = contact_search(self.track, y, ga)
        cy_p, cy_m = contact_search(self.track, y + h, ga), contact_search(self.track, y - h, ga)
        cg_p, cg_m = contact_search(self.track, y, ga + h), contact_search(self.track, y, ga - h)
        out = {"roll_rad": c["roll_rad"], "z_m": c["z_m"],
               "droll_dy": (cy_p["roll_rad"] - cy_m["roll_rad"]) / (2 * h),
               "dz_dy": (cy_p["z_m"] - cy_m["z_m"]) / (2 * h),
               "droll_dga": (cg_p["roll_rad"] - cg_m["roll_rad"]) / (2 * h),
               "dz_dga": (cg_p["z_m"] - cg_m["z_m"]) / (2 * h)}
        for side in ("left", "right"):
            out[f"r_{side}_m"] = c[f"r_{side}_m"]
            out[f"delta_{side}_rad"] = c[f"delta_{side}_rad"]
            out[f"cy_{side}_m"] = c[f"cy_{side}_m"]
            out[f"cz_{side}_m"] = c[f"cz_{side}_m"]
            out[f"curv_y_{side}_1pm"] = c[f"curv_wheel_{side}_1pm"] + c[f"curv_rail_{side}_1pm"]
        zero = np.zeros(y.shape)
        out = {k: out.get(k, zero) for k in GEOMETRY_KEYS}   # no second-point block here
        out["dr_m"] = out["r_left_m"] - out["r_right_m"]
        return out

    def kernel_args(self):
        """The arrays :func:`reference_kernel` takes, in order.

        Returns
        -------
        tuple
            ``(wheel, nwheel, rail, nrail, side_params, alpha)``
        """
        return (self.wheel, self.nwheel, self.rail, self.nrail, self.side_params, self.alpha)


@njit(cache=True)
def _rail_at(rail, k, nr, q0, dq, q):
    """Rail height, slope and second derivative at side-frame q (linear on the grid)."""
    t = (q - q0) / dq
    if t < 0.0 or t >= nr - 1:
        return -1e30, 0.0, 0.0, False
    i = int(t)
    f = t - i
    return (rail[k, 0, i] + f * (rail[k, 0, i + 1] - rail[k, 0, i]),
            rail[k, 1, i] + f * (rail[k, 1, i + 1] - rail[k, 1, i]),
            rail[k, 2, i] + f * (rail[k, 2, i + 1] - rail[k, 2, i]), True)


@njit(cache=True)
def _find(parent, c):
    """Root of component c (union-find with path halving)."""
    while parent[c] != c:
        parent[c] = parent[parent[c]]
        c = parent[c]
    return c


@njit(cache=True)
def _edge_left(s_w, pen, lo, level, hs):
    """Wheel coordinate where the penetration falls to ``level`` left of sample lo (linear)."""
    if lo > 0 and pen[lo - 1] > -1e29 and pen[lo] > pen[lo - 1]:
        f = (pen[lo] - level) / (pen[lo] - pen[lo - 1])
        return s_w[lo] - hs * min(max(f, 0.0), 1.0)
    return s_w[lo]


@njit(cache=True)
def _edge_right(s_w, pen, hi, level, hs, nw):
    """Wheel coordinate where the penetration falls to ``level`` right of sample hi (linear)."""
    if hi < nw - 1 and pen[hi + 1] > -1e29 and pen[hi] > pen[hi + 1]:
        f = (pen[hi] - level) / (pen[hi] - pen[hi + 1])
        return s_w[hi] + hs * min(max(f, 0.0), 1.0)
    return s_w[hi]


@njit(cache=True)
def _add_term(terms, nt, m, w, level, width):
    """Append a share (weight, level, width) to minimum m's terms (the last slot absorbs any
    beyond N_TERMS)."""
    if w <= 0.0:
        return
    t = nt[m]
    if t < N_TERMS:
        terms[m, t, 0] = w
        terms[m, t, 1] = level
        terms[m, t, 2] = width
        nt[m] = t + 1
    else:
        terms[m, N_TERMS - 1, 0] += w


@njit(cache=True)
def side_gap(wheel, nwheel, rail, nrail, sp, k, o, z, phi):
    """The smallest vertical gap of one side's wheel over its rail and where it is (compiled).

    The gap sampling of :func:`side_contacts` (same arguments, no contact forces): the point of
    the wheel that would touch the rail first if the wheel dropped vertically from where it is.
    Negative: the wheel penetrates there (in contact).

    Parameters
    ----------
    wheel, nwheel, rail, nrail, sp : ndarray
        as :func:`side_contacts` [SI units]
    k : int
        side, 0 left, 1 right
    o : float
        the side's lateral offset ``+-y - ga/2`` [m]
    z : float
        axle height [m]
    phi : float
        the side's roll [rad]

    Returns
    -------
    tuple
        ``(gap, s)``: the smallest vertical gap [m] and the wheel profile coordinate s of its
        sample [m]; ``(1e30, nan)`` if no wheel sample is over the rail
    """
    b, r0, q0, dq = sp[k, 0], sp[k, 1], sp[k, 2], sp[k, 3]
    c, s = math.cos(phi), math.sin(phi)
    best_g = 1e30
    best_s = np.nan
    for i in range(nwheel[k]):
        eta = b + wheel[k, 0, i]
        zeta = -(r0 + wheel[k, 1, i])
        q = o + eta * c - zeta * s
        zr, _s1, _s2, ok = _rail_at(rail, k, nrail[k], q0, dq, q)
        if ok:
            g = z + eta * s + zeta * c - zr
            if g < best_g:
                best_g = g
                best_s = wheel[k, 0, i]
    return best_g, best_s


@njit(cache=True)
def side_contacts(wheel, nwheel, rail, nrail, sp, k, o, z, phi, res):
    """The contacts of one side by the online gap search (compiled kernel).

    Every local minimum of the sampled vertical gap with penetration is a contact point. The
    penetrated region around a minimum is shared continuously (see the module docstring): the
    gap is flooded from its deepest point up; where two penetrated sub-patches join at a
    barrier of penetration ``l`` (their prominences above it ``a`` and ``b``), each one's
    minima carry on with the share ``a/(a+b)`` (resp. ``b/(a+b)``) and stop, with the rest,
    at the penetration counted from the barrier. A minimum's normal force is then the sum of
    its shares' Hertz forces, ``sum_t w_t K_H(ky_t) d_t^1.5`` with ``d_t`` its penetration
    above the share's level. That is the elder (persistence) rule made continuous: a minimum
    that emerges inside a penetrated patch starts at zero force; two minima of equal depth in
    one patch carry equal shares; a patch that separates into two at a zero barrier gives each
    its full depth.

    ``res[j] = (found, penetration_vertical, S, q, slope, curv_wheel, curv_rail, r, eta, zeta,
    curv_interpenetration, then per share t < N_TERMS: weight, vertical penetration above the
    share's level, the share's curvature sum of the interpenetration)``; row 0 is the deepest
    minimum, the others follow by their weight.

    Parameters
    ----------
    wheel : ndarray
        sampled wheel profiles, (2, 4, n): per side s, z(s), z'(s), z''(s) [m, m, -, 1/m]
    nwheel : ndarray of int
        number of valid wheel samples per side
    rail : ndarray
        sampled rail heights on the side-frame grid, (2, 3, n): z, z', z'' [m, -, 1/m]
    nrail : ndarray of int
        number of valid rail samples per side
    sp : ndarray
        side parameters, (2, 4): b, r0, q_grid0, grid step [m]
    k : int
        side, 0 left, 1 right
    o : float
        the side's lateral offset ``+-y - ga/2`` [m]
    z : float
        axle height [m]
    phi : float
        the side's roll [rad] (``-roll`` on the right)
    res : ndarray
        output, (MAX_CONTACTS, N_COL) [SI units, as above]

    Returns
    -------
    int
        the number of contacts (0 ... MAX_CONTACTS), or -1 if the wheel is off the rail
    """
    b, r0, q0, dq = sp[k, 0], sp[k, 1], sp[k, 2], sp[k, 3]
    nw = nwheel[k]
    nr = nrail[k]
    c, s = math.cos(phi), math.sin(phi)
    g_all = np.empty(nw)
    any_on = False
    best_g = 1e30
    npen = 0
    for i in range(nw):
        eta = b + wheel[k, 0, i]
        zeta = -(r0 + wheel[k, 1, i])
        q = o + eta * c - zeta * s
        zr, _s1, _s2, ok = _rail_at(rail, k, nr, q0, dq, q)
        if ok:
            any_on = True
            g = z + eta * s + zeta * c - zr
        else:
            g = 1e30
        g_all[i] = g
        if g < best_g:
            best_g = g
        if g < 0.0:
            npen += 1
    for j in range(res.shape[0]):
        for m in range(res.shape[1]):
            res[j, m] = 0.0
    if not any_on:
        return -1
    if best_g >= 0.0:
        return 0
    hs = wheel[k, 0, 1] - wheel[k, 0, 0]
    s_w = wheel[k, 0, :nw]
    pen = -g_all
    # flood the penetrated samples from the deepest up
    idx = np.empty(npen, dtype=np.int64)
    m = 0
    for i in range(nw):
        if g_all[i] < 0.0:
            idx[m] = i
            m += 1
    order = idx[np.argsort(g_all[idx], kind="mergesort")]
    comp = np.full(nw, -1, dtype=np.int64)
    parent = np.arange(nw)
    c_lo = np.empty(nw, dtype=np.int64)
    c_hi = np.empty(nw, dtype=np.int64)
    c_p = np.empty(nw)
    ncomp = 0
    m_i = np.empty(MAX_MINIMA, dtype=np.int64)
    m_c = np.empty(MAX_MINIMA, dtype=np.int64)
    m_s = np.empty(MAX_MINIMA)
    nt = np.zeros(MAX_MINIMA, dtype=np.int64)
    terms = np.zeros((MAX_MINIMA, N_TERMS, 3))
    nm = 0
    for i in order:
        lc = _find(parent, comp[i - 1]) if i > 0 and comp[i - 1] >= 0 else -1
        rc = _find(parent, comp[i + 1]) if i < nw - 1 and comp[i + 1] >= 0 else -1
        if lc < 0 and rc < 0:                     # a new minimum
            cn = ncomp
            ncomp += 1
            c_lo[cn] = i
            c_hi[cn] = i
            c_p[cn] = pen[i]
            comp[i] = cn
            if nm < MAX_MINIMA:
                m_i[nm] = i
                m_c[nm] = cn
                m_s[nm] = 1.0
                nm += 1
        elif lc >= 0 and rc >= 0:                 # a barrier: two sub-patches join
            level = pen[i]
            a = c_p[lc] - level
            bb = c_p[rc] - level
            lam = a / (a + bb) if a + bb > 0.0 else 0.5
            wl = s_w[i] - _edge_left(s_w, pen, c_lo[lc], level, hs)
            wr = _edge_right(s_w, pen, c_hi[rc], level, hs, nw) - s_w[i]
            for mm in range(nm):
                rt = _find(parent, m_c[mm])
                if rt == lc:
                    _add_term(terms, nt, mm, m_s[mm] * (1.0 - lam), level, wl)
                    m_s[mm] *= lam
                elif rt == rc:
                    _add_term(terms, nt, mm, m_s[mm] * lam, level, wr)
                    m_s[mm] *= 1.0 - lam
            parent[rc] = lc
            c_hi[lc] = c_hi[rc]
            c_p[lc] = max(c_p[lc], c_p[rc])
            comp[i] = lc
        else:                                     # the patch grows
            cc = lc if lc >= 0 else rc
            c_lo[cc] = min(c_lo[cc], i)
            c_hi[cc] = max(c_hi[cc], i)
            comp[i] = cc
    # the rest of each minimum's share reaches the patch's edge (level 0)
    size = np.zeros(nm)
    for mm in range(nm):
        rt = _find(parent, m_c[mm])
        w0 = (_edge_right(s_w, pen, c_hi[rt], 0.0, hs, nw)
              - _edge_left(s_w, pen, c_lo[rt], 0.0, hs))
        _add_term(terms, nt, mm, m_s[mm], 0.0, w0)
        for t in range(nt[mm]):
            dd = pen[m_i[mm]] - terms[mm, t, 1]
            if dd > 0.0:
                size[mm] += terms[mm, t, 0] * dd ** 1.5
    # the contacts: the deepest minimum first, then the others by their size
    picks = np.full(MAX_CONTACTS, -1, dtype=np.int64)
    deepest = 0
    for mm in range(nm):
        if pen[m_i[mm]] > pen[m_i[deepest]]:
            deepest = mm
    picks[0] = deepest
    used = np.zeros(nm, dtype=np.bool_)
    used[deepest] = True
    for j in range(1, MAX_CONTACTS):
        bst = -1
        for mm in range(nm):
            if not used[mm] and size[mm] > 0.0 and (bst < 0 or size[mm] > size[bst]):
                bst = mm
        if bst < 0:
            break
        picks[j] = bst
        used[bst] = True
    n = 0
    for j in range(MAX_CONTACTS):
        mm = picks[j]
        if mm < 0:
            continue
        i = m_i[mm]
        # parabolic refinement on (i-1, i, i+1)
        sw = wheel[k, 0, i]
        f0, f1, f2 = wheel[k, 1, i], wheel[k, 2, i], wheel[k, 3, i]
        if 0 < i < nw - 1:
            gs = np.empty(3)
            for mq in range(3):
                eta = b + wheel[k, 0, i - 1 + mq]
                zeta = -(r0 + wheel[k, 1, i - 1 + mq])
                q = o + eta * c - zeta * s
                zr, _a, _b, ok = _rail_at(rail, k, nr, q0, dq, q)
                gs[mq] = z + eta * s + zeta * c - zr if ok else 1e30
            den = gs[0] - 2.0 * gs[1] + gs[2]
            if den > 0.0 and gs[0] < 1e29 and gs[2] < 1e29:
                t = 0.5 * (gs[0] - gs[2]) / den
                if t > 1.0:
                    t = 1.0
                if t < -1.0:
                    t = -1.0
                h = hs
                sw = sw + t * h
                # z'' linear between the sample and its neighbour towards the refined point
                # (not the sample's own value): the Hertz stiffness is then continuous where the
                # deepest sample changes, instead of a force step there that a finite-difference
                # Jacobian turns into a stiffness 10^3 too large (issue 13: Newton diverged)
                f2n = wheel[k, 3, i + 1] if t >= 0.0 else wheel[k, 3, i - 1]
                f2t = f2 + abs(t) * (f2n - f2)
                f0 = f0 + t * h * f1
                f1 = f1 + t * h * 0.5 * (f2 + f2t)
                f2 = f2t
        eta = b + sw
        zeta = -(r0 + f0)
        q = o + eta * c - zeta * s
        zr, r1, r2, ok = _rail_at(rail, k, nr, q0, dq, q)
        if not ok:
            continue
        g = z + eta * s + zeta * c - zr
        if g >= 0.0:
            continue
        res[n, 0] = 1.0
        res[n, 1] = -g
        res[n, 2] = sw
        res[n, 3] = q
        res[n, 4] = r1
        res[n, 5] = -f2 / (1.0 + f1 * f1) ** 1.5
        res[n, 6] = -r2 / (1.0 + r1 * r1) ** 1.5
        res[n, 7] = r0 + f0
        res[n, 8] = eta
        res[n, 9] = zeta
        # curvature sum of the interpenetration of each share: the width of its penetrated
        # patch at the share's level (interpolated zero crossings of the sampled gap) fitted by
        # a parabola in the contact plane, ky_i = 8 d_n / w^2. It equals the local curvature sum
        # of a Hertzian contact and stays finite in a conformal one (the S1002 throat arc R13 on
        # the 60E1 gauge corner R13, where the local sum is zero).
        cosd = 1.0 / math.sqrt(1.0 + r1 * r1)
        stretch = math.sqrt(1.0 + f1 * f1)
        for t in range(nt[mm]):
            depth = -g - terms[mm, t, 1]
            if depth <= 0.0:
                continue
            width = terms[mm, t, 2] * stretch
            res[n, 11 + 3 * t] = terms[mm, t, 0]
            res[n, 12 + 3 * t] = depth
            res[n, 13 + 3 * t] = 8.0 * depth * cosd / (width * width) if width > 0.0 else 0.0
            if terms[mm, t, 1] == 0.0:
                res[n, 10] = res[n, 13 + 3 * t]
        n += 1
    return n


@njit(cache=True)
def contact_normal(r, cx, young, nu):
    """Elastic normal force and energy of one contact of :func:`side_contacts` (compiled).

    The sum over the contact's shares of ``w_t K_H(cx, ky_t) d_t^1.5`` (force) and ``w_t 2/5
    K_H d_t^2.5`` (energy), ``d_t`` along the normal and ``ky_t`` the larger of the local
    curvature sum and the share's curvature of the interpenetration (never clamped).

    Parameters
    ----------
    r : ndarray
        one row of ``res`` of :func:`side_contacts` [SI units]
    cx : float
        longitudinal curvature sum [1/m]
    young, nu : float
        Young's modulus [Pa] and Poisson's ratio [-]

    Returns
    -------
    tuple
        ``(N [N], energy [J], ky [1/m]: the force-weighted curvature sum, ok)``; ``ok`` False for
        a non-Hertzian share (a curvature sum <= 0 or an ellipse beyond the Hertz table)
    """
    cd = 1.0 / math.sqrt(1.0 + r[4] * r[4])
    local = r[5] + r[6]
    nf = 0.0
    en = 0.0
    kyw = 0.0
    ok = True
    for t in range(N_TERMS):
        w = r[11 + 3 * t]
        if w <= 0.0:
            continue
        d = r[12 + 3 * t] * cd
        ky = max(local, r[13 + 3 * t])
        if not (ky > 0.0 and cx > 0.0):
            ok = False
            continue
        kh, _mx, _my, hertz_ok = stiffness_kernel(cx, ky, young, nu)
        if not hertz_ok:
            ok = False
            continue
        f = w * kh * d ** 1.5
        nf += f
        en += 0.4 * w * kh * d ** 2.5
        kyw += f * ky
    return nf, en, (kyw / nf if nf > 0.0 else max(local, r[10])), ok


@njit(cache=True)
def reference_kernel(wheel, nwheel, rail, nrail, sp, alpha, material, y_rel, ga, z, roll,
                     vy, vz, roll_rate, yaw, yaw_rate, spin_rate, speed, out, extra):
    """Elastic two-point contact forces on one wheelset (compiled kernel).

    Fills ``out`` (layout of :data:`exurail.methods.contact_forces.OUT_KEYS`; per side the
    deepest contact, with the normal and friction forces summed over the side's contacts) and
    ``extra`` (:data:`EXTRA_KEYS`). Normal force ``N = K_H d^1.5 (1 + 1.5 alpha d_dot)``.

    Parameters
    ----------
    wheel : ndarray
        sampled wheel profiles, (2, 4, n): per side s, z(s), z'(s), z''(s) [m, m, -, 1/m]
    nwheel : ndarray of int
        number of valid wheel samples per side
    rail : ndarray
        sampled rail heights on the side-frame grid, (2, 3, n): z, z', z'' [m, -, 1/m]
    nrail : ndarray of int
        number of valid rail samples per side
    sp : ndarray
        side parameters, (2, 4): b, r0, q_grid0, grid step [m]
    alpha : float
        Hunt-Crossley damping [s/m]
    material : ndarray
        material and friction vector [SI units,
        :func:`~exurail.methods.contact_forces.material_vector`]
    y_rel : float
        lateral position relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    z : float
        axle height [m]
    roll : float
        roll [rad], positive: left side up
    vy : float
        lateral velocity of the wheelset centre [m/s]
    vz : float
        vertical velocity of the wheelset centre [m/s]
    roll_rate : float
        roll rate [rad/s]
    yaw : float
        yaw angle [rad], positive about Z (nose to the left)
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    out : ndarray
        output [SI units, layout of :data:`exurail.methods.contact_forces.OUT_KEYS`]
    extra : ndarray
        extra outputs [SI units, :data:`EXTRA_KEYS`]

    Returns
    -------
    int
        0, 5 (non-Hertzian contact: a curvature sum <= 0 or an ellipse beyond the Hertz table,
        never clamped; the forces are those of the other contacts, so that a Newton iterate stays
        defined, and the converged state stops the run), 7 (a non-finite value), 8 (a wheel off
        the rail) or 9 (penetration beyond MAX_PENETRATION): the codes of
        :data:`exurail.methods.contact_forces.STATUS`

    References
    ----------
    K.H. Hunt & F.R.E. Crossley, J. Appl. Mech. 42 (1975) 440-445 (damping); Hertz, Kalker and
    Polach as in :mod:`exurail.mechanics`.
    """
    found = np.zeros((2, MAX_CONTACTS, N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    if reference_search(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll, found, ncont) != 0:
        return 8
    return reference_forces(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw,
                            yaw_rate, spin_rate, speed, out, extra)


@njit(cache=True)
def reference_search(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll, found, ncont):
    """The online search of both sides, positions only (compiled kernel).

    Rigid rails: :func:`reference_search_rails` with the rails at rest.

    Parameters
    ----------
    wheel : ndarray
        sampled wheel profiles, (2, 4, n): per side s, z(s), z'(s), z''(s) [m, m, -, 1/m]
    nwheel : ndarray of int
        number of valid wheel samples per side
    rail : ndarray
        sampled rail heights on the side-frame grid, (2, 3, n): z, z', z'' [m, -, 1/m]
    nrail : ndarray of int
        number of valid rail samples per side
    sp : ndarray
        side parameters, (2, 4): b, r0, q_grid0, grid step [m]
    y_rel : float
        lateral position relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    found : ndarray
        output per side, as ``res`` of :func:`side_contacts`, (2, MAX_CONTACTS, N_COL) [SI
        units]
    ncont : ndarray of int
        output: the number of contacts per side

    Returns
    -------
    int
        0, or 8 (a wheel off the rail)
    """
    return reference_search_rails(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll,
                                  _RAILS_AT_REST, found, ncont)


@njit(cache=True)
def reference_search_rails(wheel, nwheel, rail, nrail, sp, y_rel, ga, z, roll, rails, found,
                           ncont):
    """:func:`reference_search` with each rail displaced (the moving-mass track).

    Each side's search sees the wheelset relative to its own rail: ``y_rel - u_s`` and ``z -
    w_s`` (the profiles translate rigidly; rail roll is not modelled). With all four zero this
    is the rigid search, bit for bit.

    Parameters
    ----------
    wheel, nwheel, rail, nrail, sp : ndarray
        as :func:`reference_search` [SI units]
    y_rel : float
        lateral position relative to the track centre line [m], positive to the left
    ga : float
        gauge irregularity [m]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    rails : ndarray
        (u_L, w_L, u_R, w_R): lateral (+ to the left, track frame) and vertical (+ up)
        displacement of the left and right rail [m]
    found : ndarray
        output per side, (2, MAX_CONTACTS, N_COL) [SI units]
    ncont : ndarray of int
        output: the number of contacts per side

    Returns
    -------
    int
        0, or 8 (a wheel off the rail)
    """
    for side in range(2):
        sgn = 1.0 if side == 0 else -1.0
        o = sgn * (y_rel - rails[2 * side]) - 0.5 * ga
        n = side_contacts(wheel, nwheel, rail, nrail, sp, side, o, z - rails[2 * side + 1],
                          sgn * roll, found[side])
        if n < 0:
            return 8
        ncont[side] = n
    return 0


@njit(cache=True)
def reference_forces(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw, yaw_rate,
                     spin_rate, speed, out, extra):
    """Forces of the contacts found by :func:`reference_search` at the given velocities (compiled).

    The part of :func:`reference_kernel` after the search; the Jacobian's velocity columns reuse
    one search. Same outputs and statuses.

    Parameters
    ----------
    found : ndarray
        the contacts of :func:`reference_search` [SI units]
    ncont : ndarray of int
        number of contacts per side
    alpha : float
        Hunt-Crossley damping [s/m]
    material : ndarray
        material and friction vector [SI units]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    vy : float
        lateral velocity of the wheelset centre [m/s]
    vz : float
        vertical velocity of the wheelset centre [m/s]
    roll_rate : float
        roll rate [rad/s]
    yaw : float
        yaw angle [rad], positive about Z (nose to the left)
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    out : ndarray
        output [SI units, layout of :data:`exurail.methods.contact_forces.OUT_KEYS`]
    extra : ndarray
        extra outputs [SI units, :data:`EXTRA_KEYS`]

    Returns
    -------
    int
        a status of :data:`exurail.methods.contact_forces.STATUS` (0 ok)

    References
    ----------
    K.H. Hunt & F.R.E. Crossley, J. Appl. Mech. 42 (1975) 440-445.
    """
    return reference_forces_rails(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw,
                                  yaw_rate, spin_rate, speed, _RAILS_AT_REST, out, extra)


@njit(cache=True)
def reference_forces_rails(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw,
                           yaw_rate, spin_rate, speed, rails_t, out, extra):
    """:func:`reference_forces` with moving rails (compiled).

    Each side's approach rate and creepages use the wheel's velocity relative to its rail
    (``vy - du_s/dt``, ``vz - dw_s/dt``); the rails translate, so the relative angular velocity
    is the wheelset's. With all four zero this is :func:`reference_forces`, bit for bit.

    Parameters
    ----------
    found, ncont : ndarray
        the contacts of :func:`reference_search_rails` [SI units]
    alpha : float
        Hunt-Crossley damping [s/m]
    material : ndarray
        material and friction vector [SI units]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    vy, vz : float
        lateral and vertical velocity of the wheelset centre [m/s]
    roll_rate : float
        roll rate [rad/s]
    yaw : float
        yaw angle [rad]
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s]
    speed : float
        forward speed V [m/s]
    rails_t : ndarray
        (du_L, dw_L, du_R, dw_R)/dt: the rails' lateral and vertical velocities, track frame
        [m/s]
    out, extra : ndarray
        outputs as :func:`reference_forces` [SI units]

    Returns
    -------
    int
        a status of :data:`exurail.methods.contact_forces.STATUS` (0 ok)
    """
    young, nu = material[0], material[1]
    for i in range(out.size):
        out[i] = 0.0
    for i in range(extra.size):
        extra[i] = 0.0
    out[6] = roll
    out[7] = z
    out[8] = roll_rate
    out[9] = vz
    cps, sps = math.cos(yaw), math.sin(yaw)
    wx, wy, wz = angular_velocity(yaw, roll, spin_rate, roll_rate, yaw_rate)
    status = 0
    nonhertz = False
    for side in range(2):
        sgn = 1.0 if side == 0 else -1.0
        res = found[side]
        n = ncont[side]
        base = 10 + side * 14
        extra[6 + side] = n
        ntot = 0.0
        n_main = 0.0
        fy_track = 0.0
        fz_track = 0.0
        tail = I_TAIL + side * N_TAIL
        vys = vy - rails_t[2 * side]          # relative to the side's rail
        vzs = vz - rails_t[2 * side + 1]
        for j in range(n):
            pen_v = res[j, 1]
            if pen_v > MAX_PENETRATION:
                status = 9
            slope = res[j, 4]
            delta = math.atan(slope)          # side frame: positive towards the centre
            cd, sd = math.cos(delta), math.sin(delta)
            d = pen_v * cd
            eta, zeta = res[j, 8], res[j, 9]
            c_s, s_s = math.cos(sgn * roll), math.sin(sgn * roll)
            lat = eta * c_s - zeta * s_s      # side frame, relative to the wheelset centre
            ver = eta * s_s + zeta * c_s
            # track frame: contact point (yaw applied) and normal (from rail into wheel)
            px, py, pz = -sgn * lat * sps, sgn * lat * cps, ver
            nx, ny, nz = 0.0, -sgn * sd, cd
            r = res[j, 7]
            cx = cd / r
            # the elastic force summed over the point's shares of its penetrated region, each
            # with the larger of the local curvature sum and that of its interpenetration
            # (conformal contact), never clamped; ky the force-weighted curvature sum
            n_el, _en, ky, hertz_ok = contact_normal(res[j], cx, young, nu)
            if not hertz_ok:
                nonhertz = True               # non-Hertzian: as the constraint kernel
            if not n_el > 0.0:
                continue
            # approach rate: the rate of the penetration of this (yaw-free) geometry, from the
            # lateral, vertical and roll motion only; the spin's components of a yawed wheel
            # (-spin sin(yaw) about X) roll the profile along itself and are no approach
            vpy = vys - roll_rate * pz
            vpz = vzs + roll_rate * py
            d_dot = -(vpy * ny + vpz * nz)
            nf = n_el * (1.0 + 1.5 * alpha * d_dot)
            if nf <= 0.0:
                continue
            (fx, fy, xi_x, xi_y, phi, a, b, fvx, fvy, fvz, fr_y,
             fr_z) = creep_force(nf, cx, ky, px, py, pz, nx, ny, nz, vys, vzs, wx, wy, wz, speed,
                                 material)
            out[0] += fvx
            out[1] += fvy
            out[2] += fvz
            out[3] += py * fvz - pz * fvy
            out[4] += pz * fvx - px * fvz
            out[5] += px * fvy - py * fvx
            ntot += nf
            fy_track += fr_y
            fz_track += fr_z
            out[tail] += fvy
            out[tail + 1] += fvz
            out[tail + 5] += py * fr_z - pz * fr_y
            if j == 0:
                n_main = nf
                store_contact(out, base, fx, fy, xi_x, xi_y, phi, a, b)
                out[base + 8] = delta
                out[base + 9] = r
                out[base + 12] = py
                out[base + 13] = pz
                extra[4 + side] = d
            else:
                extra[2 * side] = nf
                extra[2 * side + 1] = delta
                out[tail + 2] = nf
                out[tail + 3] = delta
        # the side's deepest contact is its primary point (N_s), the others its second (N2_s)
        out[base] = n_main
        out[tail + 2] = ntot - n_main
        out[tail + 4] = ntot
        out[base + 10] = fy_track
        out[base + 11] = fz_track
    for i in range(out.size):
        if not math.isfinite(out[i]):
            return 7
    for i in range(extra.size):
        if not math.isfinite(extra[i]):
            return 7
    return 5 if nonhertz else status


def check_layout():  # pragma: no cover - guards the hard-coded offsets above
    """Raise RuntimeError if the output layout of :mod:`exurail.methods.contact_forces` changed.

    The kernels here write to hard-coded offsets of ``OUT_KEYS``; this guards them at import.
    """
    if not (OUT_KEYS[10] == "N_left" and OUT_KEYS[24] == "N_right" and N_OUT == 52
            and OUT_KEYS[I_TAIL] == "force_Y_left"):
        raise RuntimeError("exurail.methods.reference: output layout changed in contact_forces")


check_layout()
