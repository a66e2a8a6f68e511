"""Track design as data: tangent, transition, circular arc, transition back, tangent (issue 12).

A :class:`TrackDesign` is a list of segments along the centre line; the station ``s`` [m] is
the arc length along the centre line (``x_m`` of a run on a curve). Every quantity is a function
of ``s``:

* curvature ``kappa(s)`` [1/m], positive for a curve to the **left** (exurail's +Y; GENSYS and
  ORVD count curvature positive to the right), and its rate ``dkappa/ds`` [1/m^2];
* cant [m], the height of the outer rail over the inner one (``cant_m > 0`` raises the outer
  rail: for a left curve the right rail), measured over :data:`CANT_BASE_M` = 1.5 m. Inside,
  :meth:`TrackDesign.cant` is signed like the cross level ``cl`` of the irregularities: the
  left rail's height over the right one, so a left curve with positive cant has ``cant(s) < 0``.
  The cant angle ``phi_t = asin(cant(s) / 1.5)`` [rad] is the track's roll about +X (a
  wheelset's roll: positive with the left side up), and ``dphi_t/ds`` its rate. exurail rotates
  the track cross-section **about the centre line** (the rail-top point midway between the
  rails); GENSYS rotates it about the low rail;
* heading ``theta(s) = integral kappa ds`` [rad] and the plan position ``(X(s), Y(s))`` [m] of the
  centre line (origin at ``s = 0``, heading 0 there).

A transition blends curvature and cant from the previous segment's end values to its own with
the same shape ``b(xi)``, ``xi`` in [0, 1] over its length: the clothoid ``b = xi`` (linear
curvature) or the cubic ``b = 3 xi^2 - 2 xi^3`` (zero curvature rate at both ends). Cant is
ramped with the curvature. Tangents and arcs hold the curvature and cant constant; curvature
and cant change only in transitions (a jump is refused), and the first segment is tangent track
without cant, which extends behind the start (``s < 0``) without end, as the last segment
extends beyond the end: every wheelset of a vehicle has track under it.

Pure: no Exudyn, no matplotlib.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

#: the lateral base of the cant (the rails' contact-point spacing) [m]
CANT_BASE_M = 1.5
#: transition shapes
SHAPES = ("clothoid", "cubic")
#: the largest cant admitted [m] (EN 13803 allows 160-180 mm; 200 mm is beyond any design)
MAX_CANT_M = 0.2
#: the smallest curve radius admitted [m]
MIN_RADIUS_M = 50.0

_GL_X, _GL_W = np.polynomial.legendre.leggauss(24)


@dataclass(frozen=True)
class Segment:
    """One piece of the layout.

    Parameters
    ----------
    kind : str
        ``tangent``, ``transition`` or ``arc``
    length : float
        length along the centre line [m]
    curvature : float
        curvature at the segment's end [1/m] (constant over a tangent (0) or an arc)
    cant : float
        cant at the segment's end [m]
    """

    kind: str
    length: float
    curvature: float = 0.0
    cant: float = 0.0


def _blend(shape, xi):
    """``(b, db/dxi, B)`` with ``B = integral_0^xi b``."""
    if shape == "clothoid":
        return xi, np.ones_like(xi), 0.5 * xi * xi
    return 3 * xi ** 2 - 2 * xi ** 3, 6 * xi - 6 * xi ** 2, xi ** 3 - 0.5 * xi ** 4


class TrackDesign:
    """A track layout over the station s (see the module docstring for the conventions).

    Parameters
    ----------
    segments : sequence of Segment
        the layout, from the start; the first is tangent track without cant
    shape : str
        the transitions' shape, ``clothoid`` or ``cubic``
    source : str
        where the layout comes from (named in messages)

    Raises
    ------
    InputError
        a segment of unknown kind, a negative or non-finite length, a first segment that is not
        tangent track without cant, a curvature or cant that jumps between segments, a radius
        below :data:`MIN_RADIUS_M`, a cant above :data:`MAX_CANT_M`, or an unknown shape
    """

    def __init__(self, segments, shape: str = "clothoid", source: str = "track design"):
        self.source = source
        if shape not in SHAPES:
            raise InputError(f"{source}: transition_shape = {shape!r}: expected "
                             f"{' or '.join(SHAPES)}")
        self.shape = shape
        segs = [s for s in segments]
        if not segs or segs[0].kind != "tangent" or segs[0].cant != 0.0:
            raise InputError(f"{source}: the layout must start with tangent track without cant "
                             "(curvature and cant start from tangent track)")
        k_prev, h_prev = 0.0, 0.0
        for i, s in enumerate(segs):
            if s.kind not in ("tangent", "transition", "arc"):
                raise InputError(f"{source}: segment {i}: kind {s.kind!r}: expected tangent, "
                                 "transition or arc")
            if not (math.isfinite(s.length) and s.length >= 0.0):
                raise InputError(f"{source}: segment {i} ({s.kind}): length = {s.length!r} m "
                                 "must be finite and >= 0")
            if not (math.isfinite(s.curvature) and math.isfinite(s.cant)):
                raise InputError(f"{source}: segment {i} ({s.kind}): curvature and cant must be "
                                 "finite")
            if abs(s.curvature) > 1.0 / MIN_RADIUS_M:
                raise InputError(f"{source}: segment {i}: radius {1 / abs(s.curvature):g} m is "
                                 f"below {MIN_RADIUS_M:g} m")
            if abs(s.cant) > MAX_CANT_M:
                raise InputError(f"{source}: segment {i}: cant_m = {s.cant:g} m is above "
                                 f"{MAX_CANT_M:g} m")
            if s.kind == "tangent" and s.curvature != 0.0:
                raise InputError(f"{source}: segment {i}: a tangent has zero curvature")
            if s.kind != "transition" and (s.curvature != k_prev or s.cant != h_prev):
                raise InputError(f"{source}: segment {i} ({s.kind}): curvature or cant jump from "
                                 f"{k_prev:g} 1/m, {h_prev:g} m to {s.curvature:g} 1/m, "
                                 f"{s.cant:g} m; they change only in transitions")
            k_prev, h_prev = s.curvature, s.cant
        self.segments = tuple(segs)
        # per segment: start station, start curvature, start cant, start heading, start position
        n = len(segs)
        self._s0 = np.zeros(n)
        self._k0 = np.zeros(n)
        self._h0 = np.zeros(n)
        self._t0 = np.zeros(n)
        self._p0 = np.zeros((n, 2))
        s0, k0, h0, t0, p0 = 0.0, 0.0, 0.0, 0.0, np.zeros(2)
        for i, seg in enumerate(segs):
            self._s0[i], self._k0[i], self._h0[i], self._t0[i] = s0, k0, h0, t0
            self._p0[i] = p0
            end = np.array([s0 + seg.length])
            t_end = float(self._heading_in(i, end)[0])
            p0 = p0 + self._chord(i, s0, s0 + seg.length)
            s0, k0, h0, t0 = s0 + seg.length, seg.curvature, seg.cant, t_end
        self.length = s0

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def standard(cls, radius: float, cant: float = 0.0, tangent: float = 50.0,
                 transition: float = 50.0, arc: float = 200.0, shape: str = "clothoid",
                 source: str = "layout"):
        """Tangent, transition, arc, a transition of the same length back, tangent to the end.

        Parameters
        ----------
        radius : float
            curve radius [m], positive to the left; ``inf`` (or -inf): tangent track throughout
        cant : float
            cant in the arc [m] (> 0 raises the outer rail)
        tangent : float
            tangent before the curve [m], >= 0
        transition : float
            length of each transition [m], > 0 for a curve
        arc : float
            length of the circular arc [m], >= 0
        shape : str
            ``clothoid`` or ``cubic``
        source : str
            named in messages

        Returns
        -------
        TrackDesign
            the layout

        Raises
        ------
        InputError
            naming the key (``curve_radius_m``, ``cant_m``, ``tangent_m``, ``transition_m``,
            ``arc_m``) of a value the layout cannot have
        """
        vals = {"curve_radius_m": radius, "cant_m": cant, "tangent_m": tangent,
                "transition_m": transition, "arc_m": arc}
        for k, v in vals.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
                raise InputError(f"{source}: {k} = {v!r} is not a number")
        if radius == 0.0:
            raise InputError(f"{source}: curve_radius_m = 0: a curve radius must be nonzero "
                             "(inf: tangent track)")
        if math.isfinite(radius) and abs(radius) < MIN_RADIUS_M:
            raise InputError(f"{source}: curve_radius_m = {radius:g} m: |R| below "
                             f"{MIN_RADIUS_M:g} m is not admitted")
        if not abs(cant) <= MAX_CANT_M:
            raise InputError(f"{source}: cant_m = {cant:g} m is above {MAX_CANT_M:g} m (cant is "
                             "the height difference of the rails over 1.5 m, in metres)")
        for k in ("tangent_m", "transition_m", "arc_m"):
            if not (math.isfinite(vals[k]) and vals[k] >= 0.0):
                extra = (" (curvature and cant must start from tangent track: the run starts "
                         "on the tangent before the curve)") if k == "tangent_m" else ""
                raise InputError(f"{source}: {k} = {vals[k]:g} m must be finite and >= 0{extra}")
        if not math.isfinite(radius):
            if cant != 0.0:
                raise InputError(f"{source}: cant_m = {cant:g} m on tangent track "
                                 "(curve_radius_m = inf): cant belongs to a curve")
            return cls([Segment("tangent", float(tangent))], shape, source)
        if transition <= 0.0:
            raise InputError(f"{source}: transition_m = {transition:g} m: a curve needs "
                             "transitions of positive length (curvature and cant change only "
                             "in transitions)")
        # cant raises the outer rail: for a left curve the right rail (the left rail's height
        # over the right one, cross-level sign, is -cant): the track rolls to the left, phi_t < 0
        k, h = 1.0 / float(radius), -float(cant) * (1.0 if radius > 0 else -1.0)
        return cls([Segment("tangent", float(tangent)),
                    Segment("transition", float(transition), k, h),
                    Segment("arc", float(arc), k, h),
                    Segment("transition", float(transition), 0.0, 0.0),
                    Segment("tangent", 0.0)], shape, source)

    # -- evaluation -------------------------------------------------------------------------
    def _index(self, s):
        i = np.searchsorted(self._s0, s, side="right") - 1
        return np.clip(i, 0, len(self.segments) - 1)

    def _local(self, s):
        """Per station: segment index, xi (clipped to [0, 1] inside finite segments), blend."""
        s = np.asarray(s, dtype=float)
        i = self._index(s)
        L = np.array([g.length for g in self.segments])[i]
        with np.errstate(invalid="ignore", divide="ignore"):
            xi = np.where(L > 0, (s - self._s0[i]) / np.where(L > 0, L, 1.0), 0.0)
        kind = np.array([g.kind for g in self.segments])[i]
        trans = kind == "transition"
        xi_t = np.clip(xi, 0.0, 1.0)
        b, db, B = _blend(self.shape, xi_t)
        return i, L, xi_t, trans, b, db, B

    def _ends(self, i):
        k1 = np.array([g.curvature for g in self.segments])[i]
        h1 = np.array([g.cant for g in self.segments])[i]
        return k1, h1

    def curvature(self, s):
        """Curvature kappa(s) [1/m], positive to the left.

        Parameters
        ----------
        s : float or array_like
            station [m] (any value: tangent behind the start and beyond the end)

        Returns
        -------
        ndarray
            curvature [1/m]
        """
        i, L, xi, trans, b, db, B = self._local(s)
        k1, _h1 = self._ends(i)
        return np.where(trans, self._k0[i] + (k1 - self._k0[i]) * b, k1)

    def curvature_rate(self, s):
        """dkappa/ds [1/m^2] (inside a transition; zero elsewhere).

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            curvature rate [1/m^2]
        """
        s = np.asarray(s, dtype=float)
        i, L, xi, trans, b, db, B = self._local(s)
        k1, _h1 = self._ends(i)
        inside = trans & (s >= self._s0[i]) & (s <= self._s0[i] + L) & (L > 0)
        return np.where(inside, (k1 - self._k0[i]) * db / np.where(L > 0, L, 1.0), 0.0)

    def cant(self, s):
        """Signed cant [m]: the left rail's height over the right one (the cross-level sign).

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            cant [m]
        """
        i, L, xi, trans, b, db, B = self._local(s)
        _k1, h1 = self._ends(i)
        return np.where(trans, self._h0[i] + (h1 - self._h0[i]) * b, h1)

    def cant_angle(self, s):
        """Cant angle phi_t(s) = asin(cant(s) / 1.5 m) [rad], the track's roll about +X.

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            cant angle [rad]
        """
        return np.arcsin(self.cant(s) / CANT_BASE_M)

    def cant_rate(self, s):
        """dphi_t/ds [rad/m].

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            cant-angle rate [rad/m]
        """
        s = np.asarray(s, dtype=float)
        i, L, xi, trans, b, db, B = self._local(s)
        _k1, h1 = self._ends(i)
        inside = trans & (s >= self._s0[i]) & (s <= self._s0[i] + L) & (L > 0)
        dh = np.where(inside, (h1 - self._h0[i]) * db / np.where(L > 0, L, 1.0), 0.0)
        h = self.cant(s)
        return dh / np.sqrt(CANT_BASE_M ** 2 - h ** 2)

    def _heading_in(self, i, s):
        """Heading at stations ``s`` measured within segment ``i`` (may lie beyond it)."""
        seg = self.segments[i]
        d = s - self._s0[i]
        k0 = self._k0[i]
        if seg.kind != "transition" or seg.length == 0.0:
            return self._t0[i] + k0 * d
        L = seg.length
        xi = np.clip(d / L, 0.0, 1.0)
        _b, _db, B = _blend(self.shape, xi)
        inside = self._t0[i] + L * (k0 * xi + (seg.curvature - k0) * B)
        return inside + seg.curvature * np.maximum(d - L, 0.0) + k0 * np.minimum(d, 0.0)

    def heading(self, s):
        """Heading theta(s) [rad] of the centre line (0 at s = 0; increasing in a left curve).

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            heading [rad]
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        i = self._index(s)
        out = np.empty_like(s)
        for j in np.unique(i):
            m = i == j
            out[m] = self._heading_in(int(j), s[m])
        return out

    def _chord(self, i, sa, sb):
        """integral over [sa, sb] of (cos theta, sin theta) ds within segment i (Gauss-Legendre,
        24 points: the heading is a polynomial of degree <= 4 in s)."""
        if sb == sa:
            return np.zeros(2)
        half, mid = 0.5 * (sb - sa), 0.5 * (sb + sa)
        # split long pieces so that the heading change per piece stays small
        n = max(1, int(math.ceil(abs(sb - sa) / 50.0)))
        acc = np.zeros(2)
        edges = np.linspace(sa, sb, n + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            half, mid = 0.5 * (b - a), 0.5 * (b + a)
            t = self._heading_in(i, mid + half * _GL_X)
            acc += half * np.array([np.dot(_GL_W, np.cos(t)), np.dot(_GL_W, np.sin(t))])
        return acc

    def position(self, s):
        """Plan position (X, Y) [m] of the centre line at station s (origin and heading 0 at s = 0).

        Parameters
        ----------
        s : float or array_like
            station [m]

        Returns
        -------
        ndarray
            ``(..., 2)``: X, Y [m]
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        i = self._index(s)
        out = np.empty(s.shape + (2,))
        for k, (sk, ik) in enumerate(zip(s, i)):
            out[k] = self._p0[ik] + self._chord(int(ik), float(self._s0[ik]), float(sk))
        return out

    def uncompensated_acceleration(self, s, speed, gravity=9.81):
        """Uncompensated lateral acceleration in the track plane [m/s^2].

        ``V^2 kappa cos phi_t + g sin phi_t`` with the signed curvature ``kappa`` (positive to
        the left) and the signed cant angle ``phi_t`` (the track's roll about +X, negative in a
        left curve with cant); the result is positive towards +Y (the left), which in a left
        curve is towards the curve's centre: there it is MODEL.md §18's
        ``V^2 kappa cos|phi_t| - g sin|phi_t|`` (the lateral force the track must apply per unit
        mass; a passenger feels it outwards).

        Parameters
        ----------
        s : float or array_like
            station [m]
        speed : float
            forward speed V [m/s]
        gravity : float
            g [m/s^2]

        Returns
        -------
        ndarray
            acceleration [m/s^2]
        """
        phi = self.cant_angle(s)
        return speed ** 2 * self.curvature(s) * np.cos(phi) + gravity * np.sin(phi)

    @property
    def is_tangent(self) -> bool:
        """True when the curvature and cant are zero everywhere."""
        return all(g.curvature == 0.0 and g.cant == 0.0 for g in self.segments)

    def arrays(self, s_start: float, s_end: float, step: float = 0.1):
        """``(s0, ds, kappa, phi_t)`` on a uniform grid for the per-step kernels.

        :func:`exurail.track.irregularities.lookup_kernel` returns ``kappa, phi_t`` and their
        rates from them.

        Parameters
        ----------
        s_start, s_end : float
            the stations to cover [m] (the grid extends one step beyond both)
        step : float
            grid step [m]

        Returns
        -------
        s0 : float
            first grid point [m]
        ds : float
            grid step [m]
        kappa, phi_t : ndarray
            curvature [1/m] and cant angle [rad] on the grid
        """
        if not (math.isfinite(s_start) and math.isfinite(s_end) and s_end > s_start):
            raise InputError(f"{self.source}: arrays: s_end = {s_end!r} must exceed "
                             f"s_start = {s_start!r}")
        n = int(math.ceil((s_end - s_start) / step)) + 3
        s = s_start - step + step * np.arange(n)
        return (float(s[0]), float(step), np.ascontiguousarray(self.curvature(s)),
                np.ascontiguousarray(self.cant_angle(s)))

    def describe(self) -> str:
        """One line per segment (for summaries).

        Returns
        -------
        str
            the layout
        """
        parts = []
        for g in self.segments:
            r = "inf" if g.curvature == 0 else f"{1 / g.curvature:g}"
            parts.append(f"{g.kind} {g.length:g} m (R {r} m, cant {g.cant * 1e3:g} mm)")
        return f"{self.shape}: " + ", ".join(parts)


def design_from_model(model, distance: float | None = None, start: float = 0.0) -> TrackDesign:
    """The layout of a model's ``[layout]`` keys (:func:`TrackDesign.standard`).

    Parameters
    ----------
    model : mapping
        ``curve_radius_m``, ``cant_m``, ``tangent_m``, ``transition_m``, ``arc_m``,
        ``transition_shape`` (a :class:`exurail.modelfile.Model` or a dict)
    distance : float or None
        the run's distance [m]: when given, the entry transition must end within it
    start : float
        the run's start station [m]: it must lie on the tangent before the curve

    Returns
    -------
    TrackDesign
        the layout

    Raises
    ------
    InputError
        naming the key (see :func:`TrackDesign.standard`; ``transition_m`` longer than the run
        after the tangent, ``x0_m`` inside the curve)
    """
    src = getattr(model, "source", "") or "model"
    given = sorted(set(getattr(model, "set_keys", ())) & {
        "curve_radius_m", "cant_m", "tangent_m", "transition_m", "arc_m", "transition_shape"})
    if given:
        # a layout key from the command line: name that origin, not only the model file
        src = f"--set {', '.join(given)} (model {src})"
    r = float(model["curve_radius_m"])
    d = TrackDesign.standard(r, float(model["cant_m"]), float(model["tangent_m"]),
                             float(model["transition_m"]), float(model["arc_m"]),
                             str(model["transition_shape"]), source=src)
    if math.isfinite(r) and distance is not None:
        if start > float(model["tangent_m"]) + 1e-9:
            raise InputError(f"{src}: x0_m = {start:g} m lies beyond tangent_m = "
                             f"{model['tangent_m']:g} m: the run must start on tangent track "
                             "(curvature and cant start from tangent track)")
        if float(model["tangent_m"]) + float(model["transition_m"]) > start + distance + 1e-9:
            raise InputError(f"{src}: transition_m = {model['transition_m']:g} m is longer than "
                             f"the track: after tangent_m = {model['tangent_m']:g} m it ends "
                             f"beyond the run's end ({start + distance:g} m, distance_m = "
                             f"{distance:g} m)")
    return d
