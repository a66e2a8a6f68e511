"""Track irregularities over distance along the track: alignment ``al(x)``, gauge ``ga(x)``,
level ``vl(x)`` and cross level ``cl(x)``.

``al = (y_lir + y_rir) / 2`` and ``ga = y_lir - y_rir`` with ``y_lir``, ``y_rir`` the lateral
displacements of the left and right rail from their ideal positions (along Y, positive left).
The wheelset's lateral position relative to the track centre line is ``y' = y - al(x)``.
``vl = (z_lir + z_rir) / 2`` (level, or vertical alignment: the mean height of the two rails,
positive up) and ``cl = z_lir - z_rir`` (cross level: the left rail's height above the right
one's, over the contact-point base :data:`CROSS_LEVEL_BASE_M` = 1.5 m; **positive = left rail
higher**, which rolls the track by ``+cl / 1.5`` about X, the sign of the wheelset's roll
coordinate). With a rigid track a wheelset on it follows ``z += vl``, ``roll += cl / 1.5``
(:mod:`exurail.mbs.wheelset`). Level and cross level are zero unless asked for (model key
``vertical_irregularities``).

Sources of irregularities (:func:`from_spec`, the model keys ``irregularities`` and
``vertical_irregularities``):

* a CSV file with the header ``x_m,al_m,ga_m`` and optionally ``vl_m`` or ``vl_m,cl_m`` after
  them (SI units), distance strictly increasing; it may start anywhere (negative x too): x is
  the absolute position along the track; an old three-column file reads as before (no level or
  cross level), read by :func:`read_csv` (:mod:`~exurail.track.irregularity_data`);
* :func:`generate`: a random realisation, with a seed, of the ORE B176 "low" or "high" level
  track irregularity spectra (:mod:`~exurail.track.spectra`: the spectra, their parameters and
  sources; :mod:`~exurail.track.generator`: the method), and :func:`default`, the scenario's
  set (level "low", seed ``irregularity_seed``, default 1: the first seed, not a selected one);
* :func:`none`: ideal track.

The parts live in their own modules and are re-exported here, so
``exurail.track.irregularities.<name>`` keeps working for all of them: the spectra
(:mod:`~exurail.track.spectra`), the :class:`Irregularities` container with its CSV format and
the compiled lookup (:mod:`~exurail.track.irregularity_data`), and the realisations
(:mod:`~exurail.track.generator`). This module keeps the model's choice of source.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .generator import DEFAULT_SEED, FADE_IN_M, default, generate
from .irregularity_data import CROSS_LEVEL_BASE_M, Irregularities, lookup_kernel, read_csv
from .spectra import (A_LEVEL, OMEGA_C, OMEGA_R, OMEGA_S, PSD_LEVELS, SPECTRUM_NAME, band_rms,
                      psd, psd_gauge, spectrum)

__all__ = ["A_LEVEL", "CROSS_LEVEL_BASE_M", "DEFAULT_SEED", "FADE_IN_M", "Irregularities",
           "OMEGA_C", "OMEGA_R", "OMEGA_S", "PSD_LEVELS", "SPECTRUM_NAME", "VERTICAL_SOURCES",
           "band_rms", "default", "from_spec", "generate", "lookup_kernel", "none", "psd",
           "psd_gauge", "read_csv", "spectrum"]


#: model key ``vertical_irregularities``: level and cross level from nowhere (zero), the
#: spectrum (with the default generated irregularities) or the CSV's vl_m, cl_m columns
VERTICAL_SOURCES = ("none", "spectrum", "file")


def none(length: float, dx: float = 0.5, x_start: float = 0.0) -> Irregularities:
    """Ideal track from ``x_start`` over ``length``.

    Parameters
    ----------
    length : float
        Length to cover [m] (the grid is rounded up to whole steps).
    dx : float
        Grid step [m].
    x_start : float
        Absolute position of the first grid point [m].

    Returns
    -------
    Irregularities
        All four irregularities zero.
    """
    n = int(math.ceil(length / dx)) + 1
    return Irregularities(float(x_start), dx, np.zeros(n), np.zeros(n),
                          source="none (ideal track)")


def from_spec(spec: str, length: float, seed: int = DEFAULT_SEED,
              x_start: float = 0.0, vertical: str = "none") -> Irregularities:
    """The irregularities a model asks for (keys ``irregularities``, ``vertical_irregularities``).

    ``spec`` is ``"none"``, ``"default"`` (both from ``x_start``) or a CSV path (its own x);
    ``vertical``: ``"none"`` (level and cross level zero; a CSV with non-zero
    ``vl_m``/``cl_m`` columns is refused, so that they are not dropped unseen), ``"spectrum"``
    (with ``"default"``: the ORE B176 level and cross-level spectra, same seed) or ``"file"``
    (a CSV's ``vl_m`` and ``cl_m`` columns, which it must have).

    Parameters
    ----------
    spec : str
        ``"none"``, ``"default"`` or the path of an irregularity CSV (:func:`read_csv`).
    length : float
        Length to cover [m] for ``"none"`` and ``"default"`` (a CSV covers what it covers).
    seed : int
        Seed of ``"default"`` (:func:`default`).
    x_start : float
        Absolute start position [m] for ``"none"`` and ``"default"``.
    vertical : str
        One of :data:`VERTICAL_SOURCES`: ``"none"``, ``"spectrum"`` or ``"file"``.

    Returns
    -------
    Irregularities
        From :func:`none`, :func:`default` or :func:`read_csv`.

    Raises
    ------
    InputError
        An unknown ``vertical``, a ``vertical`` that does not fit ``spec`` (see above), or the
        errors of :func:`generate` and :func:`read_csv`.
    """
    s = str(spec)
    key = "vertical_irregularities"
    if vertical not in VERTICAL_SOURCES:
        raise InputError(f"{key} = {vertical!r}: expected one of {', '.join(VERTICAL_SOURCES)}")
    if vertical == "spectrum" and s != "default":
        raise InputError(f"{key} = 'spectrum' generates level and cross level with the default "
                         f"irregularities; irregularities = {s!r} (use 'file' for a CSV's "
                         "vl_m, cl_m columns)")
    if vertical == "file" and s in ("none", "default"):
        raise InputError(f"{key} = 'file' reads the vl_m, cl_m columns of an irregularity CSV; "
                         f"irregularities = {s!r} is not a file")
    if s == "none":
        return none(length, x_start=x_start)
    if s == "default":
        return default(length, seed, x_start, vertical=vertical == "spectrum")
    irr = read_csv(s)
    if vertical == "none" and irr.has_vertical:
        raise InputError(f"{s}: the file has non-zero level / cross level (vl_m, cl_m) but "
                         f"{key} = 'none': set {key} = 'file' to use them (or remove the "
                         "columns)")
    if vertical == "file":
        head = next(ln for ln in Path(s).read_text().splitlines()
                    if ln.strip() and not ln.startswith("#"))
        if "cl_m" not in head.lower():
            raise InputError(f"{s}: {key} = 'file' needs the columns x_m,al_m,ga_m,vl_m,cl_m; "
                             f"the header is '{head.strip()[:60]}'")
    return irr
