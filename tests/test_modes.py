"""exurail modes (issue 11, deliverable 7) and the linear vehicle (exurail.vehicle.modes):

* the suspension part of the linear vehicle (mass, stiffness with the preloads' geometric
  stiffness, damping) equals Exudyn's own linearisation (``ComputeLinearizedSystem``) of the
  same car body, frames and connectors built by exurail.mbs (create_car_body,
  create_bogie_frame, create_primary_suspension, create_secondary_suspension), wheelsets held;
* the contract command at 5 m/s: car body bounce and pitch against a two-mass model computed
  here (1.074 / 1.299 Hz undamped, 3 %), and the damped two-mass eigenvalue (0.5 %); every
  description from the vocabulary;
* the wheelset models: the kinematic mode is that of exurail critical-speed's model;
* the vehicle's linear critical speed: the least damped hunting candidate crosses zero there.
"""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from exurail.cli.parser import main
from exurail.modelfile import load_model
from exurail.scenarios.modes import modes_of_model, vehicle_linear_critical_speed
from exurail.scenarios.run import build_method, build_track
from exurail.vehicle.modes import VOCABULARY, linear_vehicle

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "models" / "manchester_vehicle"


def two_mass(mass_a, k_s, c_s, mass_b, k_p, c_p):
    """(undamped low frequency [Hz], damped low eigenvalue [1/s]) of ``mass_a`` on (k_s, c_s)
    on ``mass_b`` on (k_p, c_p) to ground."""
    M = np.diag([mass_a, mass_b])
    K = np.array([[k_s, -k_s], [-k_s, k_s + k_p]])
    C = np.array([[c_s, -c_s], [-c_s, c_s + c_p]])
    w2 = np.linalg.eigvals(np.linalg.solve(M, K))
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    return float(np.sqrt(np.min(w2.real)) / (2 * np.pi)), complex(lam[np.argmin(np.abs(lam))])


def car_body_two_mass(v):
    """Bounce and pitch of the car body on the secondary springs, frames on the primary."""
    cb, bf, se, pr = v.car_body, v.bogie_frame, v.secondary, v.primary
    l = v.bogie_semi_spacing_m
    bounce = two_mass(cb.mass_kg, 4 * se.stiffness_z_Npm, 4 * se.damping_z_Nspm, 2 * bf.mass_kg,
                      8 * pr.stiffness_z_Npm, 8 * pr.damping_z_Nspm)
    # one end of the pitching car body: mass I / (2 l^2) on one bogie's springs
    pitch = two_mass(cb.inertia_pitch_kgm2 / (2 * l ** 2), 2 * se.stiffness_z_Npm,
                     2 * se.damping_z_Nspm, bf.mass_kg, 4 * pr.stiffness_z_Npm,
                     4 * pr.damping_z_Nspm)
    return bounce, pitch


def _allowed():
    out = set(VOCABULARY)
    for d in VOCABULARY:
        if not d.startswith("car body"):
            out |= {"front " + d, "rear " + d}
    return out


@pytest.fixture(scope="module")
def cli_doc():
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["modes", str(VEHICLE), "--speed", "5", "--json"])
    assert rc == 0
    return json.loads(buf.getvalue())


def test_contract_command_bounce_and_pitch_match_the_two_mass_model(cli_doc):
    v = load_model(VEHICLE).vehicle
    (fb, lb), (fp, lp) = car_body_two_mass(v)
    assert fb == pytest.approx(1.074, abs=5e-4) and fp == pytest.approx(1.299, abs=5e-4)
    modes = cli_doc["modes"]
    got = {d: [m for m in modes if m["description"] == d]
           for d in ("car body bounce", "car body pitch")}
    assert all(len(g) == 1 for g in got.values()), [m["description"] for m in modes]
    b, p = got["car body bounce"][0], got["car body pitch"][0]
    assert b["frequency_Hz"] == pytest.approx(fb, rel=0.03)
    assert p["frequency_Hz"] == pytest.approx(fp, rel=0.03)
    # the damped eigenvalues of the same two-mass models (|lambda| and zeta), closer
    assert b["frequency_Hz"] == pytest.approx(abs(lb) / (2 * np.pi), rel=0.005)
    assert p["frequency_Hz"] == pytest.approx(abs(lp) / (2 * np.pi), rel=0.005)
    assert b["damping_ratio"] == pytest.approx(-lb.real / abs(lb), rel=0.02)
    assert p["damping_ratio"] == pytest.approx(-lp.real / abs(lp), rel=0.02)


def test_every_description_is_from_the_vocabulary(cli_doc):
    allowed = _allowed()
    for m in cli_doc["modes"] + cli_doc["overdamped"]:
        assert m["description"] in allowed, m
        assert set(m) >= {"frequency_Hz", "damping_ratio", "description"}
    seen = {m["description"].replace("front ", "").replace("rear ", "") for m in cli_doc["modes"]}
    # the rigid-body modes of the car body and the bogies are all found at 5 m/s
    assert {"car body bounce", "car body pitch", "car body yaw", "car body lower sway",
            "car body upper sway", "bogie bounce", "bogie pitch", "bogie roll", "bogie yaw",
            "bogie lateral"} <= seen, seen


def test_suspension_equals_exudyns_linearisation_of_the_builders():
    import exudyn as exu
    from exudyn.itemInterface import NodeRigidBodyRxyz, ObjectRigidBody

    from exurail.mbs.suspension import create_primary_suspension, create_secondary_suspension
    from exurail.mbs.vehicle import create_bogie_frame, create_car_body

    v = load_model(VEHICLE).vehicle
    g = v.wheelset.gravity
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = create_car_body(mbs, v.car_body, 0.0, 10.0, g, 0.0)
    frames = [create_bogie_frame(mbs, v.bogie_frame, xb, 10.0, g, 0.0) for xb in v.bogie_x_m]
    wheelsets = []
    for x in v.wheelset_x_m:
        # a wheelset node as exurail.mbs.wheelset's: axle on the local z, pointing to -Y
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[x, 0, v.axle_height_m,
                                                                np.pi / 2, 0, 0]))
        b = mbs.AddObject(ObjectRigidBody(mass=1813.0, inertia=[1120, 112, 1120, 0, 0, 0],
                                          nodeNumber=n))
        wheelsets.append(SimpleNamespace(node=n, body=b))
    for k in range(4):
        create_primary_suspension(mbs, frames[k // 2], wheelsets[k], v.primary,
                                  v.primary_static_force_N())
    for f in frames:
        create_secondary_suspension(mbs, f, body, v.secondary, v.secondary_static_force_N(),
                                    bump_stop=False)
    mbs.Assemble()
    M, K, D = (np.asarray(a) for a in mbs.ComputeLinearizedSystem())
    idx = []
    for node in [body.node] + [f.node for f in frames]:
        i0 = mbs.GetNodeODE2Index(node)
        idx += [i0 + j for j in (1, 2, 3, 4, 5)]          # y, z, roll, pitch, yaw
    ix = np.ix_(idx, idx)
    lv = linear_vehicle(v, SimpleNamespace(roll_slope=0.0))
    for name, exu_m, ours in (("M", M[ix], lv.M[:15, :15]), ("K", K[ix], lv.K_s[:15, :15]),
                              ("D", D[ix], lv.C_s[:15, :15])):
        scale = np.max(np.abs(ours))
        assert np.max(np.abs(exu_m - ours)) <= 1e-9 * scale, name
    # the preloads' geometric stiffness is in both: car body roll 4 d^2 k_z + 2 k_arb + 4 k_y h^2 - m g h
    se, cb = v.secondary, v.car_body
    h = cb.cog_height_m - se.height_m
    k_roll = 4 * se.lateral_semi_spacing_m ** 2 * se.stiffness_z_Npm \
        + 2 * se.anti_roll_stiffness_Nmprad + 4 * se.stiffness_y_Npm * h ** 2
    assert lv.K_s[2, 2] == pytest.approx(k_roll - cb.mass_kg * g * h, rel=1e-9)


@pytest.fixture(scope="module")
def vehicle_lut():
    m = load_model(VEHICLE)
    return m, build_method("lut", build_track(m, "new"), m)


def test_vehicle_linear_critical_speed_is_a_zero_crossing(vehicle_lut):
    m, meth = vehicle_lut
    cs, lv = vehicle_linear_critical_speed(m, meth)
    assert cs.speed is not None and 20.0 < cs.speed < 150.0
    assert lv.kinematic_eigenvalue(0.97 * cs.speed).real < 0 < lv.kinematic_eigenvalue(
        1.03 * cs.speed).real
    mode = max((x for x in lv.modes(cs.speed) if x["description"].endswith(
        ("wheelset kinematic", "bogie yaw", "bogie lateral"))), key=lambda x: x["real_1ps"])
    assert abs(mode["damping_ratio"]) < 1e-6
    assert mode["frequency_Hz"] == pytest.approx(cs.frequency, rel=1e-3)


def test_the_hunting_mode_is_picked_with_or_without_a_prefix(vehicle_lut):
    """The eigenvalue the critical-speed search follows is the least damped wheelset-kinematic,
    bogie-yaw or bogie-lateral mode, also when the mode carries no "front"/"rear" prefix (the
    bogies' modes come in near-equal pairs that get none); a review found the unprefixed ones
    skipped at 29 of 40 speeds (e.g. the car body's lower sway returned at 72 m/s)."""
    m, meth = vehicle_lut
    cs, lv = vehicle_linear_critical_speed(m, meth)
    for f in (0.5, 0.75, 0.9, 1.1):
        v = f * cs.speed
        kin = [x for x in lv.modes(v) if x["oscillatory"] and x["description"].endswith(
            ("wheelset kinematic", "bogie yaw", "bogie lateral"))]
        assert kin, v
        best = max(kin, key=lambda x: x["real_1ps"])
        assert lv.kinematic_eigenvalue(v).real == pytest.approx(best["real_1ps"], rel=1e-12), v


def test_conicity_amplitude_changes_the_kinematic_modes_only(vehicle_lut):
    m, meth = vehicle_lut
    a = modes_of_model(m, meth, 30.0, 0.003)
    b = modes_of_model(m, meth, 30.0, 0.001)
    assert a["linear_model"]["conicity"] != pytest.approx(b["linear_model"]["conicity"],
                                                          rel=1e-3)
    fa = {x["description"]: x["frequency_Hz"] for x in a["modes"]}
    fb = {x["description"]: x["frequency_Hz"] for x in b["modes"]}
    assert fa["car body bounce"] == pytest.approx(fb["car body bounce"], rel=1e-9)


@pytest.mark.parametrize("name, sets", [
    ("restrained_wheelset", ["conicity=0.15", "contact_angle_rad=0", "ky_Npm=5e5",
                             "kpsi_Nmprad=2e6", "axle_load_N=92000"]),
    ("single_wheelset", [])])
def test_wheelset_models_have_the_critical_speed_models_kinematic_mode(name, sets):
    from exurail.scenarios.stability import linear_of_model
    m = load_model(ROOT / "models" / name).set(sets)
    meth = build_method("conicity", build_track(m, "new"), m)
    doc = modes_of_model(m, meth, 30.0)
    lam = linear_of_model(m, meth).kinematic_eigenvalue(30.0)
    least = doc["modes"][0]
    assert least["description"] == "wheelset kinematic"
    assert least["frequency_Hz"] == pytest.approx(abs(lam) / (2 * np.pi), rel=1e-9)
    assert least["damping_ratio"] == pytest.approx(-lam.real / abs(lam), rel=1e-9)


def _run_json(argv):
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(argv)
    return rc, buf.getvalue()


def test_critical_speed_command_on_the_vehicle_gives_its_linear_critical_speed(vehicle_lut):
    rc, out = _run_json(["critical-speed", str(VEHICLE), "--method", "lut", "--linear-only",
                         "--json"])
    assert rc == 0
    doc = json.loads(out)
    cs, _lv = vehicle_linear_critical_speed(*vehicle_lut)
    assert doc["linear_mps"] == pytest.approx(cs.speed, rel=1e-9)
    assert doc["frequency_Hz"] == pytest.approx(cs.frequency, rel=1e-9)
    # the non-linear search (tests/test_vehicle_stability.py, validation/vehicle_critical_speed)
    assert doc["nonlinear_mps"] is None and "linear-only" in doc["nonlinear_note"]


def test_bad_amplitude_is_refused_by_name(capsys):
    rc, out = _run_json(["modes", str(VEHICLE), "--conicity-amplitude", "0.02", "--json"])
    assert rc == 1 and out == ""
    assert "amplitude" in capsys.readouterr().err


# the primary suspension's derived stiffness (issue 11, deliverable 2): Manchester vehicle 1's
# numbers, per axlebox k_x = 31 391 kN/m, k_y = 3 884 kN/m at d = 1.00 m, written out here
KX_NPM, KY_NPM, D_M = 31.391e6, 3.884e6, 1.00


def test_modes_reports_the_primary_bending_and_shear_stiffness(cli_doc):
    pr = cli_doc["primary"]
    assert pr["bending_stiffness_Nmprad"] == pytest.approx(2 * KX_NPM * D_M ** 2, rel=1e-9)
    assert pr["bending_stiffness_Nmprad"] == pytest.approx(62.782e6, rel=1e-9)
    assert pr["shear_stiffness_Npm"] == pytest.approx(2 * KY_NPM, rel=1e-9)
    assert pr["shear_stiffness_Npm"] == pytest.approx(7.768e6, rel=1e-9)
    assert pr["inter_wheelset_bending_stiffness_Nmprad"] == pytest.approx(KX_NPM * D_M ** 2)
    assert pr["inter_wheelset_shear_stiffness_Npm"] == pytest.approx(KY_NPM)
    assert "Wickens" in pr["source"] and "2 k_x d^2" in pr["formula"]


def test_frame_free_shear_stiffness_is_the_energy_of_the_eliminated_frame():
    """k_s' against a direct minimisation of the springs' energy over the frame's y and yaw."""
    from exurail.vehicle.modes import primary_bending_and_shear
    v = load_model(VEHICLE).vehicle
    pr = primary_bending_and_shear(v)
    a = v.bogie_frame.semi_wheelbase_m
    kyw, kpsi = 2 * KY_NPM, 2 * KX_NPM * D_M ** 2
    # wheelsets at x = +-a: y_1 = 1 mm, the rest 0; frame (y_f, psi_f) minimises the energy
    y = np.array([1e-3, 0.0])
    x = np.array([a, -a])
    # energy = 1/2 kyw sum (y_i - y_f - x_i psi_f)^2 + 1/2 kpsi sum psi_f^2: least squares
    A = np.vstack([np.sqrt(kyw) * np.column_stack([np.ones(2), x]),
                   np.sqrt(kpsi) * np.array([[0.0, 1.0], [0.0, 1.0]])])
    b = np.concatenate([np.sqrt(kyw) * y, np.zeros(2)])
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    energy = 0.5 * float(np.sum((A @ sol - b) ** 2))
    assert 0.5 * pr["inter_wheelset_shear_stiffness_frame_free_Npm"] * 1e-6 == pytest.approx(
        energy, rel=1e-9)


def test_primary_stiffness_follows_the_model_files_k_x(tmp_path, capsys):
    import shutil
    folder = tmp_path / "manchester_vehicle"
    shutil.copytree(VEHICLE, folder)
    f = folder / "primary_suspension.toml"
    text = f.read_text()
    assert "stiffness_x_Npm = 31391000.0" in text
    f.write_text(text.replace("stiffness_x_Npm = 31391000.0", "stiffness_x_Npm = 20000000.0"))
    assert main(["modes", str(folder), "--speed", "5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["primary"]["bending_stiffness_Nmprad"] == pytest.approx(2 * 20e6 * D_M ** 2)
    assert main(["modes", str(folder), "--speed", "5"]) == 0
    assert "k_psi = 2 k_x d^2 = 40.00 MN m/rad" in capsys.readouterr().out


def test_a_nearly_double_real_eigenvalue_is_overdamped_not_a_mode(cli_doc):
    """At 5 m/s the vehicle has a nearly double real eigenvalue near -3.405 1/s (split into
    -3.405 +- 4.9e-4j, zeta = 1 - 1e-8): two overdamped entries, no 0.54 Hz "mode" at zeta 1.
    (-4.005 +- 3.7e-4j before the review of 2026-12-16 summed both of the LUT's contact points
    at y' = 0 into f11, f22: a wheelset creep-damping eigenvalue, |lambda| ~ 1 / f22.)"""
    assert all(m["damping_ratio"] < 1.0 - 1e-6 for m in cli_doc["modes"])
    near = [m for m in cli_doc["overdamped"] if abs(m["real_1ps"] + 3.405) < 0.01]
    assert len(near) == 2, cli_doc["overdamped"]
    assert all(m["imag_1ps"] < 1e-3 for m in near)


def test_oscillatory_test_is_relative_to_the_eigenvalue():
    from exurail.vehicle.modes import is_oscillatory
    assert not is_oscillatory(complex(-4.005, 3.7e-4))
    assert not is_oscillatory(complex(-4.005, -3.7e-4))
    assert not is_oscillatory(complex(-4.0, 0.0))
    # small eigenvalues oscillate as well as large ones: the test has no absolute scale
    assert is_oscillatory(complex(-1e-3, 1e-3)) and is_oscillatory(complex(-1e3, 1e3))
    zeta = 0.999                                   # heavily damped but oscillating
    assert is_oscillatory(complex(-zeta, np.sqrt(1 - zeta ** 2)))
