"""Benchmark: real-time factor (simulated seconds per wall second of the solve) of each contact
method and of the reference model on the source study's scenario (150 m at 5 m/s, default
irregularities), beside baselines in the same run: the floor (the same model and run with the
contact element's force and Jacobian returning zeros, its pre-step and the recorder kept), the
engine (the same without the element's pre-step: Exudyn, the x and z/roll constraints with their
user functions, the zero-returning callbacks and the recorder hook), both lower bounds (zero
forces need fewer Newton iterations), an upper bound of the machine's speed for this
scenario ("bare": Exudyn alone on the wheelset's rigid body with the run's settings, no user
function; "bare+cb": the same with one Python force and Jacobian callback returning zeros; both
converge in one Newton iteration per step, so the bound is not tight), and the cost of one contact user-function call of the
element the run builds; the constraint methods also with ``integration = linear_implicit``
("(li)": the forces and z/roll rows linearised once per step, no call from Exudyn into Python
during the solve). Wall times: compare within one run.

    python benchmarks/bench_simulation.py [--repeats 3] [--profile new|worn]
"""

import argparse
import math
import time

import numpy as np

import exurail.mbs.wheelset as W
from exurail.mbs.contact import create_wheel_rail_contact
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate


def _zero_contact_run(model, track, irr, args, patch):
    """The best of ``args.repeats`` conicity runs with the contact element's user functions in
    ``patch`` replaced by zero-returning ones; with the patched calls counted per step."""
    from exurail.mbs.contact import WheelRailContact
    calls = {"force": 0, "jacobian": 0, "pre_step": 0}

    def force(self, mbs, t, i, q, q_t):
        calls["force"] += 1
        return _zeros(self, "_zero_res", self._res.shape)

    def jacobian(self, mbs, t, i, q, q_t, f_q, f_qt):
        calls["jacobian"] += 1
        return _zeros(self, "_zero_jac", self._jac.shape)

    def pre_step(self, mbs, t):
        calls["pre_step"] += 1
        return True

    repl = {"force": force, "jacobian": jacobian, "pre_step": pre_step}
    saved = {k: getattr(WheelRailContact, k) for k in patch}
    try:
        for k in patch:
            setattr(WheelRailContact, k, repl[k])
        m = build_method("conicity", track, model)
        best = None
        for _ in range(args.repeats):
            for k in calls:
                calls[k] = 0
            r = simulate(model, track, m, irr, args.profile, progress=False)
            if best is None or r.wall_s < best[0].wall_s:
                best = (r, dict(calls))
    finally:
        for k, f in saved.items():
            setattr(WheelRailContact, k, f)
    r, counted = best
    steps = max(1, round(r.simulated_s / model["step_s"]))
    need = {"force": steps, "jacobian": 1, "pre_step": steps}
    short = {k: counted[k] for k in patch if counted[k] < need[k]}
    if r.status != "complete" or short:
        raise RuntimeError(f"the zero-force run did not reach the run's contact element or did "
                           f"not complete ({r.status}; patched calls {short} in {steps} steps)")
    return r, {k: v / steps for k, v in counted.items()}


def _bare_run(model, args, callback):
    """The best of ``args.repeats`` runs of Exudyn alone on the wheelset's rigid body: the run's
    node, body, gravity and ``x`` constraint (``exurail.mbs.wheelset._add_body``), ``z`` and roll
    held by Exudyn's own coordinate constraints, the run's solver settings and step, over the
    run's simulated time; no exurail code in the step. With ``callback`` an
    ``ObjectGenericODE2`` on the node adds one Python force and one Python Jacobian user
    function returning preallocated zeros (the least a contact callback can cost). This is the
    machine's ceiling for the single-wheelset scenario at this step, measured in the same run.

    An upper bound, not a tight one: with no contact force and z, roll held by linear
    constraints Newton converges in one iteration per step (2 force and 1 Jacobian calls per
    step with the callback), where a contact run needs 2-5 force evaluations.

    Returns
    -------
    (float, float, bool)
        solve wall time [s] and process CPU time [s] of the best run, and whether every run
        completed
    """
    import exudyn as exu
    from exudyn.itemInterface import (CoordinateConstraint, MarkerNodeCoordinate,
                                      NodePointGround, ObjectGenericODE2)
    from exurail.vehicle.wheelset import WheelsetParameters
    params = WheelsetParameters(mass=model["mass_kg"], inertia_roll=model["inertia_roll_kgm2"],
                                inertia_yaw=model["inertia_yaw_kgm2"],
                                inertia_spin=model["inertia_spin_kgm2"],
                                gravity=model["gravity_mps2"], axle_load=model["axle_load_N"])
    end = model["distance_m"] / model["speed_mps"]
    best, done = None, True
    for _ in range(args.repeats):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        c = type("Bare", (), {})()
        v = model["speed_mps"]
        W._add_body(mbs, c, 0.0, params, v, 0.46, [0.0] * 6, v / 0.46,
                    x_constraint="velocity")
        g = mbs.AddNode(NodePointGround())
        mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0))
        for k in (2, 3):
            mk = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=c.node, coordinate=k))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mg, mk]))
        if callback:
            res, jac = np.zeros(6), np.zeros((6, 6))
            mbs.AddObject(ObjectGenericODE2(
                nodeNumbers=[c.node], massMatrix=exu.MatrixContainer(),
                forceUserFunction=lambda mbs_, t, i, q, q_t: res,
                jacobianUserFunction=lambda mbs_, t, i, q, q_t, fq, fqt: jac))
        mbs.Assemble()
        ss = W.simulation_settings(end, model["step_s"])
        t0, c0 = time.perf_counter(), time.process_time()
        exu.config.printToConsole = False
        try:
            ok = bool(mbs.SolveDynamic(ss))
        finally:
            exu.config.printToConsole = True
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        done = done and ok
        if best is None or wall < best[0]:
            best = (wall, cpu)
    return (*best, done)


def _zeros(obj, name, shape):
    z = getattr(obj, name, None)
    if z is None:
        z = np.zeros(shape)
        setattr(obj, name, z)
    return z


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--profile", default="new", choices=("new", "worn"))
    args = ap.parse_args()
    model = load_model()
    track = build_track(model, args.profile)
    irr = irregularities_for(model)
    simulated = model["distance_m"] / model["speed_mps"]
    print(f"scenario: {model['distance_m']:g} m at {model['speed_mps']:g} m/s ({simulated:g} s), "
          f"profile {args.profile}, generalized-alpha h = {model['step_s']} s "
          f"(reference {model['reference_step_s']} s), "
          f"best of {args.repeats}")
    rows = []
    cases = [(n, "newton") for n in ("lut", "expfit", "conicity", "reference")] + [
        (n, "linear_implicit") for n in ("lut", "expfit", "conicity")]
    built = {}
    for name, integration in cases:
        if name not in built:
            built[name] = build_method(name, track, model)
        m = built[name]
        mi = model.set([f"integration={integration}"])
        simulate(mi.set(["distance_m=2"]), track, m, irr, args.profile, progress=False)
        best, _calls = None, 0
        for _ in range(args.repeats):
            r = simulate(mi, track, m, irr, args.profile, progress=False)
            if best is None or r.wall_s < best.wall_s:
                best = r
        label = name if integration == "newton" else f"{name} (li)"
        if integration != "newton":
            # no contact call from Exudyn: one linearisation per step (WheelRailContact.
            # _linearise) in the pre-step instead
            rows.append((label, best.status, best.wall_s, best.rtf, math.nan))
            continue
        # cost of one evaluation of the contact user function (Python callback + kernel)
        import exudyn as exu
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        # the element the run builds: WheelRailContact for the constraint methods (one compiled
        # call over its wheelsets, here one), the reference's own element
        if name == "reference":
            c = W.add_reference_wheelset(mbs, m, irr, model["speed_mps"])
        else:
            c = create_wheel_rail_contact(mbs, m, irr, model["speed_mps"], x0=[0.0])
        q = np.array([1.0, 0.001, -1.5e-5, 0.0, 0.001, 0.0])
        v = np.array([5.0, 0.0, 0.0, 0.0, 0.0, -10.87])
        n = 20000
        t0 = time.perf_counter()
        for _ in range(n):
            c.force(mbs, 0.2, 0, q, v)
        per_call = (time.perf_counter() - t0) / n
        rows.append((label, best.status, best.wall_s, best.rtf, per_call))
    # the floors: the same model and run with zero contact forces. The constraint methods'
    # element is exurail.mbs.contact.WheelRailContact (one compiled call for all wheelsets):
    # its force and Jacobian user functions replaced by ones returning preallocated zeros.
    # "floor" keeps exurail's pre-step (the converged state's contact evaluation, the checks)
    # and the run's recorder; "engine" replaces the element's pre-step too (left: Exudyn, the
    # x = V t constraint, the z/roll constraint's own user functions, the zero-returning
    # callbacks and the recorder hook). Both are lower bounds of the structure's cost, not its
    # cost in a run: with zero forces Newton needs 2 force evaluations per step, a contact run
    # 4-5. Each is checked to have run: a patch that misses the element the run builds (as the
    # WheelsetContact patch did after the single-wheelset path moved to WheelRailContact,
    # 2026-12-16) would time the full contact instead.
    floors = {}
    for label, patch in (("floor", ("force", "jacobian")),
                         ("engine", ("force", "jacobian", "pre_step"))):
        floors[label] = _zero_contact_run(model, track, irr, args, patch)
    bare = {label: _bare_run(model, args, cb) for label, cb in (("bare", False),
                                                                 ("bare+cb", True))}
    print(f"{'method':14s} {'status':10s} {'solve [s]':>10s} {'real-time factor':>17s} "
          f"{'contact call [us]':>18s}")
    for name, status, wall, rtf, per_call in rows:
        call = "-" if math.isnan(per_call) else f"{per_call * 1e6:.2f}"
        print(f"{name:14s} {status:10s} {wall:10.2f} {rtf:17.1f} {call:>18s}")
    for label, (r, calls) in floors.items():
        what = ("zero contact forces, exurail's pre-step kept" if label == "floor" else
                "zero contact forces, no element pre-step")
        counted = f"{calls['force']:.2f} force, {calls['jacobian']:.2f} Jacobian" + (
            f", {calls['pre_step']:.2f} pre-step" if label == "engine" else "")
        print(f"{label:14s} {r.status:10s} {r.wall_s:10.2f} {r.rtf:17.1f}   ({what}; "
              f"{counted} calls per step)")
    for label, (wall, cpu, done) in bare.items():
        what = ("Exudyn alone: the wheelset's rigid body, x, z and roll held by Exudyn's own "
                "constraints, no user function" if label == "bare" else
                "the same with one Python force and Jacobian callback returning zeros")
        per_step = cpu / (simulated / model["step_s"])
        print(f"{label:14s} {'complete' if done else 'failed':10s} {wall:10.2f} "
              f"{simulated / wall:17.1f}   ({what}; an upper bound, one Newton iteration per "
              f"step; {per_step * 1e6:.1f} us CPU per step = {model['step_s'] / per_step:.0f}x "
              "by CPU)")


if __name__ == "__main__":
    main()
