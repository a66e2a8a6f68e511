"""The reference's new-S1002 cycle at 46.25 m/s, measured at every solver step (issue 13,
validation/vehicle_critical_speed, not run in CI): the study's procedure's run (every wheelset
5 mm to the left, ideal tangent track) 12 s long, a control of the bisection's 3 s verdict at
its boundary; and, over its last 2 s, how often each wheel's main contact point swaps between
the two tread minima of new S1002's centre (a jump of the contact angle by more than 0.015 rad
from one solver step to the next) and the normal force's step at a swap against the other
steps. Writes ``figures/reference_swaps.json``.

    .venv/bin/python validation/vehicle_critical_speed/reference_swaps.py [SPEED DURATION [OUT]]

(OUT: the JSON file's name in ``figures/``, default ``reference_swaps.json``.)
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from exurail.methods.contact_forces import OUT_KEYS
from exurail.mbs import wheelset as W
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_stability import (envelope, growth_rate, hunting_frequency,
                                                 run_vehicle_constant_speed)

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"
#: a swap: the main contact's angle jumps by more than this in one solver step [rad] (the two
#: minima's angles are 0.019-0.028 and 0.064-0.066 rad; a step's smooth change is < 0.002 rad)
SWAP_RAD = 0.015


def main(argv):
    speed, dur = (float(argv[0]), float(argv[1])) if argv else (46.25, 12.0)
    out_name = argv[2] if len(argv) > 2 else "reference_swaps.json"
    K = {k: i for i, k in enumerate(OUT_KEYS)}
    model = load_model(MODEL)
    track = build_track(model, "new")
    method = build_method("reference", track, model)
    rec = {}
    orig = W.ReferenceContact.pre_step

    def pre(self, mbs, t):            # after every converged step: the element's outputs
        r = orig(self, mbs, t)
        o = self._out
        rec.setdefault(id(self), []).append(
            (t, o[K["N_left"]], o[K["N_right"]], o[K["delta_left"]], o[K["delta_right"]],
             o[K["N2_left"]], o[K["N2_right"]]))
        return r

    W.ReferenceContact.pre_step = pre
    t0 = time.perf_counter()
    try:
        r = run_vehicle_constant_speed(model, track, method, speed, dur, 0.005)
    finally:
        W.ReferenceContact.pre_step = orig
    d = r.data
    t = d["t_s"]
    tc, amps = envelope(t, [d[f"y_{i}_m"] for i in range(1, 5)], 1.0)
    _u, first = np.unique(t, return_index=True)
    keep = np.zeros(t.size, dtype=bool)
    keep[first] = True
    sel = keep & (t >= 1.0)
    doc = {"speed_mps": speed, "duration_s": dur, "status": r.status, "message": r.message,
           "wall_s": time.perf_counter() - t0,
           "amplitude_windows_mm": [float(a * 1e3) for a in amps],
           "growth_rate_last3_per_s": float(growth_rate(tc[-3:], amps[-3:])),
           "f0_Hz": float(hunting_frequency(t[sel], d["y_1_m"][sel])), "wheels": []}
    for k, rows in enumerate(rec.values()):
        a = np.array(rows)
        a = a[a[:, 0] >= a[-1, 0] - 2.0]
        for side, name in enumerate("LR"):
            n, dl = a[:, 1 + side], a[:, 3 + side]
            dn = np.abs(np.diff(n))
            nt = n + a[:, 5 + side]
            dt = np.abs(np.diff(nt))
            sw = np.abs(np.diff(dl)) > SWAP_RAD
            doc["wheels"].append({
                "wheel": f"{k + 1}{name}", "steps": int(n.size), "swaps": int(sw.sum()),
                "dN_at_swaps_mean_N": float(dn[sw].mean()) if sw.any() else None,
                "dN_at_swaps_max_N": float(dn[sw].max()) if sw.any() else None,
                "dN_other_steps_mean_N": float(dn[~sw].mean()),
                "N_min_N": float(n.min()), "N_max_N": float(n.max()),
                "delta_min_rad": float(dl.min()), "delta_max_rad": float(dl.max()),
                "N2_max_N": float(a[:, 5 + side].max()),
                # the wheel's total normal force (its main contact and the others)
                "dNtot_at_swaps_max_N": (float(dt[sw].max()) if sw.any() else None),
                "dNtot_steps_max_N": float(dt.max()),
                "dNtot_other_steps_mean_N": float(dt[~sw].mean()),
                "Ntot_min_N": float(nt.min()), "Ntot_max_N": float(nt.max())})
    out = HERE / "figures" / out_name
    out.write_text(json.dumps(doc, indent=1))
    print(json.dumps({k: v for k, v in doc.items() if k != "wheels"}, indent=1))
    for w in doc["wheels"]:
        print(w)


if __name__ == "__main__":
    main(sys.argv[1:])
