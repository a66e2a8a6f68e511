"""Random realisations of the ORE B176 spectra (:mod:`~exurail.track.spectra`):
:func:`generate` at a level, seed and band, and :func:`default`, the scenario's set.

Wavelengths are limited to 3 ... 150 m (EN 13848 D1/D2/D3 lateral bands). The realisation is
a sum of cosines on the wavenumber lines ``k 2 pi / L_p`` (period ``L_p`` >= the length and
>= 1.2 km, at least 400 lines in the band), ``u(x) = sum sqrt(2 S_k) cos(W_k (x - x_start)
+ p_k)`` with ``S_k`` the spectrum integrated over the line's share of the band and uniform
random phases ``p_k``; evaluated by an FFT, so any length is cheap and the realisation does
not repeat within it. The first 10 m fade in from ideal track.

:func:`default` is the scenario's set: level "low", seed ``irregularity_seed`` (model key,
default 1). The default seed 1 was fixed before any run with the corrected spectrum was looked
at: the first seed, not a selected one (an earlier version used seed 48, picked because a run
survived on it). Other realisations are other seeds; none is preferred.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .irregularity_data import Irregularities
from .spectra import PSD_LEVELS, SPECTRUM_NAME, _antiderivative


DEFAULT_SEED = 1
FADE_IN_M = 10.0


def generate(length: float, level: str = "low", seed: int = DEFAULT_SEED, dx: float = 0.05,
             wavelengths=(3.0, 150.0), min_lines: int = 400,
             x_start: float = 0.0, vertical: bool = False) -> Irregularities:
    """A random realisation of the ORE B176 spectra from ``x_start`` over ``length`` metres.

    Alignment and gauge, and with ``vertical`` level and cross level (see the module docstring
    for the method). The vertical phases are drawn after the lateral ones, so that alignment
    and gauge are the same with and without them. The first :data:`FADE_IN_M` (10 m) fade in
    from ideal track (a smooth step).

    Parameters
    ----------
    length : float
        Length to cover [m], positive (the grid is rounded up to whole steps).
    level : str
        Spectrum level, ``"low"`` or ``"high"``.
    seed : int
        Non-negative seed of the random phases (:data:`DEFAULT_SEED` = 1).
    dx : float
        Grid step [m].
    wavelengths : (float, float)
        Shortest and longest wavelength of the band [m] (EN 13848 D1-D3: 3 ... 150 m).
    min_lines : int
        Least number of wavenumber lines in the band (it sets the period, at least the length).
    x_start : float
        Absolute position of the first grid point [m].
    vertical : bool
        Also generate level and cross level (otherwise zero).

    Returns
    -------
    Irregularities
        The realisation, with its spectrum, level, seed and band in ``source``.

    Raises
    ------
    InputError
        An unknown level, a length that is not positive and finite, a non-finite ``x_start`` or
        a seed that is not a non-negative integer.

    References
    ----------
    ORE B176, Report no. 1, Vol. 2 (Utrecht 1989), in the form given by Frederich (1984) and
    Claus & Schiehlen (1998) (module docstring; primary texts not checked here).
    """
    if level not in PSD_LEVELS:
        raise InputError(f"PSD level must be one of {sorted(PSD_LEVELS)}, got {level!r}")
    if not (length > 0 and math.isfinite(length)):
        raise InputError(f"irregularity length {length!r} m must be positive")
    if not math.isfinite(x_start):
        raise InputError(f"irregularity start x = {x_start!r} m must be finite")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise InputError(f"irregularity seed {seed!r} must be a non-negative integer")
    rng = np.random.default_rng(int(seed))
    w_lo, w_hi = 2 * math.pi / wavelengths[1], 2 * math.pi / wavelengths[0]
    n = int(math.ceil(length / dx)) + 1
    # period L_p = M dx: at least the length and at least min_lines lines in the band
    m_min = max(n, int(math.ceil(2 * math.pi * min_lines / (w_hi - w_lo) / dx)))
    m = 1 << int(math.ceil(math.log2(m_min)))
    dw = 2 * math.pi / (m * dx)
    k = np.arange(int(math.floor(w_lo / dw + 0.5)), int(math.floor(w_hi / dw + 0.5)) + 1)
    lo = np.clip((k - 0.5) * dw, w_lo, w_hi)
    hi = np.clip((k + 0.5) * dw, w_lo, w_hi)
    x = dx * np.arange(n)
    out = {}
    for name in ("alignment", "gauge") + (("level", "cross_level") if vertical else ()):
        a = PSD_LEVELS[level][name]
        share = _antiderivative(name, a, hi) - _antiderivative(name, a, lo)   # S over the cell
        amp = np.sqrt(2 * np.maximum(share, 0.0))
        phase = rng.uniform(0, 2 * math.pi, k.size)
        c = np.zeros(m, dtype=complex)
        c[k] = amp * np.exp(1j * phase)
        out[name] = (np.fft.ifft(c) * m).real[:n]
    # fade in so that the run starts on ideal track
    ramp = np.clip(x / FADE_IN_M, 0.0, 1.0)
    ramp = ramp * ramp * (3 - 2 * ramp)
    which = "alignment, gauge, level and cross level" if vertical else "alignment and gauge"
    return Irregularities(float(x_start), dx, out["alignment"] * ramp, out["gauge"] * ramp,
                          source=f"generated: {SPECTRUM_NAME} {level}-level {which} "
                                 f"spectra, seed {int(seed)}, wavelengths "
                                 f"{wavelengths[0]:g}-{wavelengths[1]:g} m",
                          vl=out["level"] * ramp if vertical else None,
                          cl=out["cross_level"] * ramp if vertical else None)


def default(length: float = 150.0, seed: int = DEFAULT_SEED,
            x_start: float = 0.0, vertical: bool = False) -> Irregularities:
    """The default scenario's irregularities: ORE B176 level low, the given seed (default 1).

    With ``vertical`` level and cross level too (alignment and gauge unchanged). At least
    150 m are generated, whatever ``length``.

    Parameters
    ----------
    length : float
        Length to cover [m] (at least 150 m are generated).
    seed : int
        Non-negative seed of the random phases (model key ``irregularity_seed``).
    x_start : float
        Absolute position of the first grid point [m].
    vertical : bool
        Also generate level and cross level.

    Returns
    -------
    Irregularities
        :func:`generate` with ``"low"``, the default grid step (0.05 m) and band (3-150 m).
    """
    return generate(max(length, 150.0), "low", seed, x_start=x_start, vertical=vertical)
