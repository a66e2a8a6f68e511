"""What makes the reference's leading-wheel Q spread over 22-94 kN on new wheels (README):
the run of check_vehicle_reference.py (30 m/s, 60 m, main-job track) with the reference
recorded at every solver step, its wheel loads split into the main and the second contact point
(Q = N + N2 in the vertical), their spectrum, their relation to the wheel's lateral position
against the contact jumps, and the same with more contact damping; the LUT's two-point shares
beside it. Not run by the tests; prints the numbers of README.md.

    python validation/vehicle_reference/q_spread.py [new|worn] [Hunt-Crossley alphas...]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from exurail.mbs.vehicle import simulate_vehicle
from exurail.modelfile import load_model
from exurail.outputs.assessment import filtfilt
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[2] / "models" / "manchester_vehicle"
BASE = ["speed_mps=30", "distance_m=60"]


def run(profile, method, extra=()):
    model = load_model(MODEL).set(BASE + list(extra))
    track = build_track(model, profile)
    meth = build_method(method, track, model)
    r = simulate_vehicle(model, track, meth, vehicle_irregularities(model), profile,
                         progress=False)
    return r, meth


def spectrum_peak(t, q, fmin=5.0):
    """The frequency of the largest spectral line of q above fmin [Hz] and its share of the
    variance above fmin."""
    q = q - np.mean(q)
    f = np.fft.rfftfreq(q.size, float(np.median(np.diff(t))))
    p = np.abs(np.fft.rfft(q * np.hanning(q.size))) ** 2
    sel = f > fmin
    i = int(np.argmax(np.where(sel, p, 0.0)))
    band = sel & (np.abs(f - f[i]) < 0.15 * f[i])
    return float(f[i]), float(p[band].sum() / p[sel].sum())


def jumps_of(meth_lut):
    t = meth_lut.contact_table
    ig = int(np.argmin(np.abs(t.ga)))
    out = {}
    for s in ("left", "right"):
        j = np.flatnonzero(np.asarray(t.data[f"jump_{s}"])[ig][:-1])
        out[s] = 0.5 * (t.y[j] + t.y[j + 1])
    return out


def describe(tag, r, y_rel=None, jumps=None):
    d = r.data
    t = d["t_s"]
    q, n2 = d["Q_1L_N"], d["N2_1L_N"]
    sel = t > 10.0 / 30.0          # after the irregularities' 10 m fade-in
    f, share = spectrum_peak(t[sel], q[sel])
    ql = filtfilt("lowpass", (20.0,), 1.0 / float(np.median(np.diff(t))), q)[sel]
    two = np.mean(n2[sel] > 0.0)
    msg = (f"{tag}: {r.status}; Q_1L {q.min() / 1e3:.1f} ... {q.max() / 1e3:.1f} kN "
           f"(1-99 %: {np.percentile(q, 1) / 1e3:.1f} ... {np.percentile(q, 99) / 1e3:.1f}), "
           f"std {np.std(q[sel]) / 1e3:.2f} kN; second point loaded in {100 * two:.0f} % of "
           f"the samples, N2 up to {n2.max() / 1e3:.1f} kN; Q_1L spectrum above 5 Hz: peak "
           f"{f:.0f} Hz with {100 * share:.0f} % of the variance; 20 Hz low-passed "
           f"{ql.min() / 1e3:.1f} ... {ql.max() / 1e3:.1f} kN")
    if y_rel is not None and jumps is not None:
        lo = q < np.percentile(q[sel], 2)
        hi = q > np.percentile(q[sel], 98)
        dist = np.min(np.abs(y_rel[:, None] - jumps["left"][None, :]), axis=1)
        near = dist < 0.25e-3
        msg += (f"; samples within 0.25 mm of a left contact jump: {100 * near[sel].mean():.0f} %"
                f" of all, {100 * near[sel & (lo | hi)].mean():.0f} % of the 2 % extremes")
    print(msg, flush=True)


if __name__ == "__main__":
    prof = sys.argv[1] if len(sys.argv) > 1 else "new"
    alphas = [float(a) for a in sys.argv[2:]] or [0.5, 2.0, 5.0]
    fine = ["step_s=0.0005", "output_step_s=0.0005"]
    lut_r, lut = run(prof, "lut", ["output_step_s=0.003"])
    jumps = jumps_of(lut)
    print(f"{prof}: the LUT's left contact jumps at y' = "
          f"{np.round(jumps['left'] * 1e3, 3).tolist()} mm (ga = 0)")
    describe(f"{prof}/lut", lut_r, lut_r.data["y_1_m"], jumps)
    for alpha in alphas:
        r, _m = run(prof, "reference", fine + [f"reference_damping_spm={alpha}"])
        # y' of the leading wheelset relative to the track centre line (alignment subtracted)
        irr = vehicle_irregularities(load_model(MODEL).set(BASE))
        x1 = r.data["x_m"] + load_model(MODEL).vehicle.wheelset_x_m[0]
        al = np.array([irr.at(float(x))[0] for x in x1])
        describe(f"{prof}/reference, Hunt-Crossley {alpha} s/m", r, r.data["y_1_m"] - al, jumps)
