"""Validation: the comparison of the simplified methods with the reference model over an
ensemble of irregularity seeds — the committed report and its data, the verdicts of a
regenerated three-seed ensemble as the code's criteria give them, and the reference's
normal-force peaks where the contact point jumps."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from exurail.scenarios.compare import METHODS, evaluate_findings
from exurail.geometry.contact_search import contact_search
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate

HERE = Path(__file__).parent


def test_committed_report_and_data_belong_together():
    text = (HERE / "report.md").read_text()
    data = json.loads((HERE / "comparison.json").read_text())
    assert "## What the reference neglects" in text
    assert text.index("as criteria (fixed before the runs") < text.index("## Profile:")
    assert "--seeds " + " ".join(map(str, data["seeds"])) in text
    for prof, p in data["profiles"].items():
        for m in METHODS:
            d = p["methods"][m]
            assert d["completed"] + len(d["stops"]) == len(data["seeds"])
            assert f"| {m} | {d['completed']} of {len(data['seeds'])} |" in text
    for png in re.findall(r"\(([\w.]+\.png)\)", text):
        assert (HERE / png).is_file(), png


#: "near a jump": the left wheel's relative position u within this of a contact jump. The
#: peak is recorded at the first output sample (every 10 ms) after u crosses the jump; u moves
#: at most about 2 pi A V / L + the irregularities' rate = 2 pi 5 mm 5 m/s / 8.8 m + ... = 20
#: mm/s, so 0.2 mm in 10 ms: 0.25 mm.
NEAR_JUMP_M = 0.25e-3
#: significance: the number of peaks near a jump must be improbable (one-sided binomial) if
#: peaks fell on the run independently of the jumps, each near one with the null rate p0 = the
#: fraction of the run during which u is within NEAR_JUMP_M of a jump.
P_VALUE = 0.01


def peaks_near_jumps(n, u, x, jumps, count=10, separation_m=0.5):
    """The ``count`` highest distinct peaks of ``n`` (at least ``separation_m`` apart), how
    many lie near a jump, the null rate p0 and the binomial tail P(K >= k | count, p0)."""
    from scipy.signal import find_peaks
    from scipy.stats import binom
    dist = np.min(np.abs(u[:, None] - np.asarray(jumps)[None, :]), axis=1)
    near = dist < NEAR_JUMP_M
    p0 = float(np.mean(near))
    step = max(1, int(round(separation_m / float(np.median(np.diff(x))))))
    pk, _ = find_peaks(n, distance=step)
    pk = pk[np.argsort(n[pk])[::-1][:count]]
    k = int(np.sum(near[pk]))
    return pk, k, p0, float(binom.sf(k - 1, pk.size, p0))


#: The findings' thresholds, typed here independently of exurail.compare (CRITERIA_TEXT): a
#: threshold changed in compare.py makes its verdicts disagree with these.
CAPTURE_NRMS, CAPTURE_CORR = 0.5, 0.7
RANGE_LO, RANGE_HI = 0.75, 1.0 / 0.75
LITTLE_STD = 0.25
PEAKS_NONE, PEAKS_SOME = 0.5, 0.1
#: finding 4's premise: the reference's tenth-highest peak above this x the median load (d),
#: and its ten highest peaks near a contact jump with P < P_VALUE (e)
PEAK_HEIGHT = 1.3
LEVEL_TOLERANCE = 0.02
MIN_COMPLETED_FRACTION = 0.5


def recomputed_verdicts(p: dict) -> dict:
    """finding id -> verdict, from one profile's statistics in comparison.json (medians over
    the seeds, completed counts) with the thresholds above; written without exurail.compare."""
    n = len(p["seeds"])
    M = p["methods"]
    inf = float("inf")

    def med(m, *path):
        d = M[m]
        for k in path:
            d = d[k]
        v = d["median"]
        return v if v is not None and np.isfinite(v) else None

    def lt(v, limit):                      # a missing value never satisfies a criterion
        return v is not None and v < limit

    def evaluable(*methods):
        return all(M[m]["completed"] >= MIN_COMPLETED_FRACTION * n for m in methods)

    def verdict(holds, ok):
        return "not evaluable" if not ok else ("confirmed" if all(holds) else "not confirmed")

    simplified = ("lut", "expfit", "conicity")
    nrms = {m: med(m, "within", "Fy_left_N", "normalised_rms_error") for m in simplified}
    corr = med("lut", "within", "Fy_left_N", "correlation")
    dist1 = {m: abs(np.log(r)) if r is not None and r > 0 else inf
             for m, r in ((m, med(m, "std_ratio", "Fy_left_N")) for m in simplified)}
    others = min(inf if nrms[m] is None else nrms[m] for m in ("expfit", "conicity"))
    out = {1: verdict([lt(nrms["lut"], CAPTURE_NRMS), corr is not None and corr >= CAPTURE_CORR,
                       lt(nrms["lut"], others),
                       dist1["lut"] < min(dist1["expfit"], dist1["conicity"])],
                      evaluable(*simplified))}
    rin = med("expfit", "within", "Fy_left_N", "range_ratio")
    rout = med("expfit", "beyond", "Fy_left_N", "range_ratio")
    out[2] = verdict([rin is not None and RANGE_LO <= rin <= RANGE_HI,
                      rout is not None and rout > RANGE_HI], evaluable("expfit"))
    out[3] = verdict([lt(med("conicity", "std_ratio", "Fy_left_N"), LITTLE_STD)],
                     evaluable("conicity"))
    rho = {m: med(m, "N_peak_excess_ratio") for m in simplified}
    height, pval = premise(p)
    out[4] = verdict([lt(rho[m], PEAKS_NONE) for m in simplified]
                     + [rho["lut"] is not None and rho["lut"] >= PEAKS_SOME]
                     + [lt(rho[m], PEAKS_SOME) for m in ("expfit", "conicity")]
                     + [height is not None and height > PEAK_HEIGHT, lt(pval, P_VALUE)],
                     evaluable(*simplified))
    dev = [M[m]["N_left_mean_deviation"] for m in simplified]
    out[5] = ("not evaluable" if any(d["n"] == 0 for d in dev) else
              "passes" if all(lt(d["max_abs"], LEVEL_TOLERANCE) for d in dev) else "fails")
    return out


def premise(p: dict):
    """Finding 4's premise from the reference's per-seed peaks in comparison.json: the medians
    over the seeds of the lowest of its ten highest peaks / median load and of the binomial P
    (recomputed here from the per-seed values: None where no seed has one)."""
    per = p["methods"]["reference"]["peaks_at_jumps"]["per_seed"]
    h = [r["tenth_peak_over_median"] for r in per if r["peaks"]]
    pv = [r["p_value"] for r in per if r["peaks"]]
    return (float(np.median(h)) if h else None), (float(np.median(pv)) if pv else None)


def _verdicts(findings, profile):
    return {f["id"]: f["verdict"] for f in findings if f["profile"] == profile}


def test_committed_verdicts_recomputed_from_the_committed_numbers():
    """Each verdict in the committed comparison.json is what the criteria, with the thresholds
    typed in this file, give on the statistics stored beside it; and exurail.compare's criteria
    give the same verdicts on those statistics today (so a threshold changed in compare.py, or a
    criterion coded differently, is red here)."""
    data = json.loads((HERE / "comparison.json").read_text())
    for prof, p in data["profiles"].items():
        want = recomputed_verdicts(p)
        assert _verdicts(data["findings"], prof) == want, prof
        code = json.loads(json.dumps(evaluate_findings(prof, p), default=float))
        assert _verdicts(code, prof) == want, prof
        _premise_clauses_agree(data["findings"], prof, p)
        _premise_clauses_agree(code, prof, p)


def _premise_clauses_agree(findings, prof, p):
    """Finding 4's clauses (d) and (e) as stored: their values the medians recomputed here and
    their 'holds' the thresholds typed here (a threshold changed in the code that does not flip
    the verdict is red here too)."""
    f4 = next(f for f in findings if f["profile"] == prof and f["id"] == 4)
    d, e = (next(c for c in f4["checks"] if c["check"].startswith(k)) for k in ("(d)", "(e)"))
    height, pval = premise(p)
    assert d["value"] == pytest.approx(height, rel=1e-12) and e["value"] == pytest.approx(
        pval, rel=1e-12, abs=1e-300), (prof, d, e, height, pval)
    assert d["holds"] == (height > PEAK_HEIGHT) and e["holds"] == (pval < P_VALUE), (d, e)


def test_regenerated_verdicts_recomputed_from_their_numbers(ensemble_3_seeds):
    """The same on a three-seed ensemble regenerated by the current code (the issue's contract
    call, shared with tests/test_compare_ensemble.py)."""
    out, proc = ensemble_3_seeds
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "comparison.json").read_text())
    assert _verdicts(data["findings"], "new") == recomputed_verdicts(data["profiles"]["new"])
    _premise_clauses_agree(data["findings"], "new", data["profiles"]["new"])


_PEAKS: dict = {}


def reference_peaks(seed, track):
    """The reference run of seed ``seed`` (60 m, new profile; run once per session) and its ten
    highest distinct left-wheel normal-load peaks: (n, pk, k near a jump, null rate p0, P)."""
    if seed not in _PEAKS:
        model = load_model().set(["distance_m=60", f"irregularity_seed={seed}"])
        # the track and the reference method once for the three seeds (the seed is a scenario
        # key; the method's flange sweep, about 3 s, is cached on the method object, and the
        # ensemble reuses its methods across seeds the same way: exurail.scenarios.ensemble)
        if "method" not in _PEAKS:
            tr = build_track(model, "new")
            _PEAKS["method"] = (tr, build_method("reference", tr, model))
        tr, ref = _PEAKS["method"]
        r = simulate(model, tr, ref, irregularities_for(model), "new", progress=False)
        assert r.status == "complete", r.message
        # the left wheel's normal load: its largest value over every solver step of each
        # output interval (the reference's peaks last 1-1.5 ms, the output step is 10 ms)
        n = r.data["N_left_max_N"]
        n_sampled = r.data["N_left_N"] + r.data["N2_left_N"]
        x = r.data["x_m"]
        u = r.data["y_rel_m"] - r.data["ga_m"] / 2
        y = np.linspace(-0.008, 0.008, 3201)
        c = contact_search(track, y, 0.0)
        jumps = y[:-1][np.abs(np.diff(c["ywheel_left_m"])) > 1e-3]
        pk, k, p0, p = peaks_near_jumps(n, u, x, jumps)
        print(f"seed {seed}: {k} of {pk.size} peaks within {NEAR_JUMP_M * 1e3} mm of a jump; "
              f"null rate {p0:.3f} (expected {p0 * pk.size:.1f}); P(K >= {k}) = {p:.2g}; "
              f"tenth-highest peak / median {n[pk].min() / np.median(n_sampled):.3f}")
        _PEAKS[seed] = (n, pk, k, p0, p, u, jumps, n_sampled)
    return _PEAKS[seed]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_reference_peaks_at_jumps_as_the_compare_code_counts_them(seed, track,
                                                                  ensemble_3_seeds):
    """Finding 4's premise as exurail.compare evaluates it (the reference's ten highest distinct
    left normal-load peaks, every solver step: how many lie near a rigid contact jump, the null
    rate, the binomial P and the lowest peak over the median load) is what this file's own count
    gives on the same reference run (seeds 1-3 of the regenerated three-seed ensemble, 60 m, new
    S1002; the jumps from the rigid search here). The verdict these numbers give is recomputed
    by test_regenerated_verdicts_recomputed_from_their_numbers; with the shared-penetration
    reference (refswap13) clause (d) fails on every seed (README)."""
    out, proc = ensemble_3_seeds
    assert proc.returncode == 0, proc.stderr
    n, pk, k, p0, p, u, jumps, n_sampled = reference_peaks(seed, track)
    rp = json.loads((out / "comparison.json").read_text())["profiles"]["new"]["methods"][
        "reference"]["peaks_at_jumps"]
    assert rp["jumps_m"] == pytest.approx(list(jumps), abs=1e-12)
    got = next(r for r in rp["per_seed"] if r["seed"] == seed)
    assert (got["peaks"], got["near"]) == (pk.size, k), (got, pk.size, k)
    assert got["null_rate"] == pytest.approx(p0, rel=1e-12)
    assert got["p_value"] == pytest.approx(p, rel=1e-9)
    assert got["tenth_peak_over_median"] == pytest.approx(
        n[pk].min() / np.median(n_sampled), rel=1e-12)


def test_readme_findings_table_is_the_committed_verdicts():
    """The README's findings table (section "Findings on the source study's scenario") states,
    row by row, the verdicts of the committed comparison.json (finding 1-5, new and worn)."""
    import json
    from pathlib import Path
    here = Path(__file__).resolve().parent
    doc = json.loads((here / "comparison.json").read_text())
    verdicts = {(f["profile"], f["id"]): f["verdict"] for f in doc["findings"]}
    lines = (here.parents[1] / "README.md").read_text().splitlines()
    start = lines.index("| finding of the source study | new S1002 | worn S1002 |")
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    assert len(rows) == 5
    for i, (_finding, new, worn) in enumerate(rows, 1):
        assert (new, worn) == (verdicts["new", i], verdicts["worn", i]), (i, new, worn)
