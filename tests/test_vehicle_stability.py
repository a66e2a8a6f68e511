"""The vehicle's non-linear critical-speed search (exurail.scenarios.vehicle_stability) on
synthetic runs: the amplitude criterion, the bisection, the limit-cycle test, the null answers,
the hunting frequency and the EN 14363 evaluation of a run; the Polach 2005 creep slope."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import exurail.scenarios.vehicle_stability as vs
from exurail.errors import ExurailError
from exurail.modelfile import load_model
from pathlib import Path

VEHICLE = Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle"


def _fake(v_boundary, settle=0.006, grow_forever=False, leave=False):
    """Runs of a synthetic vehicle: below v_boundary the 5 mm disturbance decays at 1 1/s;
    above it the amplitude settles at ``settle`` (or keeps growing, or leaves the range)."""
    def run(model, track, method, speed, duration, y_d):
        t = np.arange(0.0, duration + 1e-9, 0.01)
        if speed < v_boundary:
            a = y_d * np.exp(-1.0 * t)
        elif grow_forever:
            a = y_d * np.exp(0.3 * t)
        else:
            s = settle(speed) if callable(settle) else settle
            a = s - (s - y_d) * np.exp(-6.0 * t)
        y = a * np.sin(2 * math.pi * 5.5 * t)
        status, msg = "complete", ""
        if leave and speed >= v_boundary:
            status, msg = "incomplete", "lateral position outside the table"
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = y
            d[f"Y_{i}L_N"] = 4e6 * y
            d[f"Y_{i}R_N"] = -4e6 * y
        return SimpleNamespace(data=d, status=status, message=msg)
    return run


@pytest.fixture
def model():
    return load_model(VEHICLE)


def test_bisection_finds_the_limit_cycle(monkeypatch, model):
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(71.3))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5)
    assert doc["nonlinear_mps"] == pytest.approx(71.3, abs=0.5)
    assert doc["nonlinear_mps"] >= 71.3
    assert "limit cycle persists" in doc["nonlinear_note"]
    assert len(doc["nonlinear_runs"]) <= 2 + math.ceil(math.log2(48.0 / 0.5))
    # ΣY = 8e6 y: r.m.s. of a 6 mm sine 8e6 * 0.006 / sqrt 2 = 33.9 kN > 23.2 kN: unstable
    top = max(doc["nonlinear_runs"], key=lambda r: r["speed_mps"])
    e = top["en14363"]
    assert e["limit_N"] == pytest.approx(0.5 * (10e3 + 2 * model.vehicle.static_wheel_load_N()
                                                / 3), rel=1e-9)
    assert e["f0_Hz"] == pytest.approx(5.5, abs=0.1)
    assert e["unstable"] and e["sumY_rms_max_N"] == pytest.approx(8e6 * 0.006 / math.sqrt(2),
                                                                  rel=0.05)
    low = min(doc["nonlinear_runs"], key=lambda r: r["speed_mps"])
    # the bracket's bottom, 40 m/s: 2 s x 40 m/s = 80 m evaluated, shorter than EN 14363's
    # 100 m window: not judged (review of 2026-12-16)
    assert low["outcome"] == "decays" and "unstable" not in low["en14363"]
    assert low["en14363"]["not_evaluated"].startswith("section < 100 m")
    # a decayed run whose last window still has 0.5 mm (5 mm e^-2 = 0.68 mm): its own spectrum
    assert low["amplitude_m"] >= 0.0005
    assert low["en14363"]["f0_Hz"] == pytest.approx(5.5, abs=0.1)
    assert doc["en14363_unstable_from_mps"] == pytest.approx(doc["nonlinear_mps"])


def test_growth_and_range_are_no_limit_cycle(monkeypatch, model):
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(71.3, grow_forever=True))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False)
    assert doc["nonlinear_mps"] is None and "not bounded" in doc["nonlinear_note"]
    assert (doc["nonlinear_runs"][-1]["duration_s"]
            == 2 ** vs.CONFIRM_REPEATS * vs.VEHICLE_DURATION_S)
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(71.3, leave=True))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False)
    assert doc["nonlinear_mps"] is None and "outside the table" in doc["nonlinear_note"]
    # the runs that stopped early are named as not evaluated by EN 14363 (review 2026-12-16)
    # (since the f0 fix of the second 2026-12-16 review every run here is evaluated: the
    # decayed ones still oscillate at >= 0.5 mm and get their own spectrum's f0)
    assert {r["speed_mps"] for r in doc["en14363_not_evaluated"]} == {
        r["speed_mps"] for r in doc["nonlinear_runs"] if "unstable" not in r["en14363"]}
    import json
    json.dumps(doc, allow_nan=False)            # no NaN in the --json document
    assert doc["nonlinear_boundary_mps"] == pytest.approx(71.3, abs=0.5)


def test_no_bracket(monkeypatch, model):
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(500.0))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False)
    assert doc["nonlinear_mps"] is None and "decays at 88.000 m/s" in doc["nonlinear_note"]
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(1.0))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False)
    assert doc["nonlinear_mps"] is None and "does not decay" in doc["nonlinear_note"]
    doc = vs.vehicle_nonlinear_critical_speed(model, None, None, None, progress=False)
    assert "no bracket" in doc["nonlinear_note"]
    with pytest.raises(ExurailError):
        vs.vehicle_nonlinear_critical_speed(model, None, None, 80.0, y_d=0.02)
    with pytest.raises(ExurailError):
        vs.vehicle_nonlinear_critical_speed(model, None, None, 80.0, v_range=(50, 40))


def test_classify_small_and_decaying_amplitudes():
    t = np.arange(0, 3.0, 0.01)
    y = 0.004 * np.sin(2 * math.pi * 5 * t)
    assert vs.classify(t, [y], True, 1.0, 0.005)[0] == "persists"
    assert vs.classify(t, [0.1 * y], True, 1.0, 0.005)[0] == "decays"      # 0.4 mm < 0.5 mm
    assert vs.classify(t, [y * np.exp(-0.2 * t)], True, 1.0, 0.005)[0] == "decays"
    assert vs.classify(t, [y], False, 1.0, 0.005)[0] == "left range"


def test_polach_creep_slope(model):
    assert vs.polach_creep_slope(model) == 1.0
    assert vs.polach_creep_slope(model.set(["polach=dry"])) == pytest.approx(0.7)
    assert vs.polach_creep_slope(model.set(["polach=wet"])) == pytest.approx(0.2)


def test_en14363_bisection(monkeypatch, model):
    """The limit cycle grows with speed, 1 mm at the boundary + 0.2 mm per m/s; ΣY = 8e6 y has
    an r.m.s. 8e6 A / sqrt 2 above the 23.2 kN limit from A = 4.10 mm, 15.5 m/s above it."""
    lim = 0.5 * (10e3 + 2 * model.vehicle.static_wheel_load_N() / 3)
    a_crit = lim * math.sqrt(2) / 8e6
    v_en = 50.0 + (a_crit - 0.001) / 0.0002
    monkeypatch.setattr(vs, "run_vehicle_constant_speed",
                        _fake(50.0, settle=lambda v: 0.001 + 0.0002 * (v - 50.0)))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                              progress=False, en14363_tolerance=0.5,
                                              v_range=(40.0, 80.0))
    assert doc["nonlinear_mps"] == pytest.approx(50.0, abs=0.5)
    lo, hi = doc["en14363_bracket_mps"]
    assert hi - lo <= 0.5 and lo <= v_en + 0.2 and hi >= v_en - 0.2
    assert doc["en14363_unstable_from_mps"] == hi
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                              progress=False, v_range=(40.0, 80.0))
    assert "upper bound" in doc["en14363_note"] and doc["en14363_unstable_from_mps"] == 80.0


def test_en14363_with_a_repeated_last_time(model):
    """A run's last row may repeat the time of the one before: still evaluated."""
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    t = np.append(t, t[-1])
    y = 0.006 * np.sin(2 * math.pi * 5.5 * t)
    d = {"t_s": t, "x_m": 80.0 * t}
    for i in range(1, 5):
        d[f"y_{i}_m"] = y
        d[f"Y_{i}L_N"] = 4e6 * y
        d[f"Y_{i}R_N"] = -4e6 * y
    e = vs.instability_of_run(d, model.vehicle, 1.0, 5.5)
    assert "not_evaluated" not in e and e["unstable"]


def test_a_slowly_decaying_run_is_no_limit_cycle():
    """The 2026-12-16 review: a run losing 3.5 % a second (the first criterion's new_lut
    'limit cycle', last / previous window 0.965) decays; one losing 1 % a second persists
    (inside ln 0.98 per second), a settled one is bounded, a growing one is not."""
    t = np.arange(0, 3.0 + 1e-9, 0.005)
    y = 0.002 * np.sin(2 * math.pi * 6.8 * t)
    kind, a_last, a_prev, _b, rate = vs.classify(t, [y * np.exp(math.log(0.965) * t)], True,
                                                 1.0, 0.005)
    assert kind == "decays" and rate == pytest.approx(math.log(0.965), abs=0.01)
    kind, *_r, bounded, rate = vs.classify(t, [y * np.exp(math.log(0.99) * t)], True, 1.0, 0.005)
    assert kind == "persists" and bounded
    kind, *_r, bounded, rate = vs.classify(t, [y * np.exp(0.3 * t)], True, 1.0, 0.005)
    assert kind == "persists" and not bounded
    # six seconds: the rate fitted over five windows
    t6 = np.arange(0, 6.0 + 1e-9, 0.005)
    tc, amps = vs.envelope(t6, [0.002 * np.exp(-0.05 * t6) * np.sin(2 * math.pi * 6.8 * t6)], 1.0)
    assert len(amps) == 5 and vs.growth_rate(tc, amps) == pytest.approx(-0.05, abs=0.005)


def test_a_boundary_run_that_decays_when_longer_moves_the_boundary(monkeypatch, model):
    """Between 71.3 and 74 m/s the synthetic vehicle decays at 1 % a second for 3 s and then
    at 0.5 1/s: the 3 s runs persist, their 6 s repeat decays, the boundary moves above."""
    base = _fake(74.0)

    def run(model_, track, method, speed, duration, y_d):
        if not (71.3 <= speed < 74.0):
            return base(model_, track, method, speed, duration, y_d)
        t = np.arange(0.0, duration + 1e-9, 0.01)
        a = y_d * np.where(t <= 3.0, np.exp(-0.01 * t), math.exp(-0.03) * np.exp(-0.5 * (t - 3)))
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = a * np.sin(2 * math.pi * 5.5 * t)
            d[f"Y_{i}L_N"] = 4e6 * d[f"y_{i}_m"]
            d[f"Y_{i}R_N"] = -4e6 * d[f"y_{i}_m"]
        return SimpleNamespace(data=d, status="complete", message="")
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", run)
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5)
    assert doc["nonlinear_mps"] is not None and 74.0 <= doc["nonlinear_mps"] <= 74.6


@pytest.mark.parametrize("cond", ["dry", "wet"])
def test_polach_2005_linear_coefficients_match_the_kernel(model, cond):
    """The linear vehicle's Polach 2005 coefficients (k f11, k f22, f23) against a finite
    difference of exurail.mechanics.polach's law at small creepage, spin included (the review
    of 2026-12-16: f23 was scaled by (k_A + k_S)/2 too; red with that)."""
    from exurail.mechanics.kalker import creep_coefficients
    from exurail.mechanics.polach import polach_2005
    sc = vs.polach_creep_scales(model.set([f"polach={cond}"]))
    q, a, b, nu, g = 55e3, 6.5e-3, 4.5e-3, 0.3, 8.077e10
    c11, c22, c23 = creep_coefficients(a, b, nu)
    h = 1e-7

    def force(sx, sy, phi):
        fx, fy = polach_2005(sx, sy, phi, q, a, b, 0.0, condition=cond, shear_modulus=g,
                             poisson=nu)
        return float(np.asarray(fx).ravel()[0]), float(np.asarray(fy).ravel()[0])
    assert -force(h, 0.0, 0.0)[0] / h == pytest.approx(sc["f11"] * g * a * b * c11, rel=1e-3)
    assert -force(0.0, h, 0.0)[1] / h == pytest.approx(sc["f22"] * g * a * b * c22, rel=1e-3)
    phi = h / a
    assert -force(0.0, 0.0, phi)[1] / phi == pytest.approx(sc["f23"] * g * (a * b) ** 1.5 * c23,
                                                           rel=1e-3)


def test_a_spectral_peak_at_the_band_floor_is_not_evaluated(model):
    """A 1.8 Hz oscillation (below the 2.5 Hz floor of the f0 search): the search would
    return its floor; the run's EN 14363 is not evaluated, with the reason (review 2026-12-16)."""
    t = np.arange(0.0, 3.0 + 1e-9, 0.005)
    f, at_floor = vs.spectral_peak(t, 0.004 * np.sin(2 * math.pi * 1.8 * t))
    assert at_floor and f == pytest.approx(vs.F0_BAND_HZ[0], abs=0.1)
    f, at_floor = vs.spectral_peak(t, 0.004 * np.sin(2 * math.pi * 5.5 * t))
    assert f == pytest.approx(5.5, abs=0.1) and not at_floor
    d = {"t_s": t, "x_m": 60.0 * t}
    for i in range(1, 5):
        d[f"y_{i}_m"] = 0.004 * np.sin(2 * math.pi * 1.8 * t)
        d[f"Y_{i}L_N"] = 4e6 * d[f"y_{i}_m"]
        d[f"Y_{i}R_N"] = -4e6 * d[f"y_{i}_m"]
    e = vs.instability_of_run(d, model.vehicle, 1.0, 5.0)
    assert "unstable" not in e and "floor" in e["not_evaluated"]
    assert "f0 > 2 Hz" in e["not_evaluated"]


def test_a_run_converging_onto_a_limit_cycle_from_above_persists(monkeypatch, model):
    """Above 71.3 m/s the 5 mm disturbance shrinks slowly onto a 1.2 mm limit cycle (the CI
    case at 63 m/s: -2.3 % a second over 3 s): repeated longer, it persists (not 'decays')."""
    def run(model_, track, method, speed, duration, y_d):
        t = np.arange(0.0, duration + 1e-9, 0.01)
        a = (1.2e-3 + (y_d - 1.2e-3) * np.exp(-0.8 * t) if speed >= 71.3
             else y_d * np.exp(-1.0 * t))
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = a * np.sin(2 * math.pi * 5.5 * t)
            d[f"Y_{i}L_N"] = 4e6 * d[f"y_{i}_m"]
            d[f"Y_{i}R_N"] = -4e6 * d[f"y_{i}_m"]
        return SimpleNamespace(data=d, status="complete", message="")
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", run)
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5)
    assert doc["nonlinear_mps"] == pytest.approx(71.3, abs=0.5) and doc["nonlinear_mps"] >= 71.3


def test_en14363_bisection_on_longer_runs(monkeypatch, model):
    """en14363_duration: the EN 14363 bisection runs its own, longer runs. Synthetic: the limit
    cycle of 1 mm + 0.2 mm per m/s above 50 m/s settles at once, but ΣY = 8e6 y (1 - 0.6
    exp(-t / 2.5 s)) builds up slowly, so a 3 s run's r.m.s. is ~25 % short of the settled one
    and its EN 14363 speed lies ~7 m/s too high; 10 s runs see the settled ΣY: unstable from
    about v_en (A = 4.10 mm). Red without the option (or with the short runs' bracket)."""
    lim = 0.5 * (10e3 + 2 * model.vehicle.static_wheel_load_N() / 3)
    fake = _fake(50.0, settle=lambda v: 0.001 + 0.0002 * (v - 50.0))

    def run(model_, track, method, speed, duration, y_d):
        r = fake(model_, track, method, speed, duration, y_d)
        g = 1.0 - 0.6 * np.exp(-r.data["t_s"] / 2.5)
        for i in range(1, 5):
            r.data[f"Y_{i}L_N"] = r.data[f"Y_{i}L_N"] * g
            r.data[f"Y_{i}R_N"] = r.data[f"Y_{i}R_N"] * g
        return r
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", run)
    kw = dict(progress=False, en14363_tolerance=0.5, v_range=(40.0, 90.0))
    v_settled = 50.0 + (lim * math.sqrt(2) / 8e6 - 0.001) / 0.0002      # g = 1
    v_10s = 50.0 + (lim * math.sqrt(2) / 8e6 / 0.98 - 0.001) / 0.0002   # g >= 0.98 after 8 s
    short = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                                **kw)
    assert short["en14363_unstable_from_mps"] > v_10s + 3.0    # the 3 s runs' verdict is late
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                              en14363_duration=10.0, **kw)
    lo, hi = doc["en14363_bracket_mps"]
    assert doc["en14363_unstable_from_mps"] == hi and hi - lo <= 0.5
    assert v_settled - 0.3 <= hi and lo <= v_10s + 0.3
    assert doc["en14363_short_unstable_from_mps"] == short["en14363_unstable_from_mps"]
    assert doc["en14363_duration_s"] == 10.0 and "10 s runs" in doc["en14363_note"]
    # the bracket's two runs are 10 s long; their independent 100 m windows: >= 5, showing
    # the synthetic build-up of ΣY (rising, 3 % a window or less at the end)
    for v in (lo, hi):
        r = next(q for q in doc["nonlinear_runs"] if q["speed_mps"] == v
                 and q["duration_s"] == 10.0)
        w = r["en14363"]["sumY_rms_windows_N"]
        assert len(w) >= 5 and all(b > a for a, b in zip(w, w[1:]))
        assert w[0] < 0.8 * w[-1] and w[-1] < 1.03 * w[-2]
    with pytest.raises(ExurailError, match="en14363_duration"):
        vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                            progress=False, en14363_duration=10.0)
    with pytest.raises(ExurailError, match="three"):
        vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                            en14363_duration=2.0, **kw)


def test_default_bracket_spans_both_linear_speeds():
    """With a Polach 2005 set the bracket starts at half the lower linear critical speed."""
    assert vs.default_bracket(80.0) == pytest.approx((40.0, 88.0))
    assert vs.default_bracket(83.4, 35.2) == pytest.approx((17.6, 91.74))
    assert vs.default_bracket(None, None) is None


def test_the_wet_search_brackets_the_polach_2005_linear_speed(monkeypatch, model):
    """Worn S1002, Polach 2005 wet: the default bracket of the non-linear search reaches below
    the 2005 law's linear critical speed (35.22 m/s), not only below half Kalker's (41.70 m/s:
    the search stopped there with null; wet_study of validation/vehicle_critical_speed)."""
    from exurail.scenarios.run import build_method, build_track
    m = model.set(["polach=wet"])
    track = build_track(m, "worn")
    method = build_method("lut", track, m)
    seen = {}

    def search(model_, track_, method_, linear_mps, **kw):
        seen.update(kw, linear_mps=linear_mps)
        return {"nonlinear_mps": None, "nonlinear_note": "not run"}
    monkeypatch.setattr(vs, "vehicle_nonlinear_critical_speed", search)
    doc = vs.vehicle_critical_speed(m, track, method, 0.003, progress=False)
    lo, hi = seen["v_range"]
    assert lo == pytest.approx(0.5 * doc["linear_polach2005_mps"])
    assert lo < doc["linear_polach2005_mps"] < doc["linear_mps"] < hi
    # the EN 14363 f0 fallback of a decayed run: the 2005 law's linear frequency, not Kalker's
    # (review 2026-12-16; red with linear_frequency = frequency_Hz)
    assert seen["linear_frequency"] == doc["linear_polach2005_frequency_Hz"]
    assert doc["linear_polach2005_frequency_Hz"] != doc["frequency_Hz"]
    # the wheelset document's keys (review 2026-12-16): the curve over A = 1 ... 5 mm with the
    # linear vehicle's critical speed per lambda_e(A), and eigenvalues_over_speed (alias of
    # modes_over_speed, with the eigenvalue pairs)
    c = doc["conicity_curve"]
    assert [e["amplitude_m"] for e in c] == pytest.approx([1e-3 + 5e-4 * i for i in range(9)])
    at3 = next(e for e in c if abs(e["amplitude_m"] - 0.003) < 1e-12)
    assert at3["linear_mps"] == pytest.approx(doc["linear_mps"], rel=1e-6)
    assert at3["conicity"] == pytest.approx(doc["linear_model"]["conicity"], rel=1e-12)
    assert len({round(e["linear_mps"], 3) for e in c}) > 3       # it varies with lambda_e(A)
    ev = doc["eigenvalues_over_speed"]
    assert [e["speed_mps"] for e in ev] == [e["speed_mps"] for e in doc["modes_over_speed"]]
    assert ev[0]["eigenvalues_1ps"][0] == [ev[0]["modes"][0]["real_1ps"],
                                           ev[0]["modes"][0]["imag_1ps"]]



def _slow_settling(v_slow, v_fast, settle=0.0011, tau=4.0):
    """Below v_slow the disturbance decays at 1 1/s; from v_slow to v_fast it shrinks onto a
    ``settle`` cycle with time constant ``tau`` (still losing > 2 % a second at 12 s, settled
    by 24 s, like worn S1002's LUT run at 76.88 m/s); from v_fast it settles at once."""
    def run(model, track, method, speed, duration, y_d):
        t = np.arange(0.0, duration + 1e-9, 0.01)
        if speed < v_slow:
            a = y_d * np.exp(-1.0 * t)
        else:
            k = 1.0 / tau if speed < v_fast else 6.0
            a = settle + (y_d - settle) * np.exp(-k * t)
        y = a * np.sin(2 * math.pi * 3.5 * t)
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = y
            d[f"Y_{i}L_N"] = 4e6 * y
            d[f"Y_{i}R_N"] = -4e6 * y
        return SimpleNamespace(data=d, status="complete", message="")
    return run


def test_the_repeat_limit_is_a_parameter(monkeypatch, model):
    """``max_run_s``: with the default limit (12 s from 3 s runs) a speed whose run settles onto
    its cycle only after ~12 s counts as decaying (the boundary lands at v_fast, 70 m/s); runs
    allowed up to 48 s find the cycle there (the boundary at v_slow, 60 m/s). Red without the
    parameter (the worn-S1002 LUT boundary: 77.27 m/s with 12 s, 76.68 m/s with 96 s runs)."""
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _slow_settling(60.0, 70.0))
    kw = dict(progress=False, linear_frequency=3.5, v_range=(40.0, 80.0))
    cheap = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                                **kw)
    assert cheap["nonlinear_mps"] == pytest.approx(70.0, abs=0.5)
    assert max(r["duration_s"] for r in cheap["nonlinear_runs"]
               if r["speed_mps"] < 70.0) == 12.0
    assert cheap["nonlinear_max_run_s"] is None
    long = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                               max_run_s=48.0, **kw)
    assert long["nonlinear_mps"] == pytest.approx(60.0, abs=0.5)
    assert max(r["duration_s"] for r in long["nonlinear_runs"]) == 48.0
    assert long["nonlinear_max_run_s"] == 48.0 and "at most 48 s" in long["nonlinear_criterion"]
    with pytest.raises(ExurailError, match="max_run_s"):
        vs.vehicle_nonlinear_critical_speed(model, None, None, 70.0, max_run_s=2.0, **kw)


def _runs_at(f_hz, a_of_t):
    """synthetic runs: every wheelset oscillates at f_hz with the amplitude a_of_t(t, speed)"""
    def run(model_, track, method, speed, duration, y_d):
        t = np.arange(0.0, duration + 1e-9, 0.005)
        y = a_of_t(t, speed) * np.sin(2 * math.pi * f_hz * t)
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = y
            d[f"Y_{i}L_N"] = 4e6 * y
            d[f"Y_{i}R_N"] = -4e6 * y
        return SimpleNamespace(data=d, status="complete", message="")
    return run


def test_a_growing_boundary_run_is_not_a_settled_limit_cycle(monkeypatch, model):
    """The review of 2026-12-16: worn_lut_wet at 17.61 m/s grew 0.775 -> 0.891 mm in 12 s
    (r = +0.094 1/s) and was called a settled limit cycle (the old band let a run grow by up to
    10 % a window). Above 71.3 m/s the synthetic run grows by 9 % a second for ever: the
    boundary still persists for the bisection, but nonlinear_mps is null, not_settled, and the
    note calls it growing (red on the old band: nonlinear_mps 71.3, 'limit cycle persists')."""
    r = math.log(1.09)
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _runs_at(
        5.5, lambda t, v: 0.0008 * np.exp(r * t) if v >= 71.3 else 0.005 * np.exp(-1.0 * t)))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False)
    assert doc["nonlinear_mps"] is None and doc["nonlinear_null_reason"] == "not_settled"
    assert doc["nonlinear_boundary_mps"] == pytest.approx(71.3, abs=0.5)
    assert "growing" in doc["nonlinear_note"] and "limit cycle persists" not in doc["nonlinear_note"]
    # a run growing 1.5 % a second is settled (inside ln 1.02)
    t = np.arange(0, 6.0 + 1e-9, 0.005)
    y = 0.001 * np.exp(math.log(1.015) * t) * np.sin(2 * math.pi * 5.5 * t)
    assert vs.classify(t, [y], True, 1.0, 0.005)[3]
    y = 0.001 * np.exp(math.log(1.03) * t) * np.sin(2 * math.pi * 5.5 * t)
    kind, *_r, bounded, rate = vs.classify(t, [y], True, 1.0, 0.005)
    assert kind == "persists" and not bounded


def test_the_rate_is_fitted_over_the_second_half_of_a_long_run():
    """A 12 s run on a settled cycle with a +-2.5 % window-to-window scatter of its amplitude
    whose last three windows happen to fall by 2.5 % a second: fitted over the run's second
    half (6 windows) it is settled; over the last 3 windows (the former fit) it is not
    (review 2026-12-16)."""
    assert [vs.rate_windows(n) for n in (2, 5, 11, 23)] == [2, 3, 6, 12]
    t = np.arange(0, 12.0 + 1e-9, 0.005)
    # window amplitudes (windows 1-2 ... 11-12 s): alternating scatter, a falling end
    w = 1.2e-3 * np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.98, 1.025, 1.0, 1.025, 1.0, 0.975])
    a = w[np.clip(np.floor(t).astype(int) - 1, 0, 10)]
    y = a * np.sin(2 * math.pi * 5.5 * t)
    tc, amps = vs.envelope(t, [y], 1.0)
    assert amps == pytest.approx(w, rel=2e-3)
    assert vs.growth_rate(tc[-3:], amps[-3:]) < -math.log(1.02)     # the former fit
    kind, *_r, bounded, rate = vs.classify(t, [y], True, 1.0, 0.005)
    assert kind == "persists" and bounded and abs(rate) < 0.01


def test_a_decayed_run_still_oscillating_gets_its_own_f0(monkeypatch, model):
    """The review of 2026-12-16: runs judged 'decays' still oscillating at 1.4-2.3 mm at 2.8 Hz
    got Kalker's linear frequency as EN 14363 f0. A run decaying 5 % a second at 2 mm, 2.8 Hz:
    f0 from its spectrum (red on the old code: the fallback 8.5 Hz); one decayed below 0.5 mm:
    the fallback."""
    for a0, f0 in ((0.002, pytest.approx(2.8, abs=0.15)), (0.0003, 8.5)):
        monkeypatch.setattr(vs, "run_vehicle_constant_speed", _runs_at(
            2.8, lambda t, v: a0 * np.exp(-0.05 * t)))
        doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                                  progress=False, linear_frequency=8.5,
                                                  v_range=(50.0, 70.0))
        assert doc["nonlinear_null_reason"] == "above_bracket"
        assert doc["nonlinear_runs"]
        for r in doc["nonlinear_runs"]:
            assert r["outcome"] == "decays" and (r["amplitude_m"] >= 0.0005) == (a0 > 0.001)
            assert r["en14363"]["f0_Hz"] == f0


def test_the_null_reasons(monkeypatch, model):
    """nonlinear_null_reason and nonlinear_upper_bound_mps (review 2026-12-16): persisting at
    the bracket's bottom gives below_bracket with V_c <= that speed; decaying at the top
    above_bracket; a boundary run leaving the range no_limit_cycle; a solver failure
    run_failed; a limit cycle None."""
    kw = dict(progress=False, v_range=(40.0, 88.0))
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(1.0))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0, **kw)
    assert doc["nonlinear_null_reason"] == "below_bracket"
    assert doc["nonlinear_upper_bound_mps"] == 40.0 and "V_c <= 40.000" in doc["nonlinear_note"]
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(500.0))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0, **kw)
    assert doc["nonlinear_null_reason"] == "above_bracket" and "nonlinear_upper_bound_mps" not in doc
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(71.3, leave=True))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0, **kw)
    assert doc["nonlinear_null_reason"] == "no_limit_cycle"
    base = _fake(71.3)

    def crash(model_, track, method, speed, duration, y_d):
        r = base(model_, track, method, speed, duration, y_d)
        if speed >= 71.3:
            r.status, r.message = "incomplete", "solver failure near t = 1.2 s: ValueError: x"
        return r
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", crash)
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0, **kw)
    assert doc["nonlinear_null_reason"] == "run_failed"
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(71.3))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0, **kw)
    assert doc["nonlinear_mps"] is not None and doc["nonlinear_null_reason"] is None
    doc = vs.vehicle_nonlinear_critical_speed(model, None, None, None, progress=False)
    assert doc["nonlinear_null_reason"] == "no_bracket"


def test_en14363_bisection_stops_at_a_run_it_cannot_evaluate(monkeypatch, model):
    """The EN 14363 bisection (on the critical-speed runs) whose midpoint run stops before EN
    14363 can judge it (here before t = 1 s, the end of the transient: "fewer than 16 samples
    after t = 1 s") keeps its bracket and stops, instead of running the same midpoint again
    until ``max_runs`` (regeneration of 2026-12-16: worn S1002, LUT, 85.48 m/s run 30 times).
    Synthetic: the cycle of ``test_en14363_bisection`` (unstable from ~65.5 m/s), runs at 68-75
    m/s stop at 0.9 s."""
    fake = _fake(50.0, settle=lambda v: 0.001 + 0.0002 * (v - 50.0))

    def run(model_, track, method, speed, duration, y_d):
        r = fake(model_, track, method, speed, duration, y_d)
        if 68.0 <= speed <= 75.0:
            keep = r.data["t_s"] <= 0.9 + 1e-9
            r.data = {k: v[keep] for k, v in r.data.items()}
            r.status, r.message = "incomplete", "the run stopped at t = 0.9 s (synthetic)"
        return r
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", run)
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 70.0,
                                              progress=False, en14363_tolerance=0.5,
                                              v_range=(40.0, 80.0))
    n70 = [r for r in doc["nonlinear_runs"] if r["speed_mps"] == 70.0]
    assert len(n70) == 1 and n70[0]["en14363"].get("unstable") is None
    lo, hi = doc["en14363_bracket_mps"]
    assert hi == 80.0 and lo < 65.5 and doc["en14363_unstable_from_mps"] == 80.0
    assert any(x["speed_mps"] == 70.0 for x in doc["en14363_not_evaluated"])


def test_a_run_shorter_than_100_m_is_not_judged_by_en14363(monkeypatch, model):
    """The evaluated part of a 3 s run at 30 m/s is 60 m, shorter than EN 14363's 100 m window:
    not evaluated, reason 'section < 100 m', listed in en14363_not_evaluated and not fed into
    en14363_unstable_from_mps (review of 2026-12-16: judged on one r.m.s. over the 60 m)."""
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    y = 0.006 * np.sin(2 * math.pi * 5.5 * t)
    d = {"t_s": t, "x_m": 30.0 * t}
    for i in range(1, 5):
        d[f"y_{i}_m"] = y
        d[f"Y_{i}L_N"] = 4e6 * y
        d[f"Y_{i}R_N"] = -4e6 * y
    e = vs.instability_of_run(d, model.vehicle, 1.0, 5.5)
    assert "unstable" not in e and e["not_evaluated"].startswith("section < 100 m")
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _fake(35.0))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 40.0,
                                              progress=False, linear_frequency=5.5,
                                              v_range=(20.0, 60.0))
    short = [r for r in doc["nonlinear_runs"] if r["speed_mps"] * 2.0 < 100.0]
    assert short and all("unstable" not in r["en14363"] for r in short)
    listed = {q["speed_mps"] for q in doc["en14363_not_evaluated"]
              if q["reason"].startswith("section < 100 m")}
    assert {r["speed_mps"] for r in short} <= listed
    assert doc["en14363_unstable_from_mps"] is None or doc["en14363_unstable_from_mps"] >= 50.0


def _runs_from(f_hz, a_of):
    """synthetic runs whose amplitude depends on the disturbance: a_of(t, speed, y_d)"""
    def run(model_, track, method, speed, duration, y_d):
        t = np.arange(0.0, duration + 1e-9, 0.005)
        y = a_of(t, speed, y_d) * np.sin(2 * math.pi * f_hz * t)
        d = {"t_s": t, "x_m": speed * t}
        for i in range(1, 5):
            d[f"y_{i}_m"] = y
            d[f"Y_{i}L_N"] = 4e6 * y
            d[f"Y_{i}R_N"] = -4e6 * y
        return SimpleNamespace(data=d, status="complete", message="")
    return run


def test_a_slowly_growing_settled_run_is_not_confirmed(monkeypatch, model):
    """The review of 2026-12-16 (the restrained soft-spring wheelset: +0.61 %/s, called a limit
    cycle): above 71.3 m/s the oscillation grows by 0.6 % a second from wherever it starts,
    inside the settled band (|r| <= ln 1.02). The limit-cycle test, the same speed from half the
    disturbance as long as the boundary run, ends at half the amplitude: null, not_confirmed,
    recorded in nonlinear_confirmation (red on the old code: 'limit cycle persists'). A true
    cycle (the amplitude forgets the disturbance) is confirmed."""
    r = math.log(1.006)
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _runs_from(
        5.5, lambda t, v, y0: y0 * np.exp(r * t) if v >= 71.3 else y0 * np.exp(-1.0 * t)))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5)
    assert doc["nonlinear_mps"] is None and doc["nonlinear_null_reason"] == "not_confirmed"
    assert doc["nonlinear_boundary_mps"] == pytest.approx(71.3, abs=0.5)
    c = doc["nonlinear_confirmation"]
    assert c["y_d_m"] == 0.0025 and not c["agrees"]
    hi_run = [q for q in doc["nonlinear_runs"] if q["speed_mps"] == c["speed_mps"]][-1]
    assert c["duration_s"] == hi_run["duration_s"]
    assert c["amplitude_m"] == pytest.approx(0.5 * hi_run["amplitude_m"], rel=1e-6)
    assert "no confirmed limit cycle" in doc["nonlinear_note"]
    assert all(q["speed_mps"] != c["speed_mps"] or q["duration_s"] != c["duration_s"]
               or q["amplitude_m"] != c["amplitude_m"] for q in doc["nonlinear_runs"])
    # the same with a cycle of 1.5 mm reached from any disturbance: confirmed
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _runs_from(
        5.5, lambda t, v, y0: (1.5e-3 + (y0 - 1.5e-3) * np.exp(-3.0 * t)) if v >= 71.3
        else y0 * np.exp(-1.0 * t)))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5)
    assert doc["nonlinear_mps"] == pytest.approx(71.3, abs=0.5)
    assert doc["nonlinear_confirmation"]["agrees"] and doc["nonlinear_null_reason"] is None
    # on an existing result (study.py --confirm): the speed, the run length, the amplitude
    c = vs.confirm_vehicle_limit_cycle(model, None, None, doc["nonlinear_mps"], 12.0, 1.5e-3)
    assert c["agrees"] and c["y_d_m"] == 0.0025 and c["duration_s"] == 12.0
    c = vs.confirm_vehicle_limit_cycle(model, None, None, doc["nonlinear_mps"], 12.0, 2.0e-3)
    assert not c["agrees"]                          # 1.5 mm is not within 10 % of 2 mm
    c = vs.confirm_vehicle_limit_cycle(model, None, None, doc["nonlinear_mps"], 12.0)
    assert c["agrees"] and c["reference_amplitude_m"] == pytest.approx(1.5e-3, rel=1e-3)


def test_an_envelope_decaying_as_t_to_the_minus_half_is_not_confirmed(monkeypatch, model):
    """Review of 2026-12-16 (worn_reference: 2.29 / 1.63 / 1.16 / 0.825 / 0.576 mm at 3-48 s,
    A ~ t^-1/2 at a Hopf point, which forgets its start): above 71.3 m/s the amplitude is
    5 mm sqrt(1 s / t) from any disturbance (0.72 mm at 48 s). The two runs agree, and the 48 s run is inside the
    settled band (-1 %/s), but the envelope loses 29 % a doubling: the limit-cycle test's
    level-off condition (CONFIRM_LEVEL_OFF) says not confirmed (red without it)."""
    monkeypatch.setattr(vs, "run_vehicle_constant_speed", _runs_from(
        5.5, lambda t, v, y0: 5e-3 * np.sqrt(1.0 / np.maximum(t, 1.0)) if v >= 71.3
        else y0 * np.exp(-1.0 * t)))
    doc = vs.vehicle_nonlinear_critical_speed(model, None, SimpleNamespace(name="fake"), 80.0,
                                              progress=False, linear_frequency=5.5,
                                              max_run_s=48.0)
    c = doc["nonlinear_confirmation"]
    assert c["half_amplitude_m"] is not None and not c["levels_off"] and not c["agrees"]
    assert abs(c["amplitude_m"] - c["reference_amplitude_m"]) <= 0.1 * c["reference_amplitude_m"]
    assert doc["nonlinear_mps"] is None and doc["nonlinear_null_reason"] == "not_confirmed"
