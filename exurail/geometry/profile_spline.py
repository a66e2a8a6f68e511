"""The :class:`Profile` object: a wheel or rail profile's sampled points, checked
(:mod:`~exurail.geometry.profile_checks`) and smoothed into a spline ``z(y)`` over its contact
domain, with slope, curvature, shifted and smoothed copies, a digest for provenance and the
flange checks of a wheel. Conventions (``y``, ``z``, the sign of the curvature):
:mod:`exurail.geometry.profiles`.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline, make_smoothing_spline

from ..errors import ProfileError
from .profile_checks import RAIL, WHEEL, _check_extent, _contact_domain


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile as a smooth function ``z(y)`` over its contact domain.

    Parameters
    ----------
    kind : str
        ``"wheel"`` or ``"rail"``
    y, z : array_like
        points [m], in the convention of the module docstring, in order of increasing or
        decreasing ``y`` (a decreasing sequence is reversed)
    name : str
        what the profile is (shown in plots and errors)
    source : str
        where it came from (a file path or ``"analytic"``)
    smoothing : float or None
        ``None`` interpolates the points with a cubic spline (for analytic or already smoothed
        data); a number is the penalty ``lam`` of :func:`scipy.interpolate.make_smoothing_spline`
        [m^3] (``0`` chooses it by generalised cross-validation), for measured data
    line_numbers : array_like of int, optional
        source line of each point, for error messages
    notes : tuple
        remarks of the reader (e.g. points dropped or reordered), shown by ``exurail geometry``
    """

    kind: str
    y: np.ndarray
    z: np.ndarray
    name: str = "profile"
    source: str = ""
    smoothing: float | None = None
    line_numbers: np.ndarray | None = None
    notes: tuple = ()
    _spline: BSpline = field(init=False, repr=False)
    y_min: float = field(init=False)
    y_max: float = field(init=False)

    def __post_init__(self):
        if self.kind not in (WHEEL, RAIL):
            raise ProfileError(f"profile kind must be 'wheel' or 'rail', got {self.kind!r}")
        y = np.asarray(self.y, dtype=float).ravel()
        z = np.asarray(self.z, dtype=float).ravel()
        lines = None if self.line_numbers is None else np.asarray(self.line_numbers).ravel()
        where = self.source or self.name
        if y.size != z.size:
            raise ProfileError(f"{where}: {y.size} lateral values but {z.size} heights")
        if y.size < 10:
            raise ProfileError(
                f"{where}: only {y.size} profile points; a {self.kind} profile needs at least 10 "
                "(the file is empty or truncated?)")
        bad = ~(np.isfinite(y) & np.isfinite(z))
        if bad.any():
            i = int(np.argmax(bad))
            at = f"line {int(lines[i])}" if lines is not None else f"point {i}"
            raise ProfileError(f"{where}: {at} holds a non-finite value (y={y[i]!r}, z={z[i]!r}); "
                               "finite numbers in millimetres were expected")
        if y[-1] < y[0]:
            y, z = y[::-1].copy(), z[::-1].copy()
            lines = None if lines is None else lines[::-1].copy()
        _check_extent(self.kind, y, z, where)
        i0, i1 = _contact_domain(self.kind, y, z, where, lines)
        ys, zs = y[i0:i1 + 1], z[i0:i1 + 1]
        if ys.size < 6:
            raise ProfileError(f"{where}: the part of the profile that can carry contact has only "
                               f"{ys.size} points")
        if self.smoothing is None:
            spl = make_interp_spline(ys, zs, k=3)
        else:
            lam = None if self.smoothing == 0 else float(self.smoothing)
            spl = make_smoothing_spline(ys, zs, lam=lam)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "line_numbers", lines)
        object.__setattr__(self, "_spline", spl)
        object.__setattr__(self, "y_min", float(ys[0]))
        object.__setattr__(self, "y_max", float(ys[-1]))

    # -- evaluation -------------------------------------------------------------------------
    def height(self, y, nu: int = 0):
        """``z`` (``nu = 0``) or its ``nu``-th derivative at ``y``; no range check.

        Parameters
        ----------
        y : float or array_like
            lateral coordinate in the profile's own frame [m]
        nu : int
            order of the derivative (0: the height itself)

        Returns
        -------
        float or ndarray
            ``z`` [m] (wheel: radius increase over the taping line; rail: height, up positive), or
            its derivative [m^(1-nu)]
        """
        return self._spline(y, nu)

    def slope(self, y):
        """Slope ``dz/dy`` of the profile.

        Parameters
        ----------
        y : float or array_like
            lateral coordinate in the profile's own frame [m]

        Returns
        -------
        float or ndarray
            ``dz/dy`` [-]
        """
        return self._spline(y, 1)

    def curvature(self, y):
        """Lateral curvature ``-z'' / (1 + z'^2)^(3/2)``, positive where convex towards the other body.

        Parameters
        ----------
        y : float or array_like
            lateral coordinate in the profile's own frame [m]

        Returns
        -------
        float or ndarray
            curvature [1/m]: positive on the rail crown and a barrel-shaped tread, negative in the
            wheel's flange root
        """
        d1 = self._spline(y, 1)
        d2 = self._spline(y, 2)
        return -d2 / (1.0 + d1 * d1) ** 1.5

    def inside(self, y) -> np.ndarray:
        """True where ``y`` lies in the contact domain ``y_min ... y_max``.

        Parameters
        ----------
        y : float or array_like
            lateral coordinate in the profile's own frame [m]

        Returns
        -------
        ndarray of bool
            inside the contact domain
        """
        y = np.asarray(y, dtype=float)
        return (y >= self.y_min) & (y <= self.y_max)

    # -- derived profiles -------------------------------------------------------------------
    def smoothed(self, lam: float = 0.0) -> "Profile":
        """The same points with a smoothing spline.

        Parameters
        ----------
        lam : float
            penalty of :func:`scipy.interpolate.make_smoothing_spline` [m^3]; 0: chosen by
            generalised cross-validation

        Returns
        -------
        Profile
            the smoothed profile
        """
        return Profile(self.kind, self.y, self.z, name=self.name, source=self.source,
                       smoothing=lam, line_numbers=self.line_numbers, notes=self.notes)

    def shifted(self, dy: float = 0.0, dz: float = 0.0, name: str | None = None) -> "Profile":
        """The profile moved by ``dy``, ``dz`` in its own coordinates.

        Parameters
        ----------
        dy : float
            lateral shift [m]
        dz : float
            vertical shift [m] (wheel: radius increase; rail: up)
        name : str or None
            name of the result (default: the same name)

        Returns
        -------
        Profile
            the moved profile
        """
        return Profile(self.kind, self.y + dy, self.z + dz, name=name or self.name,
                       source=self.source, smoothing=self.smoothing,
                       line_numbers=self.line_numbers, notes=self.notes)

    def digest(self) -> str:
        """A hash of the points and smoothing, for the provenance of tables built from it.

        Returns
        -------
        str
            16 hexadecimal digits
        """
        h = hashlib.sha256()
        h.update(self.kind.encode())
        h.update(np.ascontiguousarray(self.y).tobytes())
        h.update(np.ascontiguousarray(self.z).tobytes())
        h.update(repr(self.smoothing).encode())
        return h.hexdigest()[:16]

    def flange_height(self) -> float:
        """Height of the flange tip over the taping line (wheels).

        Returns
        -------
        float
            the largest ``z`` on the ``y < 0`` side [m] (0 without such points)
        """
        if self.kind != WHEEL:
            raise ProfileError(f"{self.name}: a rail profile has no flange")
        return float(np.max(self.z[self.y < 0])) if np.any(self.y < 0) else 0.0

    def require_flange(self, min_height: float = 0.010) -> None:
        """Raise :class:`~exurail.errors.ProfileError` unless the wheel has a flange on the ``y < 0`` side.

        Rails pass unchecked.

        Parameters
        ----------
        min_height : float
            the least flange height over the taping line that counts as a flange [m]
        """
        where = self.source or self.name
        if self.kind != WHEEL:
            return
        zmax_neg = self.flange_height()
        zmax_pos = float(np.max(self.z[self.y > 0])) if np.any(self.y > 0) else 0.0
        if zmax_neg >= min_height:
            return
        if zmax_pos >= min_height:
            raise ProfileError(
                f"{where}: the wheel's flange is on the positive-y side (rises to "
                f"{zmax_pos * 1e3:.1f} mm at y > 0); exurail expects y negative towards the flange "
                "(flange back at -70 mm for S1002); mirror the lateral coordinate")
        raise ProfileError(
            f"{where}: this wheel profile has no flange (highest point on the flange side "
            f"{zmax_neg * 1e3:.2f} mm above the taping line, at least {min_height * 1e3:.0f} mm "
            "expected); a railway wheel needs a flange to be guided")
