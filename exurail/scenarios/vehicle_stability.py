"""Non-linear critical speed of a vehicle model (issue 13, vehicle part), by bisection over
constant-speed Exudyn runs of the whole vehicle (:func:`exurail.mbs.vehicle.simulate_vehicle`).

**The procedure** (stated before any number was looked at):

* disturbance: every wheelset starts ``y_d`` to the left (model key ``y0_m``; default 5 mm;
  yaw 0; the car body and the bogie frames centred; the primary lateral springs are built
  unstretched at this displaced state (:mod:`exurail.mbs.vehicle`), so the disturbance is a
  kinematic offset, not a spring preload: corrected after the review of 2026-12-16, this
  docstring said "stretched"), then ideal tangent track (``irregularities = none``), constant speed, ``duration``
  seconds per run (default 3 s);
* amplitude ``A(w)``: the largest over the four wheelsets of half the peak-to-peak lateral
  displacement ``(max y_i - min y_i) / 2`` over a window ``w``; windows of ``window`` seconds
  (default 1 s, about 6 periods of the 5-6 Hz hunting): ``A_last`` the last, ``A_prev`` the one
  before;
* criterion (corrected after the 2026-12-16 review, which found that the first criterion,
  ``A_last >= 0.9 A_prev``, called runs decaying by up to 10 % per second limit cycles): the
  envelope's exponential growth rate ``r`` [1/s] is the least-squares slope of ``ln A`` over
  the whole windows after the first (the first is the disturbance's transient; 3 s runs: two
  windows) from the run's middle on, at least ``RATE_WINDOWS`` (3) of them (6 s: the last 3;
  12 s: the last 6; changed after the review of 2026-12-16 from "the last 3": on a settled
  1.2 mm cycle the 3-window rate varies by about ±2.5 %/s, more than the 2 % margins below; for
  random window-to-window scatter six windows give a 2.8 times smaller error, sqrt(17.5 / 2.0);
  the early windows are not fitted: a run converging from the 5 mm disturbance onto a smaller
  cycle still shrinks there; measured on the CI case, new S1002, LUT, 63 m/s: windows 2-12 s
  1.216 ... 1.275 ... 1.165 mm, rate at 6 s +1.9 %/s, at 12 s -1.0 %/s over the last 6 windows
  (the last 3: -0.0 %/s), at 24 s 0.00 %/s). Verdicts with ``|r|`` near the 2 % margins are
  noise-limited; the oscillation **persists** at a speed if ``A_last >=
  PERSIST_FRACTION * y_d`` (10 %: 0.5 mm for 5 mm) and ``r >= DECAY_RATE`` (``ln 0.98`` per
  second: it loses less than 2 % a second); a run that stopped early (a wheelset beyond the
  method's lateral range, a solver failure) counts as **left range**, not decaying; otherwise
  it **decays**; a decaying run that still has at least that amplitude and loses less than half
  of it a second (``SLOW_DECAY_RATE``) is repeated twice as long (up to ``CONFIRM_REPEATS``
  times, doubling; or, with ``max_run_s``, while the doubled run is at most that long) before
  it counts: it may be converging onto a limit cycle from the larger disturbance;
* bisection between a decaying and a persisting speed (default bracket ``0.5 ... 1.1`` times
  the linear critical speed; with a Polach 2005 set 0.5 times the lower of Kalker's and the
  2005 law's linear critical speed, :func:`default_bracket`) down to ``tolerance`` (default
  0.5 m/s);
* a **limit cycle** exists at the upper end ``V_hi`` of the final bracket if its run persisted
  and settled: ``|r| <= SETTLED_RATE`` (``ln 1.02`` per second: it neither grows nor shrinks
  by more than 2 % a second; symmetric since the review of 2026-12-16, before which a run
  growing by up to 10 % a window, ``BOUNDED``, counted as settled: worn_lut_wet at 17.61 m/s,
  0.775 -> 0.891 mm in 12 s, r = +0.094 1/s) and ``A_last >= A_prev`` is not required, but a
  persisting run that still grows, or whose last
  window is smaller than the one before, is repeated twice as long (up to
  ``CONFIRM_REPEATS`` times, doubling) and judged again on its fitted rate; where the longer
  run decays, that speed is a decaying one and the bisection goes on above it. Then
  ``nonlinear_mps = V_hi`` (the lowest speed found at which the limit cycle persists, within
  the tolerance); otherwise None, the note says why and ``nonlinear_null_reason`` names the
  case: ``"above_bracket"`` (the disturbance decays at the top of the bracket: no limit cycle
  found up to there), ``"below_bracket"`` (it does not decay at the bracket's bottom: the
  boundary lies lower, ``nonlinear_upper_bound_mps`` = that bottom speed is an upper bound of
  V_c), ``"not_settled"`` (the boundary run persists but still grows or shrinks by more than
  2 % a second after the last repeat: the speed counts as persisting for the bisection, but no
  settled limit cycle, nor its amplitude, is claimed), ``"no_limit_cycle"`` (the boundary run
  leaves the method's valid range: no limit cycle inside it), ``"run_failed"`` (a boundary
  run's set-up or solver failed), ``"no_bracket"`` (no linear critical speed and no range),
  ``"not_confirmed"`` (the limit-cycle test below disagrees);
* **the limit-cycle test** (added after the review of 2026-12-16, the lead's choice stated
  before any run; :func:`confirmation_of`): a persisting, settled run at ``V_hi`` counts as a
  limit cycle only if a second run at the same speed from a different disturbance, half of it
  (``y_d / 2``, every wheelset), as long as the boundary run's longest, ends with its last
  window within ``CONFIRM_AGREEMENT`` (10 %) of the boundary run's amplitude: both converge to
  one attractor; and the boundary run's amplitude is at least ``CONFIRM_LEVEL_OFF`` (90 %) of
  the same speed's run of half its length from ``y_d`` (the envelope levels off: an envelope
  decaying as t^-1/2 forgets its start, so the two runs agree without a cycle; added after the
  final review of 2026-12-16; a 3 s boundary run has no such run: not checked). Otherwise ``nonlinear_mps`` is None with ``"not_confirmed"``. The run is
  recorded in ``nonlinear_confirmation`` (``y_d_m``, ``duration_s``, ``amplitude_m``,
  ``agrees``, ...), not among ``nonlinear_runs``; :func:`confirm_vehicle_limit_cycle` runs the
  test on an existing result (``validation/vehicle_critical_speed/study.py --confirm``). Both
  searches, the wheelset's (:mod:`exurail.scenarios.stability`) and this one, share
  :func:`classify`, :func:`boundary_search` and :func:`confirmation_of`.

**EN 14363 instability criterion** on every run: :mod:`exurail.scenarios.vehicle_en14363`
(``en14363`` of each run, ``en14363_unstable_from_mps``, ``--en14363-tolerance``,
``--en14363-duration``).

The friction and the Polach law are the model's (``friction``; ``polach`` = 1999, dry or wet:
the 2005 sets replace the friction by their mu0, :mod:`exurail.mechanics.polach`).
"""

from __future__ import annotations

import math
import sys
import time

from ..errors import ExurailError, InputError
from ..modelfile import Model
from ..outputs.progress import Progress
# the shared limit-cycle judgement (re-exported: the names were defined here before)
from .limit_cycle import (CONFIRM_AGREEMENT, CONFIRM_REPEATS, DECAY_RATE,  # noqa: F401
                          PERSIST_FRACTION, RATE_WINDOWS, SETTLED_RATE, SLOW_DECAY_RATE, BOUNDED,
                          _finite, _run_failed, boundary_search, classify, confirmation_of,
                          half_length_run, limit_cycle_test,
                          envelope, growth_rate, not_confirmed_note, not_settled_note,
                          rate_windows, window_amplitudes)
# the linear part and the EN 14363 criterion of each run (re-exported likewise)
from .vehicle_linear import (add_amplitude_curve, polach_creep_scales,  # noqa: F401
                             polach_creep_slope, vehicle_linear_document)
from .vehicle_en14363 import (F0_BAND_HZ, en14363_verdict, hunting_frequency,  # noqa: F401
                              instability_of_run, spectral_f0, spectral_peak)

__all__ = ["BIFURCATION_LABEL", "BOUNDED", "BRACKET", "CONFIRM_AGREEMENT", "CONFIRM_REPEATS",
           "DECAY_RATE", "F0_BAND_HZ", "PERSIST_FRACTION", "RATE_WINDOWS", "SETTLED_RATE",
           "SLOW_DECAY_RATE", "VEHICLE_DISTURBANCE_M", "VEHICLE_DURATION_S",
           "VEHICLE_TOLERANCE_MPS", "VEHICLE_WINDOW_S", "add_amplitude_curve", "bifurcation_title",
           "boundary_search", "classify", "confirm_vehicle_limit_cycle", "confirmation_of",
           "default_bracket", "en14363_verdict", "envelope", "growth_rate", "half_length_run",
           "hunting_frequency", "instability_of_run", "limit_cycle_test", "not_confirmed_note",
           "not_settled_note", "polach_creep_scales", "polach_creep_slope", "print_runs",
           "rate_windows", "run_vehicle_constant_speed", "spectral_f0", "spectral_peak",
           "vehicle_critical_speed", "vehicle_linear_document", "vehicle_nonlinear_critical_speed",
           "vehicle_run_record", "window_amplitudes"]

#: defaults of the vehicle's non-linear search (module docstring)
VEHICLE_DISTURBANCE_M = 0.005
VEHICLE_DURATION_S = 3.0
VEHICLE_WINDOW_S = 1.0
VEHICLE_TOLERANCE_MPS = 0.5
#: the bracket as factors of the linear critical speed
BRACKET = (0.5, 1.1)


def run_vehicle_constant_speed(model: Model, track, method, speed: float, duration: float,
                               y_d: float):
    """One constant-speed run of the vehicle from the disturbance on ideal track.

    Parameters
    ----------
    model : Model
        the vehicle model
    track : WheelsetTrack
        the wheelset-track geometry (the method is built on it)
    method : ContactMethod
        the contact method
    speed : float
        the speed [m/s]
    duration : float
        simulated time [s]
    y_d : float
        initial lateral offset of every wheelset [m]

    Returns
    -------
    RunResult
        :func:`exurail.mbs.vehicle.simulate_vehicle`'s result
    """
    from ..mbs.vehicle import simulate_vehicle
    from .vehicle_run import vehicle_irregularities
    m = model.set([f"speed_mps={speed!r}", f"distance_m={speed * duration!r}",
                   "irregularities=none", "vertical_irregularities=none", f"y0_m={y_d!r}"])
    irr = vehicle_irregularities(m)
    return simulate_vehicle(m, track, method, irr, progress=False)


def vehicle_run_record(model: Model, track, method, speed: float, duration: float, y0: float,
                       window: float = VEHICLE_WINDOW_S, y_d=None):
    """One constant-speed vehicle run from ``y0``, classified (:func:`classify`).

    Parameters
    ----------
    model : Model
        the vehicle model
    track : WheelsetTrack
        the wheelset-track geometry
    method : ContactMethod
        the contact method
    speed : float
        the speed [m/s]
    duration : float
        simulated time [s]
    y0 : float
        the initial lateral offset of every wheelset [m]
    window : float
        amplitude window [s]
    y_d : float or None
        the disturbance of the persisting threshold (``PERSIST_FRACTION * y_d``); None: ``y0``

    Returns
    -------
    tuple
        the record (``speed_mps``, ``amplitude_m``, ``amplitude_prev_m``,
        ``growth_rate_per_s``, ``outcome``, ``bounded``, ``duration_s``, ``message``) and the
        recorded columns (None after a set-up failure: outcome ``"left range"``)
    """
    try:
        r = run_vehicle_constant_speed(model, track, method, speed, duration, y0)
    except ExurailError as exc:                 # set-up failure: outside the valid range
        return ({"speed_mps": float(speed), "amplitude_m": None, "amplitude_prev_m": None,
                 "outcome": "left range", "bounded": False, "duration_s": duration,
                 "message": f"set-up failed: {exc}"}, None)
    d = r.data
    ys = [d[f"y_{i}_m"] for i in range(1, len(model.vehicle.wheelset_x_m) + 1)]
    kind, a_last, a_prev, bounded, rate = classify(d["t_s"], ys, r.status == "complete",
                                                   window, y0 if y_d is None else y_d)
    return ({"speed_mps": float(speed), "amplitude_m": _finite(a_last),
             "amplitude_prev_m": _finite(a_prev), "growth_rate_per_s": _finite(rate),
             "outcome": kind, "bounded": bounded, "duration_s": duration,
             "message": r.message}, d)


def confirm_vehicle_limit_cycle(model: Model, track, method, speed: float, duration: float,
                                amplitude=None, *, y_d: float = VEHICLE_DISTURBANCE_M,
                                window: float = VEHICLE_WINDOW_S,
                                half_amplitude=None) -> dict:
    """The limit-cycle test of a vehicle result (review of 2026-12-16), also of an older one.

    For rows computed before the test: ``study.py --confirm``.
    :func:`~exurail.scenarios.limit_cycle.limit_cycle_test` over the vehicle's constant-speed
    runs (:func:`vehicle_run_record`) at ``speed``, ``duration`` seconds long (the boundary
    run's longest).

    Parameters
    ----------
    model : Model
        the vehicle model
    track : WheelsetTrack
        the wheelset-track geometry
    method : ContactMethod
        the contact method
    speed : float
        the non-linear critical speed found (the boundary run's speed) [m/s]
    duration : float
        the boundary run's (longest) length [s]
    amplitude, half_amplitude : float or None
        the boundary run's last-window amplitude and that of the boundary speed's run of half
        ``duration`` from ``y_d`` [m] (as in ``limit_cycle_test``)
    y_d : float
        the search's disturbance [m]
    window : float
        amplitude window [s]

    Returns
    -------
    dict
        :func:`confirmation_of`'s record (``y_d_m``, ``duration_s``, ``amplitude_m``,
        ``levels_off``, ``agrees``, ...)
    """
    return limit_cycle_test(
        lambda y0, thr: vehicle_run_record(model, track, method, speed, duration, y0, window,
                                           thr)[0], y_d, amplitude, half_amplitude)


def vehicle_nonlinear_critical_speed(model: Model, track, method, linear_mps, *,
                                     linear_frequency=None, y_d: float = VEHICLE_DISTURBANCE_M,
                                     duration: float = VEHICLE_DURATION_S,
                                     window: float = VEHICLE_WINDOW_S,
                                     tolerance: float = VEHICLE_TOLERANCE_MPS, v_range=None,
                                     progress: bool = True, max_runs: int = 30,
                                     en14363_tolerance=None, en14363_duration=None,
                                     max_run_s=None) -> dict:
    """The vehicle's non-linear critical speed (module docstring) and every run's values.

    Parameters
    ----------
    model : Model
        the vehicle model
    track : WheelsetTrack
        the wheelset-track geometry
    method : ContactMethod
        the contact method
    linear_mps : float or None
        the linear critical speed [m/s] (sets the bracket when ``v_range`` is None)
    linear_frequency : float or None
        the linear hunting frequency [Hz] (the EN 14363 f0 when a run's spectrum has none)
    y_d : float
        the disturbance, 0 < y_d <= 10 mm [m]
    duration : float
        simulated time per run, at least three windows [s]
    window : float
        amplitude window [s]
    tolerance : float
        width of the final bracket [m/s], > 0
    v_range : tuple of float or None
        the bracket (low, high) [m/s], 0 < low < high <= 150
    progress : bool
        print a line per run on stderr
    max_runs : int
        most runs of the bisection (the bracket included)
    en14363_tolerance : float or None
        width of the EN 14363 bisection's final bracket [m/s]; None: no such bisection
    en14363_duration : float or None
        with ``en14363_tolerance``: the EN 14363 bisection's runs are this long [s] (at least
        three windows), so that the sliding 100 m r.m.s. has several independent windows after
        the transient, whatever ``duration`` the critical-speed bisection uses. Seeded from the
        bisection over the ``duration`` runs: the slowest speed run so far whose long run is
        unstable, the fastest below it whose long run is stable (speeds already run, stepping
        up / down), then bisected with long runs only. ``en14363_unstable_from_mps`` and
        ``en14363_bracket_mps`` are then the long runs'; the ``duration`` runs' are kept as
        ``en14363_short_unstable_from_mps`` / ``en14363_short_bracket_mps``. None: the EN
        14363 bisection uses ``duration``
    max_run_s : float or None
        the longest run of the repeats [s] (``--max-run-s``): a slowly decaying run at a
        persisting amplitude and an unsettled boundary run are repeated twice as long while the
        doubled length is at most this. None (the default, cheap): the former limits,
        ``CONFIRM_REPEATS`` (2) doublings in each of the two repeat loops: a slowly decaying run
        up to 4 x ``duration`` (12 s with 3 s runs), the boundary run up to 4 x its own length
        (up to 48 s). Added after the worn-S1002 LUT boundary: 76.88 m/s, still shrinking at 12
        s, settles onto a 1.09 mm cycle only with a time constant of about 12 s (96 s runs,
        ``validation/vehicle_critical_speed``)

    Returns
    -------
    dict
        ``nonlinear_mps`` (or None), ``nonlinear_note``, ``nonlinear_null_reason`` (None with
        a limit cycle; else ``"above_bracket"``, ``"below_bracket"``, ``"not_settled"``,
        ``"no_limit_cycle"``, ``"run_failed"``, ``"no_bracket"`` or ``"not_confirmed"``: module
        docstring), ``nonlinear_confirmation`` (the limit-cycle test's run, None where the
        boundary run did not settle),
        ``nonlinear_upper_bound_mps`` (only where the bracket's bottom persisted: V_c <= it),
        ``nonlinear_boundary_mps`` (the lowest speed found not decaying), ``nonlinear_runs`` (per run ``speed_mps``,
        ``amplitude_m`` (A_last), ``amplitude_prev_m``, ``outcome``, ``bounded``,
        ``duration_s``, ``message``, ``wall_s``, ``en14363``), ``nonlinear_criterion``,
        ``en14363_unstable_from_mps`` (the lowest run speed judged unstable by EN 14363, or
        None), ``en14363_note``, with ``en14363_tolerance`` ``en14363_bracket_mps``, and
        ``nonlinear_wall_s``

    Raises
    ------
    InputError
        for ``y_d``, ``duration``, ``tolerance`` or ``v_range`` out of range
    """
    if not (0.0 < y_d <= 0.01):
        raise InputError(f"disturbance y_d = {y_d!r} m: expected 0 < y_d <= 10 mm")
    if not (duration >= 3 * window > 0):
        raise InputError(f"duration = {duration!r} s must be at least three windows ({window} s:"
                         " the first is the transient, the growth rate needs two more)")
    if not (tolerance > 0):
        raise InputError(f"tolerance = {tolerance!r} m/s: expected > 0")
    if en14363_duration is not None and not (en14363_duration >= 3 * window):
        raise InputError(f"en14363_duration = {en14363_duration!r} s must be at least three "
                         f"windows ({window} s)")
    if max_run_s is not None and not (max_run_s >= duration):
        raise InputError(f"max_run_s = {max_run_s!r} s: expected at least the run length "
                         f"duration = {duration!r} s")
    if en14363_duration is not None and not en14363_tolerance:
        raise InputError("en14363_duration needs en14363_tolerance (the EN 14363 bisection)")
    criterion = (f"disturbance: every wheelset {y_d * 1e3:g} mm to the left at t = 0, ideal "
                 f"tangent track, {duration:g} s per constant-speed run; amplitude: the largest "
                 f"half peak-to-peak wheelset lateral displacement over a {window:g} s window; "
                 f"persists if the last window's >= {PERSIST_FRACTION * y_d * 1e3:g} mm and the "
                 f"envelope's growth rate (least-squares slope of ln A over the windows after the "
                 f"first, those of the run's second half, at least the last 3) >= ln 0.98 per "
                 f"second (criterion corrected after the 2026-12-16 review); limit cycle if "
                 f"also |rate| <= ln 1.02 per second (symmetric, review of 2026-12-16), a still "
                 f"growing or shrinking boundary run repeated "
                 + (f"up to {CONFIRM_REPEATS} times twice as long" if max_run_s is None else
                    f"twice as long while the run stays at most {max_run_s:g} s")
                 + ", and so a run decaying slower than by half a second at a persisting "
                 "amplitude; confirmed if a run at the same speed from half the disturbance, as "
                 f"long as the boundary run, ends within {CONFIRM_AGREEMENT:.0%} of its amplitude "
                 "(review of 2026-12-16)")
    doc = {"nonlinear_mps": None, "nonlinear_boundary_mps": None, "nonlinear_runs": [],
           "nonlinear_criterion": criterion, "en14363_unstable_from_mps": None,
           "nonlinear_confirmation": None,
           "nonlinear_max_run_s": None if max_run_s is None else float(max_run_s)}
    if v_range is None:
        if not linear_mps:
            doc["nonlinear_note"] = ("no bracket: no linear critical speed and no speed range "
                                     "given (--speed-range)")
            doc["nonlinear_null_reason"] = "no_bracket"
            return doc
        v_range = (BRACKET[0] * linear_mps, BRACKET[1] * linear_mps)
    lo, hi = float(v_range[0]), float(v_range[1])
    if not (0 < lo < hi <= 150.0):
        raise InputError(f"speed range {v_range!r}: expected 0 < low < high <= 150 m/s")
    runs = doc["nonlinear_runs"]
    n_est = 2 + int(math.ceil(math.log2(max((hi - lo) / tolerance, 1.0))))
    prog = Progress(f"critical speed (non-linear, vehicle, {method.name})", enabled=progress)
    t_all = time.perf_counter()

    def run(v, dur=duration, y0=y_d, record=True):
        t0 = time.perf_counter()
        rec, d = vehicle_run_record(model, track, method, v, dur, y0, window, y_d)
        if d is None:                               # set-up failure: outside the valid range
            rec["en14363"] = {"not_evaluated": "no run"}
        elif record:
            rec["en14363"] = instability_of_run(d, model.vehicle, window, linear_frequency,
                                                spectral=spectral_f0(rec["outcome"],
                                                                     rec["amplitude_m"], y_d))
        rec["wall_s"] = time.perf_counter() - t0
        if not record:                              # the limit-cycle test's run: not a run of
            return rec                              # the bisection (nonlinear_confirmation)
        runs.append(rec)
        if d is None:
            return rec
        kind, a_last = rec["outcome"], rec["amplitude_m"] or float("nan")
        if progress:
            e = rec["en14363"]
            en = (f"EN 14363 ΣY rms max {e['sumY_rms_max_N'] / 1e3:.2f} kN "
                  f"({'unstable' if e['unstable'] else 'stable'})" if "unstable" in e else
                  "EN 14363 not evaluated")
            prog(len(runs) / max(n_est, len(runs)),
                 f"run {len(runs)}: {v:.3f} m/s {kind}, A = {a_last * 1e3:.3f} mm, {en}, "
                 f"{rec['wall_s']:.1f} s")
        return rec

    def finish(note, null_reason=None):
        doc["nonlinear_note"] = note
        doc["nonlinear_null_reason"] = null_reason
        en14363_verdict(doc, runs, run, tolerance=en14363_tolerance, duration=en14363_duration,
                        run_duration=duration, max_runs=max_runs)
        doc["nonlinear_wall_s"] = time.perf_counter() - t_all
        if progress:
            prog(1.0, "done")
        return doc

    def may_repeat(k, dur):
        """another doubling of a run of ``dur`` s after ``k`` repeats (max_run_s)"""
        if max_run_s is None:
            return k < CONFIRM_REPEATS
        return 2.0 * dur <= max_run_s * (1.0 + 1e-9)

    b = boundary_search(run, lo, hi, tolerance=tolerance, max_runs=max_runs, y_d=y_d,
                        may_repeat=may_repeat, runs=runs)
    if b["stage"] == "above_bracket":
        return finish(f"the {y_d * 1e3:g} mm disturbance decays at {hi:.3f} m/s, the top of the "
                      "searched range: no limit cycle found up to there", "above_bracket")
    if b["stage"] == "below_bracket":
        bottom = b["bottom"]
        if bottom["outcome"] == "persists":
            doc["nonlinear_upper_bound_mps"] = lo
        return finish(f"the {y_d * 1e3:g} mm disturbance does not decay at {lo:.3f} m/s, the "
                      "bottom of the searched range: the boundary lies lower (--speed-range)"
                      + (f"; it persists there: V_c <= {lo:.3f} m/s (nonlinear_upper_bound_mps)"
                         if bottom["outcome"] == "persists" else
                         f"; the run there stops early ({bottom['message']})"),
                      "below_bracket" if bottom["outcome"] == "persists" or not _run_failed(bottom)
                      else "run_failed")
    lo, hi, hi_run = b["lo"], b["hi"], b["hi_run"]
    rng = getattr(method, "range_text", None)
    rng = f" ({rng()})" if callable(rng) else ""
    if hi_run["outcome"] == "persists" and hi_run["bounded"]:
        # the limit-cycle test (review of 2026-12-16): the same speed from half the
        # disturbance, as long as the boundary run, must end on the same amplitude
        if progress:
            prog(1.0, f"limit-cycle test: {hi:.3f} m/s from {0.5 * y_d * 1e3:g} mm, "
                 f"{hi_run['duration_s']:g} s")
        conf = confirmation_of(hi_run, run(hi, hi_run["duration_s"], y0=0.5 * y_d,
                                           record=False), 0.5 * y_d,
                               half_length_run(runs, hi_run))
        doc["nonlinear_confirmation"] = conf
        if conf["agrees"]:
            doc["nonlinear_mps"] = hi
            return finish(f"a limit cycle persists from {hi:.3f} m/s (bisection to {tolerance:g} "
                          f"m/s; at {hi:.3f} m/s amplitude {hi_run['amplitude_m'] * 1e3:.2f} mm "
                          f"after {hi_run['duration_s']:g} s, and "
                          f"{conf['amplitude_m'] * 1e3:.2f} mm from {0.5 * y_d * 1e3:g} mm: "
                          f"confirmed); decays at {lo:.3f} m/s")
        doc["nonlinear_mps"] = None
        doc["nonlinear_boundary_mps"] = hi
        return finish(not_confirmed_note(hi, tolerance, hi_run, conf), "not_confirmed")
    doc["nonlinear_mps"] = None
    doc["nonlinear_boundary_mps"] = hi
    if hi_run["outcome"] == "persists":
        return finish(not_settled_note(hi, tolerance, hi_run), "not_settled")
    if hi_run["outcome"] == "left range":
        failed = _run_failed(hi_run)
        return finish(f"no limit cycle inside the model's valid range{rng}: from {hi:.3f} m/s "
                      f"the disturbance no longer decays (bisection to {tolerance:g} m/s) but "
                      f"the run stops early ({hi_run['message']})",
                      "run_failed" if failed else "no_limit_cycle")
    return finish(f"no limit cycle inside the model's valid range{rng}: from {hi:.3f} m/s the "
                  f"disturbance no longer decays (bisection to {tolerance:g} m/s) but the "
                  f"oscillation decays in the longer run", "no_limit_cycle")


def default_bracket(linear_mps, linear_polach2005_mps=None):
    """The default bracket of the non-linear search: ``BRACKET`` times the linear critical speed.

    With a Polach 2005 set (``polach = dry | wet``) both linear critical speeds are known,
    Kalker's and the 2005 law's small-creepage one: the bracket spans ``BRACKET[0]`` times the
    lower to ``BRACKET[1]`` times the higher (added after the review of the wet set: with
    Kalker's alone, 41.70 ... 91.74 m/s for worn S1002, wet, the search could not go below
    41.70 m/s although the 2005 law's linear critical speed is 35.22 m/s).

    Parameters
    ----------
    linear_mps : float or None
        the linear critical speed with Kalker's coefficients [m/s]
    linear_polach2005_mps : float or None
        the linear critical speed with the Polach 2005 slope [m/s], None without a 2005 set

    Returns
    -------
    tuple of float or None
        ``(low, high)`` [m/s]; None when neither speed is positive (no bracket)
    """
    vs = [v for v in (linear_mps, linear_polach2005_mps) if v]
    if not vs:
        return None
    return (BRACKET[0] * min(vs), BRACKET[1] * max(vs))


def vehicle_critical_speed(model: Model, track, method, amplitude: float, *,
                           linear_method=None, linear_only: bool = False, progress: bool = True, out_dir=None,
                           **nonlinear) -> dict:
    """The ``exurail critical-speed`` document of a vehicle model, linear and non-linear.

    The linear part is :func:`exurail.scenarios.modes.vehicle_critical_speed_document` (Kalker's
    linear creep coefficients); for ``polach = dry | wet`` ``linear_polach2005_mps`` and
    ``linear_polach2005_frequency_Hz`` add the linear critical speed with the creep
    coefficients scaled by the 2005 law's small-creepage slope (:func:`polach_creep_slope`).

    Parameters
    ----------
    model : Model
        the vehicle model
    track : WheelsetTrack
        the wheelset-track geometry
    method : ContactMethod
        the contact method of the non-linear runs (and of the linear part, unless
        ``linear_method`` is given)
    amplitude : float
        amplitude of the quasi-linearisation [m]
    linear_method : ContactMethod or None
        a constrained method for the linear part when ``method`` is not one (the reference:
        the LUT on the same profiles, stated in ``linear_note``)
    linear_only : bool
        skip the non-linear search
    progress : bool
        progress lines on stderr
    out_dir : str or path-like or None
        folder for ``root_locus.png`` and ``bifurcation.png``
    **nonlinear : dict
        keyword arguments of :func:`vehicle_nonlinear_critical_speed`

    Returns
    -------
    dict
        ``linear_mps``, ``frequency_Hz``, ``nonlinear_mps``, ``nonlinear_note`` and the details
    """
    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "exurail critical-speed of a vehicle model")
    doc, lm = vehicle_linear_document(model, method, amplitude, linear_method)
    if linear_only:
        doc["nonlinear_note"] = "not searched (--linear-only)"
    else:
        if nonlinear.get("v_range") is None:
            nonlinear = dict(nonlinear, v_range=default_bracket(
                doc["linear_mps"], doc.get("linear_polach2005_mps")))
        doc.update(vehicle_nonlinear_critical_speed(
            model, track, method, doc["linear_mps"],
            linear_frequency=doc.get("linear_polach2005_frequency_Hz") or doc["frequency_Hz"],
            progress=progress, **nonlinear))
    if out_dir is not None:
        from pathlib import Path

        from ..outputs.stability_plots import plot_bifurcation, plot_vehicle_root_locus
        from ..vehicle.modes import linear_vehicle
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        lv = linear_vehicle(model.vehicle, lm)
        doc["figures"] = [str(plot_vehicle_root_locus(lv, out / "root_locus.png",
                                                      doc["linear_mps"]))]
        if doc.get("nonlinear_runs"):
            doc["figures"].append(str(plot_bifurcation(
                doc["nonlinear_runs"], out / "bifurcation.png", doc["linear_mps"],
                doc["nonlinear_mps"], doc.get("nonlinear_boundary_mps"),
                nonlinear.get("y_d", VEHICLE_DISTURBANCE_M),
                amplitude_label=BIFURCATION_LABEL,
                title=bifurcation_title(method.name,
                                        nonlinear.get("y_d", VEHICLE_DISTURBANCE_M)))))
    return doc


#: the amplitude axis of the vehicle's bifurcation figure
BIFURCATION_LABEL = "largest wheelset half peak-to-peak\nlateral displacement, last window [mm]"


def bifurcation_title(method_name: str, y_d: float) -> str:
    """The title of the vehicle's bifurcation figure.

    Parameters
    ----------
    method_name : str
        the contact method
    y_d : float
        the disturbance [m]

    Returns
    -------
    str
        two lines
    """
    return (f"Bifurcation diagram of the vehicle ({method_name}): constant-speed runs\nfrom the "
            f"{y_d * 1e3:g} mm offset of every wheelset, then ideal tangent track")


def print_runs(doc: dict, stream=None) -> None:
    """Print the table of the non-linear runs (speed, outcome, amplitude, EN 14363).

    Parameters
    ----------
    doc : dict
        the document of :func:`vehicle_critical_speed`
    stream : file-like or None
        where (default stdout)
    """
    s = stream or sys.stdout
    for r in sorted(doc.get("nonlinear_runs", []), key=lambda r: r["speed_mps"]):
        e = r["en14363"]
        en = (f"ΣY rms max {e['sumY_rms_max_N'] / 1e3:6.2f} kN / {e['limit_N'] / 1e3:.1f} kN "
              f"{'UNSTABLE' if e['unstable'] else 'stable'} (f0 {e['f0_Hz']:.2f} Hz)"
              if "unstable" in e else f"EN 14363 not evaluated ({e.get('not_evaluated')})")
        a = "   n/a" if r["amplitude_m"] is None else f"{r['amplitude_m'] * 1e3:6.3f}"
        s.write(f"    {r['speed_mps']:8.3f} m/s  {r['outcome']:10s}  A = {a} mm  {en}\n")
