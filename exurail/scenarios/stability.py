"""Critical speed of a wheelset model (issue 13): the linear one from the quasi-linearised
system (:mod:`exurail.methods.stability`) and the non-linear one by bisection over constant-speed
Exudyn runs (:mod:`exurail.mbs.restrained`). The ``exurail critical-speed`` command is
:mod:`exurail.cli.critical_speed`.

**Non-linear critical speed** (the lowest speed at which a limit cycle persists; the procedure
of the vehicle's search, :mod:`exurail.scenarios.vehicle_stability`, whose classification and
bisection it shares since the review of 2026-12-16: :func:`~exurail.scenarios.limit_cycle.classify`,
:func:`~exurail.scenarios.limit_cycle.boundary_search`,
:func:`~exurail.scenarios.limit_cycle.confirmation_of`):

* disturbance: an initial lateral offset ``y_d`` (default 5 mm; yaw 0, at rest laterally,
  spin V/r0) on ideal tangent track, each run ``duration`` seconds (default 4 s) at constant
  speed;
* amplitude: half the peak-to-peak lateral displacement over windows of ``window`` seconds
  (default 1 s, about 5 periods of a 5 Hz mode); the envelope's growth rate ``r`` [1/s] is the
  least-squares slope of ``ln A`` over the whole windows after the first from the run's
  middle on, at least 3 of them; the oscillation **persists** if the last window's amplitude
  is at least 10 % of ``y_d`` and ``r >= ln 0.98`` per second; a run that stopped early (the
  lateral position beyond the method's range, a stop at flange contact such as lift-off, a
  set-up failure) is **left range**; otherwise it **decays**; a decaying run at a persisting
  amplitude losing less than half of it a second is repeated twice as long (up to 2 times)
  before it counts;
* bisection between a decaying and a persisting speed (bracket ``0.5 ... 1.5`` times the
  linear critical speed, or the given ``v_range``) down to ``tolerance`` (default 0.1 m/s); the
  run at the final bracket's top ``V_hi`` that persists but still grows or shrinks by more than
  2 % a second (``|r| > ln 1.02``, symmetric), or whose last window is smaller than the one
  before, is repeated twice as long (up to 2 times); where the longer run decays the bisection
  goes on above it;
* a **limit cycle** exists at ``V_hi`` if its (longest) run persists and is settled
  (``|r| <= ln 1.02`` per second) **and** the limit-cycle test agrees: a second run at ``V_hi``
  from half the disturbance, ``y_d / 2``, as long as the boundary run, ends with its last window
  within 10 % of the boundary run's amplitude (both converge to one attractor), and the boundary
  run's amplitude is at least 90 % of its half-length run's (the envelope levels off; a 3 s
  boundary run has none: not checked; ``nonlinear_confirmation``). Then ``nonlinear_mps = V_hi`` (the speed at which the cycle
  was shown, not a speed below it: before the review the test ran 2 % above the boundary, and
  "bounded" was the last window within 5 % of the one at half the run, which let a run growing
  by up to ~1.2 %/s over 8 s pass). Otherwise ``nonlinear_mps`` is None, ``nonlinear_note``
  says why and ``nonlinear_null_reason`` names it: ``"above_bracket"``, ``"below_bracket"``,
  ``"not_settled"``, ``"no_limit_cycle"`` (the boundary run leaves the method's valid range,
  e.g. the conicity method, which has no flange: the oscillation grows until it leaves
  |u| <= 15 mm), ``"run_failed"``, ``"no_bracket"`` or ``"not_confirmed"``.
  :func:`confirm_limit_cycle` runs the limit-cycle test on an existing result.

The bifurcation figure plots each run's last-window amplitude over its speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..methods.stability import (CURVE_AMPLITUDES, DEFAULT_AMPLITUDE, critical_speed,
                                 linear_model_of_method)
from ..modelfile import Model
from ..outputs.progress import Progress

#: defaults of the non-linear search (module docstring)
DISTURBANCE_M = 0.005
DURATION_S = 4.0
WINDOW_S = 1.0
TOLERANCE_MPS = 0.1


def linear_of_model(model: Model, method, amplitude: float = DEFAULT_AMPLITUDE,
                    roll_rate: bool = True):
    """The quasi-linear wheelset of a model with a contact method at an amplitude.

    :func:`exurail.methods.stability.linear_model_of_method` with the model's masses, inertias,
    restraint (``ky_Npm``, ``kpsi_Nmprad``, ``cy_Nspm``, ``cpsi_Nmsprad``) and material; the weight
    the contacts carry is ``mass_kg * gravity_mps2 + axle_load_N``.

    Parameters
    ----------
    model : Model
        the wheelset model (e.g. ``models/restrained_wheelset``)
    method : ContactMethod
        a constrained contact method with ``geometry``
    amplitude : float
        amplitude of the quasi-linearisation [m]
    roll_rate : bool
        keep the roll-rate term of the lateral creepage

    Returns
    -------
    LinearWheelset
        the linear model
    """
    weight = model["mass_kg"] * model["gravity_mps2"] + model["axle_load_N"]
    return linear_model_of_method(
        method, model["mass_kg"], model["inertia_yaw_kgm2"], weight, ky=model["ky_Npm"],
        kpsi=model["kpsi_Nmprad"], cy=model["cy_Nspm"], cpsi=model["cpsi_Nmsprad"],
        inertia_roll=model["inertia_roll_kgm2"], inertia_spin=model["inertia_spin_kgm2"],
        amplitude=amplitude, young=model["young_Pa"], poisson=model["poisson"],
        roll_rate=roll_rate)


def linear_result(model: Model, method, amplitude: float = DEFAULT_AMPLITUDE,
                  amplitudes=CURVE_AMPLITUDES) -> dict:
    """The linear critical speed of a model and its curve over the amplitude.

    The critical speed and frequency at ``amplitude``
    (:func:`exurail.methods.stability.critical_speed` over its default scan, 0.5 ... 150 m/s),
    a note explaining it, the eigenvalues at 0.5 ... 1.5 times the critical speed (times 20 m/s
    where it is 0 or None) and the critical speed at each of ``amplitudes`` (an amplitude the
    method's geometry does not allow gives an ``error`` entry instead).

    Parameters
    ----------
    model : Model
        the wheelset model
    method : ContactMethod
        a constrained contact method with ``geometry``
    amplitude : float
        amplitude of the quasi-linearisation [m]
    amplitudes : sequence of float
        the amplitudes of the curve [m]

    Returns
    -------
    dict
        ``linear_mps`` [m/s] (0: unstable at every speed; None: stable over the scan),
        ``frequency_Hz`` [Hz] or None, ``linear_note``, ``eigenvalues_over_speed`` (per speed
        ``speed_mps`` and ``eigenvalues_1ps`` as ``[real, imag]`` pairs [1/s]),
        ``linear_model`` (the model's ``info``), ``conicity_curve`` (per amplitude
        ``amplitude_m``, ``conicity``, ``linear_mps``, ``frequency_Hz``, or ``error``) and
        ``_model`` (the :class:`~exurail.methods.stability.LinearWheelset` itself)
    """
    lm = linear_of_model(model, method, amplitude)
    cs = critical_speed(lm)
    curve = []
    for a in amplitudes:
        try:
            la = linear_of_model(model, method, a)
            c = critical_speed(la)
            curve.append({"amplitude_m": float(a), "conicity": la.conicity, "linear_mps": c.speed,
                          "frequency_Hz": c.frequency})
        except InputError as exc:            # e.g. no oscillation of that amplitude
            curve.append({"amplitude_m": float(a), "error": str(exc)})
    note = cs.note
    if cs.speed is not None and cs.speed > 0:
        note = (f"kinematic mode's real part crosses zero at {cs.speed:.3f} m/s "
                f"({cs.frequency:.3f} Hz); lambda_e({amplitude * 1e3:g} mm) = {lm.conicity:.4f}, "
                f"k_g = {lm.gravitational_stiffness:.4g} N/m, sigma = {lm.sigma:.3f} "
                "(roll-rate term sigma r0 lambda / b0 included)")
    ref = cs.speed if cs.speed else 20.0
    eig = [{"speed_mps": f * ref, "eigenvalues_1ps": [[float(e.real), float(e.imag)]
                                                      for e in lm.eigenvalues(f * ref)]}
           for f in (0.5, 0.75, 0.95, 1.0, 1.05, 1.25, 1.5)]
    return {"linear_mps": cs.speed, "frequency_Hz": cs.frequency, "linear_note": note,
            "eigenvalues_over_speed": eig,
            "linear_model": {k: v for k, v in lm.info.items()}, "conicity_curve": curve,
            "_model": lm}


@dataclass
class NonlinearResult:
    """Result of :func:`nonlinear_critical_speed`.

    Parameters
    ----------
    speed : float or None
        the non-linear critical speed [m/s]: the boundary speed where a settled, confirmed limit
        cycle was found (module docstring); None otherwise (``note`` says why)
    note : str
        what was found, or why no critical speed
    boundary : float or None
        the bisection's boundary speed [m/s], the lowest tested speed at which the disturbance
        did not decay; None where no bracket was found
    runs : list of dict
        every run of the bisection in order: ``speed_mps`` [m/s], ``amplitude_m`` (of the last
        window, or ``max |y|`` before an early stop) [m], ``amplitude_prev_m``,
        ``growth_rate_per_s``, ``outcome`` (``"decays"``, ``"persists"`` or ``"left range"``),
        ``bounded`` (settled), ``duration_s``, ``message``
    null_reason : str or None
        None with a limit cycle, else the reason (module docstring)
    confirmation : dict or None
        the limit-cycle test's run (:func:`~exurail.scenarios.limit_cycle.confirmation_of`:
        ``y_d_m``, ``duration_s``, ``amplitude_m``, ``agrees``, ...); None where the boundary
        run did not settle
    """
    speed: float | None
    note: str
    boundary: float | None
    runs: list = field(default_factory=list)
    null_reason: str | None = None
    confirmation: dict | None = None


def run_record(model: Model, method, speed: float, duration: float, y0: float,
               window: float = WINDOW_S, y_d=None) -> dict:
    """One constant-speed run of the restrained wheelset from ``y0``, classified.

    :func:`exurail.mbs.restrained.run_constant_speed` judged by the vehicle search's
    :func:`~exurail.scenarios.limit_cycle.classify` (one wheelset).

    Parameters
    ----------
    model : Model
        the restrained wheelset model
    method : ContactMethod
        the contact method
    speed : float
        the speed [m/s]
    duration, y0 : float
        the simulated time [s] and the initial lateral offset [m]
    window : float
        amplitude window [s]
    y_d : float or None
        the disturbance of the persisting threshold (10 % of it); None: ``y0``

    Returns
    -------
    dict
        ``speed_mps``, ``amplitude_m``, ``amplitude_prev_m``, ``growth_rate_per_s``,
        ``outcome``, ``bounded``, ``duration_s``, ``message``
    """
    from ..errors import ExurailError
    from ..mbs.restrained import run_constant_speed
    from .limit_cycle import _finite, classify
    try:
        r = run_constant_speed(model, method, speed, duration, y0)
    except ExurailError as exc:
        return {"speed_mps": float(speed), "amplitude_m": None, "amplitude_prev_m": None,
                "growth_rate_per_s": None, "outcome": "left range", "bounded": False,
                "duration_s": float(duration), "message": f"set-up failed: {exc}"}
    kind, a_last, a_prev, bounded, rate = classify(r.t, [r.y], r.status == "complete", window,
                                                   y0 if y_d is None else y_d)
    return {"speed_mps": float(speed), "amplitude_m": _finite(a_last),
            "amplitude_prev_m": _finite(a_prev), "growth_rate_per_s": _finite(rate),
            "outcome": kind, "bounded": bool(bounded), "duration_s": float(duration),
            "message": r.message}


def confirm_limit_cycle(model: Model, method, speed: float, duration: float, amplitude=None, *,
                        y_d: float = DISTURBANCE_M, window: float = WINDOW_S,
                        half_amplitude=None) -> dict:
    """The limit-cycle test of a wheelset result (module docstring), also for an existing one.

    :func:`~exurail.scenarios.limit_cycle.limit_cycle_test` over the restrained wheelset's
    constant-speed runs (:func:`run_record`) at ``speed``, each ``duration`` seconds.

    Parameters
    ----------
    model : Model
        the restrained wheelset model
    method : ContactMethod
        the contact method of the runs
    speed, duration : float
        the boundary speed [m/s] and the boundary run's (longest) length [s]
    amplitude : float or None
        the boundary run's amplitude [m] (None: run from ``y_d`` here too)
    y_d, window : float
        the search's disturbance [m] and the amplitude window [s]
    half_amplitude : float or None
        the amplitude [m] after half ``duration`` from ``y_d`` (None: not checked)

    Returns
    -------
    dict
        :func:`~exurail.scenarios.limit_cycle.confirmation_of`'s record
    """
    from .limit_cycle import limit_cycle_test
    return limit_cycle_test(
        lambda y0, thr: run_record(model, method, speed, duration, y0, window, thr), y_d,
        amplitude, half_amplitude)


def nonlinear_critical_speed(model: Model, method, linear_mps, *, y_d: float = DISTURBANCE_M,
                             duration: float = DURATION_S, window: float = WINDOW_S,
                             tolerance: float = TOLERANCE_MPS, v_range=None,
                             progress: bool = True, max_runs: int = 40) -> NonlinearResult:
    """The non-linear critical speed by bisection over constant-speed Exudyn runs.

    The procedure of the module docstring (the vehicle search's classification, bisection and
    repeats, :func:`~exurail.scenarios.limit_cycle.boundary_search`, then the limit-cycle
    test at the boundary speed from half the disturbance).

    Parameters
    ----------
    model : Model
        the restrained wheelset model
    method : ContactMethod
        the contact method
    linear_mps : float or None
        the linear critical speed [m/s], which sets the bracket ``0.5 ... 1.5`` times it when
        ``v_range`` is None (None or 0 with ``v_range`` None: no search)
    y_d : float
        the initial lateral offset of every run [m], 0 < y_d <= 10 mm
    duration : float
        simulated time of each run [s], at least ``3 * window``
    window : float
        the window of the amplitude [s], > 0
    tolerance : float
        the width of the bisection's final bracket [m/s]
    v_range : tuple of float or None
        the bracket ``(low, high)`` [m/s], 0 < low < high <= 150
    progress : bool
        show a progress display on stderr
    max_runs : int
        stop the bisection after this many runs (the bracket runs and repeats included; the
        limit-cycle test comes on top)

    Returns
    -------
    NonlinearResult
        the speed (or None), the note, the boundary, every run, the null reason and the
        limit-cycle test

    Raises
    ------
    InputError
        for ``y_d``, ``duration`` or ``v_range`` out of range
    """
    from .limit_cycle import (CONFIRM_REPEATS, boundary_search, confirmation_of,
                              half_length_run,
                              not_confirmed_note, not_settled_note)

    if not (0.0 < y_d <= 0.01):
        raise InputError(f"disturbance y_d = {y_d!r} m: expected 0 < y_d <= 10 mm")
    if not (duration >= 3 * window > 0):
        raise InputError(f"duration = {duration} s must be at least three windows ({window} s:"
                         " the first is the transient, the growth rate needs two more)")
    if v_range is None:
        if not linear_mps:
            return NonlinearResult(None, "no bracket: the linear model is unstable at every "
                                   "speed (or stable at all), and no speed range was given "
                                   "(v_range)", None, null_reason="no_bracket")
        v_range = (0.5 * linear_mps, 1.5 * linear_mps)
    lo, hi = float(v_range[0]), float(v_range[1])
    if not (0 < lo < hi <= 150.0):
        raise InputError(f"speed range {v_range!r}: expected 0 < low < high <= 150 m/s")
    runs = []
    n_est = 2 + int(math.ceil(math.log2(max((hi - lo) / tolerance, 2.0))))
    prog = Progress(f"critical speed (non-linear, {method.name})", enabled=progress)

    def run(v, dur=duration, y0=y_d, record=True):
        prog(min(len(runs) / n_est, 1.0), f"run {len(runs) + 1}: {v:.3f} m/s, {dur:g} s"
             + ("" if record else f", limit-cycle test from {y0 * 1e3:g} mm"))
        rec = run_record(model, method, v, dur, y0, window, y_d)
        if record:
            runs.append(rec)
        return rec

    b = boundary_search(run, lo, hi, tolerance=tolerance, max_runs=max_runs, y_d=y_d,
                        may_repeat=lambda k, _dur: k < CONFIRM_REPEATS, runs=runs)
    if b["stage"] == "above_bracket":
        prog(1.0)
        return NonlinearResult(None, f"the {y_d * 1e3:g} mm disturbance decays at {hi:.3f} m/s, "
                               "the top of the searched range: no persisting oscillation found",
                               None, runs, "above_bracket")
    if b["stage"] == "below_bracket":
        prog(1.0)
        return NonlinearResult(None, f"the {y_d * 1e3:g} mm disturbance does not decay at "
                               f"{lo:.3f} m/s, the bottom of the searched range: the boundary "
                               "lies lower", None, runs, "below_bracket")
    lo, hi, hi_run = b["lo"], b["hi"], b["hi_run"]
    boundary = hi
    rng = getattr(method, "range_text", None)
    rng = f" ({rng()})" if callable(rng) else ""
    if hi_run["outcome"] == "persists" and hi_run["bounded"]:
        conf = confirmation_of(hi_run, run(hi, hi_run["duration_s"], 0.5 * y_d, False),
                               0.5 * y_d, half_length_run(runs, hi_run))
        prog(1.0)
        if conf["agrees"]:
            return NonlinearResult(boundary, (
                f"a limit cycle persists from {boundary:.3f} m/s (bisection to {tolerance:g} "
                f"m/s, disturbance {y_d * 1e3:g} mm; at {boundary:.3f} m/s its amplitude "
                f"settles at {hi_run['amplitude_m'] * 1e3:.2f} mm after "
                f"{hi_run['duration_s']:g} s, and at {conf['amplitude_m'] * 1e3:.2f} mm from "
                f"{0.5 * y_d * 1e3:g} mm: confirmed); decays at {lo:.3f} m/s"),
                boundary, runs, None, conf)
        return NonlinearResult(None, not_confirmed_note(hi, tolerance, hi_run, conf), boundary,
                               runs, "not_confirmed", conf)
    prog(1.0)
    if hi_run["outcome"] == "persists":
        return NonlinearResult(None, not_settled_note(hi, tolerance, hi_run), boundary, runs,
                               "not_settled")
    from .limit_cycle import _run_failed
    why = (f"the run stops early ({hi_run['message']})" if hi_run["outcome"] == "left range"
           else "the oscillation decays in the longer run")
    return NonlinearResult(None, (
        f"no limit cycle inside the model's valid range{rng}: from {boundary:.3f} m/s (bisection "
        f"to {tolerance:g} m/s, disturbance {y_d * 1e3:g} mm) the disturbance no longer decays, "
        f"but {why}"), boundary, runs,
        "run_failed" if hi_run["outcome"] == "left range" and _run_failed(hi_run)
        else "no_limit_cycle")


def critical_speed_of_model(model: Model, method, linear_only: bool = False,
                            amplitude: float = DEFAULT_AMPLITUDE, progress: bool = True,
                            out_dir=None, **nonlinear) -> dict:
    """The ``exurail critical-speed`` document of a model: linear and non-linear critical speed.

    Parameters
    ----------
    model : Model
        the restrained wheelset model
    method : ContactMethod
        a constrained contact method with ``geometry``
    linear_only : bool
        skip the non-linear search (no Exudyn runs)
    amplitude : float
        amplitude of the quasi-linearisation [m]
    progress : bool
        show a progress display on stderr
    out_dir : str or path-like or None
        folder for ``root_locus.png`` and (after a non-linear search) ``bifurcation.png``; created
        if missing; None: no figures
    **nonlinear : dict
        keyword arguments of :func:`nonlinear_critical_speed` (``y_d``, ``duration``, ``window``,
        ``tolerance``, ``v_range``, ``max_runs``)

    Returns
    -------
    dict
        ``linear_mps``, ``frequency_Hz``, ``nonlinear_mps`` (None without a limit cycle or
        search), ``nonlinear_note``, the other entries of :func:`linear_result` (but ``_model``),
        ``model`` (its source or name), ``method``; after a search ``nonlinear_boundary_mps``,
        ``nonlinear_null_reason``, ``nonlinear_confirmation`` and ``nonlinear_runs``; with ``out_dir`` ``figures`` (the paths written). Speeds [m/s],
        frequency [Hz].
    """
    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "exurail critical-speed (the linearised contact and the "
                                    "restrained wheelset's runs)")
    from ..modelfile import refuse_linear_implicit
    refuse_linear_implicit(model, "exurail critical-speed (its runs are validated with newton "
                                  "steps; no criterion covers linear_implicit there)")
    lin = linear_result(model, method, amplitude)
    lm = lin.pop("_model")
    doc = {"linear_mps": lin["linear_mps"], "frequency_Hz": lin["frequency_Hz"],
           "nonlinear_mps": None, "nonlinear_note": "", **{k: v for k, v in lin.items()
                                                           if k not in ("linear_mps",
                                                                        "frequency_Hz")}}
    doc["model"] = model.source or model.name
    doc["method"] = method.name
    if linear_only:
        doc["nonlinear_note"] = "not searched (--linear-only)"
        runs = []
    else:
        nl = nonlinear_critical_speed(model, method, lin["linear_mps"], progress=progress,
                                      **nonlinear)
        doc["nonlinear_mps"] = nl.speed
        doc["nonlinear_note"] = nl.note
        doc["nonlinear_boundary_mps"] = nl.boundary
        doc["nonlinear_null_reason"] = nl.null_reason
        doc["nonlinear_confirmation"] = nl.confirmation
        doc["nonlinear_runs"] = nl.runs
        runs = nl.runs
    if out_dir is not None:
        from pathlib import Path
        from ..outputs.stability_plots import plot_bifurcation, plot_root_locus
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        doc["figures"] = [str(plot_root_locus(lm, out / "root_locus.png", lin["linear_mps"]))]
        if runs:
            doc["figures"].append(str(plot_bifurcation(
                runs, out / "bifurcation.png", lin["linear_mps"], doc["nonlinear_mps"],
                doc.get("nonlinear_boundary_mps"), nonlinear.get("y_d", DISTURBANCE_M))))
    return doc
