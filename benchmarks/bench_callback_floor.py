"""Benchmark: what Exudyn itself costs per step, and per Python callback, on this machine.

Issue 10 states that "Exudyn itself integrates a rigid body with one Python force callback at
about 4 us per step at h = 3 ms (~750x real time)". This script measures that premise in one
run: a free rigid body (``NodeType.RotationRxyz``, 1000 kg, gravity), generalized-alpha with
modified Newton at h = 3 ms and exurail's Newton policy (the Jacobian renewed at every step,
spectral radius 0: :func:`exurail.mbs.wheelset.simulation_settings`; ``--exudyn-defaults``
for Exudyn's, which keeps the Jacobian across steps), Eigen's dense LU, no solution file, 2000
steps, and

* ``bare``: no user function at all;
* ``cb``: an ``ObjectGenericODE2`` spanning the node with a ``forceUserFunction`` returning
  zeros;
* ``cb+jac``: the same with a ``jacobianUserFunction`` returning zeros;

alternating, best of ``--repeats`` by process CPU time. It prints the CPU per step, the
real-time factor by CPU, the Python callbacks and Newton iterations per step, and the cost per
callback ``(case - bare) / callbacks`` for both cases: the price of one call from Exudyn into
Python (argument conversion included) with nothing done inside it. Nothing of exurail is used.
The machine's speed changes by up to 2x within minutes (docs/benchmarks.md): run it beside
the figures it is compared with.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import exudyn as exu
from exudyn.utilities import InertiaCuboid, ObjectGenericODE2

STEP = 3e-3


def run(callback: bool, jacobian: bool, steps: int = 2000, exurail_policy: bool = True) -> dict:
    """One solve; CPU per step [us], callbacks and Newton iterations per step."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    b = mbs.CreateRigidBody(inertia=InertiaCuboid(1000.0, [1.0, 1.0, 1.0]),
                            referencePosition=[0.0, 0.0, 0.0], gravity=[0.0, 0.0, -9.81],
                            nodeType=exu.NodeType.RotationRxyz, returnDict=True)
    calls = [0]
    if callback:
        zero6, zero66 = np.zeros(6), np.zeros((6, 6))

        def force(mbs_, t, i, q, q_t):
            calls[0] += 1
            return zero6

        kw = dict(nodeNumbers=[b["nodeNumber"]], massMatrix=exu.MatrixContainer(),
                  forceUserFunction=force)
        if jacobian:
            def jac(mbs_, t, i, q, q_t, fq, fqt):
                calls[0] += 1
                return zero66
            kw["jacobianUserFunction"] = jac
        mbs.AddObject(ObjectGenericODE2(**kw))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime, ti.numberOfSteps, ti.verboseMode = steps * STEP, steps, 0
    ti.newton.useModifiedNewton = True
    if exurail_policy:
        ti.newton.modifiedNewtonJacUpdatePerStep = True
        ti.generalizedAlpha.spectralRadius = 0.0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenDense
    ss.solution.file.write = False
    exu.config.printToConsole = False
    try:
        c0 = time.process_time()
        mbs.SolveDynamic(ss)
        cpu = time.process_time() - c0
    finally:
        exu.config.printToConsole = True
    it = mbs.sys["dynamicSolver"].it
    return {"cpu_us_per_step": cpu / steps * 1e6, "callbacks_per_step": calls[0] / steps,
            "newton_iterations_per_step": it.newtonStepsCount / steps}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--exudyn-defaults", action="store_true",
                    help="Exudyn's Newton defaults (the Jacobian kept across steps)")
    args = ap.parse_args(argv)
    cases = {"bare": (False, False), "cb": (True, False), "cb+jac": (True, True)}
    best = {}
    for _ in range(args.repeats):
        for name, (cb, jac) in cases.items():
            r = run(cb, jac, exurail_policy=not args.exudyn_defaults)
            if name not in best or r["cpu_us_per_step"] < best[name]["cpu_us_per_step"]:
                best[name] = r
    per_call = {name: (best[name]["cpu_us_per_step"] - best["bare"]["cpu_us_per_step"])
                / best[name]["callbacks_per_step"] for name in ("cb", "cb+jac")}
    if args.json:
        print(json.dumps({"cases": best, "us_per_callback": per_call}))
        return 0
    policy = "Exudyn's Newton defaults" if args.exudyn_defaults else "exurail's Newton policy"
    print(f"one free rigid body, generalized-alpha h = {STEP} s, {policy}, best of "
          f"{args.repeats} by process CPU")
    for name, r in best.items():
        print(f"  {name:7s} {r['cpu_us_per_step']:6.2f} us CPU per step "
              f"({STEP / (r['cpu_us_per_step'] * 1e-6):5.0f}x), "
              f"{r['callbacks_per_step']:.2f} callbacks, "
              f"{r['newton_iterations_per_step']:.2f} Newton iterations per step")
    print(f"  one Python callback from Exudyn (nothing inside), (case - bare) / callbacks: "
          f"{per_call['cb']:.2f} us (cb: force calls only, Exudyn differentiates them when it "
          f"renews the Jacobian), {per_call['cb+jac']:.2f} us (cb+jac: a 6x6 Jacobian returned)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
