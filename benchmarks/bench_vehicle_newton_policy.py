"""Study (criterion N2, docs/benchmarks.md): the vehicle's Newton policy "Jacobian kept across
steps, renewed below a contraction of 0.1" against the current one (renewed every step), both
judged against a converged run (the current policy at Newton relative tolerance 1e-10).

Cases: the Manchester vehicle on tangent track, default irregularities, 30 m/s, ``--distance``
(60 m): (lut, new), (lut, worn), (expfit, new), (conicity, new). Per case three solves: C
(current, tol 1e-6), K (kept, tol 1e-6), R (current, tol 1e-10); with ``--candidate G``
(criterion N3) G, the current policy without the contact Jacobian's geometric stiffness, in
K's place. Printed per case: every
solve's status, process CPU per step; the columns where ``|K - R|`` is largest against
``1.5 |C - R| + 1e-6 range(R)`` (criterion (a)); then the LUT's CPU per step, C and K
alternating (``--rounds``, best of each; criterion (c)).

    python benchmarks/bench_vehicle_newton_policy.py [--candidate K|G] [--distance 60]
                                                     [--rounds 2] [--json F]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

import exurail.mbs.vehicle as V
import exurail.mbs.wheelset as W
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle"
CASES = (("lut", "new"), ("lut", "worn"), ("expfit", "new"), ("conicity", "new"))
POLICIES = {"C": (True, 0.95, 1e-6), "K": (False, 0.1, 1e-6), "R": (True, 0.95, 1e-10)}
#: ``--candidate G`` (criterion N3): the current policy without the contact Jacobian's
#: geometric stiffness of the z/roll constraint
GEOMETRIC_OFF = {"G"}


def _solve(model, track, meth, irr, profile, policy):
    import exurail.mbs.contact as C
    every, contractivity, tol = POLICIES["C" if policy == "G" else policy]
    geo = C.WheelRailContact.geometric_stiffness
    C.WheelRailContact.geometric_stiffness = policy not in GEOMETRIC_OFF
    # simulate_vehicle imports exurail.mbs.wheelset.simulation_settings when it runs
    saved = V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY, W.simulation_settings
    original = saved[2]
    V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY = every, contractivity
    W.simulation_settings = lambda *a, **k: original(*a, **{**k, "newton_tol": tol})
    try:
        c0 = time.process_time()
        r = V.simulate_vehicle(model, track, meth, irr, profile, progress=False)
        return r, time.process_time() - c0
    finally:
        V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY, W.simulation_settings = saved
        C.WheelRailContact.geometric_stiffness = geo


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--distance", type=float, default=60.0)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--json", default=None)
    ap.add_argument("--candidate", default="K", choices=("K", "G"),
                    help="K: the Jacobian kept across steps (N2); G: no geometric stiffness (N3)")
    args = ap.parse_args()
    cand = args.candidate
    model = load_model(MODEL).set(["speed_mps=30", f"distance_m={args.distance:g}"])
    irr = vehicle_irregularities(model)
    steps = args.distance / 30.0 / model["step_s"]
    report, verdict_a, verdict_b = {}, True, True
    built = {}
    for meth_name, profile in CASES:
        track = build_track(model, profile)
        meth = build_method(meth_name, track, model, {})
        built[(meth_name, profile)] = (track, meth)
        V.simulate_vehicle(model.set(["distance_m=2"]), track, meth, irr, profile,
                           progress=False)
        runs = {}
        for p in ("C", cand, "R"):
            r, cpu = _solve(model, track, meth, irr, profile, p)
            runs[p] = r
            print(f"{meth_name}/{profile} {p}: {r.status} {r.message}, {cpu / steps * 1e6:.0f} "
                  f"us CPU per step", flush=True)
        if runs["C"].status == "complete" and runs[cand].status != "complete":
            verdict_b = False
        d = {p: runs[p].data for p in runs}
        t = {p: np.round(np.asarray(d[p]["t_s"], dtype=float), 6) for p in d}
        common = np.intersect1d(np.intersect1d(t["C"], t[cand]), t["R"])
        idx = {p: np.searchsorted(t[p], common) for p in d}
        rows, skipped = [], []
        for k in d["R"]:
            try:
                cols = {p: np.asarray(d[p][k], dtype=float)[idx[p]] for p in d}
            except (TypeError, ValueError, KeyError, IndexError):
                skipped.append(k)
                continue
            if k == "t_s" or cols["R"].ndim != 1:
                continue
            if not all(np.all(np.isfinite(cols[p])) for p in d):
                # a non-finite value in any solve fails the column (never a silent pass)
                rows.append((np.inf, k, np.nan, np.nan))
                continue
            kr = float(np.max(np.abs(cols[cand] - cols["R"])))
            cr = float(np.max(np.abs(cols["C"] - cols["R"])))
            allowed = 1.5 * cr + 1e-6 * float(np.ptp(cols["R"]))
            rows.append((kr / allowed if allowed > 0 else (0.0 if kr == 0 else np.inf), k, kr,
                         cr))
        rows.sort(reverse=True)
        bad = [r_ for r_ in rows if r_[0] > 1.0]
        verdict_a = verdict_a and not bad
        if skipped:
            print(f"  not numeric, not compared: {', '.join(skipped)}")
        print(f"  {len(common)} shared samples of {len(t['C'])}; columns beyond (a): "
              f"{len(bad)} of {len(rows)}; largest |{cand}-R| / allowed: " + "; ".join(
                  f"{k} {q:.2f} (|{cand}-R| {kr:.3g}, |C-R| {cr:.3g})"
                  for q, k, kr, cr in rows[:5]),
              flush=True)
        report[f"{meth_name}_{profile}"] = {"status": {p: runs[p].status for p in runs},
                                            "samples": int(len(common)), "columns": rows}
    track, meth = built[("lut", "new")]
    best = {"C": np.inf, cand: np.inf}
    for _ in range(args.rounds):
        for p in ("C", cand):
            _r, cpu = _solve(model, track, meth, irr, "new", p)
            best[p] = min(best[p], cpu / steps)
    fall = 1.0 - best[cand] / best["C"]
    print(f"vehicle LUT CPU per step, best of {args.rounds} alternating: C {best['C'] * 1e6:.0f} "
          f"us, {cand} {best[cand] * 1e6:.0f} us ({fall:+.1%} less with {cand})")
    name, need = ("N2", 0.10) if cand == "K" else ("N3", 0.05)
    print(f"{name} (a) {'holds' if verdict_a else 'fails'}; (b) {'holds' if verdict_b else 'fails'};"
          f" (c) {'holds' if fall >= need else 'fails'}; (d) the full suite, separately")
    if args.json:
        Path(args.json).write_text(json.dumps({"cases": report, "cpu_per_step_s": best},
                                              indent=1))


if __name__ == "__main__":
    main()
