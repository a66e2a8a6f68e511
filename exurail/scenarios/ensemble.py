"""The comparison's cases: the four methods on one profile and irregularity seed
(:func:`ensemble_case`), the reference alone at one step and damping (:func:`sensitivity_case`),
the largest normal-force peak of a run and its impulse (:func:`peak_and_impulse`), the error of
one run against the reference (:func:`errors_against`), and :func:`run_cases`, which runs cases
on any executor with the ``concurrent.futures`` interface.

A case is a plain function of a plain parameter dict, so a ``ProcessPoolExecutor`` or a Dask
``distributed.Client`` runs it; the ensemble (:func:`exurail.scenarios.compare.compare`) and the
sweep (:mod:`exurail.scenarios.sweep`) are built on these.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import Future, as_completed
from pathlib import Path

import numpy as np

from ..modelfile import SCHEMA, Model
from .executors import process_pool
from .run import build_method, build_track, irregularities_for
from ..mbs.simulate import simulate
from ..methods.registry import method_names, method_spec
from ..outputs.results import write_csv


#: the methods compared with the reference: those with z and roll constrained (the registry)
SIMPLIFIED = tuple(n for n in method_names() if method_spec(n).constrained)
QUANTITIES = {"y_m": (1e3, "mm", 1e-3), "yaw_rad": (1e3, "mrad", 1e-3),
              "Fy_left_N": (1e-3, "kN", 500.0), "N_left_N": (1e-3, "kN", 1000.0)}
"""quantity -> (display scale, display unit, band for the distance-within-band figure, SI)"""


def errors_against(reference, result) -> dict:
    """RMS and peak error of each quantity of a run against the reference.

    On the reference's distance grid, with the distance from the start over which the error
    stays within its band.

    Parameters
    ----------
    reference : RunResult
        the reference model's run
    result : RunResult
        a simplified method's run

    Returns
    -------
    dict
        per quantity the RMS and peak error and the divergence distance (SI units in the keys)
    """
    x = reference.data["x_m"]
    out = {}
    for k, (_s, _u, band) in QUANTITIES.items():
        v = np.interp(x, result.data["x_m"], result.data[k])
        e = v - reference.data[k]
        outside = np.nonzero(np.abs(e) > band)[0]
        within = float(x[outside[0]] - x[0]) if outside.size else float(x[-1] - x[0])
        out[k] = {"rms_error": float(np.sqrt(np.mean(e ** 2))), "peak_error": float(np.max(np.abs(e))),
                  "band": band, "distance_within_band_m": within,
                  "std": float(np.std(v)), "std_reference": float(np.std(reference.data[k])),
                  "mean": float(np.mean(v)), "mean_reference": float(np.mean(reference.data[k])),
                  "peak": float(np.max(np.abs(v))),
                  "correlation": float(np.corrcoef(v, reference.data[k])[0, 1])
                  if np.std(v) > 0 and np.std(reference.data[k]) > 0 else 0.0}
    return out


DEFAULT_SEEDS = tuple(range(1, 21))
METHODS = SIMPLIFIED + ("reference",)
SERIES_KEYS = ("t_s", "x_m", "y_m", "yaw_rad", "Fy_left_N", "N_left_N", "y_rel_m", "ga_m",
               "N_left_max_N")
SENSITIVITY_STEPS_S = (2.5e-4, 5e-4, 1e-3)
SENSITIVITY_DAMPING_SPM = (0.25, 0.5, 1.0)
_WORKER: dict = {}
"""per process: (profile, non-scenario model values) -> (track, method cache); the LUT's
contact table is built once per process and profile, not once per case"""


def _track_and_cache(model: Model, profile: str):
    key = (profile,) + tuple((k, model[k]) for k, spec in SCHEMA.items() if spec[0] != "scenario")
    if key not in _WORKER:
        if len(_WORKER) > 4:
            _WORKER.clear()
        _WORKER[key] = (build_track(model, profile), {})
    return _WORKER[key]


def ensemble_case(params: dict) -> dict:
    """One ensemble case: the four methods on one profile and one irregularity seed.

    A plain function of plain data, for any executor; a run that stops early is data, not an
    error.

    Parameters
    ----------
    params : dict
        ``model`` (a :class:`~exurail.modelfile.Model`), ``profile``, ``seed`` and optionally
        ``csv_dir``

    Returns
    -------
    dict
        ``profile``, ``seed``, ``irregularities`` and ``runs``: per method its status, stop
        reason and series (``SERIES_KEYS``, SI units)
    """
    seed = int(params["seed"])
    model = params["model"].set([f"irregularity_seed={seed}"])
    prof = params["profile"]
    track, cache = _track_and_cache(model, prof)
    irr = irregularities_for(model)
    runs = {}
    for name in METHODS:
        r = simulate(model, track, build_method(name, track, model, cache), irr, prof,
                     progress=False)
        if params.get("csv_dir"):
            d = Path(params["csv_dir"]) / f"seed{seed}"
            d.mkdir(parents=True, exist_ok=True)
            write_csv(r, d)
        x = r.data["x_m"]
        runs[name] = {"status": r.status, "message": r.message,
                      "stop_x_m": None if r.status == "complete" else
                      (float(x[-1]) if x.size else 0.0),
                      "solve_wall_s": r.wall_s, "real_time_factor": r.rtf,
                      "flights": r.flights, "airborne_share": r.airborne_share(),
                      "series": {k: _series(r.data, k) for k in SERIES_KEYS}}
    return {"profile": prof, "seed": seed, "irregularities": irr.source, "runs": runs}


def _series(data, key):
    """A run's column; ``N_left_N`` is the left wheel's normal load, all its contact points
    (the primary's plus a second point's: the LUT's two-point bands, the reference's second
    contact), so that methods and reference compare the same quantity."""
    v = np.asarray(data[key], dtype=float)      # N_left_max_N: N + N2 already, every step
    if key == "N_left_N" and "N2_left_N" in data:
        v = v + np.asarray(data["N2_left_N"], dtype=float)
    return v


def sensitivity_case(params: dict) -> dict:
    """The reference alone with one step and one damping coefficient, output at every step.

    Parameters
    ----------
    params : dict
        ``model``, ``profile``, ``seed``, ``reference_step_s`` [s] and
        ``reference_damping_spm`` [s/m]

    Returns
    -------
    dict
        the largest left normal-force peak and its impulse (:func:`peak_and_impulse`)
    """
    h, a = float(params["reference_step_s"]), float(params["reference_damping_spm"])
    model = params["model"].set([f"irregularity_seed={int(params['seed'])}",
                                 f"reference_step_s={h}", f"reference_damping_spm={a}",
                                 f"step_s={h}", f"output_step_s={h}"])
    prof = params["profile"]
    track, cache = _track_and_cache(model, prof)
    r = simulate(model, track, build_method("reference", track, model, cache),
                 irregularities_for(model), prof, progress=False)
    out = {"reference_step_s": h, "reference_damping_spm": a, "status": r.status,
           "message": r.message, "solve_wall_s": r.wall_s}
    out.update(peak_and_impulse(r.data["t_s"], _series(r.data, "N_left_N")))
    return out


#: the quasi-static normal force under a peak: running median over this time [s]
QUASI_STATIC_S = 0.2


def peak_and_impulse(t, n, quasi_static_s: float = QUASI_STATIC_S) -> dict:
    """The largest N(t), its excess over the quasi-static level and the impulse of that peak.

    The quasi-static level is a running median over ``quasi_static_s``, centred; the impulse is
    the integral of N - quasi-static over the contiguous interval around the peak where N
    exceeds it (trapezoidal).

    Parameters
    ----------
    t : ndarray
        time [s]
    n : ndarray
        normal force [N]
    quasi_static_s : float
        window of the running median [s]

    Returns
    -------
    dict
        ``N_peak_N``, ``N_quasi_static_N``, ``N_peak_excess_N`` [N], ``impulse_Ns`` [N s],
        ``duration_s`` and ``t_peak_s`` [s] (NaN for an empty series)
    """
    from scipy.ndimage import median_filter
    t, n = np.asarray(t, dtype=float), np.asarray(n, dtype=float)
    nan = float("nan")
    if n.size < 3:
        return {"N_peak_N": nan, "N_quasi_static_N": nan, "N_peak_excess_N": nan,
                "impulse_Ns": nan, "duration_s": nan, "t_peak_s": nan}
    dt = float(np.median(np.diff(t)))
    size = max(3, int(round(quasi_static_s / dt)) | 1)
    qs = median_filter(n, size=size, mode="nearest")
    i = int(np.argmax(n))
    lo, hi = i, i
    while lo > 0 and n[lo - 1] > qs[lo - 1]:
        lo -= 1
    while hi < n.size - 1 and n[hi + 1] > qs[hi + 1]:
        hi += 1
    seg = slice(lo, hi + 1)
    imp = float(np.trapezoid(n[seg] - qs[seg], t[seg])) if hi > lo else 0.0
    return {"N_peak_N": float(n[i]), "N_quasi_static_N": float(qs[i]),
            "N_peak_excess_N": float(n[i] - qs[i]), "impulse_Ns": imp,
            "duration_s": float(t[hi] - t[lo]), "t_peak_s": float(t[i])}


def run_cases(fn, cases, processes=2, executor=None, progress=True, label="compare",
              describe=None) -> list:
    """``fn`` over ``cases`` on an executor; progress on stderr as cases finish.

    Parameters
    ----------
    fn : callable
        a plain function of one case (picklable)
    cases : list
        the cases (plain data)
    processes : int
        size of the default process pool
    executor : concurrent.futures.Executor or None
        any executor with ``submit`` (default: a process pool of ``processes``)
    progress : bool
        show progress on stderr
    label : str
        the progress label
    describe : callable or None
        ``describe(case)``: text of a case for the progress line

    Returns
    -------
    list
        the results, in case order
    """
    own = executor is None
    ex = process_pool(max(1, int(processes))) if own else executor
    t0 = time.perf_counter()
    out = [None] * len(cases)
    try:
        futures = [ex.submit(fn, c) for c in cases]
        index = {id(f): i for i, f in enumerate(futures)}
        order = as_completed(futures) if all(isinstance(f, Future) for f in futures) \
            else futures
        for done, f in enumerate(order, 1):
            i = index[id(f)]
            out[i] = f.result()
            if progress:
                note = describe(out[i]) if describe else ""
                sys.stderr.write(f"{label}: {done}/{len(cases)} cases done "
                                 f"({time.perf_counter() - t0:.0f} s) {note}\n")
                sys.stderr.flush()
    finally:
        if own:
            ex.shutdown(cancel_futures=True)
    return out


def _describe_case(c) -> str:
    parts = []
    for m, r in c["runs"].items():
        parts.append(m if r["status"] == "complete" else f"{m} stopped at {r['stop_x_m']:.1f} m")
    return f"[{c['profile']} seed {c['seed']}: {', '.join(parts)}]"
