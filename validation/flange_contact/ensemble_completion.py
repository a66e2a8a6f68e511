"""Every constraint-method run of the default scenario completes, over twenty realisations of
the default irregularity spectrum (issue 8): ``irregularity_seed`` 1-20, new and worn S1002,
LUT / expfit / conicity, 150 m at 5 m/s, the default model otherwise (multiplier normal forces,
``conicity_flange = spring``). RUNS them (exurail's process executor, progress on stderr) and
writes completion.json beside this file (or to --out), atomically, with each run's status, stop
reason and last x, the commit and the date; ``--seeds`` / ``--methods`` / ``--profiles`` for a
subset, ``--set KEY=VALUE`` to change the model (recorded in the file).

    nice -n 10 python validation/flange_contact/ensemble_completion.py   # 120 runs, ~5-10 min
    python validation/flange_contact/ensemble_completion.py --seeds 5 --methods conicity \\
        --out /tmp/c.json

``--from-comparison JSON`` takes the rows from an ``exurail compare`` ensemble's
comparison.json instead of running (its cases are these runs); the file then says so
(``derived_from``). check_completion.py runs a subset live in CI and all 120 with
EXURAIL_SLOW=1.
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
from pathlib import Path

METHODS = ("lut", "expfit", "conicity")
PROFILES = ("new", "worn")
HERE = Path(__file__).resolve().parent


#: this process's tracks and built methods (at most four profile/model pairs): see case()
_BUILT: dict = {}


#: this process's finished runs kept by :func:`scenario_run` (``keep=True``): the default
#: scenario's runs that another check of the same session reads (validation/wheelset_dynamics'
#: boundedness on seed 1), keyed by the model's values, the profile and the method
_KEPT: dict = {}


def scenario_run(seed, profile, method, sets=(), keep=False):
    """One run of the completion check: the default model with ``irregularity_seed = seed`` and
    ``sets`` on ``profile`` with ``method`` (the track and the built methods once per profile
    and model in this process, not per seed: the seed is a scenario key; exurail's ensemble
    reuses its built methods the same way). With ``keep`` the finished run is kept in this
    process under all its inputs (every model value, the profile, the method) and a second call
    with the same inputs returns the same object (its data arrays read-only).

    Returns
    -------
    tuple
        ``(track, method, RunResult)``
    """
    import json as _json

    import numpy as np

    from exurail.mbs.simulate import simulate
    from exurail.modelfile import SCHEMA, load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    model = load_model().set([f"irregularity_seed={int(seed)}", *sets])
    rkey = (_json.dumps(model.values, sort_keys=True, default=str), profile, method)
    if rkey in _KEPT:
        return _KEPT[rkey]
    key = (profile,) + tuple((k, repr(model[k])) for k, spec in SCHEMA.items()
                             if spec[0] != "scenario")
    if key not in _BUILT:
        if len(_BUILT) >= 4:
            _BUILT.clear()
        _BUILT[key] = (build_track(model, profile), {})
    track, cache = _BUILT[key]
    meth = build_method(method, track, model, cache)
    out = (track, meth, simulate(model, track, meth, irregularities_for(model), profile,
                                 progress=False))
    if keep:
        # kept runs are shared between checks: read-only, so that no check can change what
        # another one reads (an in-place edit raises)
        for v in out[2].data.values():
            if isinstance(v, np.ndarray):
                v.flags.writeable = False
        _KEPT[rkey] = out
    return out


def case(params):
    """One seed on one profile: the named methods' runs (plain data in, plain data out; with
    ``keep`` true the runs are kept in this process: :func:`scenario_run`)."""
    seed, profile = int(params["seed"]), params["profile"]
    out = []
    for m in params.get("methods", METHODS):
        r = scenario_run(seed, profile, m, params.get("sets", ()),
                         keep=bool(params.get("keep", False)))[2]
        x = r.data["x_m"]
        out.append({"seed": seed, "profile": profile, "method": m, "status": r.status,
                    "message": r.message, "x_end_m": float(x[-1]) if x.size else 0.0})
    return out


def _describe(rows):
    return "[" + ", ".join(f"seed {r['seed']} {r['profile']}/{r['method']}: "
                           + ("complete" if r["status"] == "complete"
                              else f"stopped at {r['x_end_m']:.1f} m") for r in rows) + "]"


def run(seeds, sets=(), processes=2, progress=True, methods=METHODS, profiles=PROFILES,
        keep=False):
    """The runs of ``seeds`` x ``profiles`` x ``methods``, live, on exurail's process executor
    (``processes <= 1``: in this process, the runs kept with ``keep``: :func:`scenario_run`).

    Returns
    -------
    list of dict
        per run ``seed, profile, method, status, message, x_end_m`` (in seed, profile, method
        order)
    """
    from exurail.scenarios.ensemble import run_cases
    from exurail.scenarios.executors import make_executor
    cases = [{"seed": s, "profile": p, "sets": tuple(sets), "methods": tuple(methods),
              "keep": bool(keep and processes <= 1)} for s in seeds for p in profiles]
    if processes <= 1:
        res = []
        for k, c in enumerate(cases, 1):
            res.append(case(c))
            if progress:
                print(f"completion: {k}/{len(cases)} cases done {_describe(res[-1])}",
                      file=sys.stderr)
    else:
        with make_executor("process", processes) as ex:
            res = run_cases(case, cases, executor=ex, progress=progress, label="completion",
                            describe=_describe)
    return [r for rows in res for r in rows]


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


def _commit():
    """The checkout's commit, with ``+dirty`` for uncommitted changes in ``exurail/``,
    ``validation/`` or ``models/`` (None outside git)."""
    try:
        head = subprocess.run(["git", "-C", str(HERE), "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
        root = HERE.parent.parent
        dirty = subprocess.run(["git", "-C", str(HERE), "status", "--porcelain", "--",
                                str(root / "exurail"), str(root / "validation"),
                                str(root / "models")], check=True,
                               capture_output=True, text=True).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return None


def document(seeds, rows, sets=(), derived_from=None):
    """The completion document: counts, per-run rows, commit, date and model changes."""
    done = sum(r["status"] == "complete" for r in rows)
    doc = {"seeds": list(seeds), "runs": len(rows), "completed": done,
           "commit": _commit(),
           "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "model_changes": list(sets), "results": rows}
    if derived_from:
        doc["derived_from"] = derived_from
    return doc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 21)))
    ap.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    ap.add_argument("--profiles", nargs="+", default=list(PROFILES), choices=PROFILES)
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "completion.json"))
    ap.add_argument("--from-comparison", metavar="JSON",
                    help="take the rows from this comparison.json instead of running")
    a = ap.parse_args(argv)
    if a.from_comparison:
        seeds, rows = from_comparison(a.from_comparison)
    else:
        seeds, rows = a.seeds, run(a.seeds, a.sets, a.processes, methods=a.methods,
                                   profiles=a.profiles)
    doc = document(seeds, rows, a.sets, a.from_comparison)
    from exurail.geometry.readers import atomic_write_text
    atomic_write_text(Path(a.out), json.dumps(doc, indent=1) + "\n")
    print(f"{doc['completed']} of {doc['runs']} runs completed; written {a.out}")
    for r in rows:
        if r["status"] != "complete":
            print(f"  seed {r['seed']} {r['profile']}/{r['method']}: {r['message']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
