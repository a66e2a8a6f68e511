"""Validation (CI instance): the Manchester vehicle's non-linear critical speed on new S1002 with
the LUT, by a short bisection (56 ... 70 m/s to 2 m/s, the procedure of
exurail.scenarios.vehicle_stability run through ``exurail critical-speed --json``), checked
against

* the linear critical speed: the non-linear one lies at or below it;
* the quasi-linear (describing-function) model at the limit cycle's own amplitude A: the linear
  vehicle with lambda_e(A) has its critical speed within 10 % of the speed of the run and its
  frequency within 10 % of the run's spectral peak (the limit cycle sits where the quasi-linear
  damping crosses zero at its amplitude);
* the full study's measurement (README, 2026-12-16): the CI bracket overlaps the study's final
  bracket [61.50, 61.88] m/s;
* EN 14363: every run carries the criterion against half Prud'homme, 23.2 kN.

The full study (LUT and reference, new and worn, mu, Polach 2005 dry / wet) is study.py; its
numbers are in README.md.
"""

import json
from pathlib import Path

import pytest

from exurail.cli.parser import main
from exurail.modelfile import load_model
from exurail.scenarios.modes import vehicle_linear_critical_speed
from exurail.scenarios.run import build_method, build_track

MODEL = Path(__file__).resolve().parents[2] / "models" / "manchester_vehicle"
#: the study's final bracket on new S1002 with the LUT (README): decays at 61.504, persists
#: from 61.880 m/s
STUDY_BRACKET = (61.504, 61.880)


@pytest.fixture(scope="module")
def cheap(tmp_path_factory):
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["critical-speed", str(MODEL), "--method", "lut", "--profile", "new",
                   "--speed-range", "56", "70", "--tolerance", "2", "--quiet", "--json"])
    assert rc == 0
    return json.loads(buf.getvalue())


def test_a_limit_cycle_below_the_linear_critical_speed(cheap):
    assert cheap["linear_mps"] == pytest.approx(80.17, abs=0.05)    # validation/vehicle_modes
    assert cheap["nonlinear_mps"] is not None, cheap["nonlinear_note"]
    assert cheap["nonlinear_mps"] <= cheap["linear_mps"]
    assert "limit cycle persists" in cheap["nonlinear_note"]
    runs = cheap["nonlinear_runs"]
    lo = max(r["speed_mps"] for r in runs if r["outcome"] == "decays")
    hi = cheap["nonlinear_mps"]
    assert hi - lo <= 2.0 + 1e-9
    # the CI bracket overlaps the study's
    assert lo <= STUDY_BRACKET[1] and hi >= STUDY_BRACKET[0], (lo, hi)


def test_the_limit_cycle_matches_the_quasi_linear_model_at_its_amplitude(cheap):
    run = min((r for r in cheap["nonlinear_runs"] if r["outcome"] == "persists"),
              key=lambda r: r["speed_mps"])
    assert run["bounded"]
    a = run["amplitude_m"]
    assert 0.5e-3 < a < 3e-3                  # a small limit cycle, well inside the flange gap
    m = load_model(MODEL)
    meth = build_method("lut", build_track(m, "new"), m)
    cs, _ = vehicle_linear_critical_speed(m, meth, amplitude=a)
    assert cs.speed == pytest.approx(run["speed_mps"], rel=0.10)
    assert run["en14363"]["f0_Hz"] == pytest.approx(cs.frequency, rel=0.10)


def test_en14363_on_every_run(cheap):
    for r in cheap["nonlinear_runs"]:
        e = r["en14363"]
        assert e["limit_N"] == pytest.approx(23.2e3, abs=50.0)     # half of 10 kN + P0/3
        assert e["sumY_rms_max_N"] >= 0 and isinstance(e["unstable"], bool)
        assert e["unstable"] == (e["sumY_rms_max_N"] > e["limit_N"])
