"""The vehicle-on-curve runs shared by the checks of this folder (check_vehicle_curves.py,
check_vehicle_twist.py, check_bogie_curving.py): the issue's sharp curves, the model builds and
runs kept per process (``_RUNS``, ``_BUILT``), the arc window and its means. Not a test file
(pytest collects ``check_*.py``); each check file keeps the runs it uses to itself, so splitting
them by file costs no run twice on one worker."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from exurail.modelfile import load_model

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
VEHICLE = ROOT / "models" / "manchester_vehicle"
#: the issue's sharp curves: (R [m], cant [m], V [m/s]), 50 m tangent, 50 m transitions, 200 m arc
SHARP = {"R300": (300.0, 0.12, 16.7), "R1200": (1200.0, 0.15, 48.0)}
#: the R 300 m case's run takes about 30 s of solve (flange contact): only with EXURAIL_SLOW=1
SLOW = os.environ.get("EXURAIL_SLOW", "") == "1"
_RUNS: dict = {}
#: the applied Sum Y less all bodies' Sum m_i a_i against the quasi-static load (README): the
#: reference's neglect of the bodies' centres of gravity off the centre line's radius (heights
#: rolled by the cant: Omega^2 Sum m_i z_i sin(phi) = 10 N, 0.025 % in R 1200 m) and of the
#: local frames' headings (dtheta 9 mrad) on the wheelsets' longitudinal forces (< 10 N)
INERTIA_TOL = {"R1200": 0.001}
#: the curve runs' distance (the car body's station at the end; it starts at station 0, the rear
#: wheelsets on the tangent behind the start): 287 m keeps the arc window ``_arc`` (131.78 m to
#: the run's end, at most 288.22 m) as long as it was designed when the rear wheelset started at
#: station 0 and the runs ended with the car body at 286.78 m (distance 276 m)
CURVE_DISTANCE = "distance_m=287"


#: (track, method) by model file, method and the model's non-scenario values: the tangent
#: check's two runs and the shared-frame check's two runs build their method once (a build
#: takes seconds; the product reuses built methods across runs, exurail.scenarios.ensemble)
_BUILT: dict = {}


def _built(m, method):
    """The new profile's track and the method ``method`` for model ``m``, built once per model
    source, method and non-scenario values (every key outside the schema's scenario keys)."""
    import json

    from exurail.modelfile import SCHEMA
    from exurail.scenarios.run import build_method, build_track
    key = (str(m.source), method, json.dumps(
        {k: v for k, v in m.values.items() if SCHEMA.get(k, ("",))[0] != "scenario"},
        sort_keys=True, default=str))
    if key not in _BUILT:
        track = build_track(m, "new")
        _BUILT[key] = (track, build_method(method, track, m, {}))
    return _BUILT[key]


def _vehicle_run(settings, method="lut", applied=False):
    """A vehicle run (``simulate_vehicle``) with its CSV columns; with ``applied`` also each
    wheelset's applied lateral force in its canted rail frame per output row (the contact
    element's creep forces plus the z/roll constraint's reaction, ``applied_Y_i_N``, on the
    wheelset, positive to the left)."""
    key = (tuple(settings), method, applied)
    if key in _RUNS:
        # a run that stopped is kept too (the reference's take minutes): the same failure
        assert _RUNS[key][2].status == "complete", _RUNS[key][2].message
        return _RUNS[key]
    import exudyn as exu

    import exurail.mbs.vehicle as V
    from exurail.mbs.contact import pre_step_hooks
    from exurail.mbs.wheelset import state_time
    from exurail.scenarios.vehicle_run import vehicle_assessment, vehicle_irregularities

    m = load_model(VEHICLE).set(settings)
    track, meth = _built(m, method)
    irr = vehicle_irregularities(m)
    rows = []
    orig = V.create_vehicle

    def create(mbs, *a, **k):
        veh = orig(mbs, *a, **k)
        el = veh.contact
        if applied and el is not None:
            nodes_ref = np.concatenate([mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates,
                                                          exu.ConfigurationType.Reference)
                                        for n in el.nodes])
            state = {"next": 0.0}
            # every body's mass and node (the wheelsets, the car body and the bogie frames)
            m_ws = float(el._inertia[0])
            fl = veh.frame_loads
            bodies = [(float(fl.props[k, 0]), n) for k, n in enumerate(fl.nodes)]

            def hook(mbs_, t):
                ts = state_time(mbs_)
                if ts + 1e-12 < state["next"]:
                    return True
                state["next"] += m["output_step_s"]
                q, v_ws = el.coordinates(mbs_)
                # the lateral and vertical momentum of all bodies in F
                py = m_ws * float(np.sum(v_ws[1::6]))
                pz = m_ws * float(np.sum(v_ws[2::6]))
                for mass, n in bodies:
                    vb = mbs_.GetNodeOutput(n, exu.OutputVariableType.Coordinates_t)
                    py += mass * float(vb[1])
                    pz += mass * float(vb[2])
                # the element's pre-step ran first: el._res holds the generalised contact
                # forces in the rail frames, el.lam the converged multipliers
                res_c = el._res.copy()
                el._evaluate_constraints(ts, nodes_ref + q)
                cj = el._cj_c
                rows.append([ts] + [res_c[6 * i + 1] - cj[2 * i, 6 * i + 1] * el.lam[i, 0]
                                    - cj[2 * i + 1, 6 * i + 1] * el.lam[i, 1]
                                    for i in range(el.n)] + [py, pz])
                return True
            pre_step_hooks(mbs).hooks.append(hook)
        # every wheel's Q and Y integrated over every solver step (the step's force times its
        # length, as the single wheelset's impulses, exurail.mbs.simulate): the mean over a
        # window as (I(t1) - I(t0)) / (t1 - t0), not the mean of samples every output step,
        # which a flange's chatter (the reference's leading wheelset in R 300 m: Y std 45 kN)
        # leaves uncertain by kN
        imp = {"t": 0.0, "I": np.zeros(4 * len(veh.wheelsets))}

        def integrate(mbs_, t):
            ts = state_time(mbs_)
            if ts > imp["t"]:
                f = np.array([v for c in veh.wheelsets for v in
                              (c.last[K["force_Z_left"]], c.last[K["force_Z_right"]],
                               -c.last[K["force_Y_left"]], c.last[K["force_Y_right"]])])
                imp["I"] = imp["I"] + f * (ts - imp["t"])
                imp["t"] = ts
                imp_rows.append([ts] + list(imp["I"]))
            return True
        pre_step_hooks(mbs).hooks.append(integrate)
        return veh

    from exurail.methods.contact_forces import OUT_KEYS
    K = {k: i for i, k in enumerate(OUT_KEYS)}
    imp_rows = [[0.0] + [0.0] * 16]
    V.create_vehicle = create
    try:
        r = V.simulate_vehicle(m, track, meth, irr, "new", progress=False)
    finally:
        V.create_vehicle = orig
    if r.status != "complete":
        _RUNS[key] = (m, meth, r)
    assert r.status == "complete", r.message
    r.data.update(vehicle_assessment(r.data, r.friction, m.vehicle.static_wheel_load_N()))
    ia = np.array(imp_rows)
    for i in range(1, 5):
        for j, col in enumerate((f"Q_{i}L", f"Q_{i}R", f"Y_{i}L", f"Y_{i}R")):
            r.data[f"imp_{col}_Ns"] = np.interp(r.data["t_s"], ia[:, 0], ia[:, 1 + 4 * (i - 1) + j])
    if applied:
        a = np.array(rows)
        for i in range(1, a.shape[1] - 2):
            r.data[f"applied_Y_{i}_N"] = np.interp(r.data["t_s"], a[:, 0], a[:, i])
        r.data["momentum_y_Ns"] = np.interp(r.data["t_s"], a[:, 0], a[:, -2])
        r.data["momentum_z_Ns"] = np.interp(r.data["t_s"], a[:, 0], a[:, -1])
        # the samples at a pre-step's state (the run's last row is written after the last step,
        # which no pre-step follows)
        r.data["applied_sampled"] = r.data["t_s"] <= a[-1, 0] + 1e-12
    _RUNS[key] = (m, meth, r)
    return _RUNS[key]


def _sharp(name, method="lut"):
    R, h, v = SHARP[name]
    # the applied forces' hook reads the z/roll constraint (none for the reference: its
    # reported forces are the elastic contacts' own, the applied ones)
    return _vehicle_run([f"speed_mps={v}", f"curve_radius_m={R}", f"cant_m={h}", "tangent_m=50",
                         "transition_m=50", "arc_m=200", CURVE_DISTANCE,
                         "irregularities=none"], method, applied=method != "reference")


def _arc(d):
    """Samples with every wheelset at least 20 m into the arc (100 ... 300 m) and the front one
    before its end (the car body's station from 131.5 m)."""
    span = 10.78 + 1.0
    return (d["x_m"] >= 100.0 + span + 20.0) & (d["x_m"] <= 300.0 - span)


def _sums(m, d):
    R, h, V = float(m["curve_radius_m"]), float(m["cant_m"]), float(m["speed_mps"])
    M = float(m.vehicle.total_mass_kg)
    g, phi = 9.81, math.asin(h / 1.5)
    q_ref = M * (g * math.cos(phi) + V * V / R * math.sin(phi))
    y_ref = M * (V * V / R * math.cos(phi) - g * math.sin(phi))
    arc = _arc(d)
    q = sum(d[f"Q_{i}{s}_N"] for i in range(1, 5) for s in "LR")[arc].mean()
    # SumY (on the rails, positive to the left) of a left curve: outwards is negative
    y_rep = -sum(d[f"SumY_{i}_N"] for i in range(1, 5))[arc].mean()
    y_app = sum(d[f"applied_Y_{i}_N"] for i in range(1, 5))[arc].mean()
    # the car body's lateral inertia over the window, in the canted plane (not subtracted: shown)
    a_cb = (math.cos(phi) * d["acc_y_cb_mps2"] - math.sin(phi) * d["acc_z_cb_mps2"])[arc].mean()
    # all bodies' mean lateral inertia force over the window, Sum m_i a_i in the canted plane:
    # the change of their momentum in F over the window's duration
    t = d["t_s"][arc]
    p_c = (math.cos(phi) * d["momentum_y_Ns"] - math.sin(phi) * d["momentum_z_Ns"])[arc]
    y_inert = float((p_c[-1] - p_c[0]) / (t[-1] - t[0]))
    print(f"  car body's mean lateral acceleration over the window {a_cb:.4f} m/s^2 "
          f"(x {m.vehicle.car_body.mass_kg:g} kg = {a_cb * m.vehicle.car_body.mass_kg:.1f} N); "
          f"all bodies' Sum m_i a_i {y_inert:.1f} N")
    return q, q_ref, y_rep, y_app, y_ref, int(arc.sum()), M * g, y_inert


def _step_mean(d, col):
    """The time mean of ``col`` (``Q_1L`` ...) over every solver step in the arc window."""
    arc = np.flatnonzero(_arc(d))
    i0, i1 = arc[0], arc[-1]
    return float((d[f"imp_{col}_Ns"][i1] - d[f"imp_{col}_Ns"][i0])
                 / (d["t_s"][i1] - d["t_s"][i0]))


def _leading_outer(d):
    arc = _arc(d)
    out = {k: float(np.mean(d[k][arc])) for k in ("y_1_m", "aoa_1_rad", "delta_1R_rad")}
    for c in ("Y_1R", "Y_1L", "Q_1R", "Q_1L"):
        out[f"{c}_N"] = _step_mean(d, c)
        out[f"{c}_sampled_N"] = float(np.mean(d[f"{c}_N"][arc]))
    return out
