"""Track irregularities: alignment ``al(x)`` and gauge ``ga(x)`` over distance along the track.

``al = (y_lir + y_rir) / 2`` and ``ga = y_lir - y_rir`` with ``y_lir``, ``y_rir`` the lateral
displacements of the left and right rail from their ideal positions (along Y, positive left).
The wheelset's lateral position relative to the track centre line is ``y' = y - al(x)``.

Sources of irregularities:

* a CSV file with the header ``x_m,al_m,ga_m`` (SI units), distance strictly increasing; it may
  start anywhere (negative x too): x is the absolute position along the track;
* :func:`generate`: a random realisation, with a seed, of the ORE B176 "low" or "high" level
  track irregularity spectra (one-sided PSDs, Omega in rad/m):

      alignment  S_a(W) = A_a W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2))                [m^2/(rad/m)]
      gauge      S_g(W) = A_g W_c^2 W^2 / ((W^2 + W_r^2)(W^2 + W_c^2)(W^2 + W_s^2)) [m^2/(rad/m)]

  with W_c = 0.8246 rad/m, W_r = 0.0206 rad/m, W_s = 0.4380 rad/m, A_a = 2.119e-7 (low) /
  6.125e-7 (high) m rad, A_g = 0.532e-7 (low) / 1.032e-7 (high) m rad. Gauge (like cross level)
  carries the factor W^2/(W^2 + W_s^2), which removes its long wavelengths: between 3 and 150 m
  the low level has alignment RMS 2.08 mm and gauge RMS 0.33 mm (without the factor the gauge
  RMS would be 1.04 mm). Source: ORE B176, *Bogies with steered or steering wheelsets*, Report
  no. 1, Vol. 2 (Utrecht 1989), in the form given by F. Frederich, *Die Gleislage - aus
  fahrzeugtechnischer Sicht*, ZEV Glasers Annalen 108 (1984) 355-362, and by H. Claus and
  W. Schiehlen, *Modeling and simulation of railway bogie structural vibrations*, Vehicle
  System Dynamics 28 (Suppl.) (1998) 538-552 (the Chinese literature calls them the "German
  track spectra, low/high disturbance"). The primary texts were not available to check here
  (the references are given as they are usually cited); the form and every parameter above,
  the gauge factor included, agree in several independent published implementations of these
  spectra (see README.md, "Track irregularities").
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from ..errors import InputError
from ..geometry.interpolation import hermite

PSD_LEVELS = {
    "low": {"alignment": 2.119e-7, "gauge": 0.532e-7},
    "high": {"alignment": 6.125e-7, "gauge": 1.032e-7},
}
DEFAULT_SEED = 1
OMEGA_C = 0.8246
OMEGA_R = 0.0206
OMEGA_S = 0.4380
SPECTRUM_NAME = "ORE B176"
FADE_IN_M = 10.0


def psd(omega, a, omega_c=OMEGA_C, omega_r=OMEGA_R):
    """One-sided PSD ``A W_c^2 / ((W^2 + W_r^2)(W^2 + W_c^2))`` [m^2/(rad/m)] at W [rad/m]
    (the ORE B176 alignment spectrum; the gauge spectrum is :func:`psd_gauge`)."""
    w2 = np.asarray(omega, dtype=float) ** 2
    return a * omega_c**2 / ((w2 + omega_r**2) * (w2 + omega_c**2))


def psd_gauge(omega, a, omega_c=OMEGA_C, omega_r=OMEGA_R, omega_s=OMEGA_S):
    """One-sided ORE B176 gauge PSD: :func:`psd` times ``W^2 / (W^2 + W_s^2)``."""
    w2 = np.asarray(omega, dtype=float) ** 2
    return psd(omega, a, omega_c, omega_r) * w2 / (w2 + omega_s**2)


def spectrum(name: str, level: str):
    """The PSD function ``S(W)`` of ``"alignment"`` or ``"gauge"`` at a level."""
    if level not in PSD_LEVELS:
        raise InputError(f"PSD level must be one of {sorted(PSD_LEVELS)}, got {level!r}")
    a = PSD_LEVELS[level][name]
    return (lambda w: psd(w, a)) if name == "alignment" else (lambda w: psd_gauge(w, a))


def _antiderivative(name: str, a: float, w):
    """Closed-form integral of the spectrum from 0 to W (partial fractions of
    ``sum_i c_i / (W^2 + b_i^2)``, each integrating to ``c_i atan(W / b_i) / b_i``)."""
    b2 = [OMEGA_R**2, OMEGA_C**2] + ([OMEGA_S**2] if name == "gauge" else [])
    w = np.asarray(w, dtype=float)
    total = np.zeros_like(w)
    for i, bi2 in enumerate(b2):
        # residue of  W_c^2 [W^2] / prod (W^2 + b_j^2)  at W^2 = -b_i^2
        num = a * OMEGA_C**2 * (-bi2 if name == "gauge" else 1.0)
        den = np.prod([bj2 - bi2 for j, bj2 in enumerate(b2) if j != i])
        bi = math.sqrt(bi2)
        total = total + num / den * np.arctan(w / bi) / bi
    return total


def band_rms(name: str, level: str = "low", wavelengths=(3.0, 150.0)) -> float:
    """RMS [m] of the spectrum over the wavelength band (closed form)."""
    a = PSD_LEVELS[level][name]
    w_lo, w_hi = 2 * math.pi / wavelengths[1], 2 * math.pi / wavelengths[0]
    return float(math.sqrt(_antiderivative(name, a, w_hi) - _antiderivative(name, a, w_lo)))


@dataclass(frozen=True)
class Irregularities:
    """Alignment and gauge on a uniform grid ``x = x0 + i dx`` (SI units)."""

    x0: float
    dx: float
    al: np.ndarray
    ga: np.ndarray
    source: str = ""

    @property
    def length(self) -> float:
        return self.dx * (self.al.size - 1)

    @property
    def x(self) -> np.ndarray:
        return self.x0 + self.dx * np.arange(self.al.size)

    def at(self, x):
        """(al, ga) at distances x (linear interpolation); error outside the data."""
        x = np.asarray(x, dtype=float)
        if np.any(x < self.x0 - 1e-9) or np.any(x > self.x0 + self.length + 1e-9):
            raise InputError(f"distance outside the irregularity data ({self.x0} ... "
                             f"{self.x0 + self.length} m)")
        return np.interp(x, self.x, self.al), np.interp(x, self.x, self.ga)

    def arrays(self):
        """(x0, dx, al, ga) for the per-step kernel."""
        return float(self.x0), float(self.dx), np.ascontiguousarray(self.al), \
            np.ascontiguousarray(self.ga)

    def to_csv(self, path) -> Path:
        from ..geometry.readers import atomic_write_text
        body = "x_m,al_m,ga_m\n" + "".join(f"{x:.4f},{a:.9e},{g:.9e}\n"
                                           for x, a, g in zip(self.x, self.al, self.ga))
        return atomic_write_text(path, body)


def none(length: float, dx: float = 0.5, x_start: float = 0.0) -> Irregularities:
    """Ideal track from ``x_start`` over ``length``."""
    n = int(math.ceil(length / dx)) + 1
    return Irregularities(float(x_start), dx, np.zeros(n), np.zeros(n),
                          source="none (ideal track)")


def generate(length: float, level: str = "low", seed: int = DEFAULT_SEED, dx: float = 0.05,
             wavelengths=(3.0, 150.0), min_lines: int = 400,
             x_start: float = 0.0) -> Irregularities:
    """A random realisation of the ORE B176 alignment and gauge spectra from ``x_start`` over
    ``length`` metres (see the module docstring for the method)."""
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
    for name in ("alignment", "gauge"):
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
    return Irregularities(float(x_start), dx, out["alignment"] * ramp, out["gauge"] * ramp,
                          source=f"generated: {SPECTRUM_NAME} {level}-level alignment and gauge "
                                 f"spectra, seed {int(seed)}, wavelengths "
                                 f"{wavelengths[0]:g}-{wavelengths[1]:g} m")


def default(length: float = 150.0, seed: int = DEFAULT_SEED,
            x_start: float = 0.0) -> Irregularities:
    """The default scenario's irregularities: level low, the given seed (default 1)."""
    return generate(max(length, 150.0), "low", seed, x_start=x_start)


def read_csv(path) -> Irregularities:
    """Irregularities from a CSV with header ``x_m,al_m,ga_m``; resampled to a uniform grid."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such irregularity file (CSV with header x_m,al_m,ga_m)")
    lines = [(n, ln.strip()) for n, ln in enumerate(p.read_text().splitlines(), 1)
             if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise InputError(f"{p}: the irregularity file is empty")
    head = [c.strip().lower() for c in lines[0][1].split(",")]
    if head[:3] != ["x_m", "al_m", "ga_m"]:
        raise InputError(f"{p}: line {lines[0][0]}: the header must be 'x_m,al_m,ga_m' (SI units), "
                         f"found '{lines[0][1][:60]}'")
    rows = []
    for n, ln in lines[1:]:
        parts = ln.split(",")
        try:
            vals = [float(v) for v in parts[:3]]
        except ValueError:
            raise InputError(f"{p}: line {n}: '{ln}' is not three numbers") from None
        if len(vals) < 3 or not all(math.isfinite(v) for v in vals):
            raise InputError(f"{p}: line {n}: expected three finite numbers, found '{ln}'")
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
    return Irregularities(float(a[0, 0]), dx, np.interp(x, a[:, 0], a[:, 1]),
                          np.interp(x, a[:, 0], a[:, 2]), source=str(p))


def from_spec(spec: str, length: float, seed: int = DEFAULT_SEED,
              x_start: float = 0.0) -> Irregularities:
    """``"none"``, ``"default"`` (both from ``x_start``) or a CSV path (its own x)."""
    s = str(spec)
    if s == "none":
        return none(length, x_start=x_start)
    if s == "default":
        return default(length, seed, x_start)
    return read_csv(s)


@njit(cache=True)
def lookup_kernel(x0, dx, al, ga, x):
    """(al, ga, d al/dx, d ga/dx, ok) at distance x: cubic Hermite on the grid with
    central-difference node slopes, so that value and slope are continuous. (Linear
    interpolation has a slope jump at every grid point; with multiplier normal forces the
    z/roll constraint then takes an impulse m dz/dga d(dga/dx) V at each of them, every 10 ms
    at 5 m/s.)"""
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
