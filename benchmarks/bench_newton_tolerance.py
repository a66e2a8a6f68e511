"""Study: what the constraint methods' Newton tolerance buys and costs on the source study's
scenario (150 m at 5 m/s, default irregularities, new and worn, lut / expfit / conicity).

For each run three solves: the product's settings (relative tolerance 1e-6, h = 3 ms), the
tolerance ``--tol`` at h = 3 ms, and the product's tolerance at h = 2 ms; every CSV column's
largest difference from the first, on the output samples the three share (output every 6 ms,
a multiple of both steps), and the ratio "tolerance change / step change" per column; the
contact force evaluations and the process CPU per step of each solve. Criterion N1 (docs/
benchmarks.md, stated before the first comparison): a looser tolerance is acceptable only if
every column's ratio is at most 0.1 in all six runs.

    python benchmarks/bench_newton_tolerance.py [--tol 1e-5] [--json FILE]
"""

import argparse
import json
import time

import numpy as np

import exurail.mbs.wheelset as W
from exurail.mbs.contact import WheelRailContact
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
import exurail.mbs.simulate as S


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tol", type=float, default=1e-5)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    original = W.simulation_settings
    tol = {"v": 1e-6}

    def settings(*a, **k):
        k.setdefault("newton_tol", tol["v"])
        return original(*a, **k)

    force = WheelRailContact.force
    calls = {"n": 0}

    def counted(self, *a):
        calls["n"] += 1
        return force(self, *a)

    W.simulation_settings = S.simulation_settings = settings
    WheelRailContact.force = counted
    base = load_model().set(["output_step_s=0.006"])
    cases = (("tol 1e-6, h 3 ms", 1e-6, 0.003), (f"tol {args.tol:g}, h 3 ms", args.tol, 0.003),
             ("tol 1e-6, h 2 ms", 1e-6, 0.002))
    report = {}
    try:
        for prof in ("new", "worn"):
            track, irr = build_track(base, prof), irregularities_for(base)
            for meth in ("lut", "expfit", "conicity"):
                m = build_method(meth, track, base)
                S.simulate(base.set(["distance_m=2"]), track, m, irr, prof, progress=False)
                runs = []
                for label, t_, h in cases:
                    tol["v"], calls["n"] = t_, 0
                    c0 = time.process_time()
                    r = S.simulate(base.set([f"step_s={h}"]), track, m, irr, prof,
                                   progress=False)
                    cpu = time.process_time() - c0
                    steps = r.simulated_s / h
                    runs.append(r)
                    print(f"{prof} {meth:8s} {label}: {r.status}, {calls['n'] / steps:.2f} "
                          f"force evaluations and {cpu / steps * 1e6:.0f} us CPU per step",
                          flush=True)
                a, b, c = (r.data for r in runs)
                t = [np.round(np.asarray(d["t_s"], dtype=float), 6) for d in (a, b, c)]
                common = np.intersect1d(np.intersect1d(t[0], t[1]), t[2])
                ia, ib, ic = (np.searchsorted(t_, common) for t_ in t)
                rows = []
                for k in a:
                    xa, xb, xc = (np.asarray(d[k], dtype=float) for d in (a, b, c))
                    if k == "t_s" or xa.ndim != 1:
                        continue
                    dn = float(np.max(np.abs(xb[ib] - xa[ia])))
                    dh = float(np.max(np.abs(xc[ic] - xa[ia])))
                    rows.append((dn / dh if dh > 0 else (0.0 if dn == 0 else float("inf")),
                                 k, dn, dh))
                rows.sort(reverse=True)
                print(f"  {len(common)} shared samples; largest ratios (column: tolerance "
                      "change / step change): " + "; ".join(
                          f"{k} {q:.3f} ({dn:.3g} / {dh:.3g})" for q, k, dn, dh in rows[:4]))
                report[f"{prof}_{meth}"] = {"status": [r.status for r in runs],
                                            "ratios": rows}
    finally:
        W.simulation_settings = S.simulation_settings = original
        WheelRailContact.force = force
    worst = max(q for v in report.values() for q, *_ in v["ratios"])
    print(f"largest ratio over the six runs: {worst:.3f} (N1: at most 0.1)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
