"""Exponential fits of rolling radius and contact angle (Keck et al., Mechatronics 73, 2021).

For the left wheel, with ``u = y' - ga/2``, on the tread and the flange root:

    r(u)     = r1 + r2 exp(r3 u)
    delta(u) = d1 exp(d2 u) + d3 exp(d4 u)

the right wheel the same with ``u = -y' - ga/2`` (fitted on its own data when the two sides
differ). The parameters are fitted with :func:`scipy.optimize.least_squares` to the contact
search at ``ga = 0`` over the data from ``u = -10 mm``, all parameters non-negative (monotone
functions), weight 1 on the tread (up to 0.5 mm before flange contact ``u_fc``, where the
contact angle first exceeds 1 rad) and :data:`FLANGE_WEIGHT` beyond.

The flange (2026-12-17, expflange) follows the search up to its steepest point and beyond,
the same rule for every profile:

* **the rising exponentials end at flange contact**, ``u_hold = u_fc`` (new / worn S1002 on
  60E1 1/40: 6.26 / 7.86 mm), pinned to the search's angle there (1.221 / 1.223 rad) through
  ``d1 = delta_h f exp(-d2 u_hold)``, ``d3 = delta_h (1 - f) exp(-d4 u_hold)``, ``0 <= f <= 1``;
  the fit cannot overshoot (the unconstrained fit of the new profile reached 1.58 rad at 8 mm
  and 292 rad at 15 mm) and cannot lose the flange (the unconstrained worn fit had a second
  exponential of 8e-11 rad).
* **the flank**: delta linear from there to the search's steepest angle ``delta_p`` at
  ``u_peak`` (its largest angle within :data:`FIT_PAST_FLANGE` of flange contact: 1.2248 rad at
  6.40 mm new, 1.2251 rad at 8.00 mm worn, 70 deg, the flange's straight flank).
* **the falling branch** beyond ``u_peak`` (the contact climbing the flange; the search's angle
  falls to 0.80 / 0.92 rad at 10 mm): ``delta_p (g exp(-e1 v) + (1 - g) exp(-e2 v))``,
  ``v = u - u_peak``, ``0 <= g <= 1``, a separate piece fitted to the search up to its end
  (15 mm), continuous at ``u_peak``.
* **the radius** ``r1 + r2 exp(r3 u)`` is fitted up to ``u_hold``; beyond it
  ``r(u_hold) + ra1 (1 - exp(-k1 w)) + ra2 (1 - exp(-k2 w))``, ``w = u - u_hold``, fitted to the
  search up to 15 mm (the flange's rolling radius rises from 465 to 486 mm; k1 ends on its
  bound: the search's radius jumps by 6 mm at flange contact).
* **beyond the fitted domain** (``u < -10 mm``, ``u > 15 mm``) r and delta are held at the
  fit's end values, not extrapolated.

The choice of ``u_hold`` is a rule, not a least squares: a weighted least squares of delta alone
put it at ``u_peak`` (its plateau-free candidates cost less on the tread) and lost 2.3 mm of the
wheel's lift (``z + b0 roll``) against the search at 6.4 mm, because the search's flank between
6.26 and 6.40 mm (0.14 mm at 70 deg) carries it; pinned at ``u_fc`` the lift follows the search
within 0.3 mm (new) from 6.4 to 14.9 mm. Between about 57 deg and the steepest angle the flange
normal's roll lever ``b cos(delta) - r sin(delta)`` is negative, so the frictionless balance of
eq. 9 has no admissible solution there (new 6.18-7.48 mm, worn 7.83-9.10 mm, y' at ideal gauge),
as for the search's own geometry: the ``multiplier`` normal forces are needed at the flange.

Before (2026-12-16 ... 12-17) the fit was held from its domain's end at the search's angle 2 mm
past flange contact (0.931 / 0.933 rad, 53 deg, on the falling branch), the domain's end chosen
by least squares (6.36 / 8.14 mm): a flange 17 deg softer than the search's, with a Nadal limit
of 0.614 instead of 1.12 (friction 0.4) and no falling branch; the expfit wheelset stopped in all
three 30 m/s sweep cases on that fictitious flange.

A term of the fit that never contributes more than :data:`DEGENERATE_FRACTION` of the
function's largest value (delta), of the steepest angle (the falling terms) or of the data's
rise (r) is reported as degenerate (:meth:`SideFit.degenerate`, in :meth:`ExpFit.report`); a
parameter that ended on a bound of its least squares (worn S1002's d4 at :data:`D_RATE_MAX` =
5000 /m: the fit wanted a sharper rise; k1 of both: the radius's jump) is reported too
(:meth:`SideFit.at_bound`, ``at_bound`` in :meth:`ExpFit.report`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .contact_search import contact_search
from ..errors import ExurailError

FLANGE_WEIGHT = 0.05
FIT_PAST_FLANGE = 0.002
FLANGE_ANGLE = 1.0
U_MIN = -0.010
#: The contact search range the fit sees (and the plot shows) [m].
SEARCH_RANGE = 0.015
#: A term never contributing more than this fraction of the function is degenerate.
DEGENERATE_FRACTION = 1e-3
#: The pinned flange angle must stay clear of pi/2 (cos delta > 0 in Hertz and the balance).
DELTA_END_MAX = 1.4
#: The largest exponential rate of the contact angle's terms [1/m].
D_RATE_MAX = 5000.0
#: Bounds of the radius fit's (r1 [m], r2 [m], r3 [1/m]).
R_BOUNDS = ((0.1, 0.0, 0.0), (2.0, 0.1, 5000.0))
#: Names of the flange branch's parameters (:attr:`SideFit.flange`).
FLANGE_PARAMS = ("u_peak_m", "u_top_m", "delta_peak_rad", "g", "e1_1pm", "e2_1pm", "ra1_m",
                 "k1_1pm", "ra2_m", "k2_1pm")
#: The largest rise of each of the flange branch's radius terms [m].
R_BRANCH_MAX = 0.1


@dataclass(frozen=True)
class SideFit:
    """The fit of one side: parameters, residuals and the data it was fitted to.

    Parameters
    ----------
    params : tuple of float
        ``r1, r2, r3, d1, d2, d3, d4`` [m, m, 1/m, rad, 1/m, rad, 1/m] of
        ``r(u) = r1 + r2 exp(r3 u)``, ``delta(u) = d1 exp(d2 u) + d3 exp(d4 u)``
    u : ndarray
        the fitted domain's relative lateral position ``u`` [m] (left: ``y' - ga/2``)
    r_data : ndarray
        the contact search's rolling radius at ``u`` [m]
    delta_data : ndarray
        the contact search's contact angle at ``u`` [rad]
    tread : ndarray of bool
        mask of the tread region (up to 0.5 mm before flange contact)
    flange_contact_u : float
        ``u`` of flange contact [m] (contact angle first above 1 rad)
    u_all : ndarray or None
        the whole search range, for plots and checks [m]
    r_all : ndarray or None
        the search's rolling radius over ``u_all`` [m]
    delta_all : ndarray or None
        the search's contact angle over ``u_all`` [rad]
    u_hold : float or None
        the end of the rising exponentials [m] (flange contact; None: the end of the fitted
        data ``u[-1]``)
    flange : tuple or None
        the flange branch beyond ``u_hold`` (:data:`FLANGE_PARAMS`: ``u_peak, u_top, delta_p, g,
        e1, e2, ra1, k1, ra2, k2`` [m, m, rad, -, 1/m, 1/m, m, 1/m, m, 1/m]): delta linear from
        ``delta(u_hold)`` to the steepest angle ``delta_p`` at ``u_peak``, then ``delta_p (g
        exp(-e1 v) + (1 - g) exp(-e2 v))``, ``v = u - u_peak``; ``r = r(u_hold) + ra1 (1 -
        exp(-k1 w)) + ra2 (1 - exp(-k2 w))``, ``w = u - u_hold``; both held beyond ``u_top``
        (the end of the search's data). None: r and delta held beyond ``u_hold`` (the design
        before 2026-12-17, kept for comparisons)
    """

    params: tuple          # r1, r2, r3, d1, d2, d3, d4 (m, m, 1/m, rad, 1/m, rad, 1/m)
    u: np.ndarray          # the fitted domain's data
    r_data: np.ndarray
    delta_data: np.ndarray
    tread: np.ndarray      # boolean mask of the tread region
    flange_contact_u: float
    u_all: np.ndarray = None      # the whole search range, for plots and checks
    r_all: np.ndarray = None
    delta_all: np.ndarray = None
    u_hold: float = None   # the end of the rising exponentials (None: the data's end)
    flange: tuple = None   # the flange branch (FLANGE_PARAMS), None: held beyond u_hold

    @property
    def joint(self) -> float:
        """The end of the rising exponentials ``u_hold`` [m] (flange contact)."""
        return float(self.u[-1] if self.u_hold is None else self.u_hold)

    @property
    def domain(self) -> tuple:
        """The fitted domain ``(u_min, u_top)`` [m]; r and delta are held beyond it.

        Without a flange branch ``u_top`` is ``u_hold``.
        """
        hi = self.joint if self.flange is None else self.flange[1]
        return float(self.u[0]), float(hi)

    def flange_branch(self) -> dict:
        """The flange branch's parameters by name (empty without one).

        Returns
        -------
        dict
            ``u_peak_m``, ``u_top_m``, ``delta_peak_rad``, ``g``, ``e1_1pm``, ``e2_1pm``,
            ``ra1_m``, ``k1_1pm``, ``ra2_m``, ``k2_1pm`` and the joint's ``u_hold_m``,
            ``delta_hold_rad``, ``r_hold_m``
        """
        if self.flange is None:
            return {}
        uh = self.joint
        return {"u_hold_m": uh, "delta_hold_rad": float(self.delta_unbounded(uh)),
                "r_hold_m": float(self.r_unbounded(uh)),
                **dict(zip(FLANGE_PARAMS, map(float, self.flange)))}

    def r_unbounded(self, u):
        """Rolling radius ``r1 + r2 exp(r3 u)`` of the fit, extrapolated beyond its domain.

        Parameters
        ----------
        u : float or array_like
            relative lateral position [m] (left: ``y' - ga/2``; right: ``-y' - ga/2``)

        Returns
        -------
        ndarray
            rolling radius [m]

        References
        ----------
        Keck et al., Mechatronics 73 (2021) (exponential rolling-radius function).
        """
        r1, r2, r3 = self.params[:3]
        return r1 + r2 * np.exp(r3 * np.asarray(u, dtype=float))

    def delta_unbounded(self, u):
        """Contact angle ``d1 exp(d2 u) + d3 exp(d4 u)`` of the fit, extrapolated beyond its domain.

        Parameters
        ----------
        u : float or array_like
            relative lateral position [m]

        Returns
        -------
        ndarray
            contact angle [rad], positive towards the track centre line

        References
        ----------
        Keck et al., Mechatronics 73 (2021) (exponential contact-angle function).
        """
        d1, d2, d3, d4 = self.params[3:]
        u = np.asarray(u, dtype=float)
        return d1 * np.exp(d2 * u) + d3 * np.exp(d4 * u)

    def r(self, u):
        """Rolling radius of the fit as the method uses it.

        The exponential up to ``u_hold``, the flange branch beyond (if any), held at the fit's
        values beyond the fitted domain.

        Parameters
        ----------
        u : float or array_like
            relative lateral position [m] (left: ``y' - ga/2``; right: ``-y' - ga/2``)

        Returns
        -------
        ndarray
            rolling radius [m]
        """
        uc = np.clip(np.asarray(u, dtype=float), *self.domain)
        uh = self.joint
        out = self.r_unbounded(np.minimum(uc, uh))
        if self.flange is not None:
            ra1, k1, ra2, k2 = self.flange[6:]
            w = np.maximum(uc - uh, 0.0)
            out = out + ra1 * (1.0 - np.exp(-k1 * w)) + ra2 * (1.0 - np.exp(-k2 * w))
        return out

    def delta(self, u):
        """Contact angle of the fit as the method uses it.

        The exponentials up to ``u_hold``, the flank and the flange branch beyond (if any), held
        at the fit's values beyond the fitted domain.

        Parameters
        ----------
        u : float or array_like
            relative lateral position [m]

        Returns
        -------
        ndarray
            contact angle [rad], positive towards the track centre line
        """
        uc = np.clip(np.asarray(u, dtype=float), *self.domain)
        uh = self.joint
        rising = self.delta_unbounded(np.minimum(uc, uh))
        if self.flange is None:
            return rising
        u_peak, _, d_peak, g, e1, e2 = self.flange[:6]
        d_hold = float(self.delta_unbounded(uh))
        v = np.maximum(uc - u_peak, 0.0)
        fall = d_peak * (g * np.exp(-e1 * v) + (1.0 - g) * np.exp(-e2 * v))
        lin = d_hold + (d_peak - d_hold) * np.clip((uc - uh) / max(u_peak - uh, 1e-12), 0.0, 1.0)
        return np.where(uc <= uh, rising, np.where(uc <= u_peak, lin, fall))

    def degenerate(self) -> list:
        """Terms of the fit that never contribute noticeably over the fitted domain.

        A term is degenerate when its largest contribution is below :data:`DEGENERATE_FRACTION` of
        the function's largest value (delta; both terms are monotone, so at the domain's end) or of
        the data's rise (r).

        Returns
        -------
        list of str
            one message per degenerate term, empty for a sound fit
        """
        r1, r2, r3, d1, d2, d3, d4 = self.params
        lo, hi = self.domain[0], self.joint
        out = []
        total = float(self.delta_unbounded(hi))
        for name, a, b in (("d1 exp(d2 u)", d1, d2), ("d3 exp(d4 u)", d3, d4)):
            part = a * math.exp(b * hi)
            if part < DEGENERATE_FRACTION * total:
                out.append(f"delta term {name} = {a:.3g} exp({b:.4g} u) reaches only {part:.3g} "
                           f"rad at u = {hi * 1e3:.2f} mm (fit {total:.3g} rad)")
        rise = float(np.max(self.r_data) - np.min(self.r_data))
        part = r2 * (math.exp(r3 * hi) - math.exp(r3 * lo))
        if part < DEGENERATE_FRACTION * rise:
            out.append(f"r term r2 exp(r3 u) rises by only {part:.3g} m over the domain (data "
                       f"{rise:.3g} m)")
        if self.flange is not None:
            # the flange branch: each falling term's largest value (at u_peak) against delta's
            # there; each rising r term's whole rise against the data's rise
            g = self.flange[3]
            for name, part in (("g exp(-e1 v)", g), ("(1 - g) exp(-e2 v)", 1.0 - g)):
                if part < DEGENERATE_FRACTION:
                    out.append(f"flange delta term {name} carries only {part:.3g} of the "
                               f"steepest angle {total:.3g} rad")
            ra1, k1, ra2, k2 = self.flange[6:]
            w = self.flange[1] - hi
            for name, a, k in (("ra1 (1 - exp(-k1 w))", ra1, k1),
                               ("ra2 (1 - exp(-k2 w))", ra2, k2)):
                part = a * (1.0 - math.exp(-k * w))
                if part < DEGENERATE_FRACTION * rise:
                    out.append(f"flange r term {name} rises by only {part:.3g} m (data "
                               f"{rise:.3g} m)")
        return out

    def at_bound(self) -> list:
        """Parameters that ended on a bound of their least squares.

        The optimum lies beyond it, e.g. a contact-angle rate at :data:`D_RATE_MAX`: the fit
        wanted a sharper rise.

        Returns
        -------
        list of str
            one message per parameter at a bound (within 1e-6 relative), empty otherwise
        """
        r1, r2, r3, d1, d2, d3, d4 = self.params
        checks = [("r1", r1, R_BOUNDS[0][0], R_BOUNDS[1][0], "m"),
                  ("r2", r2, R_BOUNDS[0][1], R_BOUNDS[1][1], "m"),
                  ("r3", r3, R_BOUNDS[0][2], R_BOUNDS[1][2], "1/m"),
                  ("d2", d2, 0.0, D_RATE_MAX, "1/m"), ("d4", d4, 0.0, D_RATE_MAX, "1/m")]
        if self.flange is not None:
            _, _, _, g, e1, e2, ra1, k1, ra2, k2 = self.flange
            checks += [("e1", e1, 0.0, D_RATE_MAX, "1/m"), ("e2", e2, 0.0, D_RATE_MAX, "1/m"),
                       ("ra1", ra1, 0.0, R_BRANCH_MAX, "m"), ("k1", k1, 0.0, D_RATE_MAX, "1/m"),
                       ("ra2", ra2, 0.0, R_BRANCH_MAX, "m"), ("k2", k2, 0.0, D_RATE_MAX, "1/m")]
        out = []
        for name, v, lo, hi, unit in checks:
            for b, which in ((lo, "lower"), (hi, "upper")):
                if abs(v - b) <= 1e-6 * max(1.0, abs(b)):
                    out.append(f"{name} = {v:.6g} {unit} is at its {which} bound {b:g} {unit}")
        return out

    def residuals(self) -> dict:
        """Residuals of the fit against the search, on the tread and past flange contact.

        Returns
        -------
        dict
            ``r_rms_tread_m``, ``r_rms_flange_m``, ``r_max_tread_m``, ``r_mean_error_flange_m`` [m];
            ``delta_rms_tread_rad``, ``delta_rms_flange_rad``, ``delta_max_tread_rad``,
            ``delta_mean_error_flange_rad`` [rad] (fit minus search); the flange is the fitted data
            beyond the tread (with a flange branch: up to the search's end, 15 mm)
        """
        er = self.r(self.u) - self.r_data
        ed = self.delta(self.u) - self.delta_data
        t, f = self.tread, ~self.tread
        rms = (lambda e, m: float(np.sqrt(np.mean(e[m] ** 2))) if m.any() else 0.0)
        return {"r_rms_tread_m": rms(er, t), "r_rms_flange_m": rms(er, f),
                "r_max_tread_m": float(np.max(np.abs(er[t]))),
                "delta_rms_tread_rad": rms(ed, t), "delta_rms_flange_rad": rms(ed, f),
                "delta_max_tread_rad": float(np.max(np.abs(ed[t]))),
                "r_mean_error_flange_m": float(np.mean(er[f])) if f.any() else 0.0,
                "delta_mean_error_flange_rad": float(np.mean(ed[f])) if f.any() else 0.0}


@dataclass(frozen=True)
class ExpFit:
    """The exponential fits of both sides.

    Parameters
    ----------
    left : SideFit
        the left wheel's fit (``u = y' - ga/2``)
    right : SideFit
        the right wheel's fit (``u = -y' - ga/2``; the left's for a symmetric set-up)
    """
    left: SideFit
    right: SideFit

    def report(self) -> dict:
        """Parameters, domains, held values, degenerate terms and residuals of both sides.

        Returns
        -------
        dict
            per side: ``params`` (``r1_m``, ``r2_m``, ``r3_1pm``, ``d1_rad``, ``d2_1pm``, ``d3_rad``,
            ``d4_1pm``), ``flange_branch`` (:meth:`SideFit.flange_branch`),
            ``flange_contact_u_m``, ``fitted_domain_u_m``, ``held_beyond_domain``,
            ``degenerate_terms``, ``at_bound`` (:meth:`SideFit.at_bound`) and
            :meth:`SideFit.residuals` (units in the names)
        """
        names = ("r1_m", "r2_m", "r3_1pm", "d1_rad", "d2_1pm", "d3_rad", "d4_1pm")
        out = {}
        for side, f in (("left", self.left), ("right", self.right)):
            lo, hi = f.domain
            out[side] = {"params": dict(zip(names, map(float, f.params))),
                         "flange_branch": f.flange_branch(),
                         "flange_contact_u_m": f.flange_contact_u,
                         "fitted_domain_u_m": [lo, hi],
                         "held_beyond_domain": {"r_low_m": float(f.r(lo)),
                                                "delta_low_rad": float(f.delta(lo)),
                                                "r_high_m": float(f.r(hi)),
                                                "delta_high_rad": float(f.delta(hi))},
                         "degenerate_terms": f.degenerate(), "at_bound": f.at_bound(),
                         **f.residuals()}
        return out


def _delta_fit(u, d, w, u_hold, d_hold, u_peak, d_peak, starts):
    """The contact angle's weighted least squares with the pin ``delta(u_hold) = d_hold``, linear
    from there to ``(u_peak, d_peak)``: ``(result, delta_of)`` of the best of ``starts``."""
    span = max(u_peak - u_hold, 1e-12)

    def delta_of(q, uu):
        lin = d_hold + (d_peak - d_hold) * np.clip((uu - u_hold) / span, 0.0, 1.0)
        uu = np.minimum(uu, u_hold) - u_hold
        rise = d_hold * (q[0] * np.exp(q[1] * uu) + (1.0 - q[0]) * np.exp(q[2] * uu))
        return np.where(uu < 0.0, rise, lin)

    best = None
    for q0 in starts:
        fd = least_squares(lambda q: w * (delta_of(q, u) - d), q0,
                           bounds=([0.0, 0.0, 0.0], [1.0, D_RATE_MAX, D_RATE_MAX]),
                           x_scale=[0.1, 50.0, 100.0], max_nfev=8000)
        if best is None or fd.cost < best.cost:
            best = fd
    return best, delta_of


def _flange_delta_fit(v, d, d_peak):
    """The falling flange branch ``d_peak (g exp(-e1 v) + (1 - g) exp(-e2 v))`` by least squares
    on the search's angles ``d`` at ``v = u - u_peak > 0``: ``(g, e1, e2)``."""
    def f(q):
        return d_peak * (q[0] * np.exp(-q[1] * v) + (1.0 - q[0]) * np.exp(-q[2] * v)) - d
    best = None
    for q0 in ([0.3, 1000.0, 30.0], [0.5, 300.0, 60.0], [0.1, 3000.0, 40.0]):
        fd = least_squares(f, q0, bounds=([0.0, 0.0, 0.0], [1.0, D_RATE_MAX, D_RATE_MAX]),
                           x_scale=[0.1, 100.0, 10.0], max_nfev=8000)
        if best is None or fd.cost < best.cost:
            best = fd
    return tuple(map(float, best.x))


def _flange_r_fit(w, r, r_hold):
    """The rising flange branch of the radius ``r_hold + ra1 (1 - exp(-k1 w)) + ra2 (1 -
    exp(-k2 w))`` by least squares (mm residuals) at ``w = u - u_hold > 0``:
    ``(ra1, k1, ra2, k2)``."""
    def f(q):
        return (r_hold + q[0] * (1.0 - np.exp(-q[1] * w)) + q[2] * (1.0 - np.exp(-q[3] * w))
                - r) * 1e3
    best = None
    for q0 in ([0.01, 3000.0, 0.01, 200.0], [0.005, 1000.0, 0.02, 100.0]):
        fr = least_squares(f, q0, bounds=([0.0, 0.0, 0.0, 0.0],
                                          [R_BRANCH_MAX, D_RATE_MAX, R_BRANCH_MAX, D_RATE_MAX]),
                           x_scale=[1e-3, 100.0, 1e-3, 10.0], max_nfev=8000)
        if best is None or fr.cost < best.cost:
            best = fr
    return tuple(map(float, best.x))


def _fit_side(u_all, r_all, d_all, r0) -> SideFit:
    m = u_all >= U_MIN
    u, r, d = u_all[m], r_all[m], d_all[m]
    on_flange = (u > 0) & (d > FLANGE_ANGLE)
    if not on_flange.any():
        raise ExurailError("expfit: no flange contact within the fitted range; cannot place the "
                           "tread region")
    u_fc = float(u[np.argmax(on_flange)])
    # the flange's steepest point: the search's largest angle within FIT_PAST_FLANGE of flange
    # contact (the end of the flank's straight part; the search falls beyond it as the contact
    # climbs the flange)
    near = (u >= u_fc) & (u <= u_fc + FIT_PAST_FLANGE)
    i_peak = int(np.flatnonzero(near)[int(np.argmax(d[near]))])
    u_peak, d_peak = float(u[i_peak]), float(d[i_peak])
    if not (0.0 < d_peak <= DELTA_END_MAX):
        raise ExurailError(f"expfit: the contact search's steepest flange angle (u = "
                           f"{u_peak * 1e3:.2f} mm) is {d_peak:.4g} rad; expected 0 ... "
                           f"{DELTA_END_MAX} rad")
    tread = u <= u_fc - 0.0005
    w = np.where(tread, 1.0, FLANGE_WEIGHT)
    # the rising exponentials up to flange contact u_hold = u_fc (the first point of the flank,
    # delta > FLANGE_ANGLE), pinned to the search's angle there; linear from there to the
    # steepest point (u_peak, d_peak); fitted to the data up to u_peak
    rise = u <= u_peak
    u_hold, d_hold = u_fc, float(d[np.argmax(on_flange)])
    starts = ([0.1, 100.0, 800.0], [0.3, 300.0, 2000.0], [0.05, 50.0, 400.0])
    best, _ = _delta_fit(u[rise], d[rise], w[rise], u_hold, d_hold, u_peak, d_peak, starts)
    f, d2, d4 = map(float, best.x)
    d1 = d_hold * f * math.exp(-d2 * u_hold)
    d3 = d_hold * (1.0 - f) * math.exp(-d4 * u_hold)
    # the falling flange branch beyond u_peak, fitted to the search up to its end
    beyond = u > u_peak
    g, e1, e2 = _flange_delta_fit(u[beyond] - u_peak, d[beyond], d_peak)
    # radius: r1 + r2 exp(r3 u) up to u_hold (scaled residuals, mm), then its flange branch
    inner = u <= u_hold
    rt = r[tread]
    r3_0 = 400.0
    p0 = [float(rt.min()), max(float(rt.max() - rt.min()), 1e-5) / math.exp(r3_0 * u_fc), r3_0]
    fr = least_squares(lambda p: w[inner] * (p[0] + p[1] * np.exp(p[2] * u[inner]) - r[inner])
                       * 1e3, p0, bounds=(list(R_BOUNDS[0]), list(R_BOUNDS[1])),
                       x_scale=[1e-3, 1e-4, 100.0], max_nfev=4000)
    r_hold = float(fr.x[0] + fr.x[1] * math.exp(fr.x[2] * u_hold))
    outer = u > u_hold
    rb = _flange_r_fit(u[outer] - u_hold, r[outer], r_hold)
    flange = (u_peak, float(u[-1]), d_peak, g, e1, e2, *rb)
    return SideFit(tuple(map(float, list(fr.x) + [d1, d2, d3, d4])), u, r, d, tread, u_fc,
                   u_all, r_all, d_all, u_hold, flange)


def fit_exponential(track, step: float = 2e-5) -> ExpFit:
    """Fit both sides' exponential functions to the contact search of ``track`` at ``ga = 0``.

    Least squares (:func:`scipy.optimize.least_squares`), parameters non-negative; the rising
    exponentials pinned to the search's angle at flange contact, the flank to the steepest angle,
    a falling branch of the contact angle and a rising one of the radius on the flange beyond
    (module docstring).

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    step : float
        step of the searched lateral positions [m]

    Returns
    -------
    ExpFit
        the fits of both sides

    References
    ----------
    Keck et al., Mechatronics 73 (2021): ``r(u) = r1 + r2 exp(r3 u)``,
    ``delta(u) = d1 exp(d2 u) + d3 exp(d4 u)`` with ``u = y' - ga/2`` (left wheel); the flange
    branch is exurail's (the source study holds or underestimates the flange).
    """
    n = int(round(SEARCH_RANGE / step))
    y = step * np.arange(-n, n + 1)
    res = contact_search(track, y, 0.0)
    left = _fit_side(y, res["r_left_m"], res["delta_left_rad"], track.r0_left)
    symmetric = (track.wheel_left.digest() == track.wheel_right.digest()
                 and track.rail_left.digest() == track.rail_right.digest()
                 and track.r0_left == track.r0_right
                 and track.inclination_right == track.inclination)
    if symmetric:                      # the right wheel uses the same functions (mirror)
        return ExpFit(left, left)
    right = _fit_side(-y[::-1], res["r_right_m"][::-1], res["delta_right_rad"][::-1],
                      track.r0_right)
    return ExpFit(left, right)
