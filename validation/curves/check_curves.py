"""Curved track (issue 12): the free wheelset on a curve, tangent track unchanged, and the moving
frame alone (README.md beside this file: reference, source, tolerance)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from exurail.modelfile import load_model
from exurail.track.design import TrackDesign

sys.path.insert(0, str(Path(__file__).resolve().parent))
from frame_alone import run_frame_alone  # noqa: E402

#: the issue's contract settings of the free-wheelset case
CURVE = ["speed_mps=3", "curve_radius_m=1200", "cant_m=0.00115", "tangent_m=20",
         "transition_m=40", "arc_m=200", "distance_m=260", "irregularities=none",
         "conicity_contact_angles=constant"]


def _run(settings, method="conicity", profile="new"):
    from exurail.mbs.simulate import simulate
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    m = load_model().set(settings)
    track = build_track(m, profile)
    meth = build_method(method, track, m)
    r = simulate(m, track, meth, irregularities_for(m), profile, progress=False)
    assert r.status == "complete", r.message
    return m, meth, r


def test_free_wheelset_settles_on_the_pure_rolling_line():
    """In the arc the free conical wheelset's mean lateral position is y0 = -r0 b0 / (lambda R)
    within 3 % and its mean angle of attack is 0 within 0.05 mrad."""
    m, meth, r = _run(CURVE)
    d = r.data
    r0, lam, b0 = meth.track.r0_left, float(meth.params[2]), meth.track.b0
    R = float(m["curve_radius_m"])
    y0 = -r0 * b0 / (lam * R)
    assert -1.66e-3 < y0 < -1.60e-3               # the issue's -1.615 mm with lambda = 0.178
    x = d["x_m"]
    arc = (x >= 100.0) & (x <= 260.0)             # 40 m after the arc's start (60 m)
    y_mean = float(np.mean(d["y_rel_m"][arc]))
    aoa_mean = float(np.mean(d["aoa_rad"][arc]))
    print(f"y0 = {y0 * 1e3:.4f} mm, mean y_rel = {y_mean * 1e3:.4f} mm "
          f"({(y_mean / y0 - 1) * 100:+.2f} %), mean aoa = {aoa_mean * 1e3:.4f} mrad")
    assert y_mean == pytest.approx(y0, rel=0.03)
    assert abs(aoa_mean) < 0.05e-3
    # outputs on the curve: the layout and the uncompensated acceleration at the samples
    k, phi = d["curvature_1pm"][arc], d["cant_angle_rad"][arc]
    # a left curve: the right rail raised, the track rolled by -asin(h / 1.5) about +X
    assert np.allclose(k, 1 / R) and np.allclose(phi, -math.asin(0.00115 / 1.5))
    assert np.allclose(d["uncompensated_acc_mps2"][arc],
                       9.0 / R * np.cos(phi) - 9.81 * np.sin(-phi), atol=1e-12)
    # before the curve the wheelset stays centred
    assert np.max(np.abs(d["y_rel_m"][x < 19.0])) < 1e-6


def test_tangent_track_unchanged(monkeypatch):
    """The curved-track element on a layout of zero curvature gives the tangent-track run (default
    irregularities) within 1e-6 m over the first 20 m."""
    import exurail.mbs.simulate as sim
    base = ["speed_mps=5", "distance_m=20"]
    _m, _meth, ref = _run(base, method="lut")
    monkeypatch.setattr(sim, "curve_design", lambda model, irr: TrackDesign.standard(math.inf))
    _m, _meth, cur = _run(base, method="lut")
    assert ref.data["x_m"].size == cur.data["x_m"].size
    dy = np.max(np.abs(ref.data["y_m"] - cur.data["y_m"]))
    dyaw = np.max(np.abs(ref.data["yaw_rad"] - cur.data["yaw_rad"]))
    print(f"tangent: max |dy| = {dy:.3e} m, max |dyaw| = {dyaw:.3e} rad over 20 m; "
          f"max |y| = {np.max(np.abs(ref.data['y_m'])):.3e} m")
    assert np.max(np.abs(ref.data["y_m"])) > 1e-4     # the irregularities move it
    assert dy < 1e-6 and dyaw < 1e-6


def test_moving_frame_alone():
    """A free spinning wheelset in the moving frame with its fictitious loads follows its exact
    inertial motion (a straight line) through a transition and an arc within 1e-5 m."""
    design = TrackDesign.standard(300.0, 0.0, 10.0, 50.0, 100.0)
    t, num, exact = run_frame_alone(design, speed=20.0, distance=160.0)
    err = np.max(np.abs(num - exact), axis=0)
    print(f"frame alone: max |dx| = {err[0]:.2e} m, |dy| = {err[1]:.2e} m, |dyaw| = "
          f"{err[2]:.2e} rad, |dspin rate| = {err[3]:.2e} rad/s; final y = {exact[-1, 1]:.3f} m")
    assert abs(exact[-1, 1]) > 10.0                  # the frame has turned away from the line
    assert err[0] < 1e-5 and err[1] < 1e-5
    assert err[2] < 1e-6 and err[3] < 1e-5


@pytest.mark.parametrize("radius, cant, speed", [(1200.0, 0.06, 3.0), (300.0, 0.0, 3.0)])
def test_wheel_forces_sum_to_the_quasi_static_loads_in_a_canted_curve(radius, cant, speed):
    """Cant excess (R 1200 m, 60 mm, 3 m/s) and no cant (R 300 m, 3 m/s: the centripetal acceleration alone), conicity
    with rolled contact angles: in the arc the wheels' forces in the canted track frame sum to
    m (g cos|phi| + V^2 kappa sin|phi|) and m (V^2 kappa cos|phi| - g sin|phi|) within 0.5 %: the
    global check of the fictitious forces and the cant."""
    # the rolled contact angles (z and roll consistent with the normals, the default): with
    # constant angles the normals' lateral components +-N sin(delta0) are reported in Y but not
    # applied (z' = 0), so the reported sum differs from the applied one by (N_R - N_L) sin(delta0)
    settings = [s for s in CURVE if not s.startswith(("cant_m", "conicity_contact", "speed",
                                                      "curve_radius"))] + \
        [f"cant_m={cant}", "conicity_contact_angles=rolled", f"speed_mps={speed}",
         f"curve_radius_m={radius}"]
    m, meth, r = _run(settings)
    d = r.data
    x = d["x_m"]
    arc = (x >= 100.0) & (x <= 260.0)
    mass, g, V, R = m["mass_kg"], m["gravity_mps2"], m["speed_mps"], float(m["curve_radius_m"])
    phi = math.asin(cant / 1.5)
    q_sum = float(np.mean(d["Q_left_N"][arc] + d["Q_right_N"][arc]))
    # the wheels' lateral forces on the wheelset (+Y): -Y_left + Y_right (Y: on the rail, outward)
    y_sum = float(np.mean(-d["Y_left_N"][arc] + d["Y_right_N"][arc]))
    q_ref = mass * (g * math.cos(phi) + V ** 2 / R * math.sin(phi))
    y_ref = mass * (V ** 2 / R * math.cos(phi) - g * math.sin(phi))
    print(f"R {R:g} m, cant {cant * 1e3:g} mm, V {V:g} m/s: sum Q = {q_sum:.1f} N (hand "
          f"{q_ref:.1f}, {(q_sum / q_ref - 1) * 100:+.3f} %), sum Y on the wheelset = "
          f"{y_sum:.2f} N (hand {y_ref:.2f}, {(y_sum / y_ref - 1) * 100:+.3f} %), mean y_rel "
          f"{np.mean(d['y_rel_m'][arc]) * 1e3:.3f} mm, mean aoa "
          f"{np.mean(d['aoa_rad'][arc]) * 1e3:.3f} mrad")
    assert abs(y_ref) > 50.0
    assert q_sum == pytest.approx(q_ref, rel=0.005)
    assert y_sum == pytest.approx(y_ref, rel=0.005)
    assert np.allclose(d["uncompensated_acc_mps2"][arc], y_ref / mass, rtol=1e-9)


def test_contract_command_single_wheelset(tmp_path):
    """The issue's contract command for the single wheelset (one method, the new profile) writes
    the run CSV with ``y_rel_m``, ``aoa_rad`` and the uncompensated lateral acceleration."""
    from exurail.cli import main
    out = tmp_path / "run"
    args = ["run", "--method", "conicity", "--profile", "new", "--quiet"]
    sets = ["speed_mps=3", "curve_radius_m=1200", "cant_m=0.00115", "tangent_m=20",
            "transition_m=40", "arc_m=200", "distance_m=260", "irregularities=none"]
    for s in sets:
        args += ["--set", s]
    assert main(args + ["--out", str(out)]) == 0
    csv = out / "new_conicity.csv"
    head = csv.read_text().splitlines()[0].split(",")
    for col in ("y_rel_m", "aoa_rad", "uncompensated_acc_mps2", "curvature_1pm",
                "cant_angle_rad"):
        assert col in head
    d = np.genfromtxt(csv, delimiter=",", names=True)
    assert d["x_m"][-1] == pytest.approx(260.0, abs=0.05)
    arc = d["x_m"] >= 100.0
    # the pure-rolling line from the method the command ran (its conicity, r0, b0) and the radius
    from exurail.scenarios.run import build_method, build_track
    m = load_model().set(sets)
    meth = build_method("conicity", build_track(m, "new"), m)
    r0, lam, b0 = meth.track.r0_left, float(meth.params[2]), meth.track.b0
    y0 = -r0 * b0 / (lam * float(m["curve_radius_m"]))
    assert np.mean(d["y_rel_m"][arc]) == pytest.approx(y0, rel=0.05)


def test_gyroscopic_roll_moment_in_the_wheel_loads():
    """16 m/s in the arc of R 1200 m with balanced cant (1.5 V^2/(g R) = 32.6 mm: the lateral
    forces sum to about 0), multiplier normal forces, conicity with rolled contact angles, a yaw
    stiffness of 2 MN m/rad to F (the free wheelset hunts at this speed; at the pure-rolling line
    the angle of attack is 0 and the spring carries nothing): the roll-moment balance about the
    wheelset's centre, with the rail contact points at +-b0 from the centre line and the
    wheelset at y0 = -r0 b0 / (lambda R),

        b0 (Q_R - Q_L) = I_spin (V / r0) Omega - y0 (Q_L + Q_R) + r0 Sum Fy,

    so Q_R - Q_L = I_spin (V/r0) Omega / b0 + r0 Sum Q / (lambda R) (+ r0 Sum Fy / b0, ~0 here),
    i.e. I_spin (V/r0) Omega / (2 b0) per wheel from the gyroscopic moment. The gyroscopic term
    is 64 % of the value; tolerance 5 % (5 N: the moment of the 17.8 kN load over a 0.2 mm
    shift of the contact points from +-b0 and y0, which the cone formula leaves out)."""
    V, R, g = 16.0, 1200.0, 9.81
    h = 1.5 * V ** 2 / (g * R)
    m, meth, r = _run([f"speed_mps={V}", f"curve_radius_m={R}", f"cant_m={h:.6f}",
                       "tangent_m=20", "transition_m=40", "arc_m=200", "distance_m=260",
                       "irregularities=none", "conicity_contact_angles=rolled",
                       "kpsi_Nmprad=2e6", "normal_forces=multiplier"])
    d = r.data
    x = d["x_m"]
    arc = (x >= 100.0) & (x <= 260.0)
    r0, lam, b0 = meth.track.r0_left, float(meth.params[2]), meth.track.b0
    omega = V / R
    gyro = m["inertia_spin_kgm2"] * (V / r0) * omega / b0
    q_sum = float(np.mean(d["Q_left_N"][arc] + d["Q_right_N"][arc]))
    y_sum = float(np.mean(-d["Y_left_N"][arc] + d["Y_right_N"][arc]))
    hand = gyro + r0 * q_sum / (lam * R) + r0 * y_sum / b0
    dq = float(np.mean(d["Q_right_N"][arc] - d["Q_left_N"][arc]))
    print(f"V {V:g} m/s, R {R:g} m, cant {h * 1e3:.1f} mm: Q_R - Q_L = {dq:.2f} N (hand "
          f"{hand:.2f} N: gyroscopic {gyro:.2f}, offset {r0 * q_sum / (lam * R):.2f}, lateral "
          f"{r0 * y_sum / b0:.2f}; {(dq / hand - 1) * 100:+.2f} %); std "
          f"{np.std(d['Q_right_N'][arc] - d['Q_left_N'][arc]):.1f} N, "
          f"mean y_rel {np.mean(d['y_rel_m'][arc]) * 1e3:.4f} mm, mean aoa "
          f"{np.mean(d['aoa_rad'][arc]) * 1e3:.5f} mrad")
    assert np.mean(d["y_rel_m"][arc]) == pytest.approx(-r0 * b0 / (lam * R), rel=0.03)
    assert abs(np.mean(d["aoa_rad"][arc])) < 0.01e-3
    assert dq == pytest.approx(hand, rel=0.05)


#: the reference on a canted curve (CI speed: 9 s simulated, about 25 s): R 1200 m with 60 mm
#: cant (excess) at 10 m/s, a 40 m clothoid (1.5 mm/m of twist), 60 m of arc
REFERENCE_CURVE = ["speed_mps=10", "curve_radius_m=1200", "cant_m=0.06", "tangent_m=5",
                   "transition_m=40", "arc_m=60", "distance_m=90", "irregularities=none"]


def test_reference_wheel_forces_sum_to_the_quasi_static_loads_in_a_canted_curve():
    """The reference (online elastic contact, z and roll free) on a canted curve, new S1002 on
    60E1: in the arc (15 m after its start, to the run's end) its wheels' forces in the canted
    track frame sum to m (g cos|phi| + V^2 kappa sin|phi|) and, less the wheelset's mean
    lateral inertia over the window (m times its lateral velocity's change in the canted plane
    over the window's duration), to m (V^2 kappa cos|phi| - g sin|phi|), both within 0.5 % (as
    the constraint method's check above: the steady balance is exact for one wheelset). The
    reported forces are the elastic contacts' own (normal and creep forces in the rail frame),
    so this is the global check of the fictitious forces, the cant and the rail-frame map for the
    reference's element."""
    m, _meth, r = _run(REFERENCE_CURVE, method="reference")
    d = r.data
    x = d["x_m"]
    arc = x >= 60.0
    mass, g, V, R = m["mass_kg"], m["gravity_mps2"], m["speed_mps"], float(m["curve_radius_m"])
    phi = math.asin(float(m["cant_m"]) / 1.5)
    weight = m["axle_load_N"]
    assert weight == 0.0
    q_sum = float(np.mean(d["Q_left_N"][arc] + d["Q_right_N"][arc]))
    y_sum = float(np.mean(-d["Y_left_N"][arc] + d["Y_right_N"][arc]))
    # the lateral velocity in the canted plane (a left curve: the track rolled by -phi)
    v_c = np.cos(phi) * d["vy_mps"][arc] - np.sin(phi) * d["vz_mps"][arc]
    t = d["t_s"][arc]
    inertia = mass * float(v_c[-1] - v_c[0]) / float(t[-1] - t[0])
    q_ref = mass * (g * math.cos(phi) + V ** 2 / R * math.sin(phi))
    y_ref = mass * (V ** 2 / R * math.cos(phi) - g * math.sin(phi))
    print(f"reference, R {R:g} m, cant {float(m['cant_m']) * 1e3:g} mm, V {V:g} m/s (solve "
          f"{r.wall_s:.1f} s for {r.simulated_s:.1f} s): sum Q = {q_sum:.1f} N (hand "
          f"{q_ref:.1f}, {(q_sum / q_ref - 1) * 100:+.4f} %), sum Y = {y_sum:.2f} N, less the "
          f"mean inertia {inertia:.2f} N: {y_sum - inertia:.2f} N (hand {y_ref:.2f}, "
          f"{((y_sum - inertia) / y_ref - 1) * 100:+.3f} %); mean y_rel "
          f"{np.mean(d['y_rel_m'][arc]) * 1e3:.3f} mm, aoa {np.mean(d['aoa_rad'][arc]) * 1e3:.3f}"
          f" mrad; {int(arc.sum())} samples")
    assert arc.sum() > 250 and abs(y_ref) > 500.0
    assert q_sum == pytest.approx(q_ref, rel=0.005)
    assert y_sum - inertia == pytest.approx(y_ref, rel=0.005)
