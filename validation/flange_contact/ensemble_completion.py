"""Every constraint-method run of the default scenario completes, over twenty realisations of
the default irregularity spectrum (issue 8): ``irregularity_seed`` 1-20, new and worn S1002,
LUT / expfit / conicity, 150 m at 5 m/s, multiplier normal forces. Writes completion.json beside
this file (or to --out) with each run's status and stop reason; ``--seeds`` for a subset.

    python validation/flange_contact/ensemble_completion.py            # 120 runs, ~5 min
    python validation/flange_contact/ensemble_completion.py --seeds 1 2 3 --out /tmp/c.json
    python validation/flange_contact/ensemble_completion.py --from-comparison \
        validation/reference_comparison/comparison.json     # the same runs, not run again

``--from-comparison`` takes the rows from an ``exurail compare`` ensemble's comparison.json
instead of running: its cases are these runs (the default model with ``irregularity_seed``, the
same three methods on both profiles, 150 m), and it lists every run's completion and every stop
with its reason and distance. A completed run's ``x_end_m`` is then the model's ``distance_m``
(the comparison does not store the last sample of a completed run).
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


def from_comparison(path):
    """The rows of ``run`` from an ``exurail compare`` comparison.json (same scenario, seeds and
    methods: checked), and its seeds."""
    from exurail.modelfile import load_model
    doc = json.loads(Path(path).read_text())
    default = load_model().values
    differ = {k: (v, default[k]) for k, v in doc["values"].items()
              if k != "irregularity_seed" and k in default and v != default[k]}
    if differ or set(doc["profiles"]) != set(PROFILES):
        raise SystemExit(f"{path}: not the default scenario on both profiles "
                         f"(model values differing from the default: {differ}; profiles "
                         f"{sorted(doc['profiles'])})")
    rows = []
    for s in doc["seeds"]:
        for prof in PROFILES:
            for m in METHODS:
                d = doc["profiles"][prof]["methods"][m]
                stop = next((t for t in d["stops"] if t["seed"] == s), None)
                rows.append({"seed": s, "profile": prof, "method": m,
                             "status": "complete" if stop is None else "incomplete",
                             "message": "" if stop is None else stop["reason"],
                             "x_end_m": doc["values"]["distance_m"] if stop is None
                             else stop["x_m"]})
    for prof in PROFILES:
        for m in METHODS:
            d = doc["profiles"][prof]["methods"][m]
            got = sum(r["status"] == "complete" for r in rows
                      if r["profile"] == prof and r["method"] == m)
            if got != d["completed"] or d["runs"] != len(doc["seeds"]):
                raise SystemExit(f"{path}: {prof}/{m}: {d['completed']} completed of "
                                 f"{d['runs']}, the stops give {got}")
    return doc["seeds"], rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 21)))
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).with_name("completion.json")))
    ap.add_argument("--from-comparison", metavar="JSON",
                    help="take the rows from this comparison.json instead of running")
    a = ap.parse_args(argv)
    if a.from_comparison:
        seeds, rows = from_comparison(a.from_comparison)
    else:
        seeds, rows = a.seeds, run(a.seeds, processes=a.processes)
    done = sum(r["status"] == "complete" for r in rows)
    doc = {"seeds": seeds, "runs": len(rows), "completed": done, "results": rows}
    if a.from_comparison:
        doc["derived_from"] = a.from_comparison
    Path(a.out).write_text(json.dumps(doc, indent=1))
    print(f"{done} of {len(rows)} runs completed; written {a.out}")
    for r in rows:
        if r["status"] != "complete":
            print(f"  seed {r['seed']} {r['profile']}/{r['method']}: {r['message']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
