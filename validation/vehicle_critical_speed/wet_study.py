"""Why the non-linear critical speed of the Manchester vehicle with the Polach 2005 wet set lies
above the linear one, and whether worn_lut's boundary stands (issue 13; the README section
"Polach 2005 wet: why the non-linear critical speed lies above the linear one"). Not run in CI.

    .venv/bin/python validation/vehicle_critical_speed/wet_study.py linear
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py runs
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py bisect
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py runs-worn-wet
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py allmodes
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py runs-fold
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py --spin-sx-free runs-diag
    .venv/bin/python validation/vehicle_critical_speed/wet_study.py --spin-sx-free bisect-diag

Each writes ``figures/wet_study/<part>.json``. ``--spin-sx-free`` is a **diagnostic only**: it
replaces, in this process, the Polach kernel's spin term ``-9/16 a Q mu K_M k_spin phi / s_C``
(``s_C = sqrt(sx^2 + syC^2)``: the lateral spin force falls as the longitudinal creepage grows)
by the same term with ``s_C`` replaced by ``|syC|`` (the value it has at ``sx = 0``, where the
linear model's ``f23 phi`` is its tangent), compiled into a private numba cache
(``NUMBA_CACHE_DIR``), so the product's kernel and cache are untouched. It isolates the one
non-linearity of the kernel that the linearisation at ``sx = 0`` cannot see.
"""

import json
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"
OUT = HERE / "figures" / "wet_study"


def patch_spin_sx_free():
    """Replace the Polach kernel (this process only) by the diagnostic variant (docstring).

    The variant is the product's own two parts, :func:`exurail.mechanics.polach.polach_creep_force`
    and :func:`exurail.mechanics.polach.polach_spin_force`, with the spin term divided by
    ``|syC|`` instead of ``s_C`` (and skipped where ``syC = 0``, where it would divide by 0).
    """
    os.environ["NUMBA_CACHE_DIR"] = str(Path("/tmp") / f"exurail_numba_spin_sx_free_{os.getuid()}")
    import numba

    import exurail.mechanics.polach as P
    assert "exurail.methods.contact_forces" not in sys.modules
    creep_force, spin_force = P.polach_creep_force, P.polach_spin_force

    @numba.njit(cache=True)
    def polach_kernel_sx_free(sx, sy, spin, q, a, b, mu0, ratio_a, decay_b, speed, shear, c11,
                              c22, c23, ka, ks):
        fx, fy, mu, syc, sc = creep_force(sx, sy, spin, q, a, b, mu0, ratio_a, decay_b, speed,
                                          shear, c11, c22, ka, ks)
        if sc == 0.0 or mu0 == 0.0:
            return 0.0, 0.0, mu0
        if spin != 0.0 and syc != 0.0:
            fy += spin_force(spin, q, a, b, mu, syc, shear, c23, abs(syc))   # P.: / s_C
        return -fx, -fy, mu

    P.polach_kernel = polach_kernel_sx_free


def setup(profile, sets):
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track
    model = load_model(MODEL).set(sets)
    track = build_track(model, profile)
    return model, track, build_method("lut", track, model)


def summarise(r, model, dur, y_d, speed):
    """One run's envelope (1 s and 2 s windows), growth rates, spectral peaks, car body."""
    import numpy as np

    from exurail.scenarios.vehicle_stability import (classify, envelope, growth_rate,
                                                     spectral_peak)
    d = r.data
    t = np.asarray(d["t_s"])
    ys = [np.asarray(d[f"y_{i}_m"]) for i in range(1, len(model.vehicle.wheelset_x_m) + 1)]
    out = {"speed_mps": speed, "duration_s": dur, "y_d_m": y_d, "status": r.status,
           "message": r.message}
    if r.status != "complete":
        return out
    kind, a_last, a_prev, bounded, rate = classify(t, ys, True, 1.0, y_d)
    tc, a1 = envelope(t, ys, 1.0)
    tc2, a2 = envelope(t, ys, 2.0)
    out.update(outcome_criterion=kind, A_last_m=a_last, A_prev_m=a_prev, bounded=bounded,
               rate_last3_per_s=rate,
               rate_2s_windows_last3_per_s=growth_rate(tc2[-3:], a2[-3:]) if a2.size > 2 else None,
               envelope_1s_mm=[round(float(x) * 1e3, 6) for x in a1])
    rates = []
    for lo in range(0, len(a1) - 7, 8):
        rates.append([float(tc[lo]), float(tc[lo + 7]), growth_rate(tc[lo:lo + 8], a1[lo:lo + 8])])
    out["rate_per_8_windows"] = rates
    sel = t >= 1.0
    _u, first = np.unique(t, return_index=True)
    keep = np.zeros(t.size, dtype=bool)
    keep[first] = True
    sel &= keep
    # the wide band (0.3-20 Hz): the hunting line of the wet set may lie below 2.5 Hz
    out["f0_wide_Hz"] = spectral_peak(t[sel], ys[0][sel], (0.3, 20.0))[0]
    out["f0_band_Hz"], out["f0_at_floor"] = spectral_peak(t[sel], ys[0][sel])
    late = t >= t[-1] - 1.0
    ycb = np.asarray(d["y_cb_m"])
    out["car_body_half_pp_last_1s_m"] = float(0.5 * (ycb[late].max() - ycb[late].min()))
    out["car_body_f_wide_Hz"] = spectral_peak(t[sel], ycb[sel], (0.3, 20.0))[0]
    # the creepages of wheelset 1's left wheel over the last second (sx against |syC| ~ phi a)
    out["creep_x_1L_absmax_last_1s"] = float(np.max(np.abs(np.asarray(d["creep_x_1L"])[late])))
    out["creep_y_1L_absmax_last_1s"] = float(np.max(np.abs(np.asarray(d["creep_y_1L"])[late])))
    return out


def do_runs(cases, tag):
    from exurail.scenarios.vehicle_stability import run_vehicle_constant_speed
    res, cache = [], {}
    for profile, sets, v, dur, y_d in cases:
        key = (profile, tuple(sets))
        if key not in cache:
            cache[key] = setup(profile, sets)
        model, track, meth = cache[key]
        t0 = time.perf_counter()
        r = run_vehicle_constant_speed(model, track, meth, v, dur, y_d)
        s = summarise(r, model, dur, y_d, v)
        s.update(profile=profile, sets=sets, wall_s=time.perf_counter() - t0)
        res.append(s)
        sys.stderr.write(f"{tag}: {profile} {sets} {v:.3f} m/s {dur:g} s {y_d * 1e3:g} mm: "
                         f"{s.get('outcome_criterion')} A {1e3 * (s.get('A_last_m') or 0):.4f} mm"
                         f" rate {s.get('rate_last3_per_s')} f0 {s.get('f0_wide_Hz')}\n")
        write(tag, res)
    return res


def write(tag, doc):
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{tag}.json").write_text(json.dumps(doc, indent=1, default=float))


def linear():
    from dataclasses import replace

    from exurail.methods.stability import critical_speed
    from exurail.scenarios.modes import vehicle_contact_model
    from exurail.scenarios.vehicle_stability import polach_creep_scales
    from exurail.vehicle.modes import linear_vehicle
    doc = {}
    for profile in ("new", "worn"):
        model, _track, meth = setup(profile, ["polach=wet"])
        k = polach_creep_scales(model)["f11"]
        p = {"creep_slope_factor": k}

        def lv_of(amp, kk=k, spin=1.0):
            lm = vehicle_contact_model(model, meth, amp)
            lm2 = replace(lm, f11=lm.f11 * kk, f22=lm.f22 * kk, f23=lm.f23 * spin)
            return lm, linear_vehicle(model.vehicle, lm2)

        def vc(lv):
            cs = critical_speed(lv, 0.5, 150.0, 150)
            return {"V_c_mps": cs.speed, "f_Hz": cs.frequency}

        lm, lv = lv_of(0.003)
        cs = vc(lv)
        p["at_3mm"] = cs
        ms = []
        for m in lv.modes(cs["V_c_mps"])[:3]:
            ms.append({kk: m[kk] for kk in ("frequency_Hz", "damping_ratio", "description",
                                            "real_1ps")}
                      | {"energy_share": {b: round(s, 3) for b, s in m["energy_share"].items()}})
        p["least_damped_modes_at_V_c"] = ms
        p["kinematic_real_part_1ps"] = {str(v): lv.kinematic_eigenvalue(v).real
                                        for v in (40.0, 45.0, 50.0, 51.73)}
        p["slope_scan_3mm"] = {str(kk): vc(lv_of(0.003, kk)[1]) for kk in
                               (0.1, 0.2, 0.3, 0.5, 0.7, 1.0)}
        p["spin_scan_3mm"] = {str(sp): vc(lv_of(0.003, k, sp)[1]) for sp in (0.0, 0.25, 0.5, 1.0)}
        amps = {}
        for amp in (5e-5, 2e-4, 5e-4, 1e-3, 1.5e-3, 2e-3, 3e-3, 5e-3):
            lm, lv = lv_of(amp)
            i = lm.info
            amps[f"{amp * 1e3:g}"] = vc(lv) | {
                "conicity": i["conicity"], "gravitational_stiffness_Npm":
                i["gravitational_stiffness_Npm"], "spin_slope_1pm2": i["spin_slope_1pm2"],
                "spin_stiffness_Npm": i["f23_Nm"] * i["spin_slope_1pm2"],
                "no_spin": vc(lv_of(amp, k, 0.0)[1]),
                "kalker_1999": vc(lv_of(amp, 1.0)[1])}
        p["amplitude_scan"] = amps
        p["static"] = {kk: lm.info[kk] for kk in ("a_m", "b_m", "f23_Nm", "f22_N", "f11_N",
                                                   "normal_force_N")}
        doc[profile] = p
        sys.stderr.write(json.dumps(p, indent=1, default=float)[:3000] + "\n")
    write("linear", doc)


def allmodes():
    """The first speed at which any oscillatory mode of the linear wet vehicle grows (the linear
    critical speed only looks at the modes labelled wheelset kinematic, bogie yaw or lateral)."""
    from dataclasses import replace

    import numpy as np

    from exurail.scenarios.modes import vehicle_contact_model
    from exurail.scenarios.vehicle_stability import polach_creep_scales
    from exurail.vehicle.modes import linear_vehicle
    doc = {}
    for profile in ("new", "worn"):
        model, _track, meth = setup(profile, ["polach=wet"])
        k = polach_creep_scales(model)["f11"]
        for amp in (0.001, 0.003):
            lm = vehicle_contact_model(model, meth, amp)
            lv = linear_vehicle(model.vehicle, replace(lm, f11=lm.f11 * k, f22=lm.f22 * k))
            for v in np.arange(2.0, 60.0, 0.5):
                ms = [m for m in lv.modes(float(v)) if m["oscillatory"]]
                top = max(ms, key=lambda m: m["real_1ps"])
                if top["real_1ps"] > 0:
                    doc[f"{profile}_{amp * 1e3:g}mm"] = {
                        "first_growing_speed_mps (0.5 m/s steps)": float(v),
                        "frequency_Hz": top["frequency_Hz"], "real_1ps": top["real_1ps"],
                        "description": top["description"],
                        "energy_share": {b: round(x, 3) for b, x in top["energy_share"].items()}}
                    break
    sys.stderr.write(json.dumps(doc, indent=1) + "\n")
    write("allmodes", doc)


NEW_WET = ("new", ["polach=wet"])
WORN_WET = ("worn", ["polach=wet"])


def main(argv):
    if argv and argv[0] == "--spin-sx-free":
        patch_spin_sx_free()
        argv = argv[1:]
    part = argv[0]
    if part == "linear":
        return linear()
    if part == "runs":
        cases = []
        for v in (40.0, 45.0, 50.0):               # H2, H3: small and large disturbance, long
            for y_d in (0.0005, 0.005):
                cases.append((*NEW_WET, v, 24.0, y_d))
        for v in (51.734, 52.109):                 # the study's boundary, 48 s
            cases.append((*NEW_WET, v, 48.0, 0.005))
        for v in (76.098, 76.489, 76.684, 76.88, 77.075, 77.271):   # Task 2: worn LUT, Kalker
            cases.append(("worn", [], v, 96.0, 0.005))
        cases.append(("worn", [], 76.88, 96.0, 0.0005))
        return do_runs(cases, "runs")
    if part == "runs-worn-wet":                   # worn, wet: the oscillation at 17.6 m/s
        cases = [(*WORN_WET, v, 24.0, 0.005) for v in (10.0, 17.6)]
        return do_runs(cases, "runs_worn_wet")
    if part == "runs-fold":                       # new, wet: the fold of the rerun's boundary
        return do_runs([(*NEW_WET, 51.396, 48.0, 0.005), (*NEW_WET, 51.129, 48.0, 0.005),
                        (*NEW_WET, 51.734, 24.0, 0.0005), (*NEW_WET, 54.0, 24.0, 0.0005)],
                       "runs_fold")
    if part == "allmodes":
        return allmodes()
    if part == "runs-diag":                       # with the diagnostic kernel
        cases = [(*NEW_WET, v, 24.0, 0.005) for v in (30.0, 35.0, 40.0, 45.0)]
        cases += [(*NEW_WET, v, 24.0, 0.0005) for v in (35.0, 40.0, 45.0)]
        return do_runs(cases, "runs_spin_sx_free")
    if part in ("bisect", "bisect-diag"):
        from exurail.scenarios.vehicle_stability import vehicle_nonlinear_critical_speed
        tag = "bisect" if part == "bisect" else "bisect_spin_sx_free"
        todo = {"bisect": [("worn_lut_wet_low", WORN_WET, (17.6, 41.7)),
                           ("worn_lut_wet_10", WORN_WET, (10.0, 17.6))],
                "bisect-diag": [("new_lut_wet_spin_sx_free", NEW_WET, (19.9, 60.0)),
                                ("worn_lut_wet_spin_sx_free", WORN_WET, (17.6, 60.0))]}[part]
        doc = {}
        for name, (profile, sets), vr in todo:
            model, track, meth = setup(profile, sets)
            t0 = time.perf_counter()
            d = vehicle_nonlinear_critical_speed(model, track, meth, None, v_range=vr,
                                                 progress=True)
            d["case_wall_s"] = time.perf_counter() - t0
            d["v_range"] = vr
            doc[name] = d
            write(tag, doc)
        return doc
    raise SystemExit(f"unknown part {part!r}")


if __name__ == "__main__":
    main(sys.argv[1:])
