"""Validation (CI instance): the Manchester vehicle's non-linear critical speed on new S1002 with
the LUT, by a short bisection (56 ... 70 m/s to 2 m/s, the procedure of
exurail.scenarios.vehicle_stability run through ``exurail critical-speed --json``), checked
against

* (that the non-linear one lies at or below the linear critical speed is guaranteed here by the
  bracket, 56-70 m/s below 83.53 m/s, so it is not checked here: the study's runs show it);
* the quasi-linear (describing-function) model at the limit cycle's own amplitude A: the linear
  vehicle with lambda_e(A) has its critical speed within 10 % of the speed of the run and its
  frequency within 10 % of the run's spectral peak (the limit cycle sits where the quasi-linear
  damping crosses zero at its amplitude);
* the full study's measurement (README, 2026-12-16): the CI bracket overlaps the study's final
  bracket [61.88, 62.26] m/s (regenerated 2026-12-16 evening with the current code, commit
  de41b3c, max_run_s 96: the same bracket as before);
* EN 14363: every run carries the criterion against half Prud'homme, 23.2 kN, and the code's
  ΣY r.m.s. of one recorded run agrees with an independent band-pass (FFT, f0 ± 2 Hz brick
  wall) of the same recorded Y_L - Y_R.

STUDY_BRACKET, the 10 % describing-function tolerance and the 0.5-3 mm band were written with
the study's numbers known; their rationale is physical (README).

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
#: the study's final bracket on new S1002 with the LUT (README): decays at 61.880, persists from
#: 62.256 m/s; regenerated 2026-12-16 (evening) with the current code (commit de41b3c: after the
#: contact-Jacobian change 14117f1 and the procedure's second correction; max_run_s 96), which
#: gave the same bracket (the boundary run now settled over 48 s: 1.20 mm)
STUDY_BRACKET = (61.880, 62.256)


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
    # validation/vehicle_modes; 83.53 since the review of 2026-12-16 (f11, f22 sum both of the
    # LUT's contact points at y' = 0; 80.17 with the primary point alone)
    assert cheap["linear_mps"] == pytest.approx(83.53, abs=0.05)
    assert cheap["nonlinear_mps"] is not None, cheap["nonlinear_note"]
    assert "limit cycle persists" in cheap["nonlinear_note"]
    last = {}                        # a speed's judgement: its last (longest) run
    for r in cheap["nonlinear_runs"]:
        last[r["speed_mps"]] = r
    lo = max(v for v, r in last.items() if r["outcome"] == "decays")
    hi = cheap["nonlinear_mps"]
    assert hi - lo <= 2.0 + 1e-9
    # the CI bracket overlaps the study's
    assert lo <= STUDY_BRACKET[1] and hi >= STUDY_BRACKET[0], (lo, hi)


def test_the_limit_cycle_matches_the_quasi_linear_model_at_its_amplitude(cheap):
    last = {}                        # a speed's judgement: its last (longest) run
    for r in cheap["nonlinear_runs"]:
        last[r["speed_mps"]] = r
    run = min((r for r in last.values() if r["outcome"] == "persists"),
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


def test_en14363_rms_against_an_independent_band_pass(cheap):
    """One run at the CI limit cycle's speed, recorded: the code's largest ΣY r.m.s. (Butterworth
    band-pass, sliding 100 m windows) against an FFT brick-wall band-pass f0 ± 2 Hz of the same
    Y_L - Y_R, r.m.s. over the whole evaluated part (t >= 1 s). A settled limit cycle has one
    spectral line at f0, passed at unit gain by both filters, and the same r.m.s. in every
    window: 5 % covers the filters' edge effects over the ~2 s evaluated."""
    import numpy as np

    from exurail.scenarios.vehicle_stability import (instability_of_run,
                                                     run_vehicle_constant_speed)
    m = load_model(MODEL)
    track = build_track(m, "new")
    meth = build_method("lut", track, m)
    v = cheap["nonlinear_mps"]
    r = run_vehicle_constant_speed(m, track, meth, v, 3.0, 0.005)
    assert r.status == "complete", r.message
    d = r.data
    e = instability_of_run(d, m.vehicle, 1.0, cheap["frequency_Hz"])
    f0 = e["f0_Hz"]
    t = np.asarray(d["t_s"])
    _u, first = np.unique(t, return_index=True)
    keep = np.zeros(t.size, dtype=bool)
    keep[first] = True
    keep &= t >= 1.0
    dt = float(np.mean(np.diff(t[keep])))
    rms = []
    for i in range(1, len(m.vehicle.wheelset_x_m) + 1):
        sy = np.asarray(d[f"Y_{i}L_N"])[keep] - np.asarray(d[f"Y_{i}R_N"])[keep]
        spec = np.fft.rfft(sy)
        f = np.fft.rfftfreq(sy.size, dt)
        spec[(f < f0 - 2.0) | (f > f0 + 2.0)] = 0.0
        rms.append(float(np.sqrt(np.mean(np.fft.irfft(spec, sy.size) ** 2))))
    assert e["sumY_rms_max_N"] == pytest.approx(max(rms), rel=0.05), (e, rms)
