"""Benchmark: the vehicle's speed (issue 11's Performance section), all figures from ONE run.

The Manchester vehicle (car body, two bogie frames, four wheelsets; ``models/manchester_vehicle``)
on tangent track with its default irregularities at 30 m/s, S1002 new, as ``exurail run
models/manchester_vehicle --set speed_mps=30`` builds it (:func:`exurail.mbs.vehicle.simulate_vehicle`).
Printed, best of ``--repeats`` (the rounds alternate the cases, so a machine loaded by other jobs
slows all of them alike and the ratios hold):

* ``vehicle_lut_rtf``: the run's solver real-time factor (``RunResult.rtf``, the summary.json
  ``real_time_factor``: simulated time over the wall time of ``SolveDynamic``; compilation and
  output excluded), LUT, the model's ``step_s`` (3 ms) unless ``--step`` is given;
* ``vehicle_reference_rtf``: the same for the reference model (z and roll free, four wheelset
  elements, the model's ``reference_step_s``, 0.5 ms), over ``--reference-distance``;
* ``engine_floor_rtf``: the same 7-body model with zero contact forces (the contact element's
  force and Jacobian user functions return preallocated zeros, no pre-step; the z/roll and x
  constraints and the suspension unchanged), same step and Newton settings;
* ``single_wheelset_lut_rtf``: the source study's single wheelset (``models/single_wheelset``),
  LUT, over ``--wheelset-distance``;
* ``vehicle_lut_linear_implicit_*``, ``single_wheelset_lut_linear_implicit_rtf``: the same two
  LUT runs with ``integration = linear_implicit`` (the contact linearised once per step, no
  Python call inside the solve; docs/run.md), in the same rounds;
* ``contact_us_per_wheelset_evaluation``: the compiled contact kernel of the vehicle element
  (:func:`exurail.mbs.contact._forces_all`) timed at Newton iterates recorded from the run,
  per wheelset [us]; ``two_point_fraction``: the share of those evaluations with a second
  contact point (load sharing);
* from a separate, counted run (user functions wrapped, so not timed above): per step the
  force and Jacobian calls of the contact element, constraint calls, Newton iterations and
  system Jacobians, and the time inside each user function [us per step];
* ``baseline_*``: the vehicle LUT and the engine floor with the solver settings before the
  vspeed2 branch (Exudyn's own dense solver instead of Eigen's dense LU, no geometric
  stiffness of the z/roll constraint in the contact Jacobian), alternating in the same rounds,
  so before and after come from one run;
* ``kept_jacobian_*``: the vehicle LUT with the Jacobian kept across steps
  (:func:`kept_jacobian_settings`; measured, not adopted), in the same rounds;
* with ``--floor-variants``: the engine floor stripped step by step (:data:`FLOOR_VARIANTS`),
  process CPU and wall time per step, Newton iterations and Jacobians per step, best of the
  rounds; the variants that remove or replace a part of the model are for timing only (their
  motion differs).

    python benchmarks/bench_vehicle.py [--json] [--repeats 3] [--distance 30] [--step S]
                                       [--floor-variants]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from pathlib import Path

import numpy as np

import exudyn as exu

import exurail.mbs.contact as C
import exurail.mbs.wheelset as W
from exurail.mbs import vehicle as V
from exurail.mbs.simulate import simulate
from exurail.mbs.wheelset import simulation_settings
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.scenarios.vehicle_run import vehicle_irregularities

ROOT = Path(__file__).resolve().parents[1]
SPEED = 30.0


def vehicle_model(distance, step=None):
    sets = [f"speed_mps={SPEED!r}", f"distance_m={distance!r}"]
    if step is not None:
        sets.append(f"step_s={step!r}")
    return load_model(ROOT / "models" / "manchester_vehicle").set(sets)


@contextlib.contextmanager
def baseline_settings(on=True):
    """The solver settings before the vspeed2 branch: Exudyn's own dense linear solver, no
    geometric stiffness of the z/roll constraint in the contact element's Jacobian."""
    saved = W.LINEAR_SOLVER, C.WheelRailContact.geometric_stiffness
    if on:
        W.LINEAR_SOLVER = exu.LinearSolverType.EXUdense
        C.WheelRailContact.geometric_stiffness = False
    try:
        yield
    finally:
        W.LINEAR_SOLVER, C.WheelRailContact.geometric_stiffness = saved


@contextlib.contextmanager
def kept_jacobian_settings(on=True):
    """The Newton policy measured and not adopted in perf11: the Jacobian kept across steps
    and renewed where modified Newton contracts by less than 0.1 per iteration
    (:data:`exurail.mbs.vehicle.JACOBIAN_EVERY_STEP`, ``NEWTON_CONTRACTIVITY``)."""
    saved = V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY
    if on:
        V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY = False, 0.1
    try:
        yield
    finally:
        V.JACOBIAN_EVERY_STEP, V.NEWTON_CONTRACTIVITY = saved


#: the engine floor stripped step by step (``--floor-variants``): name, what differs from
#: the floor
FLOOR_VARIANTS = {
    "floor": {},
    "floor, settings before vspeed2": {"baseline": True},
    "+ the z/roll constraint's geometric stiffness in the Jacobian": {"contact": "stiffness"},
    "+ a Python pre-step (empty)": {"prestep": True},
    "EigenSparse": {"solver": exu.LinearSolverType.EigenSparse},
    "EigenSparse, pattern reused": {"solver": exu.LinearSolverType.EigenSparse, "reuse": True},
    "Exudyn's dense solver (EXUdense)": {"solver": exu.LinearSolverType.EXUdense},
    "z/roll: built-in coordinate constraints (z, roll fixed)": {"zroll": "builtin"},
    "no z/roll constraint": {"zroll": "none"},
    "no contact element (ObjectGenericODE2 without user functions)": {"contact": "none"},
    "contact element without Jacobian function (Exudyn differentiates)": {"contact": "nojac"},
    "no x constraints of car body and frames": {"nox": True},
    "Newton relative tolerance 1e-5": {"tol": 1e-5},
    "Newton relative tolerance 1e-4": {"tol": 1e-4},
    "Jacobian not renewed every step": {"jac_per_step": False},
    "full Newton": {"full_newton": True},
    "computeLoadsJacobian off": {"loads_jacobian": False},
    "numerical Jacobians of the connectors": {"numerical_connectors": True},
    "jacobianConnectorDerivative off": {"jcd": False},
}


#: process CPU time of the last ``SolveDynamic`` [s] (:func:`lut_run`)
_LAST_CPU = [0.0]


def lut_run(model, track, method, irr):
    """:func:`exurail.mbs.vehicle.simulate_vehicle`, its solve's process CPU time measured
    too (``MainSystem.SolveDynamic`` is Exudyn's Python function: wrapped for the call);
    returns ``(RunResult, cpu_s)``."""
    solve = exu.MainSystem.SolveDynamic

    def timed(mbs, *a, **k):
        c0 = time.process_time()
        try:
            return solve(mbs, *a, **k)
        finally:
            _LAST_CPU[0] = time.process_time() - c0
    exu.MainSystem.SolveDynamic = timed
    try:
        r = V.simulate_vehicle(model, track, method, irr, "new", progress=False)
    finally:
        exu.MainSystem.SolveDynamic = solve
    return r, _LAST_CPU[0]


def floor_run(model, track, method, irr, variant=None):
    """The engine floor: the vehicle with zero contact forces, or a variant of it
    (:data:`FLOOR_VARIANTS`); returns the solver RTF, or with ``variant`` a dict of per-step
    figures."""
    v = {} if variant is None else variant
    with baseline_settings(v.get("baseline", False)):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        veh = V.create_vehicle(mbs, model.vehicle, method, irr, model["speed_mps"],
                               V.vehicle_start(model, irr))
        c = veh.contact
        n = 6 * c.n
        zf, zj = np.zeros(n), np.zeros((n, n))
        if v.get("contact") == "none":
            mbs.SetObjectParameter(c.contact_object, "forceUserFunction", 0)
            mbs.SetObjectParameter(c.contact_object, "jacobianUserFunction", 0)
        else:
            def jac_gs(mbs_, t, i, q, q_t, fq, fqt):
                # zero contact forces, the z/roll constraint's geometric stiffness at the
                # t = 0 multipliers (the floor has no pre-step to update them)
                zj[:] = 0.0
                C._geometric_stiffness(*c._kargs, *c._irr, c.x_ref, np.asarray(q), c.loads,
                                       float(fq), zj, c._geo_s)
                return zj
            mbs.SetObjectParameter(c.contact_object, "forceUserFunction",
                                   lambda mbs_, t, i, q, q_t: zf)
            mbs.SetObjectParameter(c.contact_object, "jacobianUserFunction",
                                   0 if v.get("contact") == "nojac" else jac_gs
                                   if v.get("contact") == "stiffness" else
                                   (lambda mbs_, t, i, q, q_t, fq, fqt: zj))
        mbs.SetPreStepUserFunction((lambda mbs_, t: True) if v.get("prestep") else 0)
        if v.get("zroll"):
            mbs.SetObjectParameter(c.constraint_object, "activeConnector", False)
        if v.get("zroll") == "builtin":
            from exudyn.itemInterface import (CoordinateConstraint, MarkerNodeCoordinate,
                                              NodePointGround)
            g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()),
                                                   coordinate=0))
            for w in c.wheelsets:
                for j in (2, 3):
                    m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=w.node, coordinate=j))
                    mbs.AddObject(CoordinateConstraint(markerNumbers=[g, m]))
        if v.get("nox"):
            for b in [veh.car_body] + veh.frames:
                mbs.SetObjectParameter(b.x_constraint, "activeConnector", False)
        mbs.Assemble()
        end = model["distance_m"] / model["speed_mps"]
        ss = simulation_settings(end, model["step_s"], jacobian_every_step=V.JACOBIAN_EVERY_STEP,
                                 contractivity=V.NEWTON_CONTRACTIVITY)
    ti = ss.timeIntegration
    if "solver" in v:
        ss.linearSolver.solverType = v["solver"]
        ss.linearSolver.reuseAnalyzedPattern = bool(v.get("reuse", False))
    if "tol" in v:
        ti.newton.relativeTolerance = v["tol"]
    if "jac_per_step" in v:
        ti.newton.modifiedNewtonJacUpdatePerStep = v["jac_per_step"]
    if v.get("full_newton"):
        ti.newton.useModifiedNewton = False
    if "loads_jacobian" in v:
        ti.computeLoadsJacobian = v["loads_jacobian"]
    if "numerical_connectors" in v:
        ti.newton.numericalDifferentiation.forODE2Connectors = v["numerical_connectors"]
    if "jcd" in v:
        ti.newton.numericalDifferentiation.jacobianConnectorDerivative = v["jcd"]
    exu.config.printToConsole = False
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        mbs.SolveDynamic(ss)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        exu.config.printToConsole = True
    if variant is None:
        return end / wall
    it = mbs.sys["dynamicSolver"].it
    steps = ti.numberOfSteps
    return {"cpu_us_per_step": cpu / steps * 1e6, "wall_us_per_step": wall / steps * 1e6,
            "newton_iterations_per_step": it.newtonStepsCount / steps,
            "jacobians_per_step": it.newtonJacobiCount / steps}


def floor_variants(model, track, method, irr, repeats):
    """Every :data:`FLOOR_VARIANTS` entry, alternating, best of ``repeats`` by CPU time."""
    best = {}
    for _ in range(repeats):
        for name, v in FLOOR_VARIANTS.items():
            r = floor_run(model, track, method, irr, v)
            if name not in best or r["cpu_us_per_step"] < best[name]["cpu_us_per_step"]:
                best[name] = r
    return best


def counted_run(model, track, method, irr):
    """A run with the contact element's user functions wrapped: calls and time per step, the
    Newton statistics, and the iterates the kernel is timed at."""
    cls = C.WheelRailContact
    names = ("force", "jacobian", "constraint", "constraint_jacobian", "pre_step")
    saved = {k: getattr(cls, k) for k in names}
    stats = {k: [0, 0.0] for k in names}
    snaps, holder = [], []

    def wrap(name):
        f = saved[name]

        def g(self, *a):
            if name == "pre_step" and not holder:
                holder.append(a[0])
            if name == "force" and len(snaps) < 2000 and stats["force"][0] % 5 == 0:
                snaps.append((self, np.array(a[3], dtype=float), np.array(a[4], dtype=float),
                              self.loads.copy(), self.prev.copy()))
            t0 = time.perf_counter()
            r = f(self, *a)
            s = stats[name]
            s[0] += 1
            s[1] += time.perf_counter() - t0
            return r
        return g
    for k in names:
        setattr(cls, k, wrap(k))
    try:
        r = V.simulate_vehicle(model, track, method, irr, "new", progress=False)
    finally:
        for k, f in saved.items():
            setattr(cls, k, f)
    steps = max(1, int(round(model["distance_m"] / model["speed_mps"] / model["step_s"])))
    out = {"status": r.status}
    for k, (n, t) in stats.items():
        out[f"{k}_calls_per_step"] = n / steps
        out[f"{k}_us_per_step"] = t / steps * 1e6
    if holder:
        it = holder[0].sys["dynamicSolver"].it
        out["newton_iterations_per_step"] = it.newtonStepsCount / steps
        out["system_jacobians_per_step"] = it.newtonJacobiCount / steps
    return out, snaps


def kernel_cost(snaps, repeats=3):
    """Best-of time of the element's compiled force kernel per wheelset evaluation [us] at the
    recorded iterates (geometry looked up each time, as for a new iterate), and the share of
    evaluations with a second contact point."""
    from exurail.geometry.tables import SHARE_GAP_MAX
    from exurail.methods.constrained import geometry_kernel
    from exurail.methods.contact_forces import I_SECOND
    from exurail.track.irregularities import lookup_kernel
    c = snaps[0][0]

    def call(s):
        _c, q, qt, loads, prev = s
        c._key[:] = 0.0
        return C._forces_all(c.mode, *c._kargs, c.material, *c._irr, c.x_ref, q, qt, loads,
                             prev.copy(), c._geo, c.out, c._res, c._qa, c.status, c._key,
                             c._cache, True)
    for s in snaps[:3]:
        call(s)
    best = 1e9
    for _ in range(repeats):
        t0 = time.perf_counter()
        for s in snaps:
            call(s)
        best = min(best, (time.perf_counter() - t0) / len(snaps) / c.n)
    kind, table, params = c._kargs
    geo = np.empty_like(c._geo)
    two = tot = 0
    for s in snaps:
        for k in range(c.n):
            x = s[1][6 * k] + c.x_ref[k]
            al, ga, *_ = lookup_kernel(*c._irr, x)
            geometry_kernel(kind, table, params, s[1][6 * k + 1] - al, ga, geo)
            tot += 1
            if (geo[I_SECOND + 6] > 0.5 and geo[I_SECOND + 5] < SHARE_GAP_MAX) or \
                    (geo[I_SECOND + 13] > 0.5 and geo[I_SECOND + 12] < SHARE_GAP_MAX):
                two += 1
    return best * 1e6, two / max(tot, 1)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--distance", type=float, default=30.0,
                    help="vehicle LUT and floor runs [m] (at 30 m/s)")
    ap.add_argument("--reference-distance", type=float, default=6.0, help="reference run [m]")
    ap.add_argument("--wheelset-distance", type=float, default=30.0,
                    help="single wheelset run [m] (at its 5 m/s)")
    ap.add_argument("--step", type=float, default=None, help="vehicle LUT step [s]")
    ap.add_argument("--floor-variants", action="store_true",
                    help="also time the engine floor stripped step by step")
    args = ap.parse_args(argv)
    model = vehicle_model(args.distance, args.step)
    track = build_track(model, "new")
    irr = vehicle_irregularities(model)
    lut = build_method("lut", track, model, {})
    ref_model = vehicle_model(args.reference_distance)
    ref = build_method("reference", track, ref_model, {})
    ref_irr = vehicle_irregularities(ref_model)
    wmodel = load_model(ROOT / "models" / "single_wheelset").set(
        [f"distance_m={args.wheelset_distance!r}"])
    wtrack = build_track(wmodel, "new")
    wirr = irregularities_for(wmodel)
    wlut = build_method("lut", wtrack, wmodel, {})
    # compile / load every kernel once
    short = vehicle_model(0.6, args.step)
    V.simulate_vehicle(short, track, lut, vehicle_irregularities(short), "new", progress=False)
    V.simulate_vehicle(vehicle_model(0.3), track, ref, vehicle_irregularities(vehicle_model(0.3)),
                       "new", progress=False)
    simulate(wmodel.set(["distance_m=2"]), wtrack, wlut, wirr, "new", progress=False)
    with baseline_settings():
        V.simulate_vehicle(short, track, lut, vehicle_irregularities(short), "new",
                           progress=False)
    res = {k: [] for k in ("lut", "reference", "floor", "wheelset", "baseline_lut",
                           "baseline_floor", "kept_lut", "linear_lut", "linear_wheelset")}
    cpu = {"lut": [], "baseline_lut": [], "kept_lut": [], "linear_lut": []}
    lin_model = model.set(["integration=linear_implicit"])
    lin_wmodel = wmodel.set(["integration=linear_implicit"])
    V.simulate_vehicle(lin_model.set(["distance_m=0.6"]), track, lut, irr, "new",
                       progress=False)
    status = {}
    for _ in range(args.repeats):
        r, c = lut_run(model, track, lut, irr)
        res["lut"].append(r.rtf)
        cpu["lut"].append(c)
        status["lut"] = r.status
        res["floor"].append(floor_run(model, track, lut, irr))
        with baseline_settings():
            r, c = lut_run(model, track, lut, irr)
            res["baseline_lut"].append(r.rtf)
            cpu["baseline_lut"].append(c)
            status["baseline_lut"] = r.status
            res["baseline_floor"].append(floor_run(model, track, lut, irr))
        with kept_jacobian_settings():
            r, c = lut_run(model, track, lut, irr)
            res["kept_lut"].append(r.rtf)
            cpu["kept_lut"].append(c)
            status["kept_lut"] = r.status
        r, c = lut_run(lin_model, track, lut, irr)
        res["linear_lut"].append(r.rtf)
        cpu["linear_lut"].append(c)
        status["linear_lut"] = r.status
        r = simulate(wmodel, wtrack, wlut, wirr, "new", progress=False)
        res["wheelset"].append(r.rtf)
        status["wheelset"] = r.status
        r = simulate(lin_wmodel, wtrack, wlut, wirr, "new", progress=False)
        res["linear_wheelset"].append(r.rtf)
        status["linear_wheelset"] = r.status
        r = V.simulate_vehicle(ref_model, track, ref, ref_irr, "new", progress=False)
        res["reference"].append(r.rtf)
        status["reference"] = r.status
    counts, snaps = counted_run(model, track, lut, irr)
    with baseline_settings():
        base_counts, _snaps = counted_run(model, track, lut, irr)
    with kept_jacobian_settings():
        kept_counts, _snaps = counted_run(model, track, lut, irr)
    us_eval, two = kernel_cost(snaps)
    variants = floor_variants(model, track, lut, irr, args.repeats) if args.floor_variants \
        else None
    h = model["step_s"]
    steps = max(1, int(round(model["distance_m"] / model["speed_mps"] / h)))
    out = {"vehicle_lut_rtf": max(res["lut"]),
           "vehicle_reference_rtf": max(res["reference"]),
           "engine_floor_rtf": max(res["floor"]),
           "single_wheelset_lut_rtf": max(res["wheelset"]),
           "vehicle_lut_linear_implicit_rtf": max(res["linear_lut"]),
           "vehicle_lut_linear_implicit_cpu_us_per_step": min(cpu["linear_lut"]) / steps * 1e6,
           "single_wheelset_lut_linear_implicit_rtf": max(res["linear_wheelset"]),
           "contact_us_per_wheelset_evaluation": us_eval,
           "two_point_fraction": two,
           "vehicle_lut_us_per_step": h / max(res["lut"]) * 1e6,
           "engine_floor_us_per_step": h / max(res["floor"]) * 1e6,
           "vehicle_lut_cpu_us_per_step": min(cpu["lut"]) / steps * 1e6,
           "baseline_vehicle_lut_cpu_us_per_step": min(cpu["baseline_lut"]) / steps * 1e6,
           "baseline_vehicle_lut_rtf": max(res["baseline_lut"]),
           "kept_jacobian_vehicle_lut_rtf": max(res["kept_lut"]),
           "kept_jacobian_vehicle_lut_cpu_us_per_step": min(cpu["kept_lut"]) / steps * 1e6,
           "kept_jacobian_counted_run": kept_counts,
           "baseline_engine_floor_rtf": max(res["baseline_floor"]),
           "step_s": h, "reference_step_s": ref_model["reference_step_s"],
           "status": status, "counted_run": counts, "baseline_counted_run": base_counts,
           "floor_variants": variants,
           "spread": {k: [min(v), max(v)] for k, v in res.items()}}
    if args.json:
        print(json.dumps(out))
        return
    print(f"Manchester vehicle, tangent track with irregularities, {SPEED:g} m/s, S1002 new; "
          f"best of {args.repeats}; LUT h = {h} s over {args.distance:g} m, reference h = "
          f"{ref_model['reference_step_s']} s over {args.reference_distance:g} m")
    print(f"  vehicle LUT        real-time factor {out['vehicle_lut_rtf']:7.2f}  "
          f"({out['vehicle_lut_us_per_step']:.0f} us/step)  [goal >= 25]")
    print(f"  engine floor       real-time factor {out['engine_floor_rtf']:7.2f}  "
          f"({out['engine_floor_us_per_step']:.0f} us/step; zero contact forces)")
    print(f"  vehicle reference  real-time factor {out['vehicle_reference_rtf']:7.2f}  "
          "[goal >= 3]")
    print(f"  single wheelset LUT real-time factor {out['single_wheelset_lut_rtf']:6.2f}  "
          "[goal >= 150]")
    print(f"  integration = linear_implicit (opt-in; same rounds): vehicle LUT real-time factor "
          f"{out['vehicle_lut_linear_implicit_rtf']:.2f} (process CPU "
          f"{out['vehicle_lut_linear_implicit_cpu_us_per_step']:.0f} us/step), single "
          f"wheelset LUT {out['single_wheelset_lut_linear_implicit_rtf']:.2f}")
    print(f"  contact kernel {us_eval:.1f} us per wheelset evaluation "
          f"({two * 100:.0f} % with a second contact point)")
    print("  counted run (per step): " + ", ".join(
        f"{k} {v:.2f}" for k, v in counts.items() if k != "status"))
    print(f"  vehicle LUT solve, process CPU {out['vehicle_lut_cpu_us_per_step']:.0f} us/step; "
          f"before vspeed2 {out['baseline_vehicle_lut_cpu_us_per_step']:.0f} us/step")
    print(f"  before vspeed2 (same rounds): vehicle LUT {out['baseline_vehicle_lut_rtf']:.2f} "
          f"({h / out['baseline_vehicle_lut_rtf'] * 1e6:.0f} us/step), engine floor "
          f"{out['baseline_engine_floor_rtf']:.2f} "
          f"({h / out['baseline_engine_floor_rtf'] * 1e6:.0f} us/step)")
    print("  counted run before vspeed2 (per step): " + ", ".join(
        f"{k} {v:.2f}" for k, v in base_counts.items() if k != "status"))
    print(f"  Jacobian kept across steps (not adopted; same rounds): vehicle LUT "
          f"{out['kept_jacobian_vehicle_lut_rtf']:.2f}, process CPU "
          f"{out['kept_jacobian_vehicle_lut_cpu_us_per_step']:.0f} us/step")
    print("  counted run, Jacobian kept (per step): " + ", ".join(
        f"{k} {v:.2f}" for k, v in kept_counts.items() if k != "status"))
    if variants:
        print(f"  engine floor variants (best of {args.repeats} by CPU time; us per step):")
        for name, r in variants.items():
            print(f"    {name:68s} CPU {r['cpu_us_per_step']:6.0f}  wall "
                  f"{r['wall_us_per_step']:6.0f}  Newton {r['newton_iterations_per_step']:.2f}"
                  f"  Jacobians {r['jacobians_per_step']:.2f}")


if __name__ == "__main__":
    main()
