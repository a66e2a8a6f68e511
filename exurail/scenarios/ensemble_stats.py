"""The ensemble's statistics: per profile, every method's per-seed statistics against the
reference (:func:`exurail.outputs.stats.against_reference`, phase-free statistics, PSDs and
histograms) aggregated over the seeds as median and quartiles (:func:`summarise_profile`), the
plain data of ``comparison.json``.
"""

from __future__ import annotations

import numpy as np

from ..outputs import stats
from ..methods.registry import method_spec
from .ensemble import METHODS


def summarise_profile(cases: list, dx: float, distance_m: float) -> dict:
    """Per-seed statistics of every method against the reference, with median and quartiles.

    Plain data for ``comparison.json``.

    Parameters
    ----------
    cases : list of dict
        :func:`ensemble_case` results of one profile
    dx : float
        spacing of the common distance grid [m]
    distance_m : float
        distance travelled [m]

    Returns
    -------
    dict
        ``seeds``, per method the statistics over the seeds (SI units in the keys)
    """
    cases = sorted(cases, key=lambda c: c["seed"])
    seg = stats.psd_segment_m(distance_m)
    recs = {m: [] for m in METHODS}
    wavelength = {}
    for c in cases:
        ref = c["runs"]["reference"]
        ref_ok = ref["status"] == "complete"
        ref_own = stats.own_statistics(ref["series"]) if ref_ok else None
        for m in METHODS:
            run = c["runs"][m]
            ser = run["series"]
            rec = {"seed": c["seed"], "status": run["status"], "reason": run["message"],
                   "stop_x_m": run["stop_x_m"], "real_time_factor": run["real_time_factor"]}
            if run["status"] == "complete":
                rec["own"] = stats.own_statistics(ser)
                rec["psd"] = {}
                for q in stats.PSD_QUANTITIES:
                    wl, p = stats.psd(ser["x_m"], ser[q], seg, dx)
                    wavelength[q] = wl
                    rec["psd"][q] = p
            if method_spec(m).constrained and ref_ok and ser["x_m"].size > 1:
                rec["vs"] = stats.against_reference(ref["series"], ser)
                if "own" in rec:
                    o = rec["own"]
                    rec["ratio"] = {
                        "std": {q: stats._ratio(o["std"][q], ref_own["std"][q])
                                for q in stats.QUANTITIES},
                        "N_left_mean_deviation": o["mean"]["N_left_N"]
                        / ref_own["mean"]["N_left_N"] - 1.0,
                        "N_peak_excess": stats._ratio(o["N_peak_excess_N"],
                                                      ref_own["N_peak_excess_N"])}
            recs[m].append(rec)
    return {"seeds": [c["seed"] for c in cases],
            "methods": {m: _aggregate_method(recs[m], wavelength,
                                              method_spec(m).constrained)
                        for m in METHODS}}


def _aggregate_method(recs, wavelength, constrained) -> dict:
    """The aggregates of one method; a constrained method also against the reference."""
    agg = stats.aggregate
    done = [r for r in recs if r["status"] == "complete"]
    d = {"runs": len(recs), "completed": len(done),
         "stops": [{"seed": r["seed"], "reason": r["reason"], "x_m": r["stop_x_m"]}
                   for r in recs if r["status"] != "complete"],
         "real_time_factor": agg([r["real_time_factor"] for r in done]),
         "std": {q: agg([r["own"]["std"][q] for r in done]) for q in stats.QUANTITIES},
         "mean": {q: agg([r["own"]["mean"][q] for r in done]) for q in stats.QUANTITIES},
         "N_peak_excess_N": agg([r["own"]["N_peak_excess_N"] for r in done]),
         "percentiles": {q: {"percent": list(stats.PERCENTILES),
                             "median": [agg([r["own"]["percentiles"][q][i] for r in done])
                                        ["median"] for i in range(len(stats.PERCENTILES))]}
                         for q in stats.QUANTITIES},
         "histogram": {}, "psd": {}}
    for q, edges in stats.HIST_BINS.items():
        counts = np.sum([r["own"]["histogram"][q] for r in done], axis=0) if done else \
            np.zeros(edges.size - 1)
        tot = float(np.sum(counts))
        dens = counts / (tot * np.diff(edges)) if tot > 0 else counts * 0.0
        d["histogram"][q] = {"edges": edges.tolist(), "density": np.asarray(dens).tolist(),
                             "runs": len(done)}
    for q in stats.PSD_QUANTITIES:
        curves = [r["psd"][q] for r in done]
        d["psd"][q] = {"wavelength_m": wavelength[q].tolist() if q in wavelength else [],
                       **stats.aggregate_curves(curves)}
    if not constrained:     # the reference itself
        return d
    vs = [r for r in recs if "vs" in r]
    ratio = [r for r in vs if "ratio" in r]
    d["compared"] = len(vs)
    d["band"] = {q: agg([r["vs"]["band"][q] for r in vs]) for q in stats.QUANTITIES}
    d["divergence_m"] = {q: agg([r["vs"]["divergence_m"][q] for r in vs])
                         for q in stats.QUANTITIES}
    d["window_m"] = agg([r["vs"]["window_m"] for r in vs])
    d["within"] = {q: {s: agg([r["vs"]["within"][q][s] for r in vs])
                       for s in ("rms_error", "normalised_rms_error", "correlation",
                                 "range_ratio")} for q in stats.QUANTITIES}
    d["within_divergence"] = {q: {s: agg([r["vs"]["within_divergence"][q][s] for r in vs])
                                  for s in ("rms_error", "normalised_rms_error", "correlation")}
                              for q in stats.QUANTITIES}
    d["beyond"] = {q: {s: agg([r["vs"]["beyond"][q][s] for r in vs
                               if r["status"] == "complete"])
                       for s in ("std_ratio", "range_ratio")} for q in stats.QUANTITIES}
    d["std_ratio"] = {q: agg([r["ratio"]["std"][q] for r in ratio]) for q in stats.QUANTITIES}
    dev = [r["ratio"]["N_left_mean_deviation"] for r in ratio]
    d["N_left_mean_deviation"] = {**agg(dev), "max_abs": float(np.max(np.abs(dev)))
                                  if dev else float("nan")}
    d["N_peak_excess_ratio"] = agg([r["ratio"]["N_peak_excess"] for r in ratio])
    d["per_seed"] = [{"seed": r["seed"], "status": r["status"],
                      "divergence_m": r["vs"]["divergence_m"], "window_m": r["vs"]["window_m"],
                      "within": {q: {s: r["vs"]["within"][q][s]
                                     for s in ("rms_error", "correlation")}
                                 for q in stats.QUANTITIES}} for r in vs]
    return d
