"""Every constraint-method run of the default scenario completes, over twenty realisations of
the default irregularity spectrum (issue 8): ``irregularity_seed`` 1-20, new and worn S1002,
LUT / expfit / conicity, 150 m at 5 m/s, multiplier normal forces. Writes completion.json beside
this file (or to --out) with each run's status and stop reason; ``--seeds`` for a subset.

    python validation/flange_contact/ensemble_completion.py            # 120 runs, ~5 min
    python validation/flange_contact/ensemble_completion.py --seeds 1 2 3 --out /tmp/c.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

METHODS = ("lut", "expfit", "conicity")
PROFILES = ("new", "worn")


def case(args):
    seed, profile, sets = args
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    from exurail.mbs.simulate import simulate
    model = load_model().set([f"irregularity_seed={seed}", *sets])
    track = build_track(model, profile)
    irr = irregularities_for(model)
    out = []
    for m in METHODS:
        r = simulate(model, track, build_method(m, track, model), irr, profile, progress=False)
        out.append({"seed": seed, "profile": profile, "method": m, "status": r.status,
                    "message": r.message, "x_end_m": float(r.data["x_m"][-1])
                    if r.data["x_m"].size else 0.0})
    return out


def run(seeds, sets=(), processes=2, progress=True):
    cases = [(s, p, tuple(sets)) for s in seeds for p in PROFILES]
    rows = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(processes) as ex:
        for k, res in enumerate(ex.map(case, cases), 1):
            rows += res
            if progress:
                print(f"  {k}/{len(cases)} cases ({time.perf_counter() - t0:.0f} s)",
                      file=sys.stderr)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 21)))
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).with_name("completion.json")))
    a = ap.parse_args(argv)
    rows = run(a.seeds, processes=a.processes)
    done = sum(r["status"] == "complete" for r in rows)
    doc = {"seeds": a.seeds, "runs": len(rows), "completed": done, "results": rows}
    Path(a.out).write_text(json.dumps(doc, indent=1))
    print(f"{done} of {len(rows)} runs completed; written {a.out}")
    for r in rows:
        if r["status"] != "complete":
            print(f"  seed {r['seed']} {r['profile']}/{r['method']}: {r['message']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
