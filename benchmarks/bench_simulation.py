"""Benchmark: real-time factor (simulated seconds per wall second of the solve) of each contact
method and of the reference model on the source study's scenario (150 m at 5 m/s, default
irregularities), beside two baselines in the same run: the engine floor (the same Exudyn model,
constraints and callbacks with zero contact forces) and the cost of one contact evaluation.

    python benchmarks/bench_simulation.py [--repeats 3] [--profile new|worn]
"""

import argparse
import time

import numpy as np

import exurail.mbs.wheelset as W
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate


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
    for name in ("lut", "expfit", "conicity", "reference"):
        m = build_method(name, track, model)
        simulate(model.set(["distance_m=2"]), track, m, irr, args.profile, progress=False)
        best, _calls = None, 0
        for _ in range(args.repeats):
            r = simulate(model, track, m, irr, args.profile, progress=False)
            if best is None or r.wall_s < best.wall_s:
                best = r
        # cost of one evaluation of the contact user function (Python callback + kernel)
        import exudyn as exu
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        add = W.add_reference_wheelset if name == "reference" else W.add_wheelset
        c = add(mbs, m, irr, model["speed_mps"])
        q = np.array([1.0, 0.001, -1.5e-5, 0.0, 0.001, 0.0])
        v = np.array([5.0, 0.0, 0.0, 0.0, 0.0, -10.87])
        n = 20000
        t0 = time.perf_counter()
        for _ in range(n):
            c.force(mbs, 0.2, 0, q, v)
        per_call = (time.perf_counter() - t0) / n
        rows.append((name, best.status, best.wall_s, best.rtf, per_call))
    # engine floor: zero contact forces, same model otherwise
    zero6, zero66 = np.zeros(6), np.zeros((6, 6))
    force, jac = W.WheelsetContact.force, W.WheelsetContact.jacobian
    W.WheelsetContact.force = lambda self, mbs, t, i, q, q_t: zero6
    W.WheelsetContact.jacobian = lambda self, mbs, t, i, q, q_t, a, b: zero66
    try:
        m = build_method("conicity", track, model)
        floor = min((simulate(model, track, m, irr, args.profile, progress=False)
                     for _ in range(args.repeats)), key=lambda r: r.wall_s)
    finally:
        W.WheelsetContact.force, W.WheelsetContact.jacobian = force, jac
    print(f"{'method':10s} {'status':10s} {'solve [s]':>10s} {'real-time factor':>17s} "
          f"{'contact call [us]':>18s}")
    for name, status, wall, rtf, per_call in rows:
        print(f"{name:10s} {status:10s} {wall:10.2f} {rtf:17.1f} {per_call * 1e6:18.2f}")
    print(f"{'floor':10s} {'(zero contact forces)':21s} {floor.wall_s:.2f} s, real-time factor "
          f"{floor.rtf:.1f}")


if __name__ == "__main__":
    main()
