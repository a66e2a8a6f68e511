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


#: finding 4's premise, the reference's normal-force peaks (fixed 2026-12-16 with the earlier
#: check of them, before the shared-penetration reference's numbers): its ``PEAK_COUNT`` highest
#: distinct peaks (at least ``PEAK_SEPARATION_M`` apart, over every solver step), "near" a rigid
#: contact-point jump when the left wheel's relative position u = y_rel - ga/2 is within
#: ``NEAR_JUMP_M`` of one (the peak is recorded at the first output sample after u crosses the
#: jump; u moves at most about 2 pi 5 mm 5 m/s / 8.8 m + the irregularities' rate = 20 mm/s, so
#: 0.2 mm in 10 ms)
PEAK_COUNT = 10
PEAK_SEPARATION_M = 0.5
NEAR_JUMP_M = 0.25e-3


def peaks_at_jumps(series: dict, jumps_m) -> dict:
    """The reference's highest normal-load peaks and how many lie near a rigid contact jump.

    Peaks of the left wheel's load over every solver step (``N_left_max_N``, else the output's
    ``N_left_N``), the level the median of the output's ``N_left_N``. If the peaks fell on the
    run independently of the jumps, the number near one would be binomial(count, p0), p0 the
    fraction of the run's samples with u within :data:`NEAR_JUMP_M` of a jump (the null rate).

    Parameters
    ----------
    series : dict
        the run's series (``x_m``, ``N_left_N``, ``y_rel_m``, ``ga_m``, optionally
        ``N_left_max_N``; SI units)
    jumps_m : sequence of float
        the relative positions y' of the rigid contact jumps of the left wheel [m]

    Returns
    -------
    dict
        ``peaks`` (how many found), ``near`` (how many near a jump), ``null_rate``,
        ``p_value`` (P(K >= near) under the null rate), ``tenth_peak_over_median`` (the lowest
        of the peaks / the median load; named for the default count; NaN when fewer than
        ``PEAK_COUNT`` peaks were found: the lowest of fewer is not the tenth) and ``peak_x_m``
    """
    from scipy.signal import find_peaks
    from scipy.stats import binom
    n = np.asarray(series["N_left_N"], dtype=float)
    top = series.get("N_left_max_N")
    top = n if top is None or np.size(top) != n.size else np.asarray(top, dtype=float)
    x = np.asarray(series["x_m"], dtype=float)
    u = np.asarray(series["y_rel_m"], dtype=float) - np.asarray(series["ga_m"], dtype=float) / 2
    jumps = np.asarray(jumps_m, dtype=float).ravel()
    nan = float("nan")
    if n.size < 3 or jumps.size == 0:
        return {"peaks": 0, "near": 0, "null_rate": nan, "p_value": nan,
                "tenth_peak_over_median": nan, "peak_x_m": []}
    near = np.min(np.abs(u[:, None] - jumps[None, :]), axis=1) < NEAR_JUMP_M
    p0 = float(np.mean(near))
    step = max(1, int(round(PEAK_SEPARATION_M / float(np.median(np.diff(x))))))
    pk, _ = find_peaks(top, distance=step)
    pk = pk[np.argsort(top[pk])[::-1][:PEAK_COUNT]]
    k = int(np.sum(near[pk]))
    return {"peaks": int(pk.size), "near": k, "null_rate": p0,
            "p_value": float(binom.sf(k - 1, pk.size, p0)) if pk.size else nan,
            "tenth_peak_over_median": float(top[pk].min() / np.median(n))
            if pk.size >= PEAK_COUNT else nan,
            "peak_x_m": [float(v) for v in x[np.sort(pk)]]}


def summarise_profile(cases: list, dx: float, distance_m: float, jumps_m=None) -> dict:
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
    jumps_m : sequence of float or None
        the profile's rigid contact jumps of the left wheel in y' [m] (for the reference's
        peaks at the jumps, :func:`peaks_at_jumps`; None: not evaluated)

    Returns
    -------
    dict
        ``seeds``, per method the statistics over the seeds (SI units in the keys); the
        reference's ``peaks_at_jumps`` (per seed and median over the seeds)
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
    out = {"seeds": [c["seed"] for c in cases],
           "methods": {m: _aggregate_method(recs[m], wavelength,
                                             method_spec(m).constrained)
                       for m in METHODS}}
    out["methods"]["reference"]["peaks_at_jumps"] = _reference_peaks(cases, jumps_m)
    return out


def _reference_peaks(cases, jumps_m) -> dict:
    """:func:`peaks_at_jumps` of every completed reference run and their medians."""
    agg = stats.aggregate
    per = []
    if jumps_m is not None:
        for c in cases:
            ref = c["runs"]["reference"]
            if ref["status"] == "complete":
                per.append({"seed": c["seed"], **peaks_at_jumps(ref["series"], jumps_m)})
    return {"jumps_m": None if jumps_m is None else [float(v) for v in jumps_m],
            "near_jump_m": NEAR_JUMP_M, "count": PEAK_COUNT,
            "separation_m": PEAK_SEPARATION_M, "per_seed": per,
            **{k: agg([r[k] for r in per])
               for k in ("near", "null_rate", "p_value", "tenth_peak_over_median")}}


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
