"""Benchmark: cost per step of N wheelsets in one Exudyn system (issue 10's scaling contract).

Each wheelset is a node with its ``x = V t`` and z/roll constraints and its wheel-rail contact
on ideal track (no irregularities), LUT method, S1002 new on 60E1 1/40, the main job's step
(``step_s``, 3 ms), Newton/Jacobian policy and linear solver by the system's size
(:func:`exurail.mbs.wheelset.simulation_settings` with ``unknowns``: Eigen's sparse LU above
``SPARSE_ABOVE`` = 100 unknowns, i.e. at 16 wheelsets, dense at 1 and 4).
The wheelsets start 3 mm off the centre line (so that they move: on ideal track a centred
wheelset would stay put), 3 m apart along the track; they are independent (no suspension).

For every N, in the same run and alternating, best of ``--repeats``:

* ``us_per_step``: wall time of ``SolveDynamic`` per step [us] (compilation excluded: a warm-up
  solve first);
* ``engine_floor_us_per_step``: the same N-body model with zero contact forces (the contact
  element's force and Jacobian user functions replaced by ones returning preallocated zeros,
  no pre-step; the constraints unchanged);
* ``newton_iterations_per_step``: Exudyn's Newton iterations per step (``it.newtonStepsCount``);
* ``cpu_us_per_step``: process CPU time of ``SolveDynamic`` per step [us] (less sensitive than the
  wall time to other jobs on a shared machine);
* ``callbacks_per_step``: Python user-function calls per step, counted in a separate solve by
  wrapping every user function of the system (objects' ``*UserFunction`` parameters and the
  pre-step).

    python benchmarks/bench_scaling.py [--json] [--repeats 3] [--time 1.5]
        [--structure element|separate] [--n 1,4,16]

``--structure separate``: one contact element, z/roll constraint and x constraint per wheelset
(:func:`exurail.mbs.wheelset.add_wheelset` N times, the structure before issue 10);
``element``: one contact element over all wheelsets
(:func:`exurail.mbs.contact.create_wheel_rail_contact`) where available.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import exudyn as exu

import exurail.mbs.wheelset as W
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import from_spec
from exurail.vehicle.wheelset import WheelsetParameters

Y0 = 0.003
SPACING = 3.0


def _params(model):
    return WheelsetParameters(mass=model["mass_kg"], inertia_roll=model["inertia_roll_kgm2"],
                              inertia_yaw=model["inertia_yaw_kgm2"],
                              inertia_spin=model["inertia_spin_kgm2"],
                              gravity=model["gravity_mps2"], axle_load=model["axle_load_N"])


def build(n, structure, method, model, t_end):
    """An Exudyn system with ``n`` wheelsets; returns ``(SC, mbs, contact_objects, prestep)``."""
    speed = model["speed_mps"]
    irr = from_spec("none", speed * t_end + SPACING * n + 2.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    params = _params(model)
    x0s = [irr.x0 + 1.0 + SPACING * k for k in range(n)]
    kw = dict(friction=model["friction"], young=model["young_Pa"], poisson=model["poisson"],
              normal_forces=model["normal_forces"])
    if structure == "separate":
        cs = [W.add_wheelset(mbs, method, irr, speed, params, y0=Y0, x0=x, **kw) for x in x0s]
        pre = W.install_pre_step(mbs, cs)
        objects = [c.contact_object for c in cs]
    else:
        from exurail.mbs.contact import create_wheel_rail_contact
        ws = create_wheel_rail_contact(mbs, method, irr, speed, params, y0=[Y0] * n, x0=x0s,
                                       **kw)
        pre = ws.pre_step
        objects = [ws.contact_object]
    return SC, mbs, objects, pre


def zero_contact(mbs, objects):
    """Replace the contact element's force and Jacobian by preallocated zeros; no pre-step."""
    for o in objects:
        nc = len(mbs.GetObject(o)["nodeNumbers"]) * 6
        zf, zj = np.zeros(nc), np.zeros((nc, nc))
        mbs.SetObjectParameter(o, "forceUserFunction", lambda mbs_, t, i, q, q_t: zf)
        mbs.SetObjectParameter(o, "jacobianUserFunction",
                               lambda mbs_, t, i, q, q_t, fq, fqt: zj)
    mbs.SetPreStepUserFunction(0)


def count_callbacks(mbs, pre):
    """Wrap every Python user function of ``mbs`` with a counter; returns the counter."""
    count = [0]

    def wrap(f):
        def g(*a):
            count[0] += 1
            return f(*a)
        return g
    for i in range(mbs.systemData.NumberOfObjects()):
        for key, val in mbs.GetObject(i).items():
            if isinstance(val, dict):             # {'function': f, 'type': 'Python'}
                val = val.get("function")
            if key.endswith(("UserFunction", "UserFunction_t")) and callable(val):
                mbs.SetObjectParameter(i, key, wrap(val))
    if pre is not None:
        mbs.SetPreStepUserFunction(wrap(pre))
    return count


def solve(n, structure, method, model, t_end, zero=False, counted=False):
    SC, mbs, objects, pre = build(n, structure, method, model, t_end)
    if zero:
        zero_contact(mbs, objects)
        pre = None
    count = count_callbacks(mbs, pre) if counted else None
    mbs.Assemble()
    ss = W.simulation_settings(t_end, model["step_s"], unknowns=W.system_unknowns(mbs))
    steps = ss.timeIntegration.numberOfSteps
    exu.config.printToConsole = False
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        mbs.SolveDynamic(ss)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0
    finally:
        exu.config.printToConsole = True
    it = mbs.sys["dynamicSolver"].it
    newton = it.newtonStepsCount / steps
    return (wall / steps * 1e6, (count[0] / steps if counted else None), wall, steps, newton,
            cpu / steps * 1e6)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.5, help="simulated seconds per solve")
    ap.add_argument("--structure", choices=("element", "separate"), default=None)
    ap.add_argument("--n", default="1,4,16")
    args = ap.parse_args(argv)
    structure = args.structure
    if structure is None:
        try:
            import exurail.mbs.contact  # noqa: F401
            structure = "element"
        except ImportError:
            structure = "separate"
    ns = [int(s) for s in args.n.split(",")]
    model = load_model()
    track = build_track(model, "new")
    method = build_method("lut", track, model)
    solve(1, structure, method, model, 0.03)                 # compile / load the kernels
    total = {n: [] for n in ns}
    cpu = {n: [] for n in ns}
    floor = {n: [] for n in ns}
    calls = {}
    newton = {}
    for _ in range(args.repeats):
        for n in ns:
            r = solve(n, structure, method, model, args.time)
            total[n].append(r[0])
            cpu[n].append(r[5])
            floor[n].append(solve(n, structure, method, model, args.time, zero=True)[0])
    for n in ns:
        calls[n] = solve(n, structure, method, model, min(args.time, 0.3), counted=True)[1]
        newton[n] = solve(n, structure, method, model, args.time)[4]
    result = {"us_per_step": {str(n): min(total[n]) for n in ns},
              "callbacks_per_step": {str(n): calls[n] for n in ns},
              "engine_floor_us_per_step": {str(n): min(floor[n]) for n in ns},
              "newton_iterations_per_step": {str(n): newton[n] for n in ns},
              "cpu_us_per_step": {str(n): min(cpu[n]) for n in ns}}
    if args.json:
        print(json.dumps(result))
        return
    h = model["step_s"]
    print(f"structure: {structure}; LUT, S1002 new, ideal track, y0 = {Y0 * 1e3:g} mm, "
          f"h = {h} s, {args.time} s simulated per solve, best of {args.repeats} "
          "(spread: min-max)")
    print(f"{'N':>3s} {'us/step':>16s} {'floor us/step':>16s} {'own us/step':>11s} "
          f"{'callbacks/step':>14s}")
    for n in ns:
        own = min(total[n]) - min(floor[n])
        print(f"{n:3d} {min(total[n]):7.1f} ({min(total[n]):.0f}-{max(total[n]):.0f})"
              f" {min(floor[n]):7.1f} ({min(floor[n]):.0f}-{max(floor[n]):.0f}) {own:11.1f} "
              f"{calls[n]:14.1f}")
    if 1 in total:
        print(f"single wheelset: solver real-time factor {h / (min(total[1]) * 1e-6):.1f} "
              f"(floor {h / (min(floor[1]) * 1e-6):.1f})")
    if 1 in total and 16 in total:
        own1 = min(total[1]) - min(floor[1])
        own16 = min(total[16]) - min(floor[16])
        print(f"16 vs 1: own cost x{own16 / own1:.1f} (goal <= 8), whole step "
              f"x{min(total[16]) / min(total[1]):.1f} (goal <= 8), callbacks "
              f"{calls[1]:.1f} -> {calls[16]:.1f} (goal: not growing)")


if __name__ == "__main__":
    sys.exit(main())
