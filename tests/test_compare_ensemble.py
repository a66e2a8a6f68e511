"""The comparison over an ensemble of irregularity seeds: the command's contract (3 seeds, 60 m,
as written in issue 9), the layout of comparison.json, the statistics on series with known
answers, and the findings' criteria evaluated by code on synthetic result sets built so that a
finding must come out confirmed, not confirmed, or not evaluable."""

import json
import math

import numpy as np
import pytest

from exurail.outputs import stats
from exurail.cli import main
from exurail.scenarios.compare import (METHODS, SIMPLIFIED, evaluate_findings, peak_and_impulse,
                                       summarise_profile)
from exurail.errors import ModelFileError
from exurail.modelfile import load_model
from exurail.scenarios.run import irregularities_for


# ------------------------------------------------------------------ the contract, as written
@pytest.fixture(scope="session")
def contract(ensemble_3_seeds):
    """``exurail compare --seeds 1 2 3 --profile new --set distance_m=60 --out DIR`` (conftest)"""
    return ensemble_3_seeds


def test_contract_call_exits_0_and_writes_report_and_json(contract):
    out, proc = contract
    assert proc.returncode == 0, proc.stderr
    assert (out / "report.md").is_file()
    data = json.loads((out / "comparison.json").read_text())
    assert data["seeds"] == [1, 2, 3]
    for m in METHODS:
        d = data["profiles"]["new"]["methods"][m]
        assert isinstance(d["completed"], int) and 0 <= d["completed"] <= 3
        assert d["completed"] + len(d["stops"]) == 3
        for s in d["stops"]:
            assert s["seed"] in (1, 2, 3) and s["reason"]
    # the reference's flights per seed (the simplified methods never fly)
    fl = data["profiles"]["new"]["reference_flights"]
    assert [f["seed"] for f in fl] == [1, 2, 3]
    for f in fl:
        assert set(f["airborne_share"]) == {"left", "right"}
        assert all(0.0 <= v <= 1.0 for v in f["airborne_share"].values())
    # progress on stderr, one line per case
    assert proc.stderr.count("cases done") == 3


def test_report_says_how_many_runs_each_statistic_rests_on(contract):
    """Phase-free statistics use completed runs only: each value in the report's phase-free
    table carries the number of runs behind it, as comparison.json counts them."""
    out, _ = contract
    data = json.loads((out / "comparison.json").read_text())
    text = (out / "report.md").read_text()
    part = text[text.index("### Phase-free statistics"):text.index("Normal force: ")]
    for m, d in data["profiles"]["new"]["methods"].items():
        for q in stats.QUANTITIES:
            row = next(ln for ln in part.splitlines() if ln.startswith(f"| {m} | {q} |"))
            cells = row.split("|")
            assert cells[3].strip().endswith(f"(n = {d['std'][q]['n']})"), row
            assert cells[6].strip().endswith(f"(n = {d['completed']})"), row
            if m != "reference":
                assert cells[4].strip().endswith(f"(n = {d['std_ratio'][q]['n']})"), row
            assert d["std"][q]["n"] == d["completed"]


def _no_nan(name):
    raise AssertionError(f"comparison.json is not strict JSON: {name}")


def test_json_layout_and_report_agree(contract):
    out, _ = contract
    data = json.loads((out / "comparison.json").read_text(), parse_constant=_no_nan)
    p = data["profiles"]["new"]
    for m in SIMPLIFIED:
        d = p["methods"][m]
        for q in stats.QUANTITIES:
            for key in ("median", "q1", "q3", "n"):
                assert key in d["divergence_m"][q]
            assert set(d["within"][q]) == {"rms_error", "normalised_rms_error", "correlation",
                                           "range_ratio"}
            assert d["divergence_m"][q]["q1"] <= d["divergence_m"][q]["median"] \
                <= d["divergence_m"][q]["q3"]
        for q in stats.PSD_QUANTITIES:
            ps = d["psd"][q]
            if d["completed"]:
                assert len(ps["wavelength_m"]) == len(ps["median"]) > 10
                assert max(ps["wavelength_m"]) <= 20.0 + 1e-6      # a third of 60 m
        assert len(d["per_seed"]) == d["compared"]
    text = (out / "report.md").read_text()
    # the criteria are written before any number
    assert text.index("as criteria (fixed before the runs") < text.index("## Profile: new")
    row = next(ln for ln in text.splitlines() if ln.startswith("| lut | ")
               and ln.count("[") >= 5)
    y_med = float(row.split("|")[2].split("[")[0])
    assert y_med == pytest.approx(p["methods"]["lut"]["divergence_m"]["y_m"]["median"], abs=0.06)
    verdicts = {f["id"]: f["verdict"] for f in data["findings"]}
    assert set(verdicts) == {1, 2, 3, 4, 5}
    for f in data["findings"]:
        assert f["verdict"] in ("confirmed", "not confirmed", "not evaluable", "passes",
                                "fails")
        assert f"| new | {f['finding']} | **{f['verdict']}**" in text
    for png in ("new_ensemble_errors.png", "new_ensemble_psd.png",
                "new_ensemble_distributions.png", "new_seed1_against_reference.png"):
        assert (out / png).stat().st_size > 20000, png


def test_compare_refuses_non_generated_irregularities_and_bad_seeds(tmp_path, capsys):
    assert main(["compare", "--seeds", "1", "--set", "irregularities=none", "--out",
                 str(tmp_path), "--quiet"]) == 1
    assert "generated irregularities" in capsys.readouterr().err
    assert main(["compare", "--seeds", "1", "1", "--out", str(tmp_path), "--quiet"]) == 1
    assert "distinct" in capsys.readouterr().err


def test_irregularity_seed_key():
    m = load_model()
    assert m["irregularity_seed"] == 1
    a = irregularities_for(m.set(["distance_m=20", "irregularity_seed=5"]))
    b = irregularities_for(m.set(["distance_m=20", "irregularity_seed=6"]))
    assert "seed 5" in a.source and not np.allclose(a.al, b.al)
    for bad in ("1.5", "-1", "x", str(2**31)):
        with pytest.raises(ModelFileError, match="irregularity_seed"):
            m.set([f"irregularity_seed={bad}"])


# ------------------------------------------------------------------ statistics, known answers
X = np.arange(0.0, 60.0 + 1e-9, 0.05)


def test_divergence_distance_and_window():
    ref = {"x_m": X}
    for q in stats.QUANTITIES:
        ref[q] = np.sin(2 * np.pi * X / 12.0) * {"y_m": 3e-3, "yaw_rad": 1e-3,
                                                 "Fy_left_N": 400.0, "N_left_N": 500.0}[q]
    run = {k: v.copy() for k, v in ref.items()}
    band = 0.25 * np.std(ref["y_m"])
    run["y_m"][X >= 31.0] += 2 * band          # leaves its band at 31 m
    r = stats.against_reference(ref, run)
    assert r["divergence_m"]["y_m"] == pytest.approx(31.0, abs=0.051)
    assert r["divergence_m"]["Fy_left_N"] == pytest.approx(60.0) and not r["left_band"]["yaw_rad"]
    assert r["window_m"] == pytest.approx(31.0, abs=0.051)
    assert r["within"]["Fy_left_N"]["correlation"] == pytest.approx(1.0)
    assert r["beyond"]["y_m"]["std_ratio"] == pytest.approx(1.0)
    # a run that stops at 12 m counts up to its stop; the window is at least 20 m of its data
    short = {k: v[X <= 12.0] for k, v in run.items()}
    r = stats.against_reference(ref, short)
    assert r["divergence_m"]["y_m"] == pytest.approx(12.0)
    assert r["window_m"] == pytest.approx(12.0)


def test_errors_within_the_divergence_distance_and_within_the_window():
    """``within_divergence`` takes the errors over [0, D_y] only, ``within`` over the window
    [0, max(D_y, 20 m)]: y leaves its band at 8 m, Fy_L carries an error of 100 N beyond 8 m."""
    ref = {"x_m": X}
    for q in stats.QUANTITIES:
        ref[q] = np.sin(2 * np.pi * X / 12.0) * {"y_m": 3e-3, "yaw_rad": 1e-3,
                                                 "Fy_left_N": 400.0, "N_left_N": 500.0}[q]
    run = {k: v.copy() for k, v in ref.items()}
    run["y_m"][X > 8.0] += 1e-3
    run["Fy_left_N"][X > 8.0] += 100.0
    r = stats.against_reference(ref, run)
    assert r["divergence_m"]["y_m"] == pytest.approx(8.05, abs=0.051)
    assert r["window_m"] == pytest.approx(20.0, abs=0.051)
    assert r["within_divergence"]["Fy_left_N"]["rms_error"] < 1e-9
    # the window's 20 m: 100 N over the (20 - 8) / 20 of it beyond 8 m
    assert r["within"]["Fy_left_N"]["rms_error"] == pytest.approx(100.0 * np.sqrt(12 / 20),
                                                                  rel=0.01)


def test_psd_finds_the_wavelength_and_the_variance():
    v = 2e-3 * np.sin(2 * np.pi * X / 8.0)
    wl, p = stats.psd(X, v, 20.0, 0.05)
    assert abs(1 / wl[np.argmax(p)] - 1 / 8.0) <= 1 / 20.0 / 2 + 1e-12   # within half a bin
    f = 1.0 / wl
    assert np.trapezoid(p, f) == pytest.approx(np.var(v), rel=0.1)


def test_peak_and_impulse_of_a_triangle_on_a_slow_load():
    t = np.arange(0.0, 1.0, 1e-4)
    slow = 1000.0 + 300.0 * np.sin(2 * np.pi * t)          # quasi-static load transfer
    n = slow + np.where(np.abs(t - 0.5) < 0.002, 500.0 * (1 - np.abs(t - 0.5) / 0.002), 0.0)
    r = peak_and_impulse(t, n)
    # the running median is biased by about (peak width) x (slope of the slow load): 8 N here
    assert r["N_peak_excess_N"] == pytest.approx(500.0, abs=10.0)
    assert r["impulse_Ns"] == pytest.approx(500.0 * 0.002, rel=0.05)
    assert r["duration_s"] == pytest.approx(0.004, abs=3e-4)


# ------------------------------------------------------------------ criteria evaluated by code
def _series(y, fy, n):
    return {"t_s": X / 5.0, "x_m": X, "y_m": y, "yaw_rad": np.gradient(y, X),
            "Fy_left_N": fy, "N_left_N": n, "y_rel_m": y, "ga_m": 0 * X}


def _case(seed, runs):
    return {"profile": "new", "seed": seed, "runs": {
        m: {"status": st, "message": "" if st == "complete" else "lift-off (synthetic)",
            "stop_x_m": None if st == "complete" else float(s["x_m"][-1]),
            "real_time_factor": 10.0, "series": s} for m, (st, s) in runs.items()}}


def _synthetic(kind, seeds=(1, 2, 3)):
    """Result sets with known verdicts. ``kind`` 'study': each method behaves as the source
    study says; 'contrary': the opposite; 'stopped': LUT stops early on most seeds; 'away' and
    'low': as 'study', but the reference's peaks fall at random places (not at the jumps) or
    are a tenth as high (600 N over 8.9 kN)."""
    cases = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        ph = rng.uniform(0, 2 * np.pi)
        y = 3e-3 * np.sin(2 * np.pi * X / 14.0 + ph) * np.clip(X / 10, 0, 1)
        fy = 300.0 * np.sin(2 * np.pi * X / 14.0 + ph + 0.3) + 30 * rng.standard_normal(X.size)
        n = 8900.0 + 50 * np.sin(2 * np.pi * X / 7.0)
        spikes = np.zeros(X.size)
        spikes[_at_jumps(y, rng) if kind != "away" else
               rng.choice(X.size, 12, replace=False)] = 600.0 if kind == "low" else 6000.0
        ref = _series(y, fy, n + spikes)
        late = X > 30.0                           # expfit and conicity drift off after 30 m
        y_drift = y + np.where(late, 2e-3 * np.sin(2 * np.pi * X / 9.0), 0.0)
        if kind in ("study", "stopped", "away", "low"):
            lut = _series(y + 1e-5, fy + 20 * rng.standard_normal(X.size), n + 0.25 * spikes)
            fy_shift = 300.0 * np.sin(2 * np.pi * X / 14.0 + ph + 1.8)   # same range, no phase
            exp = _series(y_drift, np.where(late, 2.0, 1.0) * fy_shift, n)
            con = _series(y_drift, 0.1 * fy, n)
        else:
            lut = _series(y_drift, 0.05 * fy, 1.05 * n)
            exp = _series(y_drift, 0.5 * fy, n)
            con = _series(y + 1e-5, fy, n + 0.25 * spikes)
        runs = {"lut": ("complete", lut), "expfit": ("complete", exp),
                "conicity": ("complete", con), "reference": ("complete", ref)}
        if kind == "stopped" and seed != seeds[0]:
            runs["lut"] = ("incomplete", {k: v[X <= 25.0] for k, v in lut.items()})
        cases.append(_case(seed, runs))
    p = summarise_profile(cases, 0.05, 60.0, JUMPS_M)
    return p, {f["id"]: f for f in evaluate_findings("new", p)}


#: the synthetic profile's rigid contact jumps, in y' [m]
JUMPS_M = (-2.5e-3, 2.5e-3)


def _at_jumps(y, rng, count=12):
    """``count`` sample indices where y passes within 0.1 mm of a jump, at least 0.6 m apart
    (one per passage, the reference's peaks of finding 4's premise)."""
    near = np.min(np.abs(y[:, None] - np.array(JUMPS_M)[None, :]), axis=1) < 0.1e-3
    idx = []
    for i in np.nonzero(near)[0]:
        if not idx or X[i] - X[idx[-1]] > 0.6:
            idx.append(i)
    assert len(idx) >= 10, len(idx)
    return rng.choice(idx, min(count, len(idx)), replace=False)


def test_findings_confirmed_when_the_data_say_so():
    p, f = _synthetic("study")
    assert [f[i]["verdict"] for i in (1, 2, 3, 4, 5)] == \
        ["confirmed", "confirmed", "confirmed", "confirmed", "passes"], \
        {i: f[i]["checks"] for i in f}
    assert p["methods"]["lut"]["completed"] == 3 and not p["methods"]["lut"]["stops"]


def test_findings_not_confirmed_when_the_data_say_otherwise():
    _, f = _synthetic("contrary")
    assert [f[i]["verdict"] for i in (1, 2, 3, 4, 5)] == \
        ["not confirmed", "not confirmed", "not confirmed", "not confirmed", "fails"], \
        {i: f[i]["checks"] for i in f}
    assert not any(f[i]["confirmed"] for i in f)


@pytest.mark.parametrize("kind, clause", [("away", "(e)"), ("low", "(d)")])
def test_peaks_finding_not_confirmed_without_the_references_peaks_at_the_jumps(kind, clause):
    """Finding 4's premise: the same study-like methods, but the reference's peaks fall at
    random places ('away': (e) fails, the peaks are as high) or are a tenth as high ('low': (d)
    fails, still at the jumps): the finding is not confirmed, by that clause alone."""
    p, f = _synthetic(kind)
    failed = [c["check"][:3] for c in f[4]["checks"] if not c["holds"]]
    assert f[4]["verdict"] == "not confirmed" and failed == [clause], f[4]["checks"]
    rp = p["methods"]["reference"]["peaks_at_jumps"]
    assert [r["seed"] for r in rp["per_seed"]] == [1, 2, 3] and rp["p_value"]["n"] == 3
    _, study = _synthetic("study")
    assert study[4]["verdict"] == "confirmed"


def test_findings_not_evaluable_when_most_runs_stopped():
    p, f = _synthetic("stopped")
    lut = p["methods"]["lut"]
    assert lut["completed"] == 1 and [s["seed"] for s in lut["stops"]] == [2, 3]
    assert all(s["reason"] == "lift-off (synthetic)" and s["x_m"] == pytest.approx(25.0)
               for s in lut["stops"])
    assert f[1]["verdict"] == "not evaluable" and "lut completed 1 of 3" in \
        f[1]["not_evaluable_because"]
    assert f[3]["verdict"] == "confirmed"        # conicity's own finding is unaffected
    # the stopped runs still count in the divergence distances (up to their stop)
    assert lut["divergence_m"]["y_m"]["n"] == 3 and lut["divergence_m"]["y_m"]["q3"] <= 60.0
    assert math.isfinite(lut["within"]["Fy_left_N"]["correlation"]["median"])


def test_peaks_finding_uses_the_every_step_maxima_when_present():
    """The reference's peaks last 1-1.5 ms: a spike between two output samples is in the run's
    ``N_left_max_N`` column (largest N + N2 per output interval), not in ``N_left_N``; the
    peak excess of own_statistics, and so the finding's ρ, is taken from it when present."""
    n = 8900.0 + 50 * np.sin(2 * np.pi * X / 7.0)
    ser = {"x_m": X, "y_m": 0 * X, "yaw_rad": 0 * X, "Fy_left_N": 0 * X, "N_left_N": n}
    without = stats.own_statistics(ser)
    hidden = n.copy()
    hidden[X.size // 2] += 6500.0                 # a spike between output instants
    with_max = stats.own_statistics(dict(ser, N_left_max_N=hidden))
    assert without["N_peak_excess_N"] == pytest.approx(n.max() - np.median(n))
    assert with_max["N_peak_excess_N"] == pytest.approx(hidden.max() - np.median(n))
    assert without["N_peak_excess_N"] < 60.0 and with_max["N_peak_excess_N"] > 6400.0
    assert with_max["N_peak_every_step"] and not without["N_peak_every_step"]


def test_tenth_peak_ratio_is_nan_with_fewer_than_ten_peaks():
    """Finding 4's clause (d) reads the lowest of the reference's ten highest peaks: a run with
    fewer than ten distinct peaks has no tenth, so the ratio is NaN (and the clause cannot
    hold), not the lowest of the few."""
    from exurail.scenarios.ensemble_stats import PEAK_COUNT, peaks_at_jumps
    n = np.full(X.size, 8900.0)
    idx = np.searchsorted(X, [10.0, 20.0, 30.0])       # three peaks, 10 m apart
    n[idx] += 6000.0
    ser = {"x_m": X, "N_left_N": n, "y_rel_m": 3e-3 * np.sin(2 * np.pi * X / 14.0),
           "ga_m": 0 * X}
    r = peaks_at_jumps(ser, JUMPS_M)
    assert r["peaks"] == 3 < PEAK_COUNT
    assert math.isnan(r["tenth_peak_over_median"])
    n2 = 8900.0 + 50 * np.sin(2 * np.pi * X / 4.0)      # a peak per 4 m: more than ten
    r2 = peaks_at_jumps(dict(ser, N_left_N=n2), JUMPS_M)
    assert r2["peaks"] == PEAK_COUNT
    assert r2["tenth_peak_over_median"] == pytest.approx(8950.0 / np.median(n2), rel=1e-3)


def test_peaks_finding_not_evaluable_when_most_reference_runs_stopped():
    """Finding 4's premise is the reference's own peaks: with most reference runs stopped the
    finding is not evaluable (not a verdict on the surviving seeds)."""
    cases = []
    for seed in (1, 2, 3):
        rng = np.random.default_rng(seed)
        y = 3e-3 * np.sin(2 * np.pi * X / 14.0 + seed) * np.clip(X / 10, 0, 1)
        n = 8900.0 + 50 * np.sin(2 * np.pi * X / 7.0)
        spikes = np.zeros(X.size)
        spikes[_at_jumps(y, rng)] = 6000.0
        ref = _series(y, 300.0 * np.sin(2 * np.pi * X / 14.0), n + spikes)
        st = "complete" if seed == 1 else "incomplete"
        runs = {m: ("complete", _series(y + 1e-5, 300.0 * np.sin(2 * np.pi * X / 14.0), n))
                for m in SIMPLIFIED}
        runs["reference"] = (st, ref if st == "complete" else
                             {k: v[X <= 25.0] for k, v in ref.items()})
        cases.append(_case(seed, runs))
    p = summarise_profile(cases, 0.05, 60.0, JUMPS_M)
    f = {x["id"]: x for x in evaluate_findings("new", p)}
    assert p["methods"]["reference"]["completed"] == 1
    assert f[4]["verdict"] == "not evaluable", f[4]
    assert "reference completed 1 of 3" in f[4]["not_evaluable_because"]
