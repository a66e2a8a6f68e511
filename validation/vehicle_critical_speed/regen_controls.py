"""Control runs of the 2026-12-16 regeneration (not part of the procedure; chosen after the
rows were seen): single constant-speed LUT runs from the 5 mm disturbance, longer than the
procedure made them, with the amplitude of every 1 s window and the procedure's verdict
(:func:`exurail.scenarios.vehicle_stability.classify`) on the whole run. Results in
``figures/regen_controls.json``.

    .venv/bin/python validation/vehicle_critical_speed/regen_controls.py [NAME ...]
"""

import json
import sys
from pathlib import Path

import numpy as np

import exurail.scenarios.vehicle_stability as vs
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"
#: name -> (profile, --set overrides, speed [m/s], duration [s])
CONTROLS = {
    "new_lut_wet_51.93_48s": ("new", ["polach=wet"], 51.928921787569614, 48.0),
    "worn_lut_wet_15.91_96s": ("worn", ["polach=wet"], 15.9134886982683, 96.0),
    "worn_lut_wet_15.59_96s": ("worn", ["polach=wet"], 15.594, 96.0),
    "worn_lut_wet_14.95_96s": ("worn", ["polach=wet"], 14.954, 96.0),
    "worn_lut_wet_12.00_96s": ("worn", ["polach=wet"], 12.0, 96.0),
    "worn_lut_wet_9.835_96s": ("worn", ["polach=wet"], 9.835, 96.0),
}


def control(prof, sets, v, dur, y_d=0.005, window=1.0):
    model = load_model(MODEL).set(sets)
    track = build_track(model, prof)
    method = build_method("lut", track, model)
    r = vs.run_vehicle_constant_speed(model, track, method, v, dur, y_d)
    t = np.asarray(r.data["t_s"])
    ys = [np.asarray(r.data[f"y_{i}_m"]) for i in range(1, len(model.vehicle.wheelset_x_m) + 1)]
    kind, a_last, a_prev, bounded, rate = vs.classify(t, ys, r.status == "complete", window, y_d)
    a_w = []
    for k in range(int(round(t[-1] / window))):
        m = (t >= k * window) & (t < (k + 1) * window)
        if m.any():
            a_w.append(max(float(y[m].max() - y[m].min()) / 2 for y in ys))
    return {"profile": prof, "sets": sets, "speed_mps": v, "duration_s": dur,
            "status": r.status, "message": r.message, "outcome": kind, "amplitude_m": a_last,
            "amplitude_prev_m": a_prev, "bounded": bool(bounded), "growth_rate_per_s": rate,
            "amplitude_per_window_m": a_w}


def main(names):
    path = HERE / "figures" / "regen_controls.json"
    res = json.loads(path.read_text()) if path.exists() else {}
    for name in names or list(CONTROLS):
        res[name] = control(*CONTROLS[name])
        sys.stderr.write(f"{name}: {res[name]['outcome']}, A = "
                         f"{res[name]['amplitude_m'] * 1e3:.3f} mm\n")
        path.write_text(json.dumps(res, indent=1, default=float))


if __name__ == "__main__":
    main(sys.argv[1:])
