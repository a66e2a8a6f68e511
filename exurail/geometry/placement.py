"""A wheelset on a track: wheel and rail profiles placed by flange-back spacing, gauge, gauge
measuring depth and rail inclination.

Each side is described in its own *side frame*: lateral coordinate ``q`` positive outwards from
the track centre line (``q = Y`` on the left, ``q = -Y`` on the right), ``Z`` up, ``Z = 0`` at the
top of the ideal rails. In that frame both sides look alike (the right side is the mirror image
of the left), so the contact search treats them with the same code: the left side sees the
wheelset at ``y`` with roll ``phi``, the right side at ``-y`` with roll ``-phi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from scipy.interpolate import make_interp_spline

from ..errors import ProfileError, SetupError
from .profile_checks import RAIL, WHEEL
from .profile_spline import Profile
from .rail_profiles import uic60
from .wheel_profiles import s1002

#: Spacing of the rail's lookup grid in the side frame [m].
RAIL_GRID_STEP = 1e-5


def parse_inclination(value) -> float:
    """Rail inclination as a ratio ``tan(angle)``.

    Parameters
    ----------
    value : float or str
        the ratio [-]: a number (0.025), or ``"1/40"``, ``"1:40"``

    Returns
    -------
    float
        ``tan`` of the rail's cant angle [-], ``|tan| <= 0.2``

    Raises
    ------
    SetupError
        for text that is no number or ratio, or a value out of range
    """
    if isinstance(value, (int, float)):
        v = float(value)
    else:
        s = str(value).strip().replace(":", "/")
        try:
            v = float(Fraction(s)) if "/" in s else float(s)
        except (ValueError, ZeroDivisionError):
            raise SetupError(f"rail inclination '{value}' is not a number or ratio like 1/40") from None
    if not math.isfinite(v) or abs(v) > 0.2:
        raise SetupError(f"rail inclination {value} is outside the meaningful range |tan| <= 0.2 "
                         "(1/40 = 0.025 is usual; 0 for a profile that is already inclined)")
    return v


@dataclass(frozen=True, eq=False)
class SideGeometry:
    """One side (wheel and rail) in its side frame, ready for the contact search.

    The side frame: ``q`` lateral, positive outwards from the track centre line, ``Z`` up,
    ``Z = 0`` at the top of the ideal rails (module docstring).

    Parameters
    ----------
    wheel : Profile
        the side's wheel profile
    rail : Profile
        the side's rail profile
    r0 : float
        taping-line (nominal) rolling radius [m]
    b : float
        the taping line's lateral distance from the wheelset centre [m]
    cant : float
        rail rotation angle [rad], positive: top towards the track centre
    q_shift : float
        the rail profile origin's ``q`` after placement [m]
    z_shift : float
        the rail profile origin's ``Z`` after placement [m]
    """

    wheel: Profile
    rail: Profile
    r0: float
    b: float                 # taping line's lateral distance from the wheelset centre [m]
    cant: float              # rail rotation angle [rad], positive = top towards the track centre
    q_shift: float           # rail profile origin's q after placement [m]
    z_shift: float           # rail profile origin's Z after placement [m]
    q_grid0: float = field(init=False)
    z_grid: np.ndarray = field(init=False, repr=False)
    q_lo: float = field(init=False)
    q_hi: float = field(init=False)

    def __post_init__(self):
        s = np.linspace(self.rail.y_min, self.rail.y_max,
                        int(round((self.rail.y_max - self.rail.y_min) / 2e-5)) + 1)
        h = self.rail.height(s)
        q, zz = self.rail_to_side(s, h)
        if np.any(np.diff(q) <= 0):
            raise SetupError(f"{self.rail.name}: after inclination by {self.cant:.4f} rad the rail "
                             "head is no longer a function of the lateral coordinate")
        n = int(math.floor((q[-1] - q[0]) / RAIL_GRID_STEP))
        qg = q[0] + RAIL_GRID_STEP * np.arange(n + 1)
        spl = make_interp_spline(q, zz, k=3)
        object.__setattr__(self, "_rail_spline", spl)
        object.__setattr__(self, "q_grid0", float(qg[0]))
        object.__setattr__(self, "z_grid", spl(qg))
        object.__setattr__(self, "q_lo", float(qg[0]))
        object.__setattr__(self, "q_hi", float(qg[-1]))

    # rail profile coordinates (s, h) <-> side frame (q, Z)
    def rail_to_side(self, s, h):
        """Rail-profile coordinates ``(s, h)`` to side-frame coordinates ``(q, Z)``.

        Parameters
        ----------
        s : float or array_like
            lateral coordinate in the rail profile's own frame [m]
        h : float or array_like
            height in the rail profile's own frame [m]

        Returns
        -------
        q, z : float or ndarray
            side-frame lateral (outwards positive) and vertical coordinates [m]
        """
        c, sn = math.cos(self.cant), math.sin(self.cant)
        return self.q_shift + s * c - h * sn, self.z_shift + s * sn + h * c

    def side_to_rail(self, q, zz):
        """Side-frame coordinates ``(q, Z)`` to rail-profile coordinates ``(s, h)``.

        Parameters
        ----------
        q : float or array_like
            side-frame lateral coordinate, outwards positive [m]
        zz : float or array_like
            side-frame vertical coordinate, up positive [m]

        Returns
        -------
        s, h : float or ndarray
            lateral and vertical coordinates in the rail profile's own frame [m]
        """
        c, sn = math.cos(self.cant), math.sin(self.cant)
        dq, dz = q - self.q_shift, zz - self.z_shift
        return dq * c + dz * sn, -dq * sn + dz * c

    def rail_z(self, q, nu: int = 0):
        """Rail height (or its derivative) at side-frame ``q``, continuous spline; no range check.

        Parameters
        ----------
        q : float or array_like
            side-frame lateral coordinate [m]
        nu : int
            order of the derivative

        Returns
        -------
        float or ndarray
            rail height ``Z`` [m] (or its ``nu``-th derivative [m^(1-nu)])
        """
        return self._rail_spline(q, nu)

    def rail_z_fast(self, q):
        """Rail height at ``q`` by linear interpolation on the fine grid; ``-inf`` off the rail.

        Parameters
        ----------
        q : ndarray
            side-frame lateral coordinates [m]

        Returns
        -------
        ndarray
            rail height ``Z`` [m]
        """
        t = (q - self.q_grid0) * (1.0 / RAIL_GRID_STEP)
        i = np.floor(t)
        off = (i < 0) | (i >= self.z_grid.size - 1)
        i = np.where(off, 0, i).astype(np.intp)
        f = t - i
        zg = self.z_grid
        out = zg[i] * (1.0 - f) + zg[i + 1] * f
        out[off] = -np.inf
        return out


@dataclass(frozen=True, eq=False)
class WheelsetTrack:
    """Wheel and rail profiles of both sides and how they are placed.

    Parameters
    ----------
    wheel_left, rail_left : Profile
        the left wheel and rail profile
    wheel_right, rail_right : Profile or None
        the right side's profiles (``None``: the left's)
    r0_left : float
        nominal (taping-line) rolling radius of the left wheel [m]
    r0_right : float or None
        the same for the right wheel [m] (``None``: the left's)
    flange_back : float
        flange-back (back-to-back) spacing of the wheels [m]
    taping_offset : float
        lateral distance of the taping line from the flange back [m] (70 mm for S1002)
    gauge : float
        track gauge [m]
    gauge_depth : float
        the depth below the top of rail where the gauge is measured [m]
    inclination : float
        rail inclination as ``tan`` of the cant angle [-] (1/40); 0 for a rail profile that is
        already inclined
    inclination_right : float or None
        the right rail's inclination [-] (``None``: the left's)
    require_flange : bool
        refuse a wheel without a flange on its ``y < 0`` side
    check : bool
        check that the wheelset can run on the track (clearances)
    """

    wheel_left: Profile = None
    rail_left: Profile = None
    wheel_right: Profile | None = None
    rail_right: Profile | None = None
    r0_left: float = 0.46
    r0_right: float | None = None
    flange_back: float = 1.360
    taping_offset: float = 0.070
    gauge: float = 1.435
    gauge_depth: float = 0.014
    inclination: float = 1.0 / 40.0
    inclination_right: float | None = None
    require_flange: bool = True
    check: bool = True
    left: SideGeometry = field(init=False, repr=False)
    right: SideGeometry = field(init=False, repr=False)

    def __post_init__(self):
        wl = self.wheel_left if self.wheel_left is not None else s1002()
        rl = self.rail_left if self.rail_left is not None else uic60()
        wr = self.wheel_right if self.wheel_right is not None else wl
        rr = self.rail_right if self.rail_right is not None else rl
        r0r = self.r0_right if self.r0_right is not None else self.r0_left
        incr = self.inclination_right if self.inclination_right is not None else self.inclination
        for name, prof, kind in (("wheel_left", wl, WHEEL), ("wheel_right", wr, WHEEL),
                                 ("rail_left", rl, RAIL), ("rail_right", rr, RAIL)):
            if not isinstance(prof, Profile) or prof.kind != kind:
                raise SetupError(f"{name} must be a {kind} Profile, got {prof!r}")
        for name, v, lo, hi in (("r0_left", self.r0_left, 0.2, 0.8), ("r0_right", r0r, 0.2, 0.8),
                                ("flange_back", self.flange_back, 0.9, 1.8),
                                ("taping_offset", self.taping_offset, 0.03, 0.12),
                                ("gauge", self.gauge, 0.9, 1.8),
                                ("gauge_depth", self.gauge_depth, 0.0, 0.03)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise SetupError(f"{name} = {v!r} m is outside the expected range {lo} ... {hi} m")
        if self.require_flange:
            wl.require_flange()
            wr.require_flange()
        b = self.flange_back / 2 + self.taping_offset
        object.__setattr__(self, "wheel_left", wl)
        object.__setattr__(self, "wheel_right", wr)
        object.__setattr__(self, "rail_left", rl)
        object.__setattr__(self, "rail_right", rr)
        object.__setattr__(self, "r0_right", float(r0r))
        object.__setattr__(self, "inclination", parse_inclination(self.inclination))
        object.__setattr__(self, "inclination_right", parse_inclination(incr))
        object.__setattr__(self, "left", self._place(wl, rl, float(self.r0_left), b,
                                                     parse_inclination(self.inclination), "left"))
        object.__setattr__(self, "right", self._place(wr, rr, float(r0r), b,
                                                      parse_inclination(incr), "right"))
        if self.check:
            self._check_running()

    def _check_running(self, max_clearance: float = 0.025) -> None:
        """Refuse a set-up on which the wheels cannot run: no contact, contact at a profile's
        edge or on the flange at the centred position, or flanges that never reach the rails."""
        from .contact_search import contact_search

        desc = (f"gauge {self.gauge * 1e3:.1f} mm, flange-back spacing "
                f"{self.flange_back * 1e3:.1f} mm")
        try:
            c = contact_search(self, np.array([0.0]), 0.0)
        except SetupError as exc:
            raise SetupError(f"the wheels cannot run on these rails ({desc}): {exc}") from None
        for side in ("left", "right"):
            d = float(c[f"delta_{side}_rad"][0])
            if c[f"edge_{side}"][0]:
                raise SetupError(
                    f"the wheels cannot run on these rails ({desc}): at the centred position the "
                    f"{side} wheel touches its rail at the edge of a profile (wheel y = "
                    f"{c[f'ywheel_{side}_m'][0] * 1e3:.1f} mm, rail y = "
                    f"{c[f'yrail_{side}_m'][0] * 1e3:.1f} mm); the gauge is too wide or too narrow")
            wheel = self.wheel_left if side == "left" else self.wheel_right
            if self.require_flange and np.any(wheel.y < 0):
                neg = wheel.y < 0
                tip_y = float(wheel.y[neg][np.argmax(wheel.z[neg])])
                if c[f"ywheel_{side}_m"][0] < tip_y + 0.008:
                    raise SetupError(
                        f"the wheels cannot run on these rails ({desc}): at the centred position "
                        f"the {side} wheel's flange stands on the rail head (contact at wheel y = "
                        f"{c[f'ywheel_{side}_m'][0] * 1e3:.1f} mm, flange tip at "
                        f"{tip_y * 1e3:.1f} mm); the gauge is too narrow for this flange-back "
                        "spacing")
            if self.require_flange and d > 0.35:
                raise SetupError(
                    f"the wheels cannot run on these rails ({desc}): at the centred position the "
                    f"{side} wheel already bears on its flange (contact angle {d:.2f} rad); the "
                    "gauge is too narrow for this flange-back spacing")
        if self.require_flange:
            y = np.linspace(0.0, max_clearance, 101)
            c = contact_search(self, np.concatenate([y, -y]), 0.0)
            n = y.size
            for side, sl in (("left", slice(0, n)), ("right", slice(n, 2 * n))):
                if not np.any(c[f"delta_{side}_rad"][sl] > 0.8):
                    raise SetupError(
                        f"the wheels cannot be guided on these rails ({desc}): the {side} flange "
                        f"does not reach its rail within {max_clearance * 1e3:.0f} mm lateral "
                        "displacement; the gauge is too wide for this flange-back spacing")

    @property
    def b0(self) -> float:
        """Lateral semi-spacing of the taping lines [m] (0.75 m for S1002 at 1.360 m)."""
        return self.flange_back / 2 + self.taping_offset

    def _place(self, wheel, rail, r0, b, incl, side) -> SideGeometry:
        cant = math.atan(incl)
        c, s = math.cos(cant), math.sin(cant)
        # inclined raw polyline (rail coordinates rotated, origin kept)
        q = rail.y * c - rail.z * s
        zz = rail.y * s + rail.z * c
        top_i = int(np.argmax(zz))
        top = float(zz[top_i])
        level = top - self.gauge_depth
        # gauge point: walk from the top towards the gauge side (decreasing rail y) down to `level`
        gi = None
        for i in range(top_i, 0, -1):
            if zz[i - 1] <= level < zz[i] or zz[i - 1] <= level <= zz[i]:
                gi = i
                break
        if gi is None:
            raise ProfileError(
                f"{rail.source or rail.name}: the {side} rail profile does not reach "
                f"{self.gauge_depth * 1e3:.1f} mm below its top on the gauge side (it ends "
                f"{(top - zz[0]) * 1e3:.2f} mm down); the gauge cannot be measured")
        f = (level - zz[gi - 1]) / (zz[gi] - zz[gi - 1])
        q_gauge = q[gi - 1] + f * (q[gi] - q[gi - 1])
        q_shift = self.gauge / 2 - q_gauge
        return SideGeometry(wheel=wheel, rail=rail, r0=r0, b=b, cant=cant, q_shift=q_shift,
                            z_shift=-top)

    def describe(self) -> dict:
        """The set-up's parameters and profile provenance (for table metadata).

        Returns
        -------
        dict
            radii, spacing, gauge and inclinations [SI units, keys name the unit] and each profile's
            name, source and digest
        """
        return {
            "wheel_left": self.wheel_left.name, "wheel_left_source": self.wheel_left.source,
            "wheel_left_digest": self.wheel_left.digest(),
            "wheel_right": self.wheel_right.name, "wheel_right_source": self.wheel_right.source,
            "wheel_right_digest": self.wheel_right.digest(),
            "rail_left": self.rail_left.name, "rail_left_source": self.rail_left.source,
            "rail_left_digest": self.rail_left.digest(),
            "rail_right": self.rail_right.name, "rail_right_source": self.rail_right.source,
            "rail_right_digest": self.rail_right.digest(),
            "r0_left_m": self.r0_left, "r0_right_m": self.r0_right,
            "flange_back_m": self.flange_back, "taping_offset_m": self.taping_offset,
            "gauge_m": self.gauge, "gauge_depth_m": self.gauge_depth,
            "inclination_left": parse_inclination(self.inclination),
            "inclination_right": parse_inclination(self.inclination_right),
        }
