"""The lift-off and derailment criteria the wheelset elements share (MODEL.md §18, issue 8).

The lift-off modes and thresholds, the time window over which the lift-off and friction-clip
criteria average (:class:`TimeWindow`), the flange's steepest contact angle
(:func:`steepest_flange`, :func:`steepest_flange_angle`) and Nadal's limit
(:func:`nadal_limit`). Used by :class:`~exurail.mbs.wheelset_element.WheelsetContact` and the
reference's elements; re-exported by :mod:`exurail.mbs.wheelset`.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

#: what the constraint methods do where a wheel's normal force from the full balance is tensile
#: on the lift-off window's mean (model key ``liftoff``): stop the run, or release that wheel's
#: contact constraint until its gap closes (a flight; :class:`exurail.mbs.contact.WheelRailContact`)
LIFTOFF_MODES = ("flight", "stop")
#: a contact angle above this is called a flange contact in messages [rad]
FLANGE_ANGLE = 0.5
#: flange climb: lift of the wheel beyond its height at the flange's steepest angle [m]
CLIMB_LIFT = 0.005
#: flange climb: distance over which Y/Q above Nadal's limit means derailment [m] (EN 14363)
NADAL_DISTANCE = 2.0


class TimeWindow:
    """Samples over the last seconds of a run, each weighted by the time since the one before.

    The pre-step's criteria over the lift-off window use it
    (:meth:`WheelsetContact._unloading`, :meth:`WheelsetContact._jammed`). ``entries`` holds
    ``(dt, *values)``; ``span`` is their summed dt [s]. The oldest entry is dropped while the
    rest still span the window's length.
    """

    def __init__(self):
        self.entries = deque()
        self.span = 0.0
        self._t = None

    def push(self, t: float, length: float, *values) -> None:
        """Add a sample and trim the window.

        Parameters
        ----------
        t : float
            the sample's time [s]
        length : float
            the window's length [s]
        *values : float
            the sample's values
        """
        dt = t - self._t if self._t is not None else 0.0
        self._t = t
        entries = self.entries
        entries.append((dt, *values))
        span = self.span + dt
        while len(entries) > 1 and span - entries[0][0] >= length:
            span -= entries.popleft()[0]
        self.span = span

    def full(self, length: float) -> bool:
        """Whether the samples span the window.

        Parameters
        ----------
        length : float
            the window's length [s]

        Returns
        -------
        bool
            True once ``span`` reaches ``length``
        """
        return self.span >= length - 1e-12

    def mean(self, k: int) -> float:
        """Time-weighted mean of one of the values over the window.

        Parameters
        ----------
        k : int
            index of the value in ``*values`` of :meth:`push`

        Returns
        -------
        float
            the mean (the values' unit)
        """
        return sum(e[0] * e[1 + k] for e in self.entries) / self.span


def steepest_flange(method):
    """Per side the lateral position of the flange's steepest contact angle and the wheel's lift there.

    On ideal track; the lift is the wheel's height ``z +- b0 roll`` (left: ``+``).

    Parameters
    ----------
    method : ContactMethod
        the contact method

    Returns
    -------
    tuple
        per side ``(y', lift)`` [m, m]
    """
    lo, hi = -0.015, 0.015
    rng = getattr(method, "u_range", None)
    if rng is not None:
        lo, hi = max(lo, rng[0]), min(hi, rng[1])
    ct = getattr(method, "contact_table", None)
    if ct is not None:
        lo, hi = max(lo, float(ct.y[0])), min(hi, float(ct.y[-1]))
    y = np.linspace(lo, hi, 1201)
    g = method.geometry(y, 0.0)
    out = []
    for sgn, key in ((1.0, "delta_left_rad"), (-1.0, "delta_right_rad")):
        # the first maximum from the centre outwards (a fit's held flange angle is a plateau:
        # its start, on both sides)
        idx = np.flatnonzero(sgn * y > 0)
        idx = idx[np.argsort(np.abs(y[idx]), kind="stable")]
        i = idx[int(np.argmax(g[key][idx]))]
        out.append((float(y[i]), float(g["z_m"][i] + sgn * method.track.b0 * g["roll_rad"][i])))
    return tuple(out)


def steepest_flange_angle(method, steep):
    """Per side the contact angle at the flange's steepest point (ideal track).

    Parameters
    ----------
    method : ContactMethod
        the contact method
    steep : tuple
        :func:`steepest_flange` of the method

    Returns
    -------
    tuple of float
        left and right contact angle [rad]
    """
    g = method.geometry(np.array([steep[0][0], steep[1][0]]), 0.0)
    return (float(g["delta_left_rad"][0]), float(g["delta_right_rad"][1]))


def nadal_limit(delta, friction):
    """Nadal's limit of Y/Q for a flange contact angle and a friction coefficient.

    ``(tan(delta) - mu) / (1 + mu tan(delta))`` (1.12 at 70 deg, mu 0.4).

    Parameters
    ----------
    delta : float
        flange contact angle [rad]
    friction : float
        friction coefficient mu [-]

    Returns
    -------
    float
        the limit of Y/Q [-]

    References
    ----------
    M.J. Nadal, "Théorie de la stabilité des locomotives", Annales des Mines 10 (1896); EN 14363.
    """
    t = math.tan(delta)
    return (t - friction) / (1.0 + friction * t)
