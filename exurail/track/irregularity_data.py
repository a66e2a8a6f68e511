"""The irregularities on a grid: the :class:`Irregularities` container (alignment, gauge,
level and cross level on ``x = x0 + i dx``, SI units, with its CSV writer
:meth:`Irregularities.to_csv`), the CSV format's reader (:func:`read_csv`, header
``x_m,al_m,ga_m[,vl_m[,cl_m]]``) and the compiled per-step lookup (:func:`lookup_kernel`, cubic
Hermite). What the four are and their signs: :mod:`exurail.track.irregularities`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import InputError
from ..geometry.interpolation import hermite


#: contact-point base of the cross level [m]: roll angle of the rails = cl / CROSS_LEVEL_BASE_M
CROSS_LEVEL_BASE_M = 1.5


@dataclass(frozen=True)
class Irregularities:
    """Alignment, gauge, level and cross level on a uniform grid ``x = x0 + i dx``.

    SI units; ``vl``, ``cl`` default to zero (no vertical irregularities) and must have the
    grid of ``al`` (:class:`~exurail.errors.InputError` otherwise). Signs as in the module
    docstring.

    Parameters
    ----------
    x0 : float
        Absolute position along the track of the first grid point [m].
    dx : float
        Grid step [m].
    al : ndarray
        Alignment ``(y_lir + y_rir) / 2`` at the grid points [m], along Y (left positive).
    ga : ndarray
        Gauge irregularity ``y_lir - y_rir`` [m], positive widening the gauge.
    source : str
        Where the data came from (generated spectrum and seed, a file, ...).
    vl : ndarray or None
        Level ``(z_lir + z_rir) / 2`` [m], up positive; None: zero.
    cl : ndarray or None
        Cross level ``z_lir - z_rir`` over 1.5 m [m], positive with the left rail higher;
        None: zero.
    """

    x0: float
    dx: float
    al: np.ndarray
    ga: np.ndarray
    source: str = ""
    vl: np.ndarray | None = None
    cl: np.ndarray | None = None

    def __post_init__(self):
        for name in ("vl", "cl"):
            v = getattr(self, name)
            v = np.zeros_like(np.asarray(self.al, dtype=float)) if v is None else \
                np.asarray(v, dtype=float)
            if v.shape != np.shape(self.al):
                raise InputError(f"irregularities: {name} has {v.size} points, al "
                                 f"{np.size(self.al)}: one grid for all")
            object.__setattr__(self, name, v)

    @property
    def has_vertical(self) -> bool:
        """Whether level or cross level is anywhere non-zero."""
        return bool(np.any(self.vl != 0) or np.any(self.cl != 0))

    def scaled(self, k: float) -> "Irregularities":
        """All four irregularities times ``k``.

        Parameters
        ----------
        k : float
            The factor [-].

        Returns
        -------
        Irregularities
            The scaled copy on the same grid (its ``source`` says so).
        """
        return Irregularities(self.x0, self.dx, self.al * k, self.ga * k,
                              source=f"{self.source}, scaled by {k:g}", vl=self.vl * k,
                              cl=self.cl * k)

    def vertical_arrays(self):
        """``(x0, dx, vl, cl)`` for the per-step kernels.

        The layout of :meth:`arrays`, so that :func:`lookup_kernel` returns
        ``(vl, cl, d vl/dx, d cl/dx, ok)`` from them.

        Returns
        -------
        x0 : float
            First grid point [m].
        dx : float
            Grid step [m].
        vl, cl : ndarray
            Level and cross level, C-contiguous [m].
        """
        return float(self.x0), float(self.dx), np.ascontiguousarray(self.vl), \
            np.ascontiguousarray(self.cl)

    @property
    def length(self) -> float:
        """Length covered by the grid, ``dx (N - 1)`` [m]."""
        return self.dx * (self.al.size - 1)

    @property
    def x(self) -> np.ndarray:
        """Absolute positions of the grid points, ``x0 + i dx`` [m]."""
        return self.x0 + self.dx * np.arange(self.al.size)

    def at(self, x):
        """``(al, ga)`` at distances x, by linear interpolation.

        (The per-step kernel :func:`lookup_kernel` interpolates by cubic Hermite instead.)

        Parameters
        ----------
        x : float or array
            Absolute positions along the track [m], within the grid (1e-9 m of slack).

        Returns
        -------
        al, ga : float or ndarray
            Alignment and gauge irregularity there [m].

        Raises
        ------
        InputError
            A position outside the data.
        """
        x = np.asarray(x, dtype=float)
        if np.any(x < self.x0 - 1e-9) or np.any(x > self.x0 + self.length + 1e-9):
            raise InputError(f"distance outside the irregularity data ({self.x0} ... "
                             f"{self.x0 + self.length} m)")
        return np.interp(x, self.x, self.al), np.interp(x, self.x, self.ga)

    def arrays(self):
        """``(x0, dx, al, ga)`` for the per-step kernel :func:`lookup_kernel`.

        Returns
        -------
        x0 : float
            First grid point [m].
        dx : float
            Grid step [m].
        al, ga : ndarray
            Alignment and gauge irregularity, C-contiguous [m].
        """
        return float(self.x0), float(self.dx), np.ascontiguousarray(self.al), \
            np.ascontiguousarray(self.ga)

    def to_csv(self, path) -> Path:
        """Write ``x_m,al_m,ga_m`` (and ``vl_m,cl_m`` when there are vertical irregularities).

        SI units (metres); x with 4 decimals, the irregularities with 10 significant digits; the
        file is written atomically and reads back with :func:`read_csv`.

        Parameters
        ----------
        path : str or path-like
            The CSV file to write.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        from ..geometry.readers import atomic_write_text
        if self.has_vertical:
            body = "x_m,al_m,ga_m,vl_m,cl_m\n" + "".join(
                f"{x:.4f},{a:.9e},{g:.9e},{v:.9e},{c:.9e}\n"
                for x, a, g, v, c in zip(self.x, self.al, self.ga, self.vl, self.cl))
        else:
            body = "x_m,al_m,ga_m\n" + "".join(f"{x:.4f},{a:.9e},{g:.9e}\n"
                                               for x, a, g in zip(self.x, self.al, self.ga))
        return atomic_write_text(path, body)


def read_csv(path) -> Irregularities:
    """Irregularities from a CSV with header ``x_m,al_m,ga_m[,vl_m[,cl_m]]``, on a uniform grid.

    SI units (metres); blank lines and lines starting with ``#`` are skipped; x must increase
    strictly and may start anywhere (it is the absolute position). The data are resampled
    linearly onto the grid ``x_first + i dx`` with ``dx`` the smaller of 0.05 m and the
    file's smallest spacing (up to the last grid point not beyond the file's last x).

    Parameters
    ----------
    path : str or path-like
        The CSV file.

    Returns
    -------
    Irregularities
        The resampled data (``vl``, ``cl`` zero when the file does not have them); ``source``
        is the path.

    Raises
    ------
    InputError
        A missing or empty file, a wrong header, a row that is not finite numbers, fewer than
        two rows, x not strictly increasing, or a value above 0.05 m (a file in millimetres).
    """
    p = Path(path)
    expected = "x_m,al_m,ga_m[,vl_m[,cl_m]]"
    if not p.is_file():
        raise InputError(f"{p}: no such irregularity file (CSV with header {expected})")
    lines = [(n, ln.strip()) for n, ln in enumerate(p.read_text().splitlines(), 1)
             if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise InputError(f"{p}: the irregularity file is empty")
    head = [c.strip().lower() for c in lines[0][1].split(",")]
    names = ["x_m", "al_m", "ga_m", "vl_m", "cl_m"]
    ncol = 5 if head[:5] == names else 4 if head[:4] == names[:4] else 3
    if head[:3] != names[:3] or (len(head) > ncol and head[ncol] in ("vl_m", "cl_m")):
        raise InputError(f"{p}: line {lines[0][0]}: the header must be {expected} (SI units; "
                         f"level vl_m before cross level cl_m), found '{lines[0][1][:60]}'")
    rows = []
    for n, ln in lines[1:]:
        parts = ln.split(",")
        try:
            vals = [float(v) for v in parts[:ncol]]
        except ValueError:
            raise InputError(f"{p}: line {n}: '{ln}' is not {ncol} numbers") from None
        if len(vals) < ncol or not all(math.isfinite(v) for v in vals):
            raise InputError(f"{p}: line {n}: expected {ncol} finite numbers, found '{ln}'")
        rows.append(vals)
    if len(rows) < 2:
        raise InputError(f"{p}: at least two rows of irregularity data are needed")
    a = np.array(rows)
    if np.any(np.diff(a[:, 0]) <= 0):
        i = int(np.argmax(np.diff(a[:, 0]) <= 0)) + 1
        raise InputError(f"{p}: distance x_m must increase strictly (row {i + 1}: "
                         f"{a[i, 0]} after {a[i - 1, 0]})")
    if np.max(np.abs(a[:, 1:])) > 0.05:
        raise InputError(f"{p}: irregularities of {np.max(np.abs(a[:, 1:])):.3g} m: values are in "
                         "metres (a few millimetres = 0.00x); was the file written in mm?")
    dx = float(min(0.05, np.min(np.diff(a[:, 0]))))
    x = a[0, 0] + dx * np.arange(int(math.floor((a[-1, 0] - a[0, 0]) / dx)) + 1)
    col = [np.interp(x, a[:, 0], a[:, k]) for k in range(1, ncol)]
    return Irregularities(float(a[0, 0]), dx, col[0], col[1], source=str(p),
                          vl=col[2] if ncol > 3 else None, cl=col[3] if ncol > 4 else None)


@njit(cache=True)
def lookup_kernel(x0, dx, al, ga, x):
    """``(al, ga, d al/dx, d ga/dx, ok)`` at distance x (compiled).

    Cubic Hermite on the grid with central-difference node slopes
    (:func:`exurail.geometry.interpolation.hermite`), so that value and slope are continuous.
    (Linear interpolation has a slope jump at every grid point; with multiplier normal forces
    the z/roll constraint then takes an impulse m dz/dga d(dga/dx) V at each of them, every
    10 ms at 5 m/s.) Called with ``vl``, ``cl`` (:meth:`Irregularities.vertical_arrays`) it
    returns level and cross level the same way.

    Parameters
    ----------
    x0 : float
        First grid point [m].
    dx : float
        Grid step [m].
    al, ga : ndarray
        The two irregularities on the grid [m] (:meth:`Irregularities.arrays`).
    x : float
        Absolute position along the track [m].

    Returns
    -------
    al, ga : float
        The interpolated values [m].
    dal_dx, dga_dx : float
        Their slopes along the track [-] (m/m).
    ok : bool
        False (and zeros) when ``x`` lies outside the grid (1e-9 of a step of slack).
    """
    t = (x - x0) / dx
    n = al.size
    if t < -1e-9 or t > n - 1 + 1e-9:
        return 0.0, 0.0, 0.0, 0.0, False
    if t < 0.0:
        t = 0.0
    i = int(t)
    if i > n - 2:
        i = n - 2
    f = t - i
    va, da = hermite(al, i, f, dx, n)
    vg, dg = hermite(ga, i, f, dx, n)
    return va, vg, da, dg, True
