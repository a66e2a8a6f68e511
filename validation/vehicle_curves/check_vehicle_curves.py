"""The vehicle on curved track (issue 12): the vehicle's moving frame alone, tangent track
unchanged, the wheel forces' sums in sharp canted curves, flange contact and Y/Q of the leading
wheelset, the car body's offset, the contract command, the reference on curves (README.md beside
this file: reference, source, tolerance). The twist case is check_vehicle_twist.py, bogie steady
curving check_bogie_curving.py; the runs they share are vehicle_curve_runs.py."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
from exurail.modelfile import load_model  # noqa: E402
from exurail.track.design import TrackDesign  # noqa: E402
from car_body_alone import run_car_body_alone  # noqa: E402
from suspension_offset import hand_offset, offsets_run  # noqa: E402
from vehicle_curve_runs import (CURVE_DISTANCE, INERTIA_TOL, SHARP, SLOW, VEHICLE, _RUNS,  # noqa: E402,F401
                                _arc, _built, _leading_outer, _sharp, _step_mean, _sums,
                                _vehicle_run)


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
