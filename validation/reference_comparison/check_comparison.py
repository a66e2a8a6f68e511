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


def test_verdicts_follow_from_the_stored_statistics(ensemble_3_seeds):
    """The verdicts written to comparison.json are the criteria applied to the statistics
    stored beside them, and each verdict agrees with its checks."""
    out, proc = ensemble_3_seeds
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "comparison.json").read_text())
    stored = [f for f in data["findings"] if f["profile"] == "new"]
    again = json.loads(json.dumps(evaluate_findings("new", data["profiles"]["new"]),
                                  default=float))
    assert [f["verdict"] for f in again] == [f["verdict"] for f in stored]
    for f in stored:
        ok = all(c["holds"] for c in f["checks"])
        if f["not_evaluable_because"]:
            assert f["verdict"] == "not evaluable"
        else:
            assert f["verdict"] == ({True: "passes", False: "fails"}[ok] if f.get(
                "consistency_check") else {True: "confirmed", False: "not confirmed"}[ok])


@pytest.mark.xfail(strict=True, reason="after the reference's second-contact fix (the barrier, "
                   "validation/reference_model) its left-wheel peaks are lower: the tenth-highest "
                   "is 1.22-1.27 x the median on seeds 1-3, below the criterion's 1.3 (fixed "
                   "before the fix); the criterion is kept, the finding is not confirmed now")
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_reference_normal_force_peaks_at_contact_jumps(seed, track):
    """The reference's ten highest normal-force peaks on the left wheel lie where the rigid
    contact point jumps more often than chance would put them there, given how much of the run
    is spent near a jump (null rate); the ensemble's first three seeds, 60 m each."""
    model = load_model().set(["distance_m=60", f"irregularity_seed={seed}"])
    tr = build_track(model, "new")
    r = simulate(model, tr, build_method("reference", tr, model), irregularities_for(model),
                 "new", progress=False)
    assert r.status == "complete", r.message
    n = r.data["N_left_N"] + r.data["N2_left_N"]        # the left wheel's normal load
    x = r.data["x_m"]
    u = r.data["y_rel_m"] - r.data["ga_m"] / 2
    y = np.linspace(-0.008, 0.008, 3201)
    c = contact_search(track, y, 0.0)
    jumps = y[:-1][np.abs(np.diff(c["ywheel_left_m"])) > 1e-3]
    pk, k, p0, p = peaks_near_jumps(n, u, x, jumps)
    print(f"{k} of {pk.size} peaks within {NEAR_JUMP_M * 1e3} mm of a jump; null rate "
          f"{p0:.3f} (expected {p0 * pk.size:.1f}); P(K >= {k}) = {p:.2g}")
    assert pk.size == 10 and n[pk].min() > 1.3 * np.median(n)
    assert k / pk.size > p0 and p < P_VALUE, (u[pk], jumps)
