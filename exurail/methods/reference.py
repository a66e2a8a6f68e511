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

The model is split by concern; every public name keeps its import path here (re-exported,
listed in ``__all__``): :mod:`~exurail.methods.online_search` (the online search on the sampled
profiles: :func:`side_gap`, :func:`side_contacts`, :func:`reference_search`),
:mod:`~exurail.methods.elastic_contact` (the elastic forces of the contacts found:
:func:`contact_normal`, :func:`reference_forces`, the extra outputs :data:`EXTRA_KEYS`) and
:mod:`~exurail.methods.reference_track` (the track: rigid rails or :class:`MovingMassTrack`).
This module keeps the model itself (:class:`ReferenceModel`: the sampled profiles, the
methods' contract) and the per-evaluation kernel :func:`reference_kernel`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from ..geometry.placement import RAIL_GRID_STEP, WheelsetTrack
# the model's parts (re-exported: every import path of exurail.methods.reference keeps working)
from .online_search import (MAX_CONTACTS, MAX_MINIMA, MAX_PENETRATION, N_COL, N_TERMS,
                            SEPARATION, reference_search, reference_search_rails,
                            side_contacts, side_gap)
from .elastic_contact import (EXTRA_KEYS, HUNT_CROSSLEY_ALPHA, check_layout, contact_normal,
                              reference_forces, reference_forces_rails)
from .reference_track import TRACK_MODELS, MovingMassTrack

__all__ = [
    # online_search
    "MAX_CONTACTS", "MAX_MINIMA", "MAX_PENETRATION", "N_COL", "N_TERMS", "SEPARATION",
    "reference_search", "reference_search_rails", "side_contacts", "side_gap",
    # elastic_contact
    "EXTRA_KEYS", "HUNT_CROSSLEY_ALPHA", "check_layout", "contact_normal", "reference_forces",
    "reference_forces_rails",
    # reference_track
    "TRACK_MODELS", "MovingMassTrack",
    # this module
    "ONLINE_STEP", "ReferenceModel", "reference_kernel",
]

#: Wheel sampling of the online search [m].
ONLINE_STEP = 1e-4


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
