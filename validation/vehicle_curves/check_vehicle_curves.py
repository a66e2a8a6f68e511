"""The vehicle on curved track (issue 12): the vehicle's moving frame alone, tangent track
unchanged, the wheel forces' sums in sharp canted curves, flange contact and Y/Q of the leading
wheelset, bogie steady curving (README.md beside this file: reference, source, tolerance)."""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from exurail.modelfile import load_model
from exurail.track.design import TrackDesign

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
from car_body_alone import run_car_body_alone  # noqa: E402
from suspension_offset import hand_offset, offsets_run  # noqa: E402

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


def test_free_car_body_in_the_moving_frame():
    """A free car body (no suspension, no gravity) with the vehicle frame's fictitious loads
    follows its exact inertial motion (a straight line, a constant yaw rate) through a
    transition and an arc within 1e-5 m."""
    design = TrackDesign.standard(300.0, 0.0, 10.0, 50.0, 100.0)
    t, num, exact = run_car_body_alone(design, speed=20.0, distance=160.0)
    err = np.max(np.abs(num - exact), axis=0)
    print(f"car body alone: max |dx| = {err[0]:.2e} m, |dy| = {err[1]:.2e} m, |dyaw| = "
          f"{err[2]:.2e} rad; final y = {exact[-1, 1]:.3f} m")
    assert abs(exact[-1, 1]) > 10.0
    assert err[0] < 1e-5 and err[1] < 1e-5 and err[2] < 1e-6


def test_tangent_track_unchanged(monkeypatch):
    """The curved vehicle (one moving frame, the curved contact element, the frame's loads on
    every body) on a layout of zero curvature gives the tangent-track vehicle run (default
    lateral and vertical irregularities) within 1e-6 m over the first 20 m (both with the
    co-rotating suspension)."""
    import exurail.mbs.vehicle as V
    base = ["speed_mps=30", "distance_m=20", "irregularities=default"]
    # both vehicles with the curve runs' co-rotating suspension (tangent runs default to the
    # Cartesian springs): the check is of the moving frame and the curved element
    orig = V.create_vehicle

    def corotating(mbs, *a, **k):
        return orig(mbs, *a, **dict(k, corotating_suspension=True))
    monkeypatch.setattr(V, "create_vehicle", corotating)
    _RUNS.clear()
    _m, _meth, ref = _vehicle_run(base, "conicity")
    monkeypatch.setattr(V, "vehicle_design", lambda model, x0: TrackDesign.standard(math.inf))
    _RUNS.clear()
    _m, _meth, cur = _vehicle_run(base, "conicity")
    _RUNS.clear()
    assert cur.vehicle.frame_loads is not None and ref.vehicle.frame_loads is None
    assert ref.data["t_s"].size == cur.data["t_s"].size
    dmax = 0.0
    for k in [f"y_{i}_m" for i in range(1, 5)] + ["y_cb_m", "z_cb_m"]:
        dmax = max(dmax, float(np.max(np.abs(ref.data[k] - cur.data[k]))))
    da = max(float(np.max(np.abs(ref.data[f"aoa_{i}_rad"] - cur.data[f"aoa_{i}_rad"])))
             for i in range(1, 5))
    dq = max(float(np.max(np.abs(ref.data[f"Q_{i}{s}_N"] - cur.data[f"Q_{i}{s}_N"])))
             for i in range(1, 5) for s in "LR")
    print(f"tangent: max |dy| = {dmax:.3e} m, |daoa| = {da:.3e} rad, |dQ| = {dq:.3e} N; "
          f"max |y_1| = {np.max(np.abs(ref.data['y_1_m'])):.3e} m")
    assert np.max(np.abs(ref.data["y_1_m"])) > 1e-4
    assert dmax < 1e-6 and da < 1e-6


#: the free-wheelset case of validation/curves (the issue's contract settings)
FREE_CURVE = ["speed_mps=3", "curve_radius_m=1200", "cant_m=0.00115", "tangent_m=20",
              "transition_m=40", "arc_m=200", "distance_m=260", "irregularities=none",
              "conicity_contact_angles=constant"]


def _offset_wheelset_run(monkeypatch, x_i):
    """validation/curves' free-wheelset run (``simulate``, conicity) with its wheelset at
    ``X = x_i`` in a shared frame F (``frame_offsets=[x_i]``, the vehicle's element: F's origin
    on the centre line ``x_i`` behind the wheelset, F's Omega at F's station, the contact at the
    wheelset's foot station). Returns ``(model, method, rows)``, rows per output step: the
    state's time, the wheelset's foot station, F's station, ``y_rel`` (canted track plane,
    relative to the local centre line), the angle of attack, and the node's Y, yaw in F and its
    axle height above rail-top level."""
    import exurail.mbs.curve as C
    from exurail.mbs.contact import pre_step_hooks
    from exurail.mbs.simulate import simulate
    from exurail.mbs.wheelset import state_time
    from exurail.scenarios.run import irregularities_for
    rows = []
    base = C.CurvedWheelRailContact

    class Offset(base):
        def __init__(self, mbs, wheelsets, grounds, speed, design, z_ref, s_range,
                     fictitious=True, frame_offsets=None):
            assert frame_offsets is None and len(wheelsets) == 1
            # F's origin lies x_i behind the wheelset: its layout grid covers F's stations too
            lo, hi = float(s_range[0]) - max(x_i, 0.0), float(s_range[1]) + max(-x_i, 0.0)
            super().__init__(mbs, wheelsets, grounds, speed, design, z_ref, (lo, hi),
                             fictitious=fictitious, frame_offsets=[x_i])
            state = {"next": 0.0}
            dt = m["output_step_s"]

            def hook(mbs_, t):
                ts = state_time(mbs_)
                if ts + 1e-12 < state["next"]:
                    return True
                state["next"] += dt
                q, v = self.coordinates(mbs_)
                qc, _vc = self.rail_state(q, v)
                s_w = float(qc[0] + self.x_ref[0])
                s_f = float(q[0] + self.x_ref[0]) - x_i
                rows.append((ts, s_w, s_f, qc[1], qc[4], q[1], q[4], q[2] + self.z_ref[0]))
                return True
            pre_step_hooks(mbs).hooks.append(hook)

    monkeypatch.setattr(C, "CurvedWheelRailContact", Offset)
    m = load_model().set(FREE_CURVE)
    track, meth = _built(m, "conicity")
    r = simulate(m, track, meth, irregularities_for(m), "new", progress=False)
    assert r.status == "complete", r.message
    return m, meth, np.array(rows)


@pytest.mark.parametrize("lead", [True, False], ids=["ahead", "behind"])
def test_free_wheelset_away_from_the_shared_frame_origin(monkeypatch, lead):
    """validation/curves' free wheelset on a curve (R 1200 m, cant 1.15 mm, 3 m/s, conicity
    with constant contact angles, no irregularities) run through the vehicle's element with the
    wheelset at the vehicle's leading wheelset's offset ``x_i = +-10.78 m`` from the shared
    frame's origin, so that ``Omega x_i`` in the lateral creepage, F's Omega in the yaw rate,
    the angle of attack ``psi - dtheta cos(phi)`` and the foot station all enter (in F the
    wheelset sits at ``Y = x_i^2 / 2R`` = 48 mm with a yaw of ``x_i / R`` = 9 mrad): in the
    arc it settles on the pure-rolling line ``y0 = -r0 b0 / (lambda R)`` within 3 % with a mean
    angle of attack within 0.05 mrad of 0 (the issue's tolerances)."""
    x_w = load_model(VEHICLE).vehicle.wheelset_x_m[0]
    x_i = x_w if lead else -x_w
    m, meth, a = _offset_wheelset_run(monkeypatch, x_i)
    r0, lam, b0 = meth.track.r0_left, float(meth.params[2]), meth.track.b0
    R = float(m["curve_radius_m"])
    y0 = -r0 * b0 / (lam * R)
    s_w, s_f = a[:, 1], a[:, 2]
    # the wheelset 40 m into the arc (60 ... 260 m), F's origin in the arc as well
    arc = (s_w >= 100.0) & (s_w <= 260.0) & (s_f >= 60.0) & (s_f <= 260.0)
    y_mean, aoa_mean = float(np.mean(a[arc, 3])), float(np.mean(a[arc, 4]))
    Y_f, psi_f, h = (float(np.mean(a[arc, k])) for k in (5, 6, 7))
    # the same state from the node's raw coordinates in F, against the exact arc geometry (not
    # through the element's rail-frame map): on the pure-rolling line the centre lies y_l0 from
    # the centre line in the level plane (y0 in the canted plane at axle height h: y0 = cos phi
    # y_l + sin phi h) at X = x_i, i.e. at the foot's angle theta with (R - y_l0) sin theta =
    # x_i, so Y = R - (R - y_l0) cos theta, and the node's yaw is the local tangent's heading
    # theta seen about the rolled vertical, theta cos phi (angle of attack 0)
    phi = -math.asin(float(m["cant_m"]) / 1.5)        # a left curve: the right rail raised
    y_l0 = (y0 - math.sin(phi) * h) / math.cos(phi)
    theta = math.asin(x_i / (R - y_l0))
    Y_hand, psi_hand = R - (R - y_l0) * math.cos(theta), theta * math.cos(phi)
    print(f"x_i {x_i:+.2f} m: y0 = {y0 * 1e3:.4f} mm, mean y_rel = {y_mean * 1e3:.4f} mm "
          f"({(y_mean / y0 - 1) * 100:+.2f} %), mean aoa = {aoa_mean * 1e3:.4f} mrad; in F: "
          f"Y {Y_f * 1e3:.4f} mm (hand {Y_hand * 1e3:.4f}: {(Y_f - Y_hand) * 1e3:+.4f} mm), "
          f"yaw {psi_f * 1e3:.4f} mrad (hand {psi_hand * 1e3:.4f}: "
          f"{(psi_f - psi_hand) * 1e3:+.4f} mrad); {int(arc.sum())} samples")
    assert arc.sum() > 1000
    assert y_mean == pytest.approx(y0, rel=0.03)
    assert abs(aoa_mean) < 0.05e-3
    # in F: the same tolerances (3 % of y0, 0.05 mrad) around the hand position and heading
    assert abs(Y_f - Y_hand) < 0.03 * abs(y0)
    assert abs(psi_f - psi_hand) < 0.05e-3


@pytest.mark.parametrize("name", ["R1200", pytest.param("R300", marks=pytest.mark.skipif(
    not SLOW, reason="about 30 s of solve: EXURAIL_SLOW=1"))])
def test_wheel_loads_and_applied_lateral_forces_sum_to_the_quasi_static_loads(name):
    """In the arc the wheels' Q sum to M (g cos phi + V^2 kappa sin phi) within 0.5 % and the
    lateral forces the contact element applies to the wheelsets (creep forces and the z/roll
    constraint's reactions, in the canted rail frames) to M (V^2 kappa cos phi - g sin phi)
    within 3 %: the global test of the fictitious forces and the cant."""
    m, _meth, r = _sharp(name)
    q, q_ref, y_rep, y_app, y_ref, n, w, y_in = _sums(m, r.data)
    print(f"{name}: Sum Q {q:.1f} N against {q_ref:.1f} N ({(q / q_ref - 1) * 100:+.4f} %, "
          f"{q_ref / w:.4f} W); applied Sum Y {y_app:.1f} N against {y_ref:.1f} N "
          f"({(y_app / y_ref - 1) * 100:+.2f} %), less Sum m_i a_i {y_app - y_in:.1f} N "
          f"({((y_app - y_in) / y_ref - 1) * 100:+.3f} %); reported {y_rep:.1f} N "
          f"({(y_rep / y_ref - 1) * 100:+.2f} %); {n} samples")
    assert n > 100
    assert q == pytest.approx(q_ref, rel=0.005)
    assert y_app == pytest.approx(y_ref, rel=0.03)
    if name in INERTIA_TOL:
        # less all bodies' mean lateral inertia over the window (README: the budget)
        assert y_app - y_in == pytest.approx(y_ref, rel=INERTIA_TOL[name])


@pytest.mark.parametrize("name", ["R1200", pytest.param("R300", marks=pytest.mark.skipif(
    not SLOW, reason="about 30 s of solve: EXURAIL_SLOW=1"))])
def test_reported_lateral_forces_sum_to_the_quasi_static_load(name):
    """The issue's check on the reported Y (the run CSV's ``Y_iL_N, Y_iR_N``, through
    ``SumY_i_N``): M (V^2 kappa cos phi - g sin phi) within 3 %; and each wheelset's reported
    lateral force is the one the element applies to it (creep forces plus the z/roll
    constraint's reaction, ``applied_Y_i_N``) in every output sample, to 1e-6 of the quasi-static
    load (the normal and creep forces' joint iteration stops at 1e-9 of the load)."""
    m, _meth, r = _sharp(name)
    d = r.data
    _q, _qr, y_rep, _ya, y_ref, _n, _w, _yi = _sums(m, d)
    arc = _arc(d)
    worst = 0.0
    at = d["applied_sampled"]
    for i in range(1, 5):
        # SumY (on the rails, positive to the left) against the applied force on the wheelset
        diff = (-d[f"SumY_{i}_N"] - d[f"applied_Y_{i}_N"])[at]
        worst = max(worst, float(np.max(np.abs(diff))))
        print(f"  wheelset {i}: mean in the arc reported {-np.mean(d[f'SumY_{i}_N'][arc]):.1f} N, "
              f"applied {np.mean(d[f'applied_Y_{i}_N'][arc]):.1f} N; Y/Q "
              f"{np.mean(d[f'YQ_{i}L'][arc]):.4f} (L) {np.mean(d[f'YQ_{i}R'][arc]):.4f} (R)")
    print(f"{name}: reported Sum Y {y_rep:.1f} N against {y_ref:.1f} N "
          f"({(y_rep / y_ref - 1) * 100:+.2f} %); max |reported - applied| per wheelset "
          f"{worst:.3g} N over {int(at.sum())} samples")
    assert worst < 1e-6 * abs(y_ref)
    assert y_rep == pytest.approx(y_ref, rel=0.03)


@pytest.mark.skipif(not SLOW, reason="about 30 s of solve: EXURAIL_SLOW=1")
def test_leading_wheelset_flange_contact_and_nadal_in_r300():
    """R 300 m: the leading wheelset's outer (right) wheel runs on its flange in the arc
    (contact angle above 0.5 rad; the tread's are below 0.1 rad), its quasi-static Y/Q (the
    mean over the arc) below Nadal's limit 1.12 (70 deg, mu 0.4)."""
    _m, _meth, r = _sharp("R300")
    d = r.data
    arc = _arc(d)
    delta = float(np.mean(d["delta_1R_rad"][arc]))
    yq = float(np.mean(d["YQ_1R"][arc]))
    nadal = (math.tan(math.radians(70)) - 0.4) / (1 + 0.4 * math.tan(math.radians(70)))
    print(f"R300: leading outer wheel: contact angle {delta:.3f} rad, y_1 "
          f"{np.mean(d['y_1_m'][arc]) * 1e3:.2f} mm, aoa_1 {np.mean(d['aoa_1_rad'][arc]) * 1e3:.2f}"
          f" mrad, quasi-static Y/Q {yq:.3f} against Nadal {nadal:.3f}")
    assert delta > 0.5
    assert yq < nadal


#: the car body's offset against the secondary's lateral law: 2 %, the reference's neglects (the
#: car body's centre of gravity 0.29 m inside the centre line's radius: 0.1 %; the frames yawed
#: +-32 mrad against the car body: 0.05 %) and the mean over the window of the lower sway left
#: from the transition (1 mm, lightly damped, about 8 periods in the window: <= 0.7 %)
OFFSET_TOL = 0.02


@pytest.mark.skipif(not SLOW, reason="about 70 s of solve: EXURAIL_SLOW=1")
def test_car_body_offset_in_the_canted_arc_follows_the_secondary_lateral_stiffness():
    """R 300 m, cant 120 mm, 16.7 m/s (the issue's sharp curve, LUT): in the arc the car body
    sits relative to the bogie frames at secondary height where the four side springs' lateral
    stiffness carries its in-plane load along the frames' lateral axes, ``u = -M_c (V^2 kappa
    cos(phi_f) - g sin(phi_f)) / (4 k_y)`` (``phi_f`` the frames' roll, from the run: the cant
    plus their roll on the primary); mean of the two bogies (their sum is the car body's lateral
    balance; the front / rear split carries the car body's yaw balance). The co-rotating
    springs do; Exudyn's Cartesian springs along F's axes put the car body 38 mm outwards,
    against the bump stops."""
    name = "R300"
    R, h, V = SHARP[name]
    settings = [f"speed_mps={V}", f"curve_radius_m={R}", f"cant_m={h}", "tangent_m=50",
                "transition_m=50", "arc_m=200", CURVE_DISTANCE, "irregularities=none"]
    m, d, rec = offsets_run(settings, None)
    arc = _arc(d)
    u = 0.5 * (rec["u_front_m"] + rec["u_rear_m"])[arc].mean()
    phi_f = -0.5 * (rec["roll_f_front"] + rec["roll_f_rear"])[arc].mean()
    ref = hand_offset(m, phi_f)
    bump = m.vehicle.secondary.bump_stop
    print(f"car body offset at secondary height {u * 1e3:.3f} mm (front "
          f"{rec['u_front_m'][arc].mean() * 1e3:.3f}, rear {rec['u_rear_m'][arc].mean() * 1e3:.3f}"
          f", std {rec['u_front_m'][arc].std() * 1e3:.3f}) against {ref * 1e3:.3f} mm with the "
          f"frames' roll {phi_f:.5f} rad ({hand_offset(m) * 1e3:.3f} mm at the cant's "
          f"{math.asin(h / 1.5):.5f} rad): {u / ref - 1:+.3%}")
    assert abs(u) < bump.displacement_m[0]
    assert abs(u / ref - 1) < OFFSET_TOL


#: the twist case (chosen before its result was seen): R 1200 m (no flange contact), the
#: issue's 120 mm of cant over a 50 m clothoid (2.4 mm/m), at the balanced speed
#: ``sqrt(g R tan(phi))`` = 30.74 m/s (the cant deficiency zero through the transition: the
#: curvature and the cant ramp with the same blend), LUT, no irregularities
TWIST_R, TWIST_H, TWIST_L, TWIST_T = 1200.0, 0.12, 50.0, 50.0
TWIST_V = math.sqrt(9.81 * TWIST_R * math.tan(math.asin(TWIST_H / 1.5)))
#: 5 % of the hand value (README: the full hand model, written before its numbers were seen, and
#: its neglects: the creep law (Polach against Kalker's linear f11, the largest), the angles of
#: attack's rate, the frame's yaw in the secondary yaw restraint, the wheels' separate lateral
#: forces' heights, the frames' gravity on their roll (0.3 %), the car body's yaw and sway left
#: from the transition's entry 0.7 s before the window, well damped, zeta 0.5)
TWIST_TOL = 0.05


def twist_layout(s, shape="clothoid"):
    """The twist case's layout by hand (not read from exurail's layout): at stations ``s`` [m]
    the cant ``h`` [m], its slope ``h'``, the curvature ``kappa`` [1/m] and ``kappa'`` [1/m^2],
    curvature and cant with the same blend ``b(xi)`` over the entry transition (``clothoid``:
    ``b = xi``; ``cubic``: ``3 xi^2 - 2 xi^3``)."""
    s = np.asarray(s, dtype=float)
    xi = np.clip((s - TWIST_T) / TWIST_L, 0.0, 1.0)
    inside = (s > TWIST_T) & (s < TWIST_T + TWIST_L)
    if shape == "clothoid":
        b, db = xi, np.where(inside, 1.0, 0.0)
    else:
        b, db = 3 * xi ** 2 - 2 * xi ** 3, np.where(inside, 6 * xi * (1 - xi), 0.0)
    return (TWIST_H * b, TWIST_H * db / TWIST_L, b / TWIST_R, db / (TWIST_R * TWIST_L))


def _heading(s, shape):
    """The centre line's heading ``theta(s)`` [rad] from the tangent (``int kappa ds``, by
    quadrature on a 1 mm grid)."""
    grid = np.arange(0.0, float(np.max(s)) + 1e-3, 1e-3)
    th = np.concatenate([[0.0], np.cumsum(0.5 * (twist_layout(grid[1:], shape)[2]
                                                 + twist_layout(grid[:-1], shape)[2]) * 1e-3)])
    return np.interp(s, grid, th), grid, th


def twist_hand(m, meth, x_cb, y_i, shape="clothoid"):
    """The leading outer wheel's load change from the twist, by hand [N]: the part of
    ``(Q_1R - Q_1L) / 2`` that is antisymmetric between the wheelsets of the front bogie and
    between the bogies (``delta_1`` less the mean of the four wheelsets' ``delta_i``; the car
    body's roll lag, common to both bogies, drops out), at the balanced speed, the car body at
    station ``x_cb``, the wheelsets at their mean lateral positions ``y_i`` (the only input from
    the run). README: the full hand model, written down before its numbers were seen.

    The primary's vertical springs (the earlier hand):

    * the wheelsets' roll: the cant's ``-asin(h(s_i) / 1.5)`` at each station (left curve:
      the right rail raised; :func:`twist_layout`) plus their own roll on the rails at ``y_i``
      (the LUT's ``roll(y)``), ``r_i``;
    * bogie twist (rigid frame rolling at the mean of its wheelsets): the primary's vertical
      springs ``k_z`` at ``+-d`` give wheelset 1 the roll moment ``k_z d^2 (r_2 - r_1)``;
    * car-body twist (rigid car body at the mean of the bogies): per bogie the primary roll
      stiffness ``4 k_z d^2`` in series with the secondary's ``2 k_zs d_s^2 + k_arb``, against
      half the bogies' roll difference ``rho_f - rho_r`` (``rho`` a bogie's wheelsets' mean),
      half of it per wheelset;
    * the car body's load ``W_b`` per bogie is along the car body's own normal, turned by
      ``(rho_f - rho_r) / 2`` against the front bogie's track plane: an in-plane lateral load
      ``W_b (rho_f - rho_r) / 2`` at secondary height ``h_s``, roll moment ``W_b (rho_f - rho_r)
      / 2 h_s``;
    * the car body's yaw acceleration ``I_z V^2 kappa'``, from the bogies' lateral forces
      ``+-I_z V^2 kappa' / (2 x_b)`` at secondary height (the front bogie's reaction outwards);

    each moment over the wheelset's contact spacing (the LUT's ``cy_left - cy_right`` at y_1).
    Per wheelset, from its roll balance about its centre, ``delta_i = [W_i (b_L - b_R) / 2 +
    r_c F_i + I_s omega Omega_i] / (2 b_i)`` besides the springs' moments:

    * ``lever``: the contact points' lateral positions at ``y_i`` (``b_L = cy_left``, ``b_R =
      -cy_right``), the wheelset's normal load ``W_i = 2 Q0 sqrt(g^2 + (V^2 kappa_i)^2) / g``;
    * ``gyro``: the gyroscopic roll moment of the spinning wheelset, ``I_s (V / r0) V kappa_i``;
    * ``curving``: the rails' lateral forces within the front bogie, ``F_1 = -F_2 = dF / 2``,
      at the contacts' depth ``r_c`` below the centre, ``dF`` from the front bogie's yaw balance
      ``a dF = (I_f + 2 I_zw) V^2 kappa'_b + I_s omega (phidot_1 + phidot_2) - (C_1 + C_2) -
      M_s``: the creep moments ``C_i = -2 f11 b0 (b0 kappa_i + (r_L - r_R)(y_i) / (2 r0))``
      (Kalker's linear law, exurail's f11 at the static load), the gyroscopic yaw moments of the
      cant's roll rate, the frame's and wheelsets' yaw inertia, the secondary yaw restraint
      ``M_s = -k_s (theta(s_b) - theta_chord)`` (the car body along the chord between the
      bogie centres).

    Returns the terms (``bogie``, ``body``, ``tilt``, ``yaw``, ``lever``, ``gyro``,
    ``curving``: each its share of the measured quantity), ``total`` (their sum),
    ``total_springs`` (the earlier hand's), ``between`` and ``within`` (the shares of
    ``(delta_1 + delta_2 - delta_3 - delta_4) / 4`` and ``(delta_1 - delta_2) / 2``) and ``dF``.
    """
    from exurail.methods.stability import creep_coefficients_at_centre
    v = m.vehicle
    g = 9.81
    V = TWIST_V
    x_w = np.asarray(v.wheelset_x_m, dtype=float)
    s = x_cb + x_w
    h, dh, kap, dkap = twist_layout(s, shape)
    geo = [meth.geometry(float(y)) for y in y_i]
    r = -np.arcsin(h / 1.5) + np.array([float(q["roll_rad"]) for q in geo])
    two_b = float(geo[0]["cy_left_m"]) - float(geo[0]["cy_right_m"])
    p, sec = v.primary, v.secondary
    kp = p.stiffness_z_Npm * p.lateral_semi_spacing_m ** 2            # k_z d^2, one wheelset
    ks = 2 * sec.stiffness_z_Npm * sec.lateral_semi_spacing_m ** 2 + sec.anti_roll_stiffness_Nmprad
    k_ser = 1.0 / (1.0 / (4 * kp) + 1.0 / ks)
    rho_f, rho_r = 0.5 * (r[0] + r[1]), 0.5 * (r[2] + r[3])
    bogie = kp * (r[1] - r[0]) / two_b
    body = k_ser * (rho_r - rho_f) / 2 / 2 / two_b
    _h, _dh, kappa_c, dkappa_c = twist_layout(x_cb, shape)
    W_b = v.car_body.mass_kg * math.hypot(g, V * V * float(kappa_c)) / 2
    tilt = -W_b * (rho_r - rho_f) / 2 * sec.height_m / 2 / two_b
    xb = abs(v.bogie_x_m[0] - v.bogie_x_m[1]) / 2
    yaw = v.car_body.inertia_yaw_kgm2 * V * V * float(dkappa_c) / (2 * xb) * sec.height_m \
        / 2 / two_b
    # per wheelset: the contact points' levers, the gyroscopic roll, the curving forces
    q0 = v.static_wheel_load_N()
    b_l = np.array([float(q["cy_left_m"]) for q in geo])
    b_r = -np.array([float(q["cy_right_m"]) for q in geo])
    two_bi = b_l + b_r
    r_c = -0.5 * np.array([float(q["cz_left_m"]) + float(q["cz_right_m"]) for q in geo])
    dr = np.array([float(q["dr_m"]) for q in geo])
    W = 2 * q0 * np.hypot(g, V * V * kap) / g
    ws = v.wheelset
    r0, b0 = meth.track.r0_left, meth.track.b0
    omega = V / r0
    lever_i = W * (b_l - b_r) / 2 / two_bi
    gyro_i = ws.inertia_spin * omega * V * kap / two_bi
    f11, _f22, _g, _det = creep_coefficients_at_centre(meth, 2 * q0, m["young_Pa"], m["poisson"])
    C = -2 * f11 * b0 * (b0 * kap + dr / (2 * r0))
    phidot = -V * dh / (1.5 * np.sqrt(1.0 - (h / 1.5) ** 2))
    a = v.bogie_frame.semi_wheelbase_m
    s_f, s_r = x_cb + xb, x_cb - xb
    theta_b, grid, th = _heading(np.array([s_f]), shape)
    span = (grid >= s_r) & (grid <= s_f)
    theta_chord = float(np.trapezoid(th[span], grid[span]) / (grid[span][-1] - grid[span][0]))
    k_yaw = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    M_s = -k_yaw * (float(theta_b[0]) - theta_chord)
    _hb, _dhb, _kb, dkap_b = twist_layout(s_f, shape)
    inertia = (v.bogie_frame.inertia_yaw_kgm2 + 2 * ws.inertia_yaw) * V * V * float(dkap_b)
    gyro_yaw = ws.inertia_spin * omega * (phidot[0] + phidot[1])
    dF = (inertia + gyro_yaw - (C[0] + C[1]) - M_s) / a
    F = np.array([dF / 2, -dF / 2, 0.0, 0.0])
    curving_i = r_c * F / two_bi

    def lead(d):
        return float(d[0] - d.mean())

    def between(d):
        return float((d[0] + d[1] - d[2] - d[3]) / 4)

    def within(d):
        return float((d[0] - d[1]) / 2)
    lever, gyro, curving = lead(lever_i), lead(gyro_i), lead(curving_i)
    springs = bogie + body + tilt + yaw
    total = springs + lever + gyro + curving
    return {"bogie": bogie, "body": body, "tilt": tilt, "yaw": yaw, "lever": lever,
            "gyro": gyro, "curving": curving, "two_b": two_b, "total": total,
            "total_springs": springs,
            "between": body + tilt + yaw + between(lever_i) + between(gyro_i) + between(curving_i),
            "within": bogie + within(lever_i) + within(gyro_i) + within(curving_i),
            "within_lever": within(lever_i), "within_gyro": within(gyro_i),
            "within_curving": within(curving_i), "between_lever": between(lever_i),
            "between_gyro": between(gyro_i), "dF": dF,
            # the curving term per newton of dF (linear in dF): for the diagnostic with the
            # run's lateral forces in place of the hand's dF (printed, not asserted)
            "curving_per_N": curving / dF, "within_curving_per_N": within(curving_i) / dF,
            "C": C, "M_s": M_s,
            "gyro_yaw": gyro_yaw, "inertia": inertia, "f11": f11,
            "twist_bogie_m": (h[0] - h[1]), "twist_body_m": 0.5 * (h[0] + h[1] - h[2] - h[3])}


def _steady_dF(m, meth, kappa, y_front):
    """Printed beside the hand, not asserted (README): ``F_1 - F_2`` of the front bogie from the
    linear steady-curving solution (:func:`bogie_steady_curving` at the curvature ``kappa``, the
    LUT's secant conicity ``(r_L - r_R) / (2 y)`` at the front wheelsets' mean lateral positions
    ``y_front``, exurail's f11, f22 at the static load): the rails' lateral forces ``k_y (y +
    x^2 / 2R - Y_f - x Psi_f)``. Returns ``(dF, lambda)``."""
    from exurail.methods.stability import creep_coefficients_at_centre
    v = m.vehicle
    q0 = v.static_wheel_load_N()
    f11, f22, _g, _d = creep_coefficients_at_centre(meth, 2 * q0, m["young_Pa"], m["poisson"])
    lam = float(np.mean([float(meth.geometry(y)["dr_m"]) / (2 * y) for y in y_front]))
    a = v.bogie_frame.semi_wheelbase_m
    ky, kpsi = 2 * v.primary.stiffness_y_Npm, v.primary.yaw_stiffness_Nmprad()
    sec = v.secondary
    k_yaw = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    R = 1.0 / kappa
    u = bogie_steady_curving(a, R, meth.track.b0, meth.track.r0_left, lam, f11, f22, ky, kpsi,
                             k_yaw, v.bogie_x_m[0], full=True)
    # the wheelset's lateral balance there: the creep force 2 f22 psi, the rails' lateral force,
    # equals the primary's k_y (y + x^2 / 2R - Y_f - x Psi_f)
    F = [ky * (u[2 * w] + x * x / (2 * R) - u[4] - x * u[5]) for w, x in enumerate((a, -a))]
    return F[0] - F[1], lam


#: the twist runs' distance: the car body at 141 m at the end keeps the arc part (printed beside
#: the window, car body from 111.78 m) as long as before the car body started at station 0
#: (then distance 130 m, the car body from 10.78 to 140.78 m); the clothoid window (61.78-88.22
#: m) and the cubic one do not depend on it
TWIST_DISTANCE = "distance_m=141"


def _twist_run(extra=()):
    """The clothoid twist run (LUT; ``extra`` settings added, e.g. the creep law) and its means
    over the window: the measured parts, the full hand and the diagnostic with the run's own
    ``F_1 - F_2`` in the hand's place."""
    settings = [f"speed_mps={TWIST_V!r}", f"curve_radius_m={TWIST_R}", f"cant_m={TWIST_H}",
                f"tangent_m={TWIST_T}", f"transition_m={TWIST_L}", "arc_m=100",
                TWIST_DISTANCE, "irregularities=none"] + list(extra)
    m, meth, r = _vehicle_run(settings, "lut", applied=True)
    print(f"twist run {' '.join(extra) or '(creep law: the default, Polach)'}")
    d = r.data
    span = max(abs(x) for x in m.vehicle.wheelset_x_m)
    win = (d["x_m"] >= TWIST_T + span) & (d["x_m"] <= TWIST_T + TWIST_L - span)
    arc = d["x_m"] >= TWIST_T + TWIST_L + span + 10.0
    assert win.sum() > 50 and arc.sum() > 30
    delta = np.array([(d[f"Q_{i}R_N"] - d[f"Q_{i}L_N"]) / 2 for i in range(1, 5)])
    x_cb = float(d["x_m"][win].mean())
    y_i = [float(d[f"y_{i}_m"][win].mean()) for i in range(1, 5)]
    hand = twist_hand(m, meth, x_cb, y_i)
    q0 = m.vehicle.static_wheel_load_N()
    lead = delta[0] - delta.mean(axis=0)
    within = (delta[0] - delta[1]) / 2
    between = (delta[0] + delta[1] - delta[2] - delta[3]) / 4
    # the measured curving forces' roll moment (the applied lateral forces, not used by the hand)
    Y = [d[f"applied_Y_{i}_N"] for i in (1, 2)]
    x_arc = float(d["x_m"][arc].mean())
    y_arc = [float(d[f"y_{i}_m"][arc].mean()) for i in range(1, 5)]
    hand_arc = twist_hand(m, meth, x_arc, y_arc)
    kb = float(twist_layout(x_cb + m.vehicle.bogie_x_m[0])[2])
    dF_lin, lam = _steady_dF(m, meth, kb, y_i[:2])
    dF_lin_arc, lam_arc = _steady_dF(m, meth, 1.0 / TWIST_R, y_arc[:2])
    print(f"twist, R {TWIST_R:g} m, {TWIST_H * 1e3:g} mm over {TWIST_L:g} m, {TWIST_V:.2f} m/s: "
          f"window {int(win.sum())} samples, car body at {x_cb:.1f} m; y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_i) + " mm; contact spacing "
          f"{hand['two_b']:.4f} m; cant over the bogie base {hand['twist_bogie_m'] * 1e3:.2f} "
          f"mm, between the bogie centres {hand['twist_body_m'] * 1e3:.2f} mm")
    print(f"  leading outer wheel, twist part: {lead[win].mean():.0f} N "
          f"({lead[win].mean() / q0:+.2%} of Q0, std {lead[win].std():.0f} N) against the hand "
          f"{hand['total']:.0f} N ({hand['total'] / q0:+.2%}): "
          f"{lead[win].mean() / hand['total'] - 1:+.2%}"
          f"; terms: bogie {hand['bogie']:.0f}, car body {hand['body']:.0f}, load tilt "
          f"{hand['tilt']:.0f}, yaw inertia {hand['yaw']:.0f} (springs {hand['total_springs']:.0f}"
          f": {lead[win].mean() / hand['total_springs'] - 1:+.2%}), levers {hand['lever']:.0f}, "
          f"gyroscopic {hand['gyro']:.0f}, curving {hand['curving']:.0f}; its whole "
          f"(Q_1R - Q0) / Q0 {float(((d['Q_1R_N'] - q0) / q0)[win].mean()):+.2%}")
    print(f"  between the bogies {between[win].mean():.0f} N against {hand['between']:.0f} N "
          f"({between[win].mean() / hand['between'] - 1:+.2%}; levers {hand['between_lever']:.0f}"
          f", gyroscopic {hand['between_gyro']:.0f}); within the front bogie "
          f"{within[win].mean():.0f} N against {hand['within']:.0f} N "
          f"({within[win].mean() / hand['within'] - 1:+.2%}: bogie twist {hand['bogie']:.0f}, "
          f"levers {hand['within_lever']:.0f}, gyroscopic {hand['within_gyro']:.0f}, curving "
          f"{hand['within_curving']:.0f})")
    print(f"  front bogie's yaw balance: dF = F_1 - F_2 {hand['dF']:.0f} N by hand (creep moments "
          f"{hand['C'][0]:.0f} / {hand['C'][1]:.0f} N m with f11 {hand['f11']:.4g} N, secondary "
          f"{hand['M_s']:.0f} N m, gyroscopic yaw {hand['gyro_yaw']:.0f} N m, yaw inertia "
          f"{hand['inertia']:.0f} N m); measured (applied Y) "
          f"{float((Y[0] - Y[1])[win].mean()):.0f} N (Y_1 {Y[0][win].mean():.0f}, Y_2 "
          f"{Y[1][win].mean():.0f} N); the linear steady-curving solution {dF_lin:.0f} N "
          f"(lambda {lam:.4f}, R {1 / kb:.0f} m)")
    print(f"  in the arc (no twist; car body at {x_arc:.1f} m, y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_arc) + " mm): within the front bogie "
          f"{within[arc].mean():.0f} N against {hand_arc['within']:.0f} N "
          f"({within[arc].mean() / hand_arc['within'] - 1:+.2%}: roll {hand_arc['bogie']:.0f}, "
          f"levers {hand_arc['within_lever']:.0f}, curving {hand_arc['within_curving']:.0f}); "
          f"dF {hand_arc['dF']:.0f} N by hand, measured "
          f"{float((Y[0] - Y[1])[arc].mean()):.0f} N, linear steady curving {dF_lin_arc:.0f} N "
          f"(lambda {lam_arc:.4f})")
    # diagnostic, not a hand value: the run's own dF (applied Y) in place of the hand's
    dF_run, dF_run_arc = float((Y[0] - Y[1])[win].mean()), float((Y[0] - Y[1])[arc].mean())
    diag = hand["total"] + hand["curving_per_N"] * (dF_run - hand["dF"])
    diag_w = hand["within"] + hand["within_curving_per_N"] * (dF_run - hand["dF"])
    diag_arc = hand_arc["within"] + hand_arc["within_curving_per_N"] * (dF_run_arc - hand_arc["dF"])
    # the creep moments C_1 + C_2 the run's dF implies through the same yaw balance
    a = m.vehicle.bogie_frame.semi_wheelbase_m
    c_run = hand["inertia"] + hand["gyro_yaw"] - hand["M_s"] - a * dF_run
    print(f"  the run's dF implies creep moments C_1 + C_2 = {c_run:.0f} N m, "
          f"{c_run / (hand['C'][0] + hand['C'][1]):.1%} of Kalker's linear ones")
    print(f"  with the run's dF in place of the hand's (diagnostic): the leading outer wheel "
          f"{diag:.0f} N ({lead[win].mean() / diag - 1:+.2%}), within the front bogie "
          f"{diag_w:.0f} N ({within[win].mean() / diag_w - 1:+.2%}); in the arc within "
          f"{diag_arc:.0f} N ({within[arc].mean() / diag_arc - 1:+.2%})")
    return {"lead": float(lead[win].mean()), "between": float(between[win].mean()),
            "hand": hand, "hand_between": hand["between"], "q0": q0, "diag": diag,
            "within": float(within[win].mean()), "diag_within": diag_w,
            "dF_run": dF_run}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 8954 N against the full hand's 7638 N (+17.2 %): "
                   "its curving forces from Kalker's linear creep moments at the static load "
                   "(F_1 - F_2 -20.3 kN against the run's -9.9 kN: the leading wheelset's "
                   "creepage -1.2e-3, f11 |s_x| 16 kN against mu Q 22 kN); with the run's "
                   "F_1 - F_2 in their place -3.2 % (README)")
def test_twist_wheel_load_change_of_the_leading_outer_wheel():
    """Through the entry clothoid (R 1200 m, 120 mm over 50 m, 2.4 mm/m, balanced speed 30.74
    m/s, LUT): the leading outer (right) wheel's load change from the twist (the part of
    ``(Q_1R - Q_1L) / 2`` antisymmetric between the front bogie's wheelsets and between the
    bogies) while all four wheelsets are in the clothoid, against the full hand calculation of
    :func:`twist_hand` (the primary's vertical stiffness, the roll stiffness chain, the car
    body's load and yaw inertia; the contact points' levers, the gyroscopic roll moment and the
    curving forces within the front bogie from its yaw balance with Kalker's linear creep),
    within 5 % (the case and the check chosen before the result was seen, the full hand written
    down before its numbers were seen; both failed: the earlier hand -11.4 %, the full one
    +17.2 %; README)."""
    r = _twist_run()
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


def test_twist_between_the_bogies_follows_the_roll_stiffness_chain():
    """The same run, the part of the wheel load change antisymmetric between the bogies only
    (``(delta_1 + delta_2 - delta_3 - delta_4) / 4``: the car-body twist; the curving forces
    within each bogie cancel in it, as the bogie's roll balance about the rails does not see
    the lateral forces at rail level), against the hand calculation's car-body terms (the
    primary's and secondary's roll stiffnesses in series over the cant difference between the
    bogie centres, the car body's load tilt, its yaw inertia) and, since the full hand, the
    between-bogie parts of its contact points' levers and gyroscopic roll moments, within 5 %
    (examined after the check above failed)."""
    r = _twist_run()
    assert r["hand_between"] > 0.1 * r["q0"]
    assert abs(r["between"] / r["hand_between"] - 1) < TWIST_TOL


#: the twist case on its full hand's premise (README, written down and committed before the
#: run): the same clothoid run with the creep law the hand's curving forces assume
KALKER = ("creep_law=kalker_linear",)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 8287 N against the full hand's 9135 N (-9.3 %) "
                   "with creep_law = kalker_linear: the run's F_1 - F_2 -15.3 kN against the "
                   "hand's -11.2 kN (its creep moments 134 % of the hand's f11-only ones: the "
                   "run's linear law has the lateral and spin terms, the trailing wheelset at "
                   "y_2 -0.17 mm); with the run's F_1 - F_2 in their place -2.6 % (README)")
def test_twist_kalker_linear_leading_outer_wheel_follows_the_full_hand():
    """The clothoid twist case with ``creep_law = kalker_linear`` (Kalker's linear theory, the
    law :func:`twist_hand` uses for the front bogie's creep moments; the bogie steady-curving
    check does the same): the leading outer wheel's twist part within 5 % of the full hand at
    this run's own mean ``y_i`` (criterion written down before the run; README)."""
    r = _twist_run(KALKER)
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


def test_twist_kalker_linear_between_the_bogies_follows_the_full_hand():
    """The same ``kalker_linear`` run: the part antisymmetric between the bogies within 5 % of
    the full hand's between-bogie parts (criterion written down before the run; README)."""
    r = _twist_run(KALKER)
    assert r["hand_between"] > 0.1 * r["q0"]
    assert abs(r["between"] / r["hand_between"] - 1) < TWIST_TOL


def _twist_cubic_run():
    """The issue's layout (README): the cubic blend, 120 mm over 50 m, up to 3.6 mm/m; the
    leading outer wheel's twist part and the full hand where the front bogie's centre is within
    2.5 m of the transition's middle."""
    settings = [f"speed_mps={TWIST_V!r}", f"curve_radius_m={TWIST_R}", f"cant_m={TWIST_H}",
                f"tangent_m={TWIST_T}", f"transition_m={TWIST_L}", "arc_m=100",
                TWIST_DISTANCE, "irregularities=none", "transition_shape=cubic"]
    m, meth, r = _vehicle_run(settings, "lut", applied=True)
    d = r.data
    xb = m.vehicle.bogie_x_m[0]
    mid = TWIST_T + TWIST_L / 2
    win = np.abs(d["x_m"] + xb - mid) <= 2.5
    assert win.sum() > 10
    delta = np.array([(d[f"Q_{i}R_N"] - d[f"Q_{i}L_N"]) / 2 for i in range(1, 5)])
    x_cb = float(d["x_m"][win].mean())
    y_i = [float(d[f"y_{i}_m"][win].mean()) for i in range(1, 5)]
    hand = twist_hand(m, meth, x_cb, y_i, shape="cubic")
    q0 = m.vehicle.static_wheel_load_N()
    lead = delta[0] - delta.mean(axis=0)
    within = (delta[0] - delta[1]) / 2
    between = (delta[0] + delta[1] - delta[2] - delta[3]) / 4
    Y = [d[f"applied_Y_{i}_N"] for i in (1, 2)]
    dF_run = float((Y[0] - Y[1])[win].mean())
    diag = hand["total"] + hand["curving_per_N"] * (dF_run - hand["dF"])
    h = twist_layout(x_cb + np.asarray(m.vehicle.wheelset_x_m), "cubic")[0]
    print(f"twist, cubic blend, R {TWIST_R:g} m, {TWIST_H * 1e3:g} mm over {TWIST_L:g} m: "
          f"{int(win.sum())} samples, car body at {x_cb:.2f} m; y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_i) + f" mm; cant over the bogie base "
          f"{(h[0] - h[1]) * 1e3:.2f} mm, between the bogie centres "
          f"{hand['twist_body_m'] * 1e3:.2f} mm")
    print(f"  leading outer wheel, twist part: {lead[win].mean():.0f} N "
          f"({lead[win].mean() / q0:+.2%} of Q0, std {lead[win].std():.0f} N) against the hand "
          f"{hand['total']:.0f} N ({hand['total'] / q0:+.2%}): "
          f"{lead[win].mean() / hand['total'] - 1:+.2%}; terms: bogie {hand['bogie']:.0f}, car "
          f"body {hand['body']:.0f}, load tilt {hand['tilt']:.0f}, yaw inertia "
          f"{hand['yaw']:.0f} (springs {hand['total_springs']:.0f}: "
          f"{lead[win].mean() / hand['total_springs'] - 1:+.2%}), levers {hand['lever']:.0f}, "
          f"gyroscopic {hand['gyro']:.0f}, curving {hand['curving']:.0f}; its whole "
          f"(Q_1R - Q0) / Q0 {float(((d['Q_1R_N'] - q0) / q0)[win].mean()):+.2%}")
    print(f"  between the bogies {between[win].mean():.0f} N against {hand['between']:.0f} N "
          f"({between[win].mean() / hand['between'] - 1:+.2%}); within the front bogie "
          f"{within[win].mean():.0f} N against {hand['within']:.0f} N; dF {hand['dF']:.0f} N by "
          f"hand, the run's {dF_run:.0f} N; with the run's dF in place of the hand's "
          f"(diagnostic) {diag:.0f} N ({lead[win].mean() / diag - 1:+.2%})")
    return {"lead": float(lead[win].mean()), "hand": hand, "q0": q0, "diag": diag,
            "dF_run": dF_run}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 13147 N (24.1 % of Q0) against the full hand's "
                   "12064 N (+9.0 %): its curving forces from Kalker's linear creep moments "
                   "(F_1 - F_2 -13.2 kN against the run's -5.9 kN); with the run's F_1 - F_2 in "
                   "their place -0.2 % (README)")
def test_twist_cubic_blend_wheel_load_change_of_the_leading_outer_wheel():
    """The issue's layout: the cubic blend, 120 mm over 50 m (up to 3.6 mm/m, 9.2 mm over the
    bogie base where the front bogie's centre passes the transition's middle), R 1200 m,
    balanced speed, LUT: the leading outer wheel's twist part there against the full hand
    (:func:`twist_hand` with the cubic blend), within 5 % (written down before the run; README)."""
    r = _twist_cubic_run()
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


@pytest.mark.parametrize("shape", ["clothoid", "cubic"])
def test_twist_roll_balance_given_the_runs_lateral_forces(shape):
    """Examined **after** the twist checks above failed (README): the full hand's vertical and
    roll load transfer (the primary's vertical springs, the roll stiffness chain, the car body's
    load tilt and yaw inertia, the contact points' levers, the gyroscopic roll) with the run's
    own lateral forces within the front bogie (``F_1 - F_2``, the applied Y of the default
    Polach run) in place of the hand's from Kalker's linear creep moments: the leading outer
    wheel's twist part within 5 %. A consistency check conditioned on the run's lateral
    forces, chosen after every predictive hand had failed (springs-only -11.4 % Polach /
    -17.9 % kalker_linear; full hand +17.2 / +9.0 / -9.3 %); not a prediction of the lateral
    forces and not the issue's hand calculation: issue 12 item 3's predictive comparison
    remains a strict xfail (the tests above)."""
    r = _twist_run() if shape == "clothoid" else _twist_cubic_run()
    assert abs(r["lead"] / r["diag"] - 1) < TWIST_TOL


def bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb, full=False):
    """The linear steady-curving solution of one two-axle bogie (built here, MODEL.md §19's
    model with the car body's secondary yaw restraint ``ks``): wheelsets at ``+-a`` (leading
    +a) on the primary ``ky`` (lateral) and ``kpsi`` (yaw) per wheelset to a free frame, which
    ``ks`` restrains in yaw to the car body (straight, heading ``-xb / R`` relative to the bogie
    centre's tangent, ``xb`` the bogie's station from the car body's centre). Linear creep
    (``2 f22 psi`` laterally, ``-2 f11 b0 (b0 / R + lambda y / r0)`` in yaw; no spin, no
    gravitational stiffness), balanced cant (no net lateral load), the secondary's lateral
    springs unloaded (both bogies alike). Unknowns: each wheelset's lateral position y and
    angle of attack psi relative to the local centre line and tangent, the frame's lateral
    position and yaw relative to the bogie centre's. Returns ``(y_lead, psi_lead, y_trail,
    psi_trail)`` (with ``full`` the whole solution, the frame's ``Y_f, Psi_f`` appended). ``f11``,
    ``f22`` either one value or a pair (leading, trailing wheelset)."""
    A = np.zeros((6, 6))
    rhs = np.zeros(6)
    yf, pf = 4, 5
    f11s, f22s = np.broadcast_to(f11, 2), np.broadcast_to(f22, 2)
    for w, x in enumerate((a, -a)):
        f11, f22 = float(f11s[w]), float(f22s[w])
        iy, ip = 2 * w, 2 * w + 1
        # lateral: 2 f22 psi - ky (y + x^2/2R - Yf - x Psi_f) = 0
        A[iy, ip] += 2 * f22
        A[iy, iy] += -ky
        A[iy, yf] += ky
        A[iy, pf] += ky * x
        rhs[iy] += ky * x * x / (2 * R)
        # yaw: -2 f11 b0 (b0/R + lam y / r0) - kpsi (psi + x/R - Psi_f) = 0
        A[ip, iy] += -2 * f11 * b0 * lam / r0
        A[ip, ip] += -kpsi
        A[ip, pf] += kpsi
        rhs[ip] += 2 * f11 * b0 * b0 / R + kpsi * x / R
        # frame lateral: sum ky (y + x^2/2R - Yf - x Psi_f) = 0
        A[4, iy] += ky
        A[4, yf] += -ky
        A[4, pf] += -ky * x
        rhs[4] += -ky * x * x / (2 * R)
        # frame yaw: sum [kpsi (psi + x/R - Psi_f) + x ky (y + x^2/2R - Yf - x Psi_f)]
        A[5, ip] += kpsi
        A[5, pf] += -kpsi - ky * x * x
        A[5, iy] += x * ky
        A[5, yf] += -x * ky
        rhs[5] += -kpsi * x / R - x * ky * x * x / (2 * R)
    # ... - ks (Psi_f + xb / R) = 0
    A[5, pf] += -ks
    rhs[5] += ks * xb / R
    u = np.linalg.solve(A, rhs)
    if full:
        return u
    return u[0], u[1], u[2], u[3]


def polach_bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb):
    """:func:`bogie_steady_curving` with the small-creepage limit of Polach's model
    (``exurail.mechanics.polach``) instead of Kalker's linear theory: for combined creepage
    Polach's force is ``G a b c_jj`` times the creepage in **both** directions, with
    ``c_jj = sqrt((c11 s_x / s)^2 + (c22 s_y / s)^2)``, so each wheelset's longitudinal and
    lateral coefficient is ``sqrt((f11 s_x)^2 + (f22 s_y)^2) / s`` for its own creepages
    (``s_x = b0 / R + lambda y / r0``, ``s_y = psi``; the same on both wheels). Solved by
    fixed-point passes on the two wheelsets' coefficients (to 1e-12). Returns
    ``((y_lead, psi_lead, y_trail, psi_trail), (f_lead, f_trail))``."""
    f = np.array([f11, f11], dtype=float), np.array([f22, f22], dtype=float)
    for _ in range(500):
        u = bogie_steady_curving(a, R, b0, r0, lam, f[0], f[1], ky, kpsi, ks, xb)
        sx = np.array([b0 / R + lam * u[0] / r0, b0 / R + lam * u[2] / r0])
        sy = np.array([u[1], u[3]])
        c = np.hypot(f11 * sx, f22 * sy) / np.hypot(sx, sy)
        done = np.allclose(c, f[0], rtol=1e-12, atol=0.0) and np.allclose(c, f[1], rtol=1e-12,
                                                                           atol=0.0)
        f = c, c.copy()
        if done:
            return u, tuple(c)
    raise AssertionError("the fixed-point passes on Polach's coefficients did not converge")


def elastic_bogie_closed_form(a, R, b0, r0, lam, f11, f22, ky, kpsi):
    """MODEL.md §19: the angles of attack and lateral positions of a bogie with an elastic
    primary and a free frame, ``(y_lead, alpha_lead, y_trail, alpha_trail)``."""
    alpha = -(a / R) / (1 + (4 * b0 * lam * f11 * f22 / r0) * (a * a * ky + kpsi)
                        / (kpsi ** 2 * ky))
    den = R * b0 * f11 * lam * (4 * a * a * b0 * f11 * f22 * ky * lam
                                + 4 * b0 * f11 * f22 * kpsi * lam + kpsi ** 2 * ky * r0)

    def y(s):
        return -r0 * (s * 2 * a ** 3 * b0 * f11 * f22 * kpsi * ky * lam
                      + 4 * a * a * b0 ** 3 * f11 ** 2 * f22 * ky * lam
                      + a * a * f22 * kpsi ** 2 * ky * r0 + s * 2 * a * b0 * f11 * f22 * kpsi ** 2 * lam
                      + 4 * b0 ** 3 * f11 ** 2 * f22 * kpsi * lam + b0 ** 2 * f11 * kpsi ** 2 * ky * r0
                      ) / den
    return y(1.0), alpha, y(-1.0), -alpha


def _bogie_r3000(extra):
    """The R 3000 m bogie case (balanced cant, 30 m/s, conicity with constant contact angles,
    the settings ``extra`` added): per bogie the measured means in the arc ``(y_lead, aoa_lead,
    y_trail, aoa_trail)``, MODEL.md §19's closed form (free frame; Kalker's f11, f22 at the
    static load), the linear solution with ks (Kalker) and the same with Polach's small-creepage
    coefficients (:func:`polach_bogie_steady_curving`); printed."""
    from exurail.methods.stability import creep_coefficients_at_centre
    R, V = 3000.0, 30.0
    h = 1.5 * math.sin(math.atan(V * V / (9.81 * R)))          # balanced: V^2 kappa = g tan phi
    m, meth, r = _vehicle_run([f"speed_mps={V}", f"curve_radius_m={R}", f"cant_m={h!r}",
                               "tangent_m=50", "transition_m=50", "arc_m=200",
                               CURVE_DISTANCE, "irregularities=none",
                               "conicity_contact_angles=constant"] + list(extra), "conicity")
    veh = m.vehicle
    r0, b0, lam = meth.track.r0_left, meth.track.b0, float(meth.params[2])
    f11, f22, _g, _det = creep_coefficients_at_centre(meth, 2 * veh.static_wheel_load_N(),
                                                      m["young_Pa"], m["poisson"])
    a = veh.bogie_frame.semi_wheelbase_m
    ky = 2 * veh.primary.stiffness_y_Npm
    kpsi = veh.primary.yaw_stiffness_Nmprad()
    sec = veh.secondary
    ks = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    d = r.data
    arc = _arc(d)
    cf = elastic_bogie_closed_form(a, R, b0, r0, lam, f11, f22, ky, kpsi)
    free = bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, 0.0, 0.0)
    # the linear model without the secondary is the closed form (the test's own model checked)
    assert np.allclose(free, cf, rtol=1e-9, atol=0.0)
    print(f"R3000 balanced (h {h * 1e3:.2f} mm), {' '.join(extra)} mu {m['friction']:g}: lambda "
          f"{lam:.4f}, f11 {f11:.4g} N, f22 {f22:.4g} N, ky {ky:.4g} N/m, kpsi {kpsi:.4g} N m/rad, "
          f"ks {ks:.4g} N m/rad")
    print(f"  closed form (free frame): y {cf[0] * 1e3:.4f} / {cf[2] * 1e3:.4f} mm, "
          f"aoa {cf[1] * 1e3:.4f} / {cf[3] * 1e3:.4f} mrad")
    out = []
    for bogie, xb in ((0, veh.bogie_x_m[0]), (1, veh.bogie_x_m[1])):
        lin = bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb)
        pol, fp = polach_bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb)
        i, j = 2 * bogie + 1, 2 * bogie + 2
        meas = tuple(float(np.mean(d[k][arc])) for k in (f"y_{i}_m", f"aoa_{i}_rad",
                                                          f"y_{j}_m", f"aoa_{j}_rad"))
        y_l, a_l, y_t, a_t = meas
        print(f"  bogie {bogie + 1} (x {xb:+g} m): linear with ks: y {lin[0] * 1e3:.4f} / "
              f"{lin[2] * 1e3:.4f} mm, aoa {lin[1] * 1e3:.4f} / {lin[3] * 1e3:.4f} mrad; "
              f"exurail: y {y_l * 1e3:.4f} / {y_t * 1e3:.4f} mm "
              f"({(y_l / lin[0] - 1) * 100:+.2f} / {(y_t / lin[2] - 1) * 100:+.2f} %), aoa "
              f"{a_l * 1e3:.4f} / {a_t * 1e3:.4f} mrad ({(a_l / cf[1] - 1) * 100:+.2f} / "
              f"{(a_t / cf[3] - 1) * 100:+.2f} % of the closed form)")
        print(f"    Polach's small-creepage coefficients {fp[0]:.4g} / {fp[1]:.4g} N: y "
              f"{pol[0] * 1e3:.4f} / {pol[2] * 1e3:.4f} mm, aoa {pol[1] * 1e3:.4f} / "
              f"{pol[3] * 1e3:.4f} mrad; exurail off by " + " / ".join(
                  f"{(e / q - 1) * 100:+.2f}" for e, q in zip(meas, pol[:4])) + " %")
        out.append((meas, cf, lin, pol))
    return out


def test_bogie_steady_curving_r3000():
    """R 3000 m, balanced cant, 30 m/s, conicity with constant contact angles, with the creep law
    the closed form assumes, Kalker's linear theory (``creep_law = kalker_linear``): each
    bogie's angles of attack within 5 % of MODEL.md §19's elastic-primary closed form (free
    frame) and the wheelsets' lateral positions within 5 % of the linear steady-curving solution
    with the secondary yaw restraint (:func:`bogie_steady_curving`), with exurail's own f11, f22
    at the static wheel load (the issue's check, on the issue's settings otherwise: delta0
    auto, mu 0.4). With Polach's law (the default) the same run is off by up to 44 % (README:
    Polach's combined-creepage coefficient c_jj, not Kalker's f11, f22)."""
    for (y_l, a_l, y_t, a_t), cf, lin, _pol in _bogie_r3000(["creep_law=kalker_linear"]):
        assert a_l == pytest.approx(cf[1], rel=0.05) and a_t == pytest.approx(cf[3], rel=0.05)
        assert y_l == pytest.approx(lin[0], rel=0.05) and y_t == pytest.approx(lin[2], rel=0.05)


def test_bogie_steady_curving_r3000_polach_small_creepage():
    """The same bogie case on the closed form's premise and against exurail's creep law's own
    small-creepage limit (examined after the check above failed): contact angle 0 (no spin from
    the cone: with the auto delta0 0.0898 rad and constant angles each wheel spins at
    sin(delta0)/r0, about 0.2 1/m, opposite on the two wheels, its lateral forces cancelling on
    the wheelset only while creep is linear), mu 1.0 (the schema's upper
    bound; at mu 0.4 the leading wheelset's longitudinal creepage, about 9e-4, is half-way to
    saturation), and the linear solution with Polach's combined-creepage coefficient
    ``sqrt((f11 s_x)^2 + (f22 s_y)^2) / s`` per wheelset (:func:`polach_bogie_steady_curving`)
    instead of Kalker's f11, f22: every angle of attack and lateral position within 5 % (the
    issue's tolerance; what remains at mu 1.0 is saturation, 0.3 % with mu 5 set past the
    schema in an experiment)."""
    for meas, _cf, _lin, pol in _bogie_r3000(["contact_angle_rad=0", "friction=1.0"]):
        for e, q in zip(meas, pol[:4]):
            assert e == pytest.approx(q, rel=0.05)


def test_contract_command_vehicle(tmp_path):
    """The issue's command for the vehicle: the run CSV's ``y_i_m``, ``aoa_i_rad`` relative to
    the local centre line and tangent (in a left curve the wheelsets run outwards: y < 0, the
    leading wheelset of each bogie with a negative angle of attack)."""
    import subprocess
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "exurail", "run", str(VEHICLE), "--method", "conicity",
           "--profile", "new", "--set", "speed_mps=30", "--set", "curve_radius_m=3000",
           "--set", "cant_m=0.0", "--set", "tangent_m=50", "--set", "transition_m=50",
           "--set", "arc_m=200", "--set", "distance_m=150", "--set", "irregularities=none",
           "--out", str(out), "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    d = np.genfromtxt(out / "new_conicity.csv", delimiter=",", names=True)
    arc = d["x_m"] >= 131.78
    assert arc.sum() > 50
    for i in range(1, 5):
        assert np.all(d[f"y_{i}_m"][arc] < 0)
    assert np.mean(d["aoa_1_rad"][arc]) < 0 and np.mean(d["aoa_3_rad"][arc]) < 0


# -------------------------------------------------------------------------------------------
# the reference method on curves (README: "The reference method on curves")
# -------------------------------------------------------------------------------------------
def _reported_sums(m, d):
    """``(Sum Q, its hand value, Sum Y reported, its hand value, samples)`` in the arc window."""
    R, h, V = float(m["curve_radius_m"]), float(m["cant_m"]), float(m["speed_mps"])
    M = float(m.vehicle.total_mass_kg)
    g, phi = 9.81, math.asin(h / 1.5)
    # the time means over every solver step in the window (the impulses' change over it)
    q = sum(_step_mean(d, f"Q_{i}{s}") for i in range(1, 5) for s in "LR")
    # Sum Y on the wheelsets, positive to the left: -Y_L + Y_R (Y on the rails, outwards)
    y = sum(_step_mean(d, f"Y_{i}R") - _step_mean(d, f"Y_{i}L") for i in range(1, 5))
    arc = _arc(d)
    return (q, M * (g * math.cos(phi) + V * V / R * math.sin(phi)), y,
            M * (V * V / R * math.cos(phi) - g * math.sin(phi)), int(arc.sum()))


#: main's reference kernel lets the normal force step where two penetrated gap minima of a wheel
#: swap (the deepest takes the main point); branch refswap13 shares them continuously (its
#: kernel has ``MAX_CONTACTS``). On the step the vehicle's runs in both sharp curves stop with a
#: Newton failure (a residual of 14 kN at any step size: R 1200 m at t = 1.90 s, wheelset 3
#: between tread and flange; R 300 m at t = 3.13 s); with the continuous kernel they complete
SWAP_STEP = not hasattr(__import__("exurail.methods.reference", fromlist=["x"]), "MAX_CONTACTS")
#: the R 300 m reference run's stop at t = 14.04 s with the co-rotating suspension (a diverging
#: Newton iterate the reference element raised on, README) is gone since the element judges only
#: converged states; measured then (co-rotating suspension, reported Y = applied): expfit's
#: Y_1R outside the band, the method's flange geometry (y_1 -7.03 against -6.19 mm)
_SWAP_XFAIL = pytest.mark.xfail(SWAP_STEP, strict=True, reason=(
    "the reference kernel's normal-force step where two penetrated minima swap stops the "
    "reference's vehicle run (Newton: a 14 kN residual at any step size); fixed on branch "
    "refswap13 (README)"))


@pytest.mark.skipif(not SLOW, reason="the reference's vehicle runs take 1 to 4 min of solve: "
                    "EXURAIL_SLOW=1")
@pytest.mark.parametrize("name", [pytest.param("R1200", marks=_SWAP_XFAIL),
                                  pytest.param("R300", marks=_SWAP_XFAIL)])
def test_reference_wheel_loads_and_lateral_forces_sum_to_the_quasi_static_loads(name):
    """The reference on the vehicle in the issue's sharp curves: in the arc the wheels' Q sum to
    M (g cos phi + V^2 kappa sin phi) within 0.5 % and their Y (the run CSV's, the elastic
    contacts' own forces: reported = applied) to M (V^2 kappa cos phi - g sin phi) within 3 %,
    both as time means over every solver step (the means of the 10 ms output samples are not:
    the leading wheelset's flange chatter in R 300 m, Y std 45 kN, left them 1.8 kN off)."""
    m, _meth, r = _sharp(name, "reference")
    q, q_ref, y, y_ref, n = _reported_sums(m, r.data)
    print(f"{name} reference (solve {r.wall_s:.1f} s for {r.simulated_s:.2f} s simulated): "
          f"Sum Q {q:.1f} N against {q_ref:.1f} N ({(q / q_ref - 1) * 100:+.4f} %); Sum Y "
          f"{y:.1f} N against {y_ref:.1f} N ({(y / y_ref - 1) * 100:+.2f} %); {n} samples")
    assert n > 100
    assert q == pytest.approx(q_ref, rel=0.005)
    assert y == pytest.approx(y_ref, rel=0.03)


#: the comparison's band (README, written before the comparison): 10 % of the reference's
#: quasi-static Y_1R plus 1 kN
BAND_REL, BAND_ABS_N = 0.10, 1000.0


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


def _outside(reason):
    return pytest.mark.xfail(strict=True, reason=reason)


#: measured 2026-12-17 on 068ffeb (EXURAIL_SLOW=1): with its flange spring (conicity_flange =
#: spring, the default since that day) the conicity vehicle stays in range in both curves; in
#: R 1200 m it passes (Y_1R 5914 / 5378 N, band 1538 N); expfit in R 300 m passes since the
#: fitted domain end (58afc4e: Y_1R 30 728 / 30 046 N, band 4005 N; before: 21 719 N, strict xfail;
#: later on 2026-12-17, branch orphans: 33 027 / 29 876 N, band 3988 N; conicity 45 270 / 29 876 N)
_CONICITY_R300 = _outside(
    "measured 2026-12-17 on 068ffeb: the conicity vehicle with its flange spring (lateral only, "
    "no vertical part: Cooperrider's model) stays in range in R 300 m, but its leading outer "
    "wheel's Y_1R is 45 270 N against the reference's 30 046 N (+15 224 N, band 4005 N): the "
    "spring holds the leading wheelset at y_1 -10.17 mm (reference -6.19 mm) and carries the "
    "flange force without the flange's vertical share (Q_1R 45.2 against 63.9 kN)")


@pytest.mark.skipif(not SLOW, reason="the reference's vehicle runs take 1 to 4 min of solve: "
                    "EXURAIL_SLOW=1")
@pytest.mark.parametrize("method, name", [
    pytest.param("lut", "R1200", marks=_SWAP_XFAIL),
    pytest.param("lut", "R300", marks=_SWAP_XFAIL),
    pytest.param("expfit", "R1200", marks=_SWAP_XFAIL),
    pytest.param("expfit", "R300", marks=_SWAP_XFAIL),
    pytest.param("conicity", "R1200", marks=_SWAP_XFAIL),
    pytest.param("conicity", "R300", marks=_SWAP_XFAIL if SWAP_STEP else _CONICITY_R300)])
def test_leading_outer_wheel_lateral_force_against_the_reference(method, name):
    """The constraint methods against the reference on the leading outer wheel's quasi-static
    lateral force (the mean of the run CSV's ``Y_1R_N`` over the arc window): within
    ``0.10 |Y_ref| + 1 kN`` (README: the band and its reasons, written before the comparison)."""
    _m, _mr, ref = _sharp(name, "reference")
    _m, _mm, run = _sharp(name, method)
    a, b = _leading_outer(ref.data), _leading_outer(run.data)
    band = BAND_REL * abs(a["Y_1R_N"]) + BAND_ABS_N
    print(f"{name} {method}: Y_1R {b['Y_1R_N']:.0f} N against the reference's {a['Y_1R_N']:.0f}"
          f" N (difference {b['Y_1R_N'] - a['Y_1R_N']:+.0f} N, band {band:.0f} N); Y_1L "
          f"{b['Y_1L_N']:.0f} / {a['Y_1L_N']:.0f} N, Q_1R {b['Q_1R_N']:.0f} / {a['Q_1R_N']:.0f} N,"
          f" Q_1L {b['Q_1L_N']:.0f} / {a['Q_1L_N']:.0f} N, y_1 {b['y_1_m'] * 1e3:.2f} / "
          f"{a['y_1_m'] * 1e3:.2f} mm, aoa_1 {b['aoa_1_rad'] * 1e3:.2f} / "
          f"{a['aoa_1_rad'] * 1e3:.2f} mrad, delta_1R {b['delta_1R_rad']:.3f} / "
          f"{a['delta_1R_rad']:.3f} rad; the means of the output samples: Y_1R "
          f"{b['Y_1R_sampled_N']:.0f} / {a['Y_1R_sampled_N']:.0f} N")
    assert abs(b["Y_1R_N"] - a["Y_1R_N"]) <= band
