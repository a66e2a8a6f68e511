"""``exurail sweep``: errors of each method against the reference over speed and irregularity
amplitude (:func:`exurail.scenarios.compare.run_sweep`)."""

from __future__ import annotations

import json
from pathlib import Path

from ..scenarios.compare import plot_sweep, run_sweep
from ..geometry.readers import atomic_write_text
from ..scenarios.run import PROFILES


def add_command(sub):
    from .options import add_json_option, positive_float
    s = sub.add_parser("sweep", help="errors of each method against the reference over speed "
                       "and irregularity amplitude, in parallel processes")
    s.add_argument("--speeds", nargs="+", type=positive_float, default=[5, 10, 20, 30, 50])
    s.add_argument("--scales", nargs="+", type=float, default=[0.5, 1.0, 2.0])
    s.add_argument("--distance", type=positive_float, default=60.0, help="distance per case [m]")
    s.add_argument("--profile", choices=PROFILES, default="new")
    s.add_argument("--processes", type=int, default=2)
    s.add_argument("--out", default="results/sweep")
    add_json_option(s, "the sweep.json written to the output folder")
    s.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res = run_sweep(args.speeds, args.scales, args.distance, args.profile,
                    processes=args.processes)
    atomic_write_text(out / "sweep.json", json.dumps(res, indent=1, default=float))
    if getattr(args, "json", False):
        from .options import emit_json
        emit_json(args, json.loads((out / "sweep.json").read_text()))
    plot_sweep(res, out / "sweep.png")
    bad = [r for r in res if any(s != "complete" for s in r["status"].values())]
    print(f"{len(res)} cases, {len(bad)} with a run that stopped early; wrote {out}/sweep.png")
    for r in bad:
        print(f"  V = {r['params']['speed_mps']}, x{r['params']['scale']}: {r['messages']}")
    return 0
