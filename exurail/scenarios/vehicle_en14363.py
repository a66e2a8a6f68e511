"""The EN 14363 instability criterion of the vehicle's constant-speed runs (issue 13, vehicle
part): the hunting frequency from a run's spectrum, the track-shift force's r.m.s. against half
Prud'homme's limit, and the search's EN 14363 verdict (the speed from which EN 14363 calls the
vehicle unstable, with or without a bisection of its own).

**EN 14363 instability criterion** on every run
(:func:`exurail.outputs.assessment.en14363_instability`): per wheelset ΣY = Y_L - Y_R,
band-passed ``f0 ± 2 Hz`` (f0: the peak of the leading wheelset's lateral-displacement spectrum
over the evaluated part, 2.5 ... 20 Hz, for a run that did not decay or whose last window
still has the persisting amplitude, ``PERSIST_FRACTION * y_d``: such a run still oscillates at
its own frequency (review of 2026-12-16: runs judged "decays" at 1.4-2.3 mm, ~2.8 Hz, had got
Kalker's ~5.4 or ~8.5 Hz); otherwise the linear critical frequency, with a Polach 2005 set the
2005 law's, ``linear_polach2005_frequency_Hz``), sliding r.m.s. over 100 m (a shorter evaluated part
is not evaluated, reason ``"section < 100 m"``, listed in ``en14363_not_evaluated``; review of
2026-12-16: before it such a part got one r.m.s. over all of it and a verdict) against half Prud'homme's limit for the static axle load (23.2 kN
for the Manchester vehicle). Evaluated from the end of the first window to the end of the run
(the start is the disturbance's transient). Each run reports the largest r.m.s. over the
wheelsets and ``unstable`` (larger than the limit). With ``en14363_tolerance``, a second
bisection over the same kind of runs, between the fastest run judged stable below the slowest
one judged unstable, gives the speed from which EN 14363 calls the vehicle unstable
(``en14363_unstable_from_mps``; without it, that is the slowest run judged unstable, an upper
bound). With ``en14363_duration`` that second bisection runs its own runs of that length
(``--en14363-duration``; e.g. 10 s: >= 5 independent 100 m windows after the transient above
67 m/s), each run reporting the r.m.s. of its independent 100 m windows
(``sumY_rms_windows_N``).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..outputs.assessment import en14363_instability, sum_y
from .limit_cycle import PERSIST_FRACTION


#: the spectral band in which the hunting frequency f0 is looked for [Hz]
F0_BAND_HZ = (2.5, 20.0)


def hunting_frequency(t, y, band=F0_BAND_HZ):
    """The peak of the amplitude spectrum of ``y`` (mean removed, Hann window) inside ``band``.

    Parameters
    ----------
    t : array
        uniform sample times [s]
    y : array
        the signal
    band : tuple of float
        the frequency band searched [Hz]

    Returns
    -------
    float or None
        the frequency [Hz]; None when the band holds no spectral line
    """
    return spectral_peak(t, y, band)[0]


def spectral_peak(t, y, band=F0_BAND_HZ):
    """:func:`hunting_frequency` and whether the peak lies at the band's floor.

    A peak within one (zero-padded) frequency line of ``band[0]``, or a strongest line (from
    1 / duration up) below ``band[0]``, is clipped by the search: the hunting line may lie
    below the band (review of 2026-12-16).

    Parameters
    ----------
    t, y : array
        uniform sample times [s] and the signal sampled at them
    band : tuple of float
        the frequency band searched [Hz]

    Returns
    -------
    tuple
        the frequency [Hz] or None, and ``at_floor`` (bool)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.size < 8:
        return None, False
    dt = float(np.mean(np.diff(t)))
    n = 8 * y.size                                     # zero-padded: finer frequency lines
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size), n))
    f = np.fft.rfftfreq(n, dt)
    sel = (f >= band[0]) & (f <= band[1])
    if not np.any(sel):
        return None, False
    fp = float(f[sel][np.argmax(spec[sel])])
    # the strongest line from the first resolved frequency (1 / duration) up to the band's top
    wide = (f >= 1.0 / (y.size * dt)) & (f <= band[1])
    f_wide = float(f[wide][np.argmax(spec[wide])]) if np.any(wide) else fp
    return fp, bool(fp - band[0] <= 1.0 / (n * dt) + 1e-12 or f_wide < band[0])


def spectral_f0(outcome: str, a_last, y_d: float) -> bool:
    """Whether a run's EN 14363 f0 comes from its spectrum (module docstring).

    Parameters
    ----------
    outcome : str
        the run's outcome (:func:`classify`)
    a_last : float
        its last window's amplitude [m]
    y_d : float
        the disturbance [m]

    Returns
    -------
    bool
        True unless the run decays and its last window is below ``PERSIST_FRACTION * y_d``
        (review of 2026-12-16: a run judged "decays" that still oscillates at the persisting
        amplitude has its own hunting line, not the linear model's frequency)
    """
    return outcome != "decays" or bool(a_last is not None and math.isfinite(a_last)
                                       and a_last >= PERSIST_FRACTION * y_d)


def instability_of_run(data: dict, vehicle, window: float, f0_fallback=None,
                       spectral: bool = True) -> dict:
    """The EN 14363 instability criterion of one vehicle run (module docstring).

    Parameters
    ----------
    data : dict
        the recorded columns (:func:`exurail.mbs.vehicle.recorded_columns`)
    vehicle : Vehicle
        the vehicle (wheelset stations, static wheel load)
    window : float
        the evaluation starts at the end of the first window [s]
    f0_fallback : float or None
        f0 [Hz] when the spectrum gives none or is not asked for (the linear model's frequency)
    spectral : bool
        take f0 from the spectrum (a run that did not decay); False: ``f0_fallback`` (a decayed
        run has no hunting line, only noise)

    Returns
    -------
    dict
        ``f0_Hz``, ``sumY_rms_max_N`` (the largest sliding r.m.s. over the wheelsets),
        ``sumY_rms_max_wheelset``, ``limit_N`` (half Prud'homme), ``unstable``,
        ``sumY_rms_windows_N`` (that wheelset's r.m.s. over consecutive non-overlapping 100 m
        windows from the start of the evaluated part: is it stationary), ``note``; or
        ``not_evaluated`` with the reason
    """
    t = data["t_s"]
    # a row may repeat the time of the one before (the last state's row at the end time):
    # keep the first of each time
    _u, first = np.unique(t, return_index=True)
    sel = np.zeros(t.size, dtype=bool)
    sel[first] = True
    sel &= t >= window
    if np.count_nonzero(sel) < 16:
        return {"not_evaluated": f"fewer than 16 samples after t = {window:g} s"}
    f0, at_floor = spectral_peak(t[sel], data["y_1_m"][sel]) if spectral else (None, False)
    if at_floor:
        return {"not_evaluated": (f"the spectral peak of y_1 lies at the search band's floor "
                                  f"({f0:.2f} Hz, band {F0_BAND_HZ[0]:g}-{F0_BAND_HZ[1]:g} Hz): "
                                  "the hunting frequency may lie lower (the strongest line lies "
                                  "at or below the floor), and the f0 ± 2 Hz band needs f0 > 2 "
                                  "Hz"), "f0_Hz": f0}
    f0 = f0 or f0_fallback
    if f0 is None:
        return {"not_evaluated": "no hunting frequency"}
    p0 = 2.0 * vehicle.static_wheel_load_N()
    best, note = None, ""
    for i, xw in enumerate(vehicle.wheelset_x_m, start=1):
        sy = sum_y(data[f"Y_{i}L_N"][sel], data[f"Y_{i}R_N"][sel])
        try:
            r = en14363_instability(data["x_m"][sel] + xw, sy, f0, None, p0, t_s=t[sel])
        except InputError as exc:
            return {"not_evaluated": str(exc), "f0_Hz": f0}
        if not r.evaluated:                 # EN 14363 needs the 100 m window
            return {"not_evaluated": (f"section < 100 m ({r.window_m:.1f} m evaluated after "
                                      f"t = {window:g} s)"),
                    "f0_Hz": float(f0), "section_m": float(r.window_m),
                    "sumY_rms_section_N": float(r.max_rms_N)}
        if best is None or r.max_rms_N > best[1].max_rms_N:
            best = (i, r)
        note = r.note
    i, r = best
    # the r.m.s. of independent (non-overlapping) 100 m windows of the worst wheelset, counted
    # from the start of the evaluated part: whether the r.m.s. is stationary over the run
    c, rms = np.asarray(r.x_m, dtype=float), np.asarray(r.rms_N, dtype=float)
    n_ind = int(math.floor((c[-1] - c[0]) / r.window_m + 1e-9)) + 1
    ind = np.interp(c[0] + r.window_m * np.arange(n_ind), c, rms)
    return {"f0_Hz": float(f0), "sumY_rms_max_N": float(r.max_rms_N),
            "sumY_rms_max_wheelset": i, "limit_N": float(r.limit_N),
            "unstable": bool(not r.passed),
            "sumY_rms_windows_N": [float(q) for q in ind],
            "note": f"from t = {window:g} s to the end; {note}"}


def _en14363_bisection(doc, runs, run, tolerance, max_runs):
    """The EN 14363 bisection over the search's runs (the module docstring's second bisection)."""
    def judged(flag):
        return [r["speed_mps"] for r in runs if r["en14363"].get("unstable") is flag]
    n = 0
    while True:
        uns = judged(True)
        if not uns:
            return
        u = min(uns)
        st = [v for v in judged(False) if v < u]
        if not st or u - max(st) <= tolerance or n >= max_runs:
            doc["en14363_bracket_mps"] = [max(st) if st else None, u]
            return
        r = run(0.5 * (max(st) + u))
        n += 1
        if r["en14363"].get("unstable") is None:
            # not evaluated (stopped early, f0 at the floor): the bracket stands; running
            # the same midpoint again gives the same run (regeneration of 2026-12-16:
            # worn S1002, LUT, 85.48 m/s run 30 times)
            doc["en14363_bracket_mps"] = [max(st), u]
            return


def _en14363_long_bisection(doc, runs, run, dur, tolerance, max_runs):
    """The EN 14363 bisection on runs ``dur`` s long (``en14363_duration``, module docstring)."""
    def at(v):
        for q in runs:
            if q["speed_mps"] == v and abs(q["duration_s"] - dur) < 1e-9:
                return q["en14363"].get("unstable")
        return run(v, dur)["en14363"].get("unstable")
    uns = [r["speed_mps"] for r in runs if r["en14363"].get("unstable")]
    if not uns:
        return None
    speeds = sorted({r["speed_mps"] for r in runs})
    u = next((v for v in speeds if v >= min(uns) and at(v) is True), None)
    if u is None:
        return None
    s = next((v for v in reversed(speeds) if v < u and at(v) is False), None)
    n = 0
    while s is not None and u - s > tolerance and n < max_runs:
        m = 0.5 * (s + u)
        f = at(m)
        n += 1
        if f is True:
            u = m
        elif f is False:
            s = m
        else:                              # not evaluated: stop, the bracket stands
            break
    doc["en14363_bracket_mps"] = [s, u]
    return u


def en14363_verdict(doc: dict, runs: list, run, *, tolerance, duration, run_duration: float,
                    max_runs: int) -> dict:
    """The search's EN 14363 keys: from which speed EN 14363 calls the vehicle unstable.

    With ``tolerance``, first a bisection over runs of the search's own length between the
    fastest run judged stable below the slowest one judged unstable; with ``duration``, then a
    bisection on runs of that length seeded from the runs so far (module docstring). The runs
    EN 14363 could not judge are named, so that "none" is never read as "stable".

    Parameters
    ----------
    doc : dict
        the search's document, completed here
    runs : list of dict
        the search's run records so far, each with its ``en14363`` entry
        (:func:`instability_of_run`); the bisections' runs are appended by ``run``
    run : callable
        ``run(v)`` / ``run(v, dur)``: one run at speed ``v`` [m/s] of the search's length or of
        ``dur`` [s], recorded in ``runs``
    tolerance : float or None
        width of the EN 14363 bisection's final bracket [m/s]; None: no bisection
    duration : float or None
        the length of the EN 14363 bisection's runs [s] (with ``tolerance``); None: the
        search's
    run_duration : float
        the search's run length [s]
    max_runs : int
        most runs of each bisection

    Returns
    -------
    dict
        ``doc`` with ``en14363_unstable_from_mps``, ``en14363_note``,
        ``en14363_not_evaluated``, with ``tolerance`` ``en14363_bracket_mps``, with
        ``duration`` ``en14363_duration_s``, ``en14363_short_unstable_from_mps`` and
        ``en14363_short_bracket_mps``
    """
    if tolerance:
        _en14363_bisection(doc, runs, run, tolerance, max_runs)
    uns = [r["speed_mps"] for r in runs if r["en14363"].get("unstable")]
    doc["en14363_unstable_from_mps"] = min(uns) if uns else None
    doc["en14363_note"] = (
        "no run judged unstable by EN 14363" if not uns else
        f"the slowest run judged unstable by EN 14363 (ΣY r.m.s. > half Prud'homme)"
        + (f", bisection to {tolerance:g} m/s" if tolerance else
           " (an upper bound: no EN 14363 bisection)"))
    if duration is not None:
        doc["en14363_short_unstable_from_mps"] = doc["en14363_unstable_from_mps"]
        doc["en14363_short_bracket_mps"] = doc.pop("en14363_bracket_mps", None)
        doc["en14363_duration_s"] = float(duration)
        u = _en14363_long_bisection(doc, runs, run, duration, tolerance, max_runs)
        doc["en14363_unstable_from_mps"] = u
        doc.setdefault("en14363_bracket_mps", None)
        doc["en14363_note"] = (
            f"EN 14363 bisection on {duration:g} s runs: " + (
                "no such run judged unstable" if u is None else
                f"the slowest {duration:g} s run judged unstable (ΣY r.m.s. > half "
                f"Prud'homme), bisection to {tolerance:g} m/s")
            + f"; on the {run_duration:g} s runs: " + doc["en14363_note"])
    # runs EN 14363 could not judge (stopped early, f0 at the search's floor): named, so
    # that "none" is never read as "stable" (review 2026-12-16)
    ne = sorted({(r["speed_mps"], r["en14363"]["not_evaluated"]) for r in runs
                 if "not_evaluated" in r["en14363"]})
    doc["en14363_not_evaluated"] = [{"speed_mps": v, "reason": why} for v, why in ne]
    if ne:
        doc["en14363_note"] += ("; not evaluated at " + ", ".join(
            f"{v:.3f} m/s ({why})" for v, why in ne))
    return doc
