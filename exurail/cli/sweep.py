"""``exurail sweep``: errors of each method against the reference over speed and irregularity
amplitude (:func:`exurail.scenarios.sweep.run_sweep`), on local processes or a Dask cluster
(:func:`exurail.scenarios.executors.make_executor`)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..scenarios.sweep import plot_sweep, run_sweep
from ..scenarios.executors import DEFAULT_WORKERS, EXECUTORS, make_executor
from ..geometry.readers import atomic_write_text
from ..scenarios.run import PROFILES


def _positive_int(text: str) -> int:
    import argparse
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"'{text}' must be at least 1")
    return v


def add_command(sub):
    """Add the ``sweep`` sub-parser (errors over speed and irregularity scale) to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        the sub-parsers of the ``exurail`` parser
    """
    from .options import add_json_option, positive_float
    s = sub.add_parser("sweep", help="errors of each method against the reference over speed "
                       "and irregularity amplitude, in parallel processes or on a Dask cluster")
    s.add_argument("--speeds", nargs="+", type=positive_float, default=[5, 10, 20, 30, 50])
    s.add_argument("--scales", nargs="+", type=float, default=[0.5, 1.0, 2.0])
    s.add_argument("--distance", type=positive_float, default=60.0, help="distance per case [m]")
    s.add_argument("--profile", choices=PROFILES, default="new")
    s.add_argument("--executor", choices=EXECUTORS, default="process",
                   help="where the cases run: local processes, or Dask (a local cluster, or "
                        "the one at --scheduler; needs the extra exurail[distributed]) "
                        "(process)")
    s.add_argument("--workers", type=_positive_int, default=None,
                   help=f"worker processes: of the process pool, or of the local Dask cluster "
                        f"({DEFAULT_WORKERS}); wins over --processes")
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (tcp://host:8786) whose workers "
                        "run the cases (with --executor dask)")
    s.add_argument("--processes", type=_positive_int, default=None,
                   help="the older name of --workers (--workers wins when both are given)")
    s.add_argument("--out", default="results/sweep")
    add_json_option(s, "the sweep.json written to the output folder")
    s.set_defaults(func=cmd_sweep)


def workers_of(args):
    """The worker count the options ask for; ``--workers`` wins when both are given.

    Parameters
    ----------
    args : argparse.Namespace
        the parsed options

    Returns
    -------
    int or None
        ``--workers``, else ``--processes``, else None (the executor's default)
    """
    if args.workers is not None and args.processes is not None \
            and args.workers != args.processes:
        sys.stderr.write(f"sweep: --workers {args.workers} wins over --processes "
                         f"{args.processes}\n")
    return args.workers if args.workers is not None else args.processes


def cmd_sweep(args) -> int:
    """Run ``exurail sweep``: the cases on the chosen executor, ``sweep.json`` and ``sweep.png``.

    Parameters
    ----------
    args : argparse.Namespace
        the parsed options

    Returns
    -------
    int
        the exit code (0: every case ran, whether or not a run stopped early)
    """
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with make_executor(args.executor, workers_of(args), args.scheduler) as ex:
        res = run_sweep(args.speeds, args.scales, args.distance, args.profile, executor=ex)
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
