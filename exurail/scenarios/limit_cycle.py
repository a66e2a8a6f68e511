"""The limit-cycle judgement shared by the wheelset's and the vehicle's non-linear critical-speed
searches (:mod:`exurail.scenarios.stability`, :mod:`exurail.scenarios.vehicle_stability`, whose
module docstring states the procedure): the window amplitudes and the envelope's fitted growth
rate of a run, its outcome (:func:`classify`), the bisection with its repeats
(:func:`boundary_search`) and the limit-cycle test (:func:`confirmation_of`). Moved here from
``vehicle_stability`` after the review of 2026-12-16, so that both searches use one
implementation (the names are re-exported there). Pure (numpy).
"""

from __future__ import annotations

import math

import numpy as np

#: persists: A_last >= PERSIST_FRACTION * y_d and the envelope's growth rate >= DECAY_RATE
PERSIST_FRACTION = 0.1
#: [1/s]: losing 2 % a second or more is decaying (corrected after the 2026-12-16 review; the
#: first criterion, A_last >= 0.9 A_prev, let runs decaying by up to 10 % a second persist)
DECAY_RATE = math.log(0.98)
#: settled (a limit cycle): |growth rate| <= SETTLED_RATE [1/s], i.e. neither growing nor
#: shrinking by more than 2 % a second (symmetric since the 2026-12-16 review; before it, a run
#: counted as settled while growing by up to BOUNDED = 10 % a window)
SETTLED_RATE = math.log(1.02)
#: the former (pre-review) settled bound, growth per window; no longer used by the criterion
BOUNDED = 0.1
#: how many times an unsettled or shrinking persisting run at the boundary is repeated, doubling
CONFIRM_REPEATS = 2
#: the growth rate is fitted over the windows of the run's second half, at least the last
#: RATE_WINDOWS (a run converging from the disturbance onto a limit cycle is judged on its end,
#: not its transient; more windows than 3 on long runs: less scatter, review 2026-12-16)
RATE_WINDOWS = 3
#: [1/s]: a decaying run that still has the amplitude of a persisting one and loses less than
#: half its amplitude a second is ambiguous (decaying to zero, or onto a limit cycle from the
#: larger disturbance): repeated twice as long (up to CONFIRM_REPEATS times) before it counts
SLOW_DECAY_RATE = math.log(0.5)


def _finite(x):
    """``x`` as a float, or None where it is not finite (JSON has no NaN)."""
    return float(x) if x is not None and math.isfinite(x) else None


def window_amplitudes(t, ys, window: float):
    """``(A_last, A_prev)``: the largest half peak-to-peak lateral amplitude of the wheelsets.

    Parameters
    ----------
    t : array
        sample times [s]
    ys : sequence of array
        lateral displacement of each wheelset [m] at ``t``
    window : float
        window length [s]

    Returns
    -------
    tuple of float
        the amplitude [m] over the last ``window`` seconds and over the window before it
    """
    a = envelope(t, ys, window)[1]
    return (a[-1] if a.size else float("nan")), (a[-2] if a.size > 1 else float("nan"))


def envelope(t, ys, window: float):
    """The window amplitudes of every whole window after the first, counted back from the end.

    Parameters
    ----------
    t : array
        sample times [s]
    ys : sequence of array
        lateral displacement of each wheelset [m] at ``t``
    window : float
        window length [s]

    Returns
    -------
    tuple of array
        the windows' centre times [s] and amplitudes [m] (largest half peak-to-peak over the
        wheelsets), oldest first
    """
    t = np.asarray(t, dtype=float)
    n = max(int(math.floor(t[-1] / window + 0.01)) - 1, 0) if t.size else 0
    tc, amps = [], []
    for k in range(n, 0, -1):
        hi = t[-1] - (k - 1) * window
        sel = (t >= hi - window) & (t <= hi) if k == 1 else (t >= hi - window) & (t < hi)
        if not np.any(sel):
            continue
        tc.append(hi - 0.5 * window)
        amps.append(max(0.5 * float(np.max(y[sel]) - np.min(y[sel])) for y in ys))
    return np.array(tc), np.array(amps)


def growth_rate(tc, amps) -> float:
    """The envelope's exponential growth rate: the least-squares slope of ``ln A`` [1/s].

    Parameters
    ----------
    tc : array
        window centre times [s]
    amps : array
        window amplitudes [m]

    Returns
    -------
    float
        the rate [1/s]; NaN with fewer than two windows
    """
    if len(amps) < 2:
        return float("nan")
    la = np.log(np.maximum(np.asarray(amps, dtype=float), 1e-15))
    return float(np.polyfit(np.asarray(tc, dtype=float), la, 1)[0])


def classify(t, ys, complete: bool, window: float, y_d: float):
    """The outcome of one run: ``(outcome, A_last, A_prev, bounded, rate)`` (module docstring).

    Parameters
    ----------
    t : array
        sample times [s]
    ys : sequence of array
        lateral displacement of each wheelset [m]
    complete : bool
        whether the run reached its end
    window : float
        window length [s]
    y_d : float
        the disturbance [m]

    Returns
    -------
    tuple
        ``outcome`` (``"persists"``, ``"decays"`` or ``"left range"``), ``A_last``, ``A_prev``
        [m], ``bounded`` (settled: ``|rate| <= SETTLED_RATE``) and the envelope's growth rate
        [1/s] (fitted over :func:`rate_windows` of the envelope)
    """
    if not complete or len(t) < 2 or t[-1] < 2.99 * window:
        a = max(float(np.max(np.abs(y))) for y in ys) if len(t) else float("nan")
        return "left range", a, float("nan"), False, float("nan")
    tc, amps = envelope(t, ys, window)
    a_last, a_prev = float(amps[-1]), float(amps[-2])
    k = rate_windows(len(amps))
    rate = growth_rate(tc[-k:], amps[-k:])
    persists = a_last >= PERSIST_FRACTION * y_d and rate >= DECAY_RATE
    bounded = abs(rate) <= SETTLED_RATE
    return ("persists" if persists else "decays"), a_last, a_prev, bool(bounded), rate


def rate_windows(n: int) -> int:
    """How many of a run's last envelope windows the growth rate is fitted over.

    The whole windows after the first that lie in the run's second half, at least
    ``RATE_WINDOWS`` of them (review of 2026-12-16).

    Parameters
    ----------
    n : int
        the envelope's windows

    Returns
    -------
    int
        ``min(n, max(RATE_WINDOWS, (n + 1) // 2))`` (3 s: 2, 6 s: 3, 12 s: 6, 24 s: 12)
    """
    return min(n, max(RATE_WINDOWS, (n + 1) // 2))


#: the limit-cycle test: the run from half the disturbance ends within this fraction of the
#: boundary run's amplitude (review of 2026-12-16; the lead's choice, stated before any run)
CONFIRM_AGREEMENT = 0.10
#: the limit-cycle test's second condition (review of 2026-12-16, after worn_reference's
#: boundary run decayed as t^-1/2 from both disturbances): the boundary run's amplitude is at
#: least this fraction of the same speed's run of half its length from the same disturbance (the
#: envelope levels off; A ~ t^-1/2 loses 29 % a doubling)
CONFIRM_LEVEL_OFF = 0.90


def boundary_search(run, lo: float, hi: float, *, tolerance: float, max_runs: int, y_d: float,
                    may_repeat, runs: list) -> dict:
    """The bisection of the non-linear searches, shared by the wheelset's and the vehicle's.

    The bracket's top must not decay and its bottom must (each run judged as below), then
    bisection down to ``tolerance`` (or ``max_runs`` runs); a decaying run that still has the
    persisting amplitude (``PERSIST_FRACTION * y_d``) and loses less than half of it a second
    (``SLOW_DECAY_RATE``) is repeated twice as long while ``may_repeat`` allows, before it
    counts; the run at the final bracket's top that persists but is not settled (``|rate| >
    SETTLED_RATE``) or whose last window is smaller than the one before is repeated twice as
    long likewise, and where the longer run decays the bisection goes on above it (module
    docstring).

    Parameters
    ----------
    run : callable
        ``run(v, dur)`` -> a run record (``speed_mps``, ``outcome``, ``amplitude_m``,
        ``amplitude_prev_m``, ``growth_rate_per_s``, ``bounded``, ``duration_s``), appended by
        it to ``runs``; ``run(v)``: the search's run length
    lo, hi : float
        the bracket [m/s]
    tolerance : float
        width of the final bracket [m/s]
    max_runs : int
        most runs of the bisection
    y_d : float
        the disturbance [m]
    may_repeat : callable
        ``may_repeat(k, dur)``: whether a run of ``dur`` s repeated ``k`` times may be doubled
    runs : list
        the run records so far (appended by ``run``)

    Returns
    -------
    dict
        ``stage`` (``"above_bracket"``: the top decays; ``"below_bracket"``: the bottom does
        not; ``"boundary"``), ``top``, ``bottom`` (records; ``bottom`` None above the bracket),
        and for ``"boundary"`` ``lo``, ``hi`` (the final bracket [m/s]) and ``hi_run`` (the
        judged, longest run at ``hi``)
    """
    def judged(v):
        """run(v), repeated twice as long while it decays slowly at a persisting amplitude"""
        r, k = run(v), 0
        while (r["outcome"] == "decays" and may_repeat(k, r["duration_s"])
               and (r["amplitude_m"] or 0) >= PERSIST_FRACTION * y_d
               and (r.get("growth_rate_per_s") or -math.inf) >= SLOW_DECAY_RATE):
            k += 1
            r = run(v, r["duration_s"] * 2.0)
        return r

    top = judged(hi)
    if top["outcome"] == "decays":
        return {"stage": "above_bracket", "top": top, "bottom": None}
    bottom = judged(lo)
    if bottom["outcome"] != "decays":
        return {"stage": "below_bracket", "top": top, "bottom": bottom}
    hi_run = top
    while True:
        while hi - lo > tolerance and len(runs) < max_runs:
            mid = 0.5 * (lo + hi)
            r = judged(mid)
            if r["outcome"] == "decays":
                lo = mid
            else:
                hi, hi_run = mid, r
        # confirm the boundary run: still growing, or its last window smaller than the one
        # before: look longer (doubling), until it settles or decays
        k = 0
        while (hi_run["outcome"] == "persists" and may_repeat(k, hi_run["duration_s"])
               and (not hi_run["bounded"]
                    or (hi_run["amplitude_m"] or 0) < (hi_run["amplitude_prev_m"] or 0))):
            k += 1
            hi_run = run(hi, hi_run["duration_s"] * 2.0)
        if hi_run["outcome"] != "decays" or len(runs) >= max_runs:
            break
        # the longer run decays: hi is a decaying speed; go on above it
        lo = hi
        # the speeds above whose last (longest) run did not decay
        last = {}
        for q in runs:
            last[q["speed_mps"]] = q
        above = [q for v, q in last.items() if v > lo and q["outcome"] != "decays"]
        if not above:
            break
        hi_run = min(above, key=lambda r: r["speed_mps"])
        hi = hi_run["speed_mps"]
    return {"stage": "boundary", "top": top, "bottom": bottom, "lo": lo, "hi": hi,
            "hi_run": hi_run}


def half_length_run(runs, ref: dict):
    """The run at ``ref``'s speed of half its length (the repeat before it), or None.

    Parameters
    ----------
    runs : list of dict
        the search's run records
    ref : dict
        the boundary run's record (``speed_mps``, ``duration_s``)

    Returns
    -------
    dict or None
        the last such record with an amplitude
    """
    half = [r for r in runs if r.get("speed_mps") == ref.get("speed_mps")
            and r.get("amplitude_m") is not None
            and abs(r.get("duration_s", -1.0) - 0.5 * ref.get("duration_s", 0.0)) < 1e-9]
    return half[-1] if half else None


def confirmation_of(ref: dict, rec: dict, y0: float, half=None) -> dict:
    """The limit-cycle test's verdict: the run from the other disturbance ends on the same amplitude?

    Review of 2026-12-16: both runs must converge to one attractor.

    Parameters
    ----------
    ref : dict
        the boundary run's record (its ``amplitude_m``, last window) or ``{"amplitude_m": A}``
    rec : dict
        the run from the other disturbance ``y0`` (same speed, as long as the boundary run)
    y0 : float
        that disturbance [m]
    half : dict or None
        the boundary speed's run of half the boundary run's length from the boundary run's
        disturbance (:func:`half_length_run`); None: none was run (a 3 s boundary run)

    Returns
    -------
    dict
        ``y_d_m``, ``duration_s``, ``amplitude_m`` (its last window [m], or None),
        ``half_amplitude_m`` and ``levels_off`` (the boundary run's amplitude at least
        ``CONFIRM_LEVEL_OFF`` of the half-length run's, or no such run),
        ``reference_amplitude_m``, ``speed_mps``, ``outcome``, ``growth_rate_per_s``,
        ``message`` and ``agrees``: the run reached its end and its last window's amplitude
        lies within ``CONFIRM_AGREEMENT`` (10 %) of the boundary run's (both converge to one
        attractor)
    """
    a, a_ref = rec.get("amplitude_m"), ref.get("amplitude_m")
    a_half = None if half is None else half.get("amplitude_m")
    levels_off = bool(a_half is None or (a_ref is not None and a_ref >= CONFIRM_LEVEL_OFF * a_half))
    agrees = bool(rec["outcome"] != "left range" and a is not None and a_ref
                  and abs(a - a_ref) <= CONFIRM_AGREEMENT * a_ref and levels_off)
    return {"y_d_m": float(y0), "duration_s": float(rec["duration_s"]),
            "amplitude_m": a, "reference_amplitude_m": a_ref,
            "speed_mps": float(rec["speed_mps"]), "outcome": rec["outcome"],
            "growth_rate_per_s": rec.get("growth_rate_per_s"), "message": rec.get("message", ""),
            "half_amplitude_m": a_half, "levels_off": levels_off, "agrees": agrees}


def limit_cycle_test(run, y_d: float, amplitude=None, half_amplitude=None) -> dict:
    """The limit-cycle test at a boundary speed, also of a result computed before it existed.

    Shared by the wheelset's and the vehicle's searches (review of 2026-12-16): a run from half
    the disturbance, ``y_d / 2``, as long as the boundary run's longest, must end within
    ``CONFIRM_AGREEMENT`` (10 %) of the boundary run's last-window amplitude (both converge to
    one attractor) and, where the half-length run is known, the boundary run's amplitude must be
    at least ``CONFIRM_LEVEL_OFF`` (90 %) of it (the envelope levels off):
    :func:`confirmation_of`.

    Parameters
    ----------
    run : callable
        ``run(y0, y_d)`` -> the record of a run at the boundary speed, as long as the boundary
        run, from the initial offset ``y0`` [m] (``y_d``: the disturbance of the persisting
        threshold, None: ``y0``)
    y_d : float
        the search's disturbance [m]
    amplitude : float or None
        the boundary run's last-window amplitude [m]; None: run it here too (from ``y_d``)
    half_amplitude : float or None
        the amplitude of the boundary speed's run of half the length from ``y_d`` [m]; None: the
        level-off condition is not checked

    Returns
    -------
    dict
        :func:`confirmation_of`'s record (``y_d_m``, ``duration_s``, ``amplitude_m``,
        ``levels_off``, ``agrees``, ...)
    """
    ref = run(y_d, None) if amplitude is None else {"amplitude_m": float(amplitude)}
    rec = run(0.5 * y_d, y_d)
    half = None if half_amplitude is None else {"amplitude_m": float(half_amplitude)}
    return confirmation_of(ref, rec, 0.5 * y_d, half)


def not_confirmed_note(hi: float, tolerance: float, hi_run: dict, conf: dict) -> str:
    """The ``nonlinear_note`` of a settled boundary run whose limit-cycle test disagrees.

    Parameters
    ----------
    hi : float
        the boundary speed [m/s]
    tolerance : float
        the bisection's tolerance [m/s]
    hi_run : dict
        the boundary run's record
    conf : dict
        the limit-cycle test's record (:func:`confirmation_of`)

    Returns
    -------
    str
        the note
    """
    a = conf["amplitude_m"]
    return (f"no confirmed limit cycle: from {hi:.3f} m/s the disturbance no longer decays "
            f"(bisection to {tolerance:g} m/s) and the run settles at "
            f"{(hi_run['amplitude_m'] or 0) * 1e3:.3f} mm after {hi_run['duration_s']:g} s "
            f"({(hi_run.get('growth_rate_per_s') or 0) * 100:+.2f} %/s), but the same speed "
            f"from {conf['y_d_m'] * 1e3:g} mm ends at "
            + ("(stopped early: " + (conf["message"] or "") + ")" if a is None or
               conf["outcome"] == "left range" else f"{a * 1e3:.3f} mm")
            + (f", not within {CONFIRM_AGREEMENT:.0%} of it: the two runs do not converge to one "
               "attractor (a slowly growing or shrinking oscillation, not a limit cycle)"
               if conf.get("levels_off", True) else
               f"; the envelope does not level off: {(hi_run['amplitude_m'] or 0) * 1e3:.3f} mm "
               f"against {(conf.get('half_amplitude_m') or 0) * 1e3:.3f} mm after half the "
               f"length (less than {CONFIRM_LEVEL_OFF:.0%} of it: a slow decay that forgets its "
               "start, not a limit cycle)"))


def not_settled_note(hi: float, tolerance: float, hi_run: dict) -> str:
    """The ``nonlinear_note`` of a persisting boundary run that is still growing or shrinking.

    Parameters
    ----------
    hi : float
        the boundary speed [m/s]
    tolerance : float
        the bisection's tolerance [m/s]
    hi_run : dict
        the boundary run's record

    Returns
    -------
    str
        the note
    """
    r = hi_run.get("growth_rate_per_s") or 0.0
    return (f"no settled limit cycle: from {hi:.3f} m/s the disturbance no longer decays "
            f"(bisection to {tolerance:g} m/s) but the oscillation is still "
            f"{'growing' if r > 0 else 'shrinking'} after {hi_run['duration_s']:g} s (last "
            f"windows {(hi_run['amplitude_prev_m'] or 0) * 1e3:.3f} -> "
            f"{(hi_run['amplitude_m'] or 0) * 1e3:.3f} mm, {r * 100:+.1f} %/s; not bounded: "
            f"|rate| > ln 1.02 per second): no limit-cycle amplitude is claimed")


def _run_failed(rec: dict) -> bool:
    """Whether a run that stopped early failed (its set-up, or the solver: the messages of
    :func:`exurail.mbs.vehicle.simulate_vehicle` and of the search's ``run``) rather than left
    the method's valid range (an :class:`~exurail.errors.ExurailError` of the method)."""
    m = rec.get("message") or ""
    return m.startswith(("set-up failed", "solver failure"))
