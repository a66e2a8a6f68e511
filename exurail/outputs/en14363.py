"""The EN 14363 statistical processing of a signal over the distance run: the sliding mean
with its percentiles (:func:`en14363_sliding_mean`) and the instability criterion, the
band-passed track-shift force's sliding r.m.s. against half Prud'homme's limit
(:func:`en14363_instability`).

The low-pass and band-pass filters are :mod:`exurail.outputs.butterworth`'s; signs, standards
and provenance: :mod:`exurail.outputs.assessment`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .butterworth import FILTER_ORDER, filtfilt
from .running_safety import prudhomme_limit_N

#: Fewer sliding-mean values than this and the 0.15 / 99.85 % percentiles are replaced by the
#: minimum / maximum (issue 11: "their maximum when fewer than ~700 samples exist"): 0.15 % of
#: 700 samples is about one sample, so below it the percentile only interpolates between the
#: two most extreme values.
MIN_PERCENTILE_SAMPLES = 700


#: Percentiles of the EN 14363 statistical evaluation [%].
PERCENTILES = (0.15, 50.0, 99.85)


def _time_base(x, t_s, speed_mps, who):
    """Sample times (given, or x / V at constant speed), checked."""
    if t_s is not None:
        t = np.asarray(t_s, dtype=float)
        if t.shape != x.shape:
            raise InputError(f"{who}: t_s has {t.size} samples, x_m {x.size}")
    elif speed_mps is not None:
        if not (math.isfinite(speed_mps) and speed_mps > 0):
            raise InputError(f"{who}: speed_mps = {speed_mps!r} must be positive")
        t = (x - x[0]) / speed_mps
    else:
        raise InputError(f"{who}: the low-pass / band-pass filters are in Hz: give t_s or "
                         "speed_mps")
    if np.any(np.diff(t) <= 0):
        raise InputError(f"{who}: the sample times must increase strictly")
    return t


def _uniform(t, x, v):
    """The samples on a uniform time grid (linear interpolation, step the median step) when
    their steps differ by more than 1e-6 relative; returns (t, x, v, resampled)."""
    dt = np.diff(t)
    h = float(np.median(dt))
    if np.all(np.abs(dt - h) <= 1e-6 * h):
        return t, x, v, False
    tu = t[0] + h * np.arange(int(math.floor((t[-1] - t[0]) / h + 1e-9)) + 1)
    return tu, np.interp(tu, t, x), np.interp(tu, t, v), True


def _check_series(x_m, signal, who):
    x = np.asarray(x_m, dtype=float)
    v = np.asarray(signal, dtype=float)
    if x.ndim != 1 or v.shape != x.shape:
        raise InputError(f"{who}: x_m and the signal must be 1-D arrays of the same length "
                         f"(got {x.shape} and {v.shape})")
    if x.size < 2:
        raise InputError(f"{who}: at least two samples are needed (got {x.size})")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
        raise InputError(f"{who}: x_m and the signal must be finite (NaN or inf given: mark "
                         "unloaded samples before the evaluation, see y_over_q)")
    if np.any(np.diff(x) <= 0):
        raise InputError(f"{who}: x_m must increase strictly (the vehicle moves forward)")
    return x, v


def _lowpass(t, x, v, lowpass_Hz, who):
    """(t, x, filtered v, text) with the zero-phase low-pass at ``lowpass_Hz``."""
    t, x, v, resampled = _uniform(t, x, v)
    fs = 1.0 / (t[1] - t[0])
    note = " (resampled onto a uniform time grid)" if resampled else ""
    if lowpass_Hz is None:
        return x, v, "none" + note
    if not (math.isfinite(lowpass_Hz) and lowpass_Hz > 0):
        raise InputError(f"{who}: lowpass_Hz = {lowpass_Hz!r} must be positive")
    if lowpass_Hz >= 0.5 * fs:
        return x, v, (f"not applied: the sampling rate {fs:.6g} Hz holds nothing above "
                      f"{0.5 * fs:.6g} Hz <= {lowpass_Hz:g} Hz" + note)
    return x, filtfilt("lowpass", (lowpass_Hz,), fs, v), \
        (f"Butterworth {lowpass_Hz:g} Hz, order {FILTER_ORDER} forward and backward (zero "
         f"phase), at {fs:.6g} Hz" + note)


@dataclass
class SlidingMean:
    """The EN 14363 sliding mean of one signal over a section and its statistics.

    Made by :func:`en14363_sliding_mean`. When fewer than :data:`MIN_PERCENTILE_SAMPLES`
    sliding means exist, ``p0_15`` and ``p99_85`` are their minimum and maximum and
    ``statistic`` says so.

    Parameters
    ----------
    x_m : ndarray
        Centres of the windows along the track [m].
    values : ndarray
        The sliding means at those centres (in the signal's unit).
    section_m : tuple of float
        ``(start, end)`` of the section evaluated [m].
    window_m : float
        Length of the sliding-mean window [m].
    step_m : float
        Distance between successive window centres [m].
    lowpass : str
        What low-pass was applied (or why none was).
    p0_15, p50, p99_85 : float
        The 0.15 / 50 / 99.85 % values of ``values`` (signal unit; see above for the
        extremes); ``p50`` is the quasi-static value.
    statistic : str
        Which statistic ``p0_15`` / ``p99_85`` are (percentiles or extremes) and of how many
        sliding means.

    Attributes
    ----------
    n : int
        Number of sliding means (set from ``values``).
    """

    x_m: np.ndarray
    values: np.ndarray
    section_m: tuple
    window_m: float
    step_m: float
    lowpass: str
    p0_15: float
    p50: float
    p99_85: float
    statistic: str
    n: int = field(init=False)

    def __post_init__(self):
        self.n = int(self.values.size)

    def summary(self) -> dict:
        """The record without the series (JSON-ready).

        Returns
        -------
        dict
            ``section_m``, ``section_length_m``, ``window_m``, ``step_m`` [m], ``lowpass``,
            ``n_sliding_means``, ``statistic``, ``p0_15``, ``p50``, ``p99_85``.
        """
        return {"section_m": list(self.section_m), "section_length_m":
                self.section_m[1] - self.section_m[0], "window_m": self.window_m,
                "step_m": self.step_m, "lowpass": self.lowpass, "n_sliding_means": self.n,
                "statistic": self.statistic, "p0_15": self.p0_15, "p50": self.p50,
                "p99_85": self.p99_85}


def en14363_sliding_mean(x_m, signal, window_m=2.0, step_m=0.5, lowpass_Hz=20.0, t_s=None,
                         speed_mps=None, section_m=None) -> SlidingMean:
    """EN 14363 processing of a running-safety quantity (Y/Q, ΣY): sliding mean and percentiles.

    Low-pass at ``lowpass_Hz``, the sliding mean over ``window_m`` metres sampled every
    ``step_m`` metres, and its 0.15 / 50 / 99.85 % values (50 %: the quasi-static value).
    Samples at non-uniform times are first interpolated linearly onto a uniform time grid (the
    ``lowpass`` text says so).

    Parameters
    ----------
    x_m : array
        Distance along the track of each sample [m], strictly increasing.
    signal : array
        The quantity at those samples (finite: unloaded samples of Y/Q must be dealt with
        before, see :func:`y_over_q`).
    window_m, step_m : float
        Sliding-mean window and its step [m] (EN 14363: 2 m and 0.5 m).
    lowpass_Hz : float or None
        Cut-off of the zero-phase Butterworth low-pass [Hz] (EN 14363: 20 Hz); None: no
        filter. Not applied (and said so) when the samples hold nothing above it.
    t_s : array, optional
        Sample times [s]; without them ``speed_mps`` gives ``t = (x - x0) / V``.
    speed_mps : float, optional
        Constant speed [m/s] (when ``t_s`` is not given).
    section_m : (float, float), optional
        The section evaluated [m] (default: all the samples); the filter runs over all of them
        first.

    Returns
    -------
    SlidingMean
        Window centres ``c = s0 + w/2 + k step`` for every window inside the section, the means
        ``(1/w) ∫_{c-w/2}^{c+w/2} s dx`` (trapezoidal rule on the samples, linear between
        them), and the statistics; with fewer than :data:`MIN_PERCENTILE_SAMPLES` means the
        0.15 / 99.85 % values are replaced by the minimum / maximum and ``statistic`` says so.

    Raises
    ------
    InputError
        Samples that are not 1-D, finite and strictly increasing in ``x_m`` (and ``t_s``), no
        time base, a window, step or cut-off that is not positive, a section outside the
        samples or shorter than one window.

    References
    ----------
    EN 14363:2016 (20 Hz low-pass, 2 m sliding mean every 0.5 m, 0.15 / 99.85 % values), as
    summarised in MODEL.md §18 and issue 11.
    """
    who = "en14363_sliding_mean"
    x, v = _check_series(x_m, signal, who)
    for name, val in (("window_m", window_m), ("step_m", step_m)):
        if not (math.isfinite(val) and val > 0):
            raise InputError(f"{who}: {name} = {val!r} must be positive")
    t = _time_base(x, t_s, speed_mps, who)
    x, v, lp = _lowpass(t, x, v, lowpass_Hz, who)
    s0, s1 = (float(x[0]), float(x[-1])) if section_m is None else map(float, section_m)
    if not (x[0] - 1e-9 <= s0 < s1 <= x[-1] + 1e-9):
        raise InputError(f"{who}: section {section_m!r} m must lie within the samples "
                         f"({x[0]:g} ... {x[-1]:g} m)")
    if s1 - s0 < window_m - 1e-9:
        raise InputError(f"{who}: the section ({s1 - s0:g} m) is shorter than one window "
                         f"({window_m:g} m)")
    k = int(math.floor((s1 - s0 - window_m) / step_m + 1e-9)) + 1
    c = s0 + 0.5 * window_m + step_m * np.arange(k)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(x))])

    def integral(xq):
        i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
        f = xq - x[i]
        slope = (v[i + 1] - v[i]) / (x[i + 1] - x[i])
        return cum[i] + v[i] * f + 0.5 * slope * f * f

    means = (integral(c + 0.5 * window_m) - integral(c - 0.5 * window_m)) / window_m
    p50 = float(np.percentile(means, 50.0))
    if means.size >= MIN_PERCENTILE_SAMPLES:
        lo, hi = np.percentile(means, [PERCENTILES[0], PERCENTILES[2]])
        stat = f"percentiles 0.15 / 50 / 99.85 % of {means.size} sliding means"
    else:
        lo, hi = float(np.min(means)), float(np.max(means))
        stat = (f"minimum / median / maximum: only {means.size} sliding means (fewer than "
                f"{MIN_PERCENTILE_SAMPLES}), so the 0.15 / 99.85 % values are replaced by the "
                "extremes")
    return SlidingMean(c, means, (s0, s1), float(window_m), float(step_m), lp, float(lo), p50,
                       float(hi), stat)


@dataclass
class Instability:
    """The EN 14363 stability evaluation of one wheelset's ΣY.

    Made by :func:`en14363_instability`.

    Parameters
    ----------
    x_m : ndarray
        Centres of the r.m.s. windows along the track [m].
    rms_N : ndarray
        Sliding r.m.s. of the band-passed ΣY at those centres [N].
    max_rms_N : float
        Its maximum [N].
    limit_N : float
        Half of Prud'homme's limit, ``α (10 kN + P0/3) / 2`` [N].
    passed : bool or None
        ``max_rms_N <= limit_N``; None where the section is shorter than one window (not
        evaluated, ``evaluated`` False).
    band_Hz : tuple of float
        The pass band ``(f0 - half band, f0 + half band)`` [Hz].
    window_m : float
        Length of the r.m.s. window used [m] (the section's length when shorter than the
        requested window).
    note : str
        How the evaluation was done (windows, resampling, a short section).
    evaluated : bool
        False where the section is shorter than one window (``window_m``, EN 14363: 100 m):
        the one r.m.s. over all of it is informative only, no verdict (review of 2026-12-16).
    """

    x_m: np.ndarray          # window centres [m]
    rms_N: np.ndarray        # sliding r.m.s. of the band-passed ΣY [N]
    max_rms_N: float
    limit_N: float           # half of Prud'homme's limit
    passed: bool | None
    band_Hz: tuple
    window_m: float
    note: str
    evaluated: bool = True

    def summary(self) -> dict:
        """The record without the series (JSON-ready).

        Returns
        -------
        dict
            ``max_rms_N``, ``limit_N`` [N], ``passed``, ``band_Hz`` [Hz], ``window_m`` [m],
            ``note``.
        """
        return {"max_rms_N": self.max_rms_N, "limit_N": self.limit_N, "passed": self.passed,
                "band_Hz": list(self.band_Hz), "window_m": self.window_m, "note": self.note,
                "evaluated": self.evaluated}


def en14363_instability(x_m, sum_y_N, f0_Hz, speed_mps, axle_load_static_N, window_m=100.0,
                        step_m=10.0, half_band_Hz=2.0, alpha=1.0, t_s=None) -> Instability:
    """EN 14363 running-stability criterion from the track-shift force ΣY of one wheelset.

    ΣY band-passed ``f0 ± half_band_Hz`` (zero-phase Butterworth band-pass, :func:`filtfilt`),
    its sliding r.m.s. over ``window_m`` metres (windows every ``step_m`` metres; EN 14363:
    100 m; the step is exurail's choice) compared with half of Prud'homme's limit,
    ``α (10 kN + P0/3) / 2`` (:func:`prudhomme_limit_N`).

    Parameters
    ----------
    x_m, sum_y_N : array
        Distance [m] and ΣY [N] per sample.
    f0_Hz : float
        Frequency of the (hunting) instability [Hz], larger than ``half_band_Hz``.
    speed_mps : float or None
        Constant speed [m/s] (the time base when ``t_s`` is not given).
    axle_load_static_N : float
        Static axle load P0 [N].
    window_m : float
        Length of the sliding r.m.s. window [m] (EN 14363: 100 m).
    step_m : float
        Distance between successive window centres [m] (exurail's choice).
    half_band_Hz : float
        Half width of the pass band around ``f0_Hz`` [Hz] (EN 14363: 2 Hz), positive.
    alpha : float
        Prud'homme's factor α [-] (1 for passenger vehicles, :func:`prudhomme_limit_N`).
    t_s : array, optional
        Sample times [s]; when given they are the time base and ``speed_mps`` is not used
        (non-uniform times are interpolated onto a uniform grid first).

    Returns
    -------
    Instability
        The r.m.s. series, its maximum, the limit and ``passed = max <= limit``; a section
        shorter than one window is **not evaluated** (``evaluated`` False, ``passed`` None;
        EN 14363 needs the 100 m window): its one r.m.s. over all of it is informative only
        (``note`` says so; review of 2026-12-16, which found such a section judged).

    Raises
    ------
    InputError
        Samples that are not 1-D, finite and strictly increasing, ``f0_Hz <= half_band_Hz``,
        no time base, an invalid axle load or α, or a band reaching the Nyquist frequency.

    References
    ----------
    EN 14363:2016 (running stability from ΣY: band-pass f0 ± 2 Hz, sliding r.m.s. over 100 m
    against half of Prud'homme's limit), as summarised in MODEL.md §18.
    """
    who = "en14363_instability"
    x, v = _check_series(x_m, sum_y_N, who)
    if not (math.isfinite(f0_Hz) and f0_Hz > half_band_Hz > 0):
        raise InputError(f"{who}: f0 = {f0_Hz!r} Hz must exceed the half band "
                         f"{half_band_Hz!r} Hz > 0")
    t = _time_base(x, t_s, speed_mps, who)
    limit = 0.5 * prudhomme_limit_N(axle_load_static_N, alpha)
    t, x, v, resampled = _uniform(t, x, v)
    fs = 1.0 / (t[1] - t[0])
    band = (f0_Hz - half_band_Hz, f0_Hz + half_band_Hz)
    if band[1] >= 0.5 * fs:
        raise InputError(f"{who}: the band {band[0]:g}-{band[1]:g} Hz reaches the Nyquist "
                         f"frequency {0.5 * fs:g} Hz of the samples: write them more often")
    vb = filtfilt("bandpass", band, fs, v)
    note = "resampled onto a uniform time grid; " if resampled else ""
    length = x[-1] - x[0]
    sq = np.concatenate([[0.0], np.cumsum(0.5 * (vb[1:] ** 2 + vb[:-1] ** 2) * np.diff(x))])
    short = length < window_m - 1e-9
    if short:
        w = length
        c = np.array([x[0] + 0.5 * length])
        note += (f"not evaluated: the section ({length:g} m) is shorter than the {window_m:g} m "
                 "window (one r.m.s. over all of it, informative only)")
    else:
        w = window_m
        k = int(math.floor((length - window_m) / step_m + 1e-9)) + 1
        c = x[0] + 0.5 * window_m + step_m * np.arange(k)
        note += f"{k} windows of {window_m:g} m every {step_m:g} m"
    lo = np.interp(c - 0.5 * w, x, sq)
    hi = np.interp(c + 0.5 * w, x, sq)
    rms = np.sqrt(np.maximum(hi - lo, 0.0) / w)
    mx = float(np.max(rms))
    return Instability(c, rms, mx, float(limit), None if short else bool(mx <= limit), band,
                       float(w), note, evaluated=not short)
