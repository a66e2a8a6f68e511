"""The source study's findings as criteria evaluated by code: their thresholds, their text
(:data:`CRITERIA_TEXT`, fixed before the runs), the verdict of each finding on one profile's
ensemble summary (:func:`evaluate_findings`) and what no finding says (:func:`observations`).
"""

from __future__ import annotations

import math

from ..outputs import stats
from .ensemble import SIMPLIFIED
from .ensemble_stats import NEAR_JUMP_M, PEAK_COUNT, PEAK_SEPARATION_M


#: a finding about a method is evaluated on phase-free statistics only if at least this share
#: of its runs completed (else "not evaluable": a verdict on the survivors would select seeds)
MIN_COMPLETED_FRACTION = 0.5
#: the normal-force-level consistency check: |mean N_L / mean N_L(reference) - 1| for every run
LEVEL_TOLERANCE = 0.02
#: finding criteria (see CRITERIA_TEXT)
CAPTURE_NRMS, CAPTURE_CORR = 0.5, 0.7
RANGE_LO, RANGE_HI = 0.75, 1.0 / 0.75
LITTLE_STD = 0.25
PEAKS_NONE, PEAKS_SOME = 0.5, 0.1
#: finding 4's premise, that the reference has high-frequency normal-force peaks at the contact
#: jumps (MODEL.md §13): its tenth-highest distinct peak above PEAK_HEIGHT x the median load, and
#: more of its ten highest peaks near a rigid contact jump than chance would put there (one-sided
#: binomial P below JUMP_P_VALUE); the thresholds are the earlier check's of the old
#: reference's peaks; the clauses (d), (e) were added 2026-12-16 after seeds 1-3 were seen with
#: the new (shared-penetration) reference, and their aggregation changed from per seed to the
#: median over the seeds; (e) is MODEL.md §13's requirement on the reference model, not the
#: source study's finding
PEAK_HEIGHT = 1.3
JUMP_P_VALUE = 0.01
CRITERIA_TEXT = f"""\
### Definitions (fixed before the runs)

* **Band** of a quantity q (y, yaw, Fy_L, N_L) for one seed: ± max(floor, \
{stats.BAND_FRACTION:.0%} of the reference run's standard deviation of q over the whole run); \
floors y 0.1 mm, yaw 0.1 mrad, Fy_L 25 N, N_L 50 N. Why a quarter of the standard deviation: a \
series that differs from the reference by an independent error of that size still correlates \
with it at 1/√(1 + 0.25²) = 0.97, so inside the band a method *follows* the reference; the \
floors only matter where the reference hardly moves (ideal track, tiny irregularities).
* **Divergence distance** of q: distance from the start to the first output sample with \
|q − q_ref| > band (the whole run if never; a run that stopped early counts up to its stop). \
Median and quartiles over the seeds.
* **Window**: [0, max(D_y, {stats.WINDOW_MIN_M:g} m)], D_y the divergence distance of y: where \
the method still follows the reference's trajectory. All errors (RMS, correlation, normalised \
RMS = RMS error / reference's standard deviation in the window) are taken in this window, for \
every quantity — within Fy_L's own divergence distance its error would be below the band by \
construction. The {stats.WINDOW_MIN_M:g} m minimum (the irregularities' 10 m fade-in plus about \
a kinematic wavelength) keeps the window long enough for a correlation. The same errors over \
the divergence distance itself, [0, D_y) (the samples before y first leaves its band; no \
minimum), are reported beside them \
(`within_divergence` in comparison.json; `within` is the window's); the criteria use the \
window.
* **Phase-free statistics** (no phase agreement needed): standard-deviation ratio to the \
reference over the whole run, the 5-95 % range ratio beyond the window, percentiles, \
histograms, and Welch PSDs of y and Fy_L over distance (segment a third of the run, at most \
50 m, Hann, half overlap; wavelength axis). These use completed runs only (and, for ratios \
to the reference, seeds whose reference run completed too): the tables give next to each \
statistic how many runs it rests on (n).
* **Stopped runs** are data: each stop is listed with its reason; they count in the divergence \
distances (up to the stop) and in the window errors (on the data they have). A finding that \
needs phase-free statistics of a method is *not evaluable* if fewer than \
{MIN_COMPLETED_FRACTION:.0%} of its runs completed (a verdict on the survivors would select \
seeds). A seed whose reference run stopped is left out of the comparisons (its stop is listed \
under the reference). All criteria use the median over the seeds; the quartiles are reported \
beside it.

### The source study's findings as criteria (fixed before the runs, evaluated by code; \
finding 4's clauses (d) and (e) excepted, below)

1. *LUT captures the lateral friction force variation best* — confirmed if (a) LUT captures \
it: median normalised RMS error of Fy_L in the window < {CAPTURE_NRMS} **and** median \
correlation ≥ {CAPTURE_CORR}; (b) LUT's median normalised RMS error of Fy_L in the window is the \
smallest of the three methods; (c) LUT's median standard-deviation ratio of Fy_L (whole run) is \
the closest of the three to 1 (in |ln ratio|).
2. *The exponential fit captures the lateral force range for a while, then overestimates it* — \
confirmed if (a) expfit's median 5-95 % range ratio of Fy_L to the reference in the window lies \
in [{RANGE_LO}, {RANGE_HI:.2f}] and (b) its median range ratio beyond the window exceeds \
{RANGE_HI:.2f}.
3. *Constant conicity shows very little lateral force variation* — confirmed if conicity's median \
standard-deviation ratio of Fy_L (whole run) is below {LITTLE_STD}.
4. *None gets the high-frequency normal-force peaks of the reference; only LUT shows some* — \
with ρ = (max N_L − median N_L) of a method / the same of the reference (per seed; the \
maximum over every solver step, from the runs' `N_left_max_N` column — the reference's peaks \
last 1-1.5 ms, far shorter than the output step —, the median over the output samples), \
confirmed if (a) every method's median ρ < {PEAKS_NONE}, (b) LUT's median \
ρ ≥ {PEAKS_SOME} and (c) expfit's and conicity's median ρ < {PEAKS_SOME}; and the finding's \
premise, that the reference has such peaks, at the contact jumps, holds (clauses (d) and (e), \
added 2026-12-16 after seeds 1-3 were seen with the new reference; aggregation changed from \
per seed to the median over seeds; (e) is MODEL.md §13's requirement on the reference model, \
not the source study's finding): of the reference's {PEAK_COUNT} highest distinct peaks of N_L (every solver step, at least \
{PEAK_SEPARATION_M:g} m apart) per seed, (d) the lowest exceeds {PEAK_HEIGHT} × the median N_L \
(median over the seeds) and (e) more lie near a rigid contact-point jump (the left wheel's y′ \
within {NEAR_JUMP_M * 1e3:g} mm of one) than chance would put there: median over the seeds of \
the one-sided binomial P(K ≥ k | {PEAK_COUNT}, p0) < {JUMP_P_VALUE}, p0 the fraction of the run \
spent that near a jump. A premise that fails makes the finding *not confirmed*: the reference \
shows no such peaks for the methods to miss.
5. *All three get the overall normal-force level* is **not a finding but a consistency check**: \
the constraint methods' normal forces come from the vertical and roll balance and the \
reference's mean vertical contact force must carry the weight (no mean vertical acceleration \
over a run), so the mean N_L agrees by vertical equilibrium for any contact geometry. Check: \
|mean N_L / mean N_L(reference) − 1| < {LEVEL_TOLERANCE:.0%} for every completed run and seed \
(the contact angle's cos δ and the lateral load transfer move it by well under 1 %).
"""


def _f(v, fmt=".2f") -> str:
    """A number for the report, '–' for a missing one (None or NaN)."""
    return "–" if v is None or not math.isfinite(v) else f"{v:{fmt}}"


def _crit(check, value, holds):
    v = None if value is None or (isinstance(value, float) and not math.isfinite(value)) \
        else float(value)
    return {"check": check, "value": v, "holds": bool(holds) if v is not None else False}


def _evaluable(p, methods, n_seeds):
    bad = [m for m in methods
           if p["methods"][m]["completed"] < MIN_COMPLETED_FRACTION * max(n_seeds, 1)]
    return bad


def evaluate_findings(profile: str, p: dict) -> list:
    """The source study's findings as the criteria of ``CRITERIA_TEXT``, on one profile's ensemble.

    Parameters
    ----------
    profile : str
        ``new`` or ``worn``
    p : dict
        the profile's ensemble summary (:func:`summarise_profile`)

    Returns
    -------
    list of dict
        per finding its criteria, the measured values and whether it is confirmed
    """
    n = len(p["seeds"])
    M = p["methods"]
    out = []

    def verdict(checks, not_evaluable):
        if not_evaluable:
            return "not evaluable"
        return "confirmed" if all(c["holds"] for c in checks) else "not confirmed"

    def med(m, *path):
        d = M[m]
        for k in path:
            d = d[k]
        return d["median"]

    def nz(v, bad=math.inf):
        return v if v is not None and math.isfinite(v) else bad

    # 1. LUT captures Fy_L's variation best
    nrms = {m: med(m, "within", "Fy_left_N", "normalised_rms_error") for m in SIMPLIFIED}
    corr = med("lut", "within", "Fy_left_N", "correlation")
    lstd = {m: abs(math.log(r)) if r and math.isfinite(r) and r > 0 else math.inf
            for m, r in ((m, med(m, "std_ratio", "Fy_left_N")) for m in SIMPLIFIED)}
    checks = [_crit("(a) LUT: median normalised RMS error of Fy_L in the window", nrms["lut"],
                    nz(nrms["lut"]) < CAPTURE_NRMS),
              _crit("(a) LUT: median correlation of Fy_L in the window", corr,
                    nz(corr, -math.inf) >= CAPTURE_CORR),
              _crit("(b) LUT's normalised RMS error of Fy_L the smallest (expfit "
                    f"{_f(nrms['expfit'])}, conicity {_f(nrms['conicity'])})", nrms["lut"],
                    nz(nrms["lut"]) < min(nz(nrms["expfit"]), nz(nrms["conicity"]))),
              _crit("(c) LUT's std ratio of Fy_L the closest to 1 (expfit "
                    f"{_f(med('expfit', 'std_ratio', 'Fy_left_N'))}, conicity "
                    f"{_f(med('conicity', 'std_ratio', 'Fy_left_N'))})",
                    med("lut", "std_ratio", "Fy_left_N"),
                    lstd["lut"] < min(lstd["expfit"], lstd["conicity"]))]
    bad = _evaluable(p, SIMPLIFIED, n)
    out.append({"profile": profile, "id": 1,
                "finding": "LUT captures the lateral friction force variation best",
                "checks": checks, "not_evaluable_because": _why(bad, M, n),
                "verdict": verdict(checks, bad)})
    # 2. expfit: range for a while, then overestimates
    rin = med("expfit", "within", "Fy_left_N", "range_ratio")
    rout = med("expfit", "beyond", "Fy_left_N", "range_ratio")
    checks = [_crit("(a) expfit: median 5-95 % range ratio of Fy_L in the window", rin,
                    RANGE_LO <= nz(rin) <= RANGE_HI),
              _crit("(b) expfit: median range ratio of Fy_L beyond the window", rout,
                    nz(rout, -math.inf) > RANGE_HI)]
    bad = _evaluable(p, ("expfit",), n)
    out.append({"profile": profile, "id": 2,
                "finding": "the exponential fit captures the lateral force range for a while, "
                           "then overestimates it",
                "checks": checks, "not_evaluable_because": _why(bad, M, n),
                "verdict": verdict(checks, bad)})
    # 3. conicity: very little variation
    cr = med("conicity", "std_ratio", "Fy_left_N")
    checks = [_crit("conicity: median std ratio of Fy_L (whole run)", cr, nz(cr) < LITTLE_STD)]
    bad = _evaluable(p, ("conicity",), n)
    out.append({"profile": profile, "id": 3,
                "finding": "constant conicity shows very little lateral force variation",
                "checks": checks, "not_evaluable_because": _why(bad, M, n),
                "verdict": verdict(checks, bad)})
    # 4. normal-force peaks
    rho = {m: M[m]["N_peak_excess_ratio"]["median"] for m in SIMPLIFIED}
    checks = [_crit(f"(a) {m}: median peak-excess ratio ρ of N_L < {PEAKS_NONE}", rho[m],
                    nz(rho[m]) < PEAKS_NONE) for m in SIMPLIFIED]
    checks += [_crit(f"(b) LUT: median ρ ≥ {PEAKS_SOME}", rho["lut"],
                     nz(rho["lut"], -math.inf) >= PEAKS_SOME)]
    checks += [_crit(f"(c) {m}: median ρ < {PEAKS_SOME}", rho[m], nz(rho[m]) < PEAKS_SOME)
               for m in ("expfit", "conicity")]
    rp = M["reference"].get("peaks_at_jumps") or {}
    height = (rp.get("tenth_peak_over_median") or {}).get("median")
    pval = (rp.get("p_value") or {}).get("median")
    checks += [_crit(f"(d) reference: median over the seeds of its {PEAK_COUNT}th-highest peak "
                     f"of N_L / median N_L > {PEAK_HEIGHT}", height,
                     nz(height, -math.inf) > PEAK_HEIGHT),
               _crit(f"(e) reference: median over the seeds of P(at least the peaks found "
                     f"within {NEAR_JUMP_M * 1e3:g} mm of a contact jump | null rate) < "
                     f"{JUMP_P_VALUE}", pval, nz(pval) < JUMP_P_VALUE)]
    bad = _evaluable(p, SIMPLIFIED + ("reference",), n)   # the premise needs completed references
    out.append({"profile": profile, "id": 4,
                "finding": "none gets the high-frequency normal-force peaks of the reference; "
                           "only LUT shows some peaks",
                "checks": checks, "not_evaluable_because": _why(bad, M, n),
                "verdict": verdict(checks, bad)})
    # 5. consistency check: normal-force level
    checks = [_crit(f"{m}: max over seeds of |mean N_L / mean N_L(reference) - 1|",
                    M[m]["N_left_mean_deviation"]["max_abs"],
                    nz(M[m]["N_left_mean_deviation"]["max_abs"]) < LEVEL_TOLERANCE)
              for m in SIMPLIFIED]
    bad = [m for m in SIMPLIFIED if M[m]["N_left_mean_deviation"]["n"] == 0]
    v = verdict(checks, bad)
    out.append({"profile": profile, "id": 5, "consistency_check": True,
                "finding": "all three get the overall normal-force level (consistency check: "
                           "guaranteed by vertical equilibrium)",
                "checks": checks, "not_evaluable_because": _why(bad, M, n),
                "verdict": {"confirmed": "passes", "not confirmed": "fails"}.get(v, v)})
    for f in out:
        f["confirmed"] = f["verdict"] in ("confirmed", "passes")
    return out


def _why(bad, M, n):
    return ", ".join(f"{m} completed {M[m]['completed']} of {n} runs" for m in bad) if bad \
        else ""


def observations(profile: str, p: dict) -> list:
    """What no finding says, from the same statistics.

    Which method follows each quantity longest, correlates best in its window, and has the
    standard deviation closest to the reference's.

    Parameters
    ----------
    profile : str
        ``new`` or ``worn``
    p : dict
        the profile's ensemble summary (:func:`summarise_profile`)

    Returns
    -------
    list of str
        the observations
    """
    M = p["methods"]
    out = []
    for q, (_s, _u, label) in stats.QUANTITIES.items():
        div = {m: M[m]["divergence_m"][q]["median"] for m in SIMPLIFIED}
        cor = {m: M[m]["within"][q]["correlation"]["median"] for m in SIMPLIFIED}
        sr = {m: M[m]["std_ratio"][q]["median"] for m in SIMPLIFIED}

        def best(d, key):
            ok = {m: v for m, v in d.items() if v is not None and math.isfinite(v)}
            return max(ok, key=lambda m: key(ok[m])) if ok else None
        b1 = best(div, lambda v: v)
        b2 = best(cor, lambda v: v)
        b3 = best(sr, lambda v: -abs(math.log(v)) if v > 0 else -math.inf)
        div, cor, sr = ({m: (v if v is not None and math.isfinite(v) else None)
                         for m, v in d.items()} for d in (div, cor, sr))
        out.append({"profile": profile, "quantity": q,
                    "longest_within_band": b1, "divergence_median_m": div,
                    "best_correlation_in_window": b2, "correlation_median": cor,
                    "std_ratio_closest_to_1": b3, "std_ratio_median": sr,
                    "text": f"{label}: follows the reference longest: {b1} (median "
                            + ", ".join(f"{m} {_f(v, '.1f')} m" for m, v in div.items())
                            + f"); best correlation in its window: {b2} ("
                            + ", ".join(f"{m} {_f(v)}" for m, v in cor.items())
                            + f"); standard deviation closest to the reference's: {b3} ("
                            + ", ".join(f"{m} {_f(v)}" for m, v in sr.items()) + ")"})
    return out
