"""The constraint methods against the reference on Manchester vehicle 1: the leading wheelset's
lateral displacement, its lateral forces on the rails and its wheel loads, within the bands
stated in README.md (written before the numbers were seen; the single wheelset's bands)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from exurail.mbs.vehicle import simulate_vehicle
from exurail.modelfile import load_model
from exurail.outputs.assessment import filtfilt
from exurail.outputs.stats import against_reference
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[2] / "models" / "manchester_vehicle"
SETTINGS = ["speed_mps=30", "distance_m=60", "output_step_s=0.003"]
#: criteria (README): y's pre-divergence distance, Y's capture thresholds, Q's level
D_MIN_M = 20.0
NRMS_MAX, CORR_MIN = 0.5, 0.7
LEVEL_TOL = 0.02
LOWPASS_HZ = 20.0


@lru_cache(maxsize=None)
def run(profile, method):
    model = load_model(MODEL).set(SETTINGS)
    track = build_track(model, profile)
    r = simulate_vehicle(model, track, build_method(method, track, model),
                         vehicle_irregularities(model), profile, progress=False)
    assert r.status == "complete", f"{profile}/{method}: {r.message}"
    return r.data


def _lowpass(d, key):
    t = d["t_s"]
    return filtfilt("lowpass", (LOWPASS_HZ,), 1.0 / float(np.median(np.diff(t))), d[key])


def _series(d, side):
    """The leading wheelset's series in the names of :func:`against_reference`."""
    return {"x_m": d["x_m"], "y_m": d["y_1_m"], "yaw_rad": d["aoa_1_rad"],
            "Fy_left_N": _lowpass(d, f"Y_1{side}_N"), "N_left_N": d[f"Q_1{side}_N"]}


def comparison(profile, method):
    """Per side L/R: the statistics of :func:`against_reference` and the mean-Q ratio."""
    ref, m = run(profile, "reference"), run(profile, method)
    # (against_reference interpolates the method's series onto the reference's stations)
    out = {}
    for side in "LR":
        vs = against_reference(_series(ref, side), _series(m, side))
        vs["Q_mean_ratio"] = float(np.mean(m[f"Q_1{side}_N"]) / np.mean(ref[f"Q_1{side}_N"]))
        out[side] = vs
    return out


def verdict(profile, method):
    """The criteria's numbers and, per criterion (``y``, ``Y``, ``Q``), what fails (README)."""
    c = comparison(profile, method)
    L = c["L"]
    num = {"D_y_m": float(L["divergence_m"]["y_m"]), "band_y_mm": L["band"]["y_m"] * 1e3,
           "window_m": L["window_m"]}
    bad = {"y": [], "Y": [], "Q": []}
    if num["D_y_m"] < D_MIN_M:
        bad["y"].append(f"D_y {num['D_y_m']:.1f} m < {D_MIN_M:g} m")
    for s in "LR":
        w = c[s]["within"]["Fy_left_N"]
        num[f"Y_1{s}_nrms"], num[f"Y_1{s}_corr"] = w["normalised_rms_error"], w["correlation"]
        if not w["normalised_rms_error"] < NRMS_MAX:
            bad["Y"].append(f"Y_1{s} NRMS {w['normalised_rms_error']:.2f} >= {NRMS_MAX}")
        if not w["correlation"] >= CORR_MIN:
            bad["Y"].append(f"Y_1{s} correlation {w['correlation']:.2f} < {CORR_MIN}")
        num[f"Q_1{s}_mean_ratio"] = c[s]["Q_mean_ratio"]
        if not abs(c[s]["Q_mean_ratio"] - 1.0) < LEVEL_TOL:
            bad["Q"].append(f"mean Q_1{s} ratio {c[s]['Q_mean_ratio']:.4f}")
    return num, bad


CASES = [(p, m, k) for p in ("new", "worn") for m in ("lut", "expfit", "conicity")
         for k in ("y", "Y", "Q")]
#: the cases outside their band, with their numbers (measured 2026-12-16, README; remeasured
#: with the reference's shared penetration, refswap13); the bands were fixed before (README)
#: and not changed
XFAIL = {
    ("new", "lut", "Y"): "Y_1L NRMS 0.54, correlation 0.86; Y_1R NRMS 0.68 (0.77) in 60 m (the reported Y "
                         "is the applied one since ylin12: the z/roll constraint's reaction, README)",
    ("new", "expfit", "y"): "re-measured 2026-12-17 with the fit's flange branch (expflange): y_1 leaves its band (0.49 mm) after D_y = 2.0 m < 20 m (1.7 m with the fitted domain end, 58afc4e)",
    ("new", "expfit", "Y"): "re-measured 2026-12-17 with the fit's flange branch (expflange): Y_1L NRMS 0.85, correlation 0.59; Y_1R 1.08, 0.40 in 20 m (58afc4e: 0.90, 0.52; 1.14, 0.32)",
    ("new", "conicity", "y"): "y_1 leaves its band (0.49 mm) after D_y = 5.0 m < 20 m",
    ("new", "conicity", "Y"): "Y_1L NRMS 0.98, correlation 0.70; Y_1R 0.90, 0.65 in 20 m",
    ("worn", "expfit", "Y"): "re-measured 2026-12-17 with the fit's flange branch (expflange): Y_1L NRMS 1.48, Y_1R 1.62 (correlations 0.95, 0.94) in 49 m (58afc4e: 1.49, 1.62; 0.95, 0.93)",
}


@pytest.mark.parametrize("profile, method, criterion", [
    pytest.param(*c, marks=pytest.mark.xfail(strict=True, reason=XFAIL[c]))
    if c in XFAIL else c for c in CASES])
def test_the_method_follows_the_reference(profile, method, criterion):
    num, bad = verdict(profile, method)
    assert not bad[criterion], (f"{profile}/{method}: " + "; ".join(bad[criterion])
                                + f" ({num})")


if __name__ == "__main__":          # the measured values for README.md
    for p in ("new", "worn"):
        for m in ("lut", "expfit", "conicity"):
            num, bad = verdict(p, m)
            print(p, m, {k: round(float(v), 4) for k, v in num.items()}, bad, flush=True)
