"""Criteria L1 and L2 of ``integration = linear_implicit`` (CRITERIA.md, written before the runs)
against ``integration = newton``; writes ``study.json`` beside this file.

L1: new S1002, no irregularities, y0 = 3 mm, 40 m at 5 m/s; per method the y(t) difference from
``newton`` at h = 0.75 ms (RMS over the run, over the RMS of that reference's y) of
``linear_implicit`` at h = 3 ms against ``newton`` at h = 3 ms: holds where it is at most
``max(2 x newton's, 0.02)``. L2: the default scenario (150 m, 5 m/s, default irregularities),
new and worn: ``linear_implicit`` completes where ``newton`` does, y RMS within 5 % and the mean of
``N_left_N + N2_left_N`` within 0.5 % of ``newton``'s. V1: the Manchester vehicle, 30 m/s,
default irregularities, 200 m, new and worn: completes where ``newton`` does, y_1 RMS within
5 %, Y_1L RMS within 10 %, Q_1L mean within 0.5 %.

    PYTHONPATH=. python validation/linear_implicit/linear_implicit_study.py [--only L1|L2|V1]

About a minute of CPU with the numba cache warm (progress on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from exurail.mbs.simulate import simulate
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for

HERE = Path(__file__).resolve().parent
METHODS = ("lut", "expfit", "conicity")
#: L1's floor and factor, L2's tolerances (CRITERIA.md)
L1_FLOOR, L1_FACTOR = 0.02, 2.0
L2_Y_RMS, L2_N_MEAN = 0.05, 0.005
V1_Y_RMS, V1_YL_RMS, V1_Q_MEAN = 0.05, 0.10, 0.005
VEHICLE = HERE.parents[1] / "models" / "manchester_vehicle"


def _run(model, meth, prof):
    track = build_track(model, prof)
    return simulate(model, track, build_method(meth, track, model), irregularities_for(model),
                    prof, progress=False)


def smooth_errors(meth: str) -> dict:
    """L1 for one method: the two relative y errors and the verdict."""
    base = load_model().set(["irregularities=none", "y0_m=0.003", "distance_m=40",
                             "output_step_s=0.003"])
    ref = _run(base.set(["step_s=0.00075"]), meth, "new")
    runs = {"newton_3ms": _run(base, meth, "new"),
            "linear_implicit_3ms": _run(base.set(["integration=linear_implicit"]), meth, "new")}
    t, yr = ref.data["t_s"], ref.data["y_m"]
    res = {"statuses": {"newton_0.75ms": ref.status,
                        **{k: r.status for k, r in runs.items()}}}
    for k, r in runs.items():
        y = np.interp(t, r.data["t_s"], r.data["y_m"])
        res[k] = float(np.sqrt(np.mean((y - yr) ** 2)) / np.sqrt(np.mean(yr ** 2)))
    res["allowed"] = max(L1_FACTOR * res["newton_3ms"], L1_FLOOR)
    res["holds"] = bool(all(s == "complete" for s in res["statuses"].values())
                        and res["linear_implicit_3ms"] <= res["allowed"])
    return res


def main_job(prof: str, meth: str) -> dict:
    """L2 for one profile and method."""
    base = load_model()
    d = {}
    for name, model in (("newton", base), ("linear_implicit",
                                           base.set(["integration=linear_implicit"]))):
        r = _run(model, meth, prof)
        y, n = r.data["y_m"], r.data["N_left_N"] + r.data["N2_left_N"]
        d[name] = {"status": r.status, "message": r.message,
                   "y_rms_mm": float(np.sqrt(np.mean(y ** 2)) * 1e3),
                   "N_left_mean_N": float(np.mean(n)), "solve_s": float(r.wall_s)}
    a, b = d["newton"], d["linear_implicit"]
    ok = a["status"] != "complete" or b["status"] == "complete"
    if a["status"] == b["status"] == "complete":
        d["y_rms_change"] = b["y_rms_mm"] / a["y_rms_mm"] - 1.0
        d["N_left_mean_change"] = b["N_left_mean_N"] / a["N_left_mean_N"] - 1.0
        ok = ok and abs(d["y_rms_change"]) <= L2_Y_RMS and abs(
            d["N_left_mean_change"]) <= L2_N_MEAN
    d["holds"] = bool(ok)
    return d


def vehicle_job(prof: str, meth: str) -> dict:
    """V1 for one profile and method."""
    from exurail.mbs.vehicle import simulate_vehicle
    from exurail.scenarios.vehicle_run import vehicle_irregularities
    base = load_model(VEHICLE).set(["speed_mps=30", "distance_m=200"])
    track = build_track(base, prof)
    method = build_method(meth, track, base)
    d = {}
    for name, model in (("newton", base), ("linear_implicit",
                                           base.set(["integration=linear_implicit"]))):
        r = simulate_vehicle(model, track, method, vehicle_irregularities(model), prof,
                             progress=False)
        dd = r.data
        d[name] = {"status": r.status, "message": r.message,
                   "y_1_rms_mm": float(np.sqrt(np.mean(dd["y_1_m"] ** 2)) * 1e3),
                   "Y_1L_rms_N": float(np.sqrt(np.mean(dd["Y_1L_N"] ** 2))),
                   "Q_1L_mean_N": float(np.mean(dd["Q_1L_N"])), "solve_s": float(r.wall_s)}
    a, b = d["newton"], d["linear_implicit"]
    ok = a["status"] != "complete" or b["status"] == "complete"
    if a["status"] == b["status"] == "complete":
        d["changes"] = {k: b[k] / a[k] - 1.0 for k in ("y_1_rms_mm", "Y_1L_rms_N", "Q_1L_mean_N")}
        c = d["changes"]
        ok = ok and (abs(c["y_1_rms_mm"]) <= V1_Y_RMS and abs(c["Y_1L_rms_N"]) <= V1_YL_RMS
                     and abs(c["Q_1L_mean_N"]) <= V1_Q_MEAN)
    d["holds"] = bool(ok)
    return d


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=("L1", "L2", "V1"), default=None)
    args = ap.parse_args(argv)
    path = HERE / "study.json"
    out = json.loads(path.read_text()) if path.exists() else {}
    if args.only in (None, "L1"):
        out["L1"] = {}
        for meth in METHODS:
            print(f"L1 {meth} ...", file=sys.stderr, flush=True)
            out["L1"][meth] = smooth_errors(meth)
    for key, job in (("L2", main_job), ("V1", vehicle_job)):
        if args.only in (None, key):
            out[key] = {}
            for prof in ("new", "worn"):
                for meth in METHODS:
                    print(f"{key} {prof} {meth} ...", file=sys.stderr, flush=True)
                    out[key][f"{prof}_{meth}"] = job(prof, meth)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    tmp.replace(path)
    print(json.dumps({k: {c: v["holds"] for c, v in out[k].items()} for k in out}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
