"""``exurail critical-speed``: the linear and non-linear critical (hunting) speed of a wheelset
model (:func:`exurail.scenarios.stability.critical_speed_of_model`). Exits 0 whether or not a
non-linear critical speed was found (``nonlinear_mps`` null with the reason in
``nonlinear_note``; for a vehicle also ``nonlinear_null_reason``: ``above_bracket``,
``below_bracket`` (with ``nonlinear_upper_bound_mps``), ``not_settled``, ``no_limit_cycle``,
``run_failed``, ``no_bracket``, :mod:`exurail.scenarios.vehicle_stability`)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..methods.registry import method_names
from ..modelfile import load_model
from ..scenarios.run import PROFILES, build_method, build_track
from ..scenarios.stability import (DISTURBANCE_M, DURATION_S, TOLERANCE_MPS,
                                   critical_speed_of_model)
from ..methods.stability import DEFAULT_AMPLITUDE


def _default_model() -> Path:
    return Path(str(resources.files("exurail") / "data" / "models" / "restrained_wheelset" /
                    "model.toml"))


def _or(value, default):
    return default if value is None else value


def add_command(sub):
    """Add the ``critical-speed`` sub-parser (linear and non-linear critical speed) to ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        the sub-parsers of the ``exurail`` parser
    """
    from .options import add_json_option, positive_float
    p = sub.add_parser("critical-speed", help="linear and non-linear critical (hunting) speed "
                       "of a wheelset model")
    p.add_argument("model", nargs="?", default=None,
                   help="model folder or file (TOML); default: models/restrained_wheelset")
    p.add_argument("--method", choices=method_names(), default="conicity",
                   help="contact method (a constrained one: lut, expfit, conicity)")
    p.add_argument("--profile", choices=PROFILES, default="new", help="wheel profile (new)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a model value, e.g. ky_Npm=5e5 (repeatable)")
    p.add_argument("--amplitude", type=positive_float, default=DEFAULT_AMPLITUDE,
                   help="amplitude of the quasi-linearisation [m] (0.003)")
    p.add_argument("--linear-only", action="store_true",
                   help="skip the non-linear search (no Exudyn runs)")
    p.add_argument("--disturbance", type=positive_float, default=None,
                   help="non-linear search: initial lateral offset [m] (0.005; a vehicle: of "
                        "every wheelset, 0.005)")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="non-linear search: seconds per constant-speed run (4; a vehicle: 3)")
    p.add_argument("--tolerance", type=positive_float, default=None,
                   help="non-linear search: bisection width [m/s] (0.1; a vehicle: 0.5)")
    p.add_argument("--speed-range", nargs=2, type=positive_float, default=None,
                   metavar=("LOW", "HIGH"),
                   help="non-linear search bracket [m/s] (default 0.5 ... 1.5 x linear; a "
                        "vehicle: 0.5 ... 1.1 x linear)")
    p.add_argument("--en14363-tolerance", type=positive_float, default=None,
                   help="a vehicle: also bisect the EN 14363 instability criterion to this width "
                        "[m/s] (default: no; the slowest run judged unstable is reported)")
    p.add_argument("--en14363-duration", type=positive_float, default=None,
                   help="a vehicle, with --en14363-tolerance: seconds per run of the EN 14363 "
                        "bisection (default: --duration), so that the sliding 100 m r.m.s. has "
                        "several independent windows after the transient")
    p.add_argument("--max-run-s", type=positive_float, default=None,
                   help="a vehicle: the longest run of the repeats [s] (a slowly decaying or "
                        "unsettled boundary run is repeated twice as long while it stays at "
                        "most this long; default: 2 doublings per repeat, e.g. 12 s from 3 s)")
    p.add_argument("--out", default=None,
                   help="folder for critical_speed.json and the figures (root_locus.png, "
                        "bifurcation.png); none by default")
    from ..scenarios.stability_map import MAP_PARAMETERS
    p.add_argument("--map", default=None, choices=list(MAP_PARAMETERS),
                   help="instead: a critical-speed map (linear) over conicity (wheelset or "
                        "vehicle) or primary_yaw_stiffness_Nmprad (vehicle), written to --out as "
                        "critical_speed_map.json and .png")
    p.add_argument("--map-values", nargs="+", type=float, default=None, metavar="VALUE",
                   help="the map's parameter values (default: 0.05 ... 0.5 for conicity; 0.25 "
                        "... 4 x the model's for a stiffness)")
    p.add_argument("--map-speeds", nargs=3, type=positive_float, default=(1.0, 150.0, 150),
                   metavar=("LOW", "HIGH", "N"), help="the map's speeds [m/s] (1 150 150)")
    from ..scenarios.executors import EXECUTORS
    p.add_argument("--executor", choices=EXECUTORS, default="process",
                   help="where the map's cases run: local processes or Dask (exurail[distributed])")
    p.add_argument("--workers", type=int, default=None, help="the map's worker processes (2)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (with --executor dask)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    add_json_option(p, "linear_mps, frequency_Hz, nonlinear_mps, nonlinear_note and details (a "
                       "vehicle: nonlinear_null_reason = above_bracket | below_bracket | "
                       "not_settled | no_limit_cycle | run_failed | no_bracket, null with a "
                       "limit cycle; nonlinear_upper_bound_mps where the bracket's bottom "
                       "persisted; conicity_curve; eigenvalues_over_speed = modes_over_speed)")
    p.set_defaults(func=cmd_critical_speed)


def cmd_critical_speed(args) -> int:
    """Run ``exurail critical-speed``: the linear and non-linear critical speed of a model.

    Loads the model (default ``models/restrained_wheelset``) with its ``--set`` overrides, builds
    the track and the contact method and calls
    :func:`exurail.scenarios.stability.critical_speed_of_model`; prints the result, writes
    ``critical_speed.json`` (and the figures) into ``--out`` if given, and the result document
    as JSON with ``--json``.

    A vehicle model gets its linear critical speed from
    :func:`exurail.scenarios.modes.vehicle_critical_speed_document`.

    Parameters
    ----------
    args : argparse.Namespace
        the parsed command line

    Returns
    -------
    int
        the exit status: 0 whether or not a non-linear critical speed was found (errors raise an
        :class:`~exurail.errors.ExurailError`, which :func:`exurail.cli.parser.main` reports)
    """
    import json

    model = load_model(args.model if args.model is not None else _default_model()).set(args.set)
    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "exurail critical-speed" + (" --map" if args.map is not None
                                                                else ""))
    track = build_track(model, args.profile)
    method = build_method(args.method, track, model)
    if args.map is not None:
        _check_map_speeds(args.map_speeds)
        return _cmd_map(args, model, method)
    v_range = tuple(args.speed_range) if args.speed_range else None
    if model.vehicle is not None:         # a vehicle: linear vehicle modes, vehicle runs
        from ..scenarios.vehicle_stability import (VEHICLE_DISTURBANCE_M, VEHICLE_DURATION_S,
                                                   VEHICLE_TOLERANCE_MPS, vehicle_critical_speed)
        lin_method = method
        from ..methods.registry import spec_of
        if not spec_of(method).constrained:   # the linear part needs a constrained method's tables
            lin_method = build_method("lut", track, model)
        doc = vehicle_critical_speed(
            model, track, method, args.amplitude, linear_method=lin_method,
            linear_only=args.linear_only, progress=not args.quiet, out_dir=args.out,
            y_d=_or(args.disturbance, VEHICLE_DISTURBANCE_M),
            duration=_or(args.duration, VEHICLE_DURATION_S),
            tolerance=_or(args.tolerance, VEHICLE_TOLERANCE_MPS), v_range=v_range,
            en14363_tolerance=args.en14363_tolerance,
            en14363_duration=args.en14363_duration, max_run_s=args.max_run_s)
    else:
        if args.max_run_s is not None:
            from ..errors import InputError
            raise InputError(f"--max-run-s {args.max_run_s:g}: only for a vehicle model (the "
                             "wheelset search does not repeat its runs)")
        doc = critical_speed_of_model(
            model, method, linear_only=args.linear_only, amplitude=args.amplitude,
            progress=not args.quiet, out_dir=args.out, y_d=_or(args.disturbance, DISTURBANCE_M),
            duration=_or(args.duration, DURATION_S), tolerance=_or(args.tolerance, TOLERANCE_MPS),
            v_range=v_range)
    doc["profile"] = args.profile
    if args.out is not None:
        from ..geometry.readers import atomic_write_text
        atomic_write_text(Path(args.out) / "critical_speed.json",
                          json.dumps(doc, indent=1, default=float))
    if getattr(args, "json", False):
        from .options import emit_json
        emit_json(args, doc)
    lin = doc["linear_mps"]
    f = doc["frequency_Hz"]
    print(f"{doc['model']} ({args.method}, {args.profile}):")
    print(f"  linear critical speed: "
          + (f"{lin:.3f} m/s ({lin * 3.6:.1f} km/h)" if lin is not None else "none")
          + (f" at {f:.3f} Hz" if f is not None else ""))
    print(f"    {doc['linear_note']}")
    nl = doc["nonlinear_mps"]
    print("  non-linear critical speed: " + (f"{nl:.3f} m/s" if nl is not None else "null"))
    print(f"    {doc['nonlinear_note']}")
    if doc.get("nonlinear_null_reason"):
        print(f"    (nonlinear_null_reason: {doc['nonlinear_null_reason']})")
    if model.vehicle is not None and doc.get("nonlinear_runs"):
        from ..scenarios.vehicle_stability import print_runs
        print(f"    criterion: {doc['nonlinear_criterion']}")
        print_runs(doc)
    for fig in doc.get("figures", []):
        print(f"  wrote {fig}")
    return 0


#: options of the critical-speed search that a --map run does not use
MAP_IGNORED = ("linear_only", "disturbance", "duration", "tolerance", "speed_range",
               "en14363_tolerance", "en14363_duration", "max_run_s")


def _check_map_speeds(map_speeds) -> None:
    """Refuse ``--map-speeds LOW HIGH N`` with N not an integer >= 2 or LOW > HIGH."""
    from ..errors import InputError
    lo, hi, n = map_speeds
    if n != int(n) or n < 2:
        raise InputError(f"--map-speeds: N = {n:g}: expected a whole number of speeds >= 2")
    if lo > hi:
        raise InputError(f"--map-speeds: LOW = {lo:g} > HIGH = {hi:g} m/s: expected LOW <= HIGH")


def _cmd_map(args, model, method) -> int:
    """``exurail critical-speed --map PARAMETER``: the map through the chosen executor."""
    import json

    import numpy as np

    from ..scenarios.executors import make_executor
    from ..scenarios.stability_map import MAP_CONICITY, critical_speed_map
    lo, hi, n = args.map_speeds
    speeds = np.linspace(lo, hi, int(n))
    ignored = [o for o in MAP_IGNORED if getattr(args, o, None) not in (None, False)]
    if ignored:
        import sys
        sys.stderr.write("critical-speed --map: ignored (the map is linear): " + ", ".join(
            "--" + o.replace("_", "-") for o in ignored) + "\n")
    values = args.map_values
    if values is None:
        if args.map == MAP_CONICITY:
            values = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]
        elif model.vehicle is not None:
            k = model.vehicle.primary.yaw_stiffness_Nmprad()
            values = list(k * np.geomspace(0.25, 4.0, 9))
        else:
            values = []
    with make_executor(args.executor, args.workers, args.scheduler) as ex:
        doc = critical_speed_map(model, method, args.map, values, speeds, executor=ex,
                                 amplitude=args.amplitude, progress=not args.quiet)
    doc["profile"] = args.profile
    doc["executor"] = args.executor
    if args.out is not None:
        from ..geometry.readers import atomic_write_text
        from ..outputs.stability_plots import plot_critical_speed_map
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "critical_speed_map.json", json.dumps(doc, indent=1, default=float))
        doc["figures"] = [str(plot_critical_speed_map(doc, out / "critical_speed_map.png"))]
    if getattr(args, "json", False):
        from .options import emit_json
        emit_json(args, doc)
    print(f"{doc['model']} ({args.method}, {args.profile}): critical-speed map over "
          f"{doc['parameter']} ({args.executor})")
    for v, c, f in zip(doc["values"], doc["linear_mps"], doc["frequency_Hz"]):
        print(f"  {doc['parameter']} = {v:10.4g}: linear critical speed "
              + (f"{c:8.3f} m/s at {f:.3f} Hz" if c else "none in the scan"))
    for fig in doc.get("figures", []):
        print(f"  wrote {fig}")
    return 0
