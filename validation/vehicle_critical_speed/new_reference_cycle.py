"""What the reference's new-S1002 oscillation is, against the LUT's limit cycle (issue 13,
validation/vehicle_critical_speed, not run in CI): constant-speed runs of the study's procedure
(every wheelset 5 mm to the left, ideal tangent track), longer than the bisection's, and per run
the measured quantities of the last windows: envelope (1 s windows) and its growth rate, the
spectral peak of the leading wheelset's y, the largest contact angle (flange contact), the
second contact point's normal force (two-point contact), the wheel loads Q against the static
one, the largest |Y|. Writes ``figures/new_reference_cycle.json`` and
``figures/new_reference_cycle.png``.

    .venv/bin/python validation/vehicle_critical_speed/new_reference_cycle.py [RUN ...]

RUN: the names of RUNS (default all). The runs were chosen before their results were known:
the reference at 47.50 m/s (its lowest persisting speed in the regenerated bisection, whose
boundary run would have been repeated 6 and 12 s long had the 46.25 m/s run not failed) and at
62.26 m/s (the LUT's V_c), the LUT at 62.26 m/s (its limit cycle) and at 47.50 m/s; and the
failing 46.25 m/s reference run with the time step halved (is the failure numerical?).
"""

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_stability import (envelope, growth_rate, hunting_frequency,
                                                 run_vehicle_constant_speed)

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"
OUT = HERE / "figures"

#: name -> (method, speed [m/s], duration [s], --set overrides[, profile (default new)])
RUNS = {
    "reference_47.50": ("reference", 47.5, 12.0, []),
    "lut_62.26": ("lut", 62.255633068217364, 12.0, []),
    "lut_47.50": ("lut", 47.5, 12.0, []),
    "reference_62.26": ("reference", 62.255633068217364, 6.0, []),
    "reference_46.25_step1.5ms": ("reference", 46.25, 3.0, ["step_s=0.0015"]),
    # added after the runs above (the reference's wheel loads chatter on new S1002): the same
    # at 47.50 m/s on the worn profile, whose reference and LUT critical speeds agree
    "reference_worn_47.50": ("reference", 47.5, 3.0, [], "worn"),
}
#: contact angle above which a contact point counts as on the flange [rad] (S1002's tread
#: angles stay below ~0.1 rad within the flange gap; its flange flank is ~1.2 rad)
FLANGE_RAD = 0.35


def measure(d, status, message, model, window=1.0, last=2.0):
    """The measured quantities of one run (module docstring), over its last ``last`` seconds."""
    t = d["t_s"]
    n = len(model.vehicle.wheelset_x_m)
    ys = [d[f"y_{i}_m"] for i in range(1, n + 1)]
    rec = {"status": status, "message": message, "t_end_s": float(t[-1])}
    if t[-1] < 3 * window - 0.01:
        return rec
    tc, amps = envelope(t, ys, window)
    rec["window_end_s"] = [float(c + 0.5 * window) for c in tc]
    rec["amplitude_windows_mm"] = [float(a * 1e3) for a in amps]
    rec["growth_rate_last3_per_s"] = float(growth_rate(tc[-3:], amps[-3:]))
    sel = t >= t[-1] - last
    _u, first = np.unique(t, return_index=True)
    keep = np.zeros(t.size, dtype=bool)
    keep[first] = True
    f_sel = keep & (t >= window)
    rec["f0_Hz"] = hunting_frequency(t[f_sel], d["y_1_m"][f_sel])
    q0 = model.vehicle.static_wheel_load_N()
    per = {}
    for i in range(1, n + 1):
        w = {"y_amplitude_mm": float(0.5 * np.ptp(d[f"y_{i}_m"][sel]) * 1e3)}
        for s in "LR":
            key = f"{i}{s}"
            w[f"delta_max_{s}_deg"] = float(np.degrees(np.max(d[f"delta_{key}_rad"][sel])))
            w[f"N2_max_{s}_kN"] = float(np.max(d[f"N2_{key}_N"][sel]) * 1e-3)
            w[f"N2_share_{s}"] = float(np.mean(d[f"N2_{key}_N"][sel] > 1.0))
            w[f"Q_min_{s}_kN"] = float(np.min(d[f"Q_{i}{s}_N"][sel]) * 1e-3)
            w[f"Q_max_{s}_kN"] = float(np.max(d[f"Q_{i}{s}_N"][sel]) * 1e-3)
            w[f"Y_absmax_{s}_kN"] = float(np.max(np.abs(d[f"Y_{i}{s}_N"][sel])) * 1e-3)
        per[f"wheelset_{i}"] = w
    rec["wheelsets"] = per
    rec["Q0_kN"] = q0 * 1e-3
    allw = per.values()
    rec["delta_max_deg"] = max(max(w["delta_max_L_deg"], w["delta_max_R_deg"]) for w in allw)
    rec["flange_contact"] = rec["delta_max_deg"] > math.degrees(FLANGE_RAD)
    rec["N2_max_kN"] = max(max(w["N2_max_L_kN"], w["N2_max_R_kN"]) for w in allw)
    rec["two_point_contact"] = rec["N2_max_kN"] > 0.001
    rec["dQ_over_Q0_max"] = max(max(abs(w[f"Q_{m}_{s}_kN"] - q0 * 1e-3) for m in ("min", "max")
                                    for s in "LR") for w in allw) / (q0 * 1e-3)
    rec["Y_absmax_kN"] = max(max(w["Y_absmax_L_kN"], w["Y_absmax_R_kN"]) for w in allw)
    rec["series"] = {"t_s": t[keep].tolist(), "y_1_mm": (d["y_1_m"][keep] * 1e3).tolist(),
                     "delta_1L_deg": np.degrees(d["delta_1L_rad"][keep]).tolist(),
                     "Q_1L_kN": (d["Q_1L_N"][keep] * 1e-3).tolist()}
    return rec


def figure(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for k, (name, r) in enumerate(res.items()):
        s = r.get("series")
        if not s:
            continue
        lab = f"{name.replace('_', ' ')} m/s"
        axs[0].plot(s["t_s"], s["y_1_mm"], lw=0.7, color=f"C{k}", label=lab)
        axs[1].plot(s["t_s"], s["delta_1L_deg"], lw=0.7, color=f"C{k}")
        axs[2].plot(s["t_s"], s["Q_1L_kN"], lw=0.7, color=f"C{k}")
    axs[0].set_ylabel("leading wheelset y [mm]")
    axs[1].set_ylabel("contact angle, wheel 1L [deg]")
    axs[2].set_ylabel("wheel load Q, wheel 1L [kN]")
    axs[2].set_xlabel("t [s]")
    axs[0].legend(fontsize=7)
    axs[0].set_title("new S1002: reference against LUT runs from the 5 mm disturbance "
                     "(ideal track)", fontsize=9)
    for a in axs:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv):
    names = argv or list(RUNS)
    path = OUT / "new_reference_cycle.json"
    res = json.loads(path.read_text()) if path.exists() else {}
    base = load_model(MODEL)
    tracks = {}
    for name in names:
        meth, v, dur, sets, *prof = RUNS[name]
        prof = prof[0] if prof else "new"
        track = tracks.setdefault(prof, build_track(base, prof))
        model = base.set(sets)
        method = build_method(meth, track, model)
        t0 = time.perf_counter()
        r = run_vehicle_constant_speed(model, track, method, v, dur, 0.005)
        rec = measure(r.data, r.status, r.message, model)
        rec.update({"method": meth, "profile": prof, "speed_mps": v, "duration_s": dur, "sets": sets,
                    "wall_s": time.perf_counter() - t0})
        res[name] = rec
        sys.stderr.write(f"=== {name}: {rec.get('status')} {rec.get('message', '')[:120]} "
                         f"A {rec.get('amplitude_windows_mm', [None])[-1:]} mm, f0 "
                         f"{rec.get('f0_Hz')}, delta {rec.get('delta_max_deg')} deg, N2 "
                         f"{rec.get('N2_max_kN')} kN, dQ/Q0 {rec.get('dQ_over_Q0_max')}, "
                         f"{rec['wall_s']:.0f} s\n")
        path.write_text(json.dumps(res, indent=1, default=float))
    figure(res, OUT / "new_reference_cycle.png")


if __name__ == "__main__":
    main(sys.argv[1:])
