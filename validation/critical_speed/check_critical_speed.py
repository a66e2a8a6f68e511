"""Validation: the linear critical speed of the restrained wheelset (issue 13) against a
two-degree-of-freedom model written here independently of exurail.methods.stability, against the
large-creep closed form of MODEL.md §19, and against constant-speed Exudyn runs of the same model
(decay at 0.95 V_c, growth at 1.05 V_c). README.md beside this file has the references and
tolerances.

The case: conicity method, lambda 0.15, contact angle 0 (no cone spin, no roll, no gravitational
stiffness), m 1813 kg, I_z 1120 kg m^2, k_y 0.5 MN/m, k_psi 2 MNm/rad, added vertical load
92 kN (wheel load 54.9 kN), S1002 on 60E1 1/40 for the curvatures of the ellipse.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from exurail.mechanics.hertz import hertz_ellipse
from exurail.mechanics.kalker import kalker_coefficients
from exurail.methods.stability import (LinearWheelset, critical_speed,
                                       large_creep_critical_speed)
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.stability import linear_of_model

from pathlib import Path

MODEL = Path(__file__).resolve().parents[2] / "models" / "restrained_wheelset"
SETS = ["conicity=0.15", "contact_angle_rad=0", "ky_Npm=5e5", "kpsi_Nmprad=2e6",
        "axle_load_N=92000"]
M, IZ, KY, KPSI, LAM, R0, B0 = 1813.0, 1120.0, 5e5, 2e6, 0.15, 0.46, 0.75


@pytest.fixture(scope="module")
def case():
    model = load_model(MODEL).set(SETS)
    method = build_method("conicity", build_track(model, "new"), model)
    return model, method


@pytest.fixture(scope="module")
def creep(case):
    """f11, f22 per wheel from the ellipse the conicity method uses at y' = 0, computed here:
    normal force (m g + 92 kN) / 2 (contact angle 0), longitudinal curvature 1 / r0 (cos 0 / r0,
    rail straight), lateral curvature sum of the method at the centre; G = E / (2 (1 + nu))."""
    _model, method = case
    n = (M * 9.81 + 92000.0) / 2.0
    ky = float(method.geometry(0.0, 0.0)["curv_y_left_1pm"])
    e = hertz_ellipse(n, 1.0 / R0, ky, 2.1e11, 0.3)
    c11, c22, _c23 = kalker_coefficients(e.a, e.b, 0.3)
    g = 2.1e11 / 2.6
    return g * e.a * e.b * c11, g * e.a * e.b * c22


def two_dof_critical_speed(f11, f22, roll_term=0.0):
    """The issue's 2-DOF model, m y'' + 2 f22 ((1 + roll_term) y'/V - psi) + k_y y = 0,
    I psi'' + 2 f11 b0 (b0 psi'/V + lambda y / r0) + k_psi psi = 0: eigenvalues of its
    first-order form, the speed where the largest real part crosses zero, and its frequency."""
    def eig(v):
        a = np.zeros((4, 4))
        a[0, 2] = a[1, 3] = 1.0
        a[2, 0] = -KY / M
        a[2, 1] = 2 * f22 / M
        a[2, 2] = -2 * f22 * (1 + roll_term) / (M * v)
        a[3, 0] = -2 * f11 * B0 * LAM / (R0 * IZ)
        a[3, 1] = -KPSI / IZ
        a[3, 3] = -2 * f11 * B0 ** 2 / (IZ * v)
        return np.linalg.eigvals(a)

    def re(v):
        return float(np.max(eig(v).real))
    vc = brentq(re, 20.0, 80.0, xtol=1e-8)
    ev = eig(vc)
    return vc, abs(ev[np.argmax(ev.real)].imag) / (2 * math.pi)


def test_creep_coefficients_are_those_of_model_md(creep):
    """MODEL.md §19: f11 = 12.7 MN, f22 = 10.1 MN at a wheel load of 54.5 kN (here 54.9 kN)."""
    f11, f22 = creep
    assert f11 == pytest.approx(12.7e6, rel=0.02)
    assert f22 == pytest.approx(10.1e6, rel=0.02)
    assert f22 / f11 == pytest.approx(0.795, abs=0.005)


def test_linear_critical_speed_against_the_two_dof_eigenvalues(case, creep):
    model, method = case
    lm = linear_of_model(model, method)
    got = critical_speed(lm)
    vc, f = two_dof_critical_speed(*creep)
    assert vc == pytest.approx(47.7, rel=0.02) and f == pytest.approx(5.0, rel=0.03)
    assert got.speed == pytest.approx(vc, rel=0.02)
    assert got.frequency == pytest.approx(f, rel=0.03)


def test_linear_critical_speed_against_the_large_creep_closed_form(case, creep):
    model, method = case
    lm = linear_of_model(model, method)
    gamma = creep[1] / creep[0]
    closed = large_creep_critical_speed(M, IZ, KY, KPSI, LAM, R0, B0, gamma)
    assert closed == pytest.approx(47.5, rel=0.005)
    assert critical_speed(lm).speed == pytest.approx(closed, rel=0.02)
    # and the limit itself: the eigenvalue model with creep coefficients x 1e4 (spin dropped)
    big = LinearWheelset(mass=M, inertia_yaw=IZ, f11=creep[0] * 1e4, f22=creep[1] * 1e4,
                         conicity=LAM, r0=R0, b0=B0, ky=KY, kpsi=KPSI)
    assert critical_speed(big).speed == pytest.approx(closed, rel=1e-3)


def test_roll_rate_term(creep):
    """Issue 13: a method that rolls the wheelset by sigma Delta r / (2 b0) adds
    sigma r0 lambda / b0 to the lateral creepage's y' term; sigma = 0.204 gives 48.3 m/s."""
    sigma = 0.204
    lm = LinearWheelset(mass=M, inertia_yaw=IZ, f11=creep[0], f22=creep[1], conicity=LAM,
                        r0=R0, b0=B0, ky=KY, kpsi=KPSI, roll_slope=sigma * LAM / B0)
    vc, _f = two_dof_critical_speed(*creep, roll_term=sigma * R0 * LAM / B0)
    assert vc == pytest.approx(48.3, rel=0.01)
    assert critical_speed(lm).speed == pytest.approx(vc, rel=1e-4)


# -------------------------------------------------------------------------------------------
# constant-speed Exudyn runs of the same model. Stated before the first run: disturbance an
# initial lateral offset of 1 mm (yaw 0, at rest laterally, spin V/r0), ideal track, 3 s;
# growth measure: the least-squares slope of ln|y| at the successive extrema of y after
# t = 0.5 s (exurail.mbs.restrained.growth_rate), negative = decays, positive = grows.
# -------------------------------------------------------------------------------------------
DISTURBANCE, DURATION, T_START = 0.001, 3.0, 0.5


@pytest.fixture(scope="module")
def linear_vc(case):
    model, method = case
    return critical_speed(linear_of_model(model, method)).speed


@pytest.mark.parametrize("factor, grows", [(0.95, False), (1.05, True)])
def test_exudyn_runs_decay_below_and_grow_above(case, linear_vc, factor, grows):
    from exurail.mbs.restrained import growth_rate, run_constant_speed
    model, method = case
    run = run_constant_speed(model, method, factor * linear_vc, DURATION, DISTURBANCE)
    assert run.status == "complete", run.message
    rate, n = growth_rate(run.t, run.y, T_START)
    assert n >= 20                                   # ~5 Hz over 2.5 s: about 25 extrema
    print(f"V = {factor} V_c = {factor * linear_vc:.3f} m/s: rate {rate:+.4f} 1/s ({n} extrema)")
    assert (rate > 0) == grows, rate


def test_contract_command_with_the_nonlinear_search(tmp_path, capsys):
    """The issue's contract, the non-linear search included (coarser bisection than the
    default to stay quick): exits 0; the conicity method has no flange, so the oscillation that
    no longer decays cannot settle on a cycle: nonlinear_mps is null with the reason, and the
    boundary lies within a few per cent above the linear critical speed. Since the review of
    2026-12-16 (the limit cycle judged at the boundary itself, the vehicle's criterion) the
    boundary run grows too slowly to leave the range in its repeats; it is inside the settled
    band, and the limit-cycle test (from half the disturbance) disagrees: not_confirmed (before:
    a run 2 % above the boundary left the range, 'no limit cycle inside the valid range')."""
    import json

    from exurail.cli.parser import main
    rc = main(["critical-speed", str(MODEL), "--method", "conicity", *sum(
        (["--set", s] for s in SETS), []), "--json", "--quiet", "--tolerance", "0.5",
        "--out", str(tmp_path)])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert doc["linear_mps"] == pytest.approx(47.7, rel=0.02)
    assert doc["nonlinear_mps"] is None
    assert doc["nonlinear_null_reason"] in ("no_limit_cycle", "not_confirmed"), doc
    if doc["nonlinear_null_reason"] == "no_limit_cycle":
        assert "no limit cycle inside the model's valid range" in doc["nonlinear_note"]
    else:
        assert not doc["nonlinear_confirmation"]["agrees"]
        assert "no confirmed limit cycle" in doc["nonlinear_note"]
    assert doc["linear_mps"] < doc["nonlinear_boundary_mps"] < 1.05 * doc["linear_mps"]
    assert (tmp_path / "root_locus.png").is_file() and (tmp_path / "bifurcation.png").is_file()


def test_soft_springs_grow_or_shrink_slowly_no_limit_cycle(capsys):
    """The review of 2026-12-16: with soft springs (k_y 50 kN/m, k_psi 0.2 MNm/rad; linear V_c
    14.6 m/s, 1.5 Hz) the former search called a run at 15.36 m/s growing 5.06 -> 5.99 mm over
    30 s (+0.61 %/s) a limit cycle (nonlinear_mps 15.062). The conicity method has no flange:
    whatever persists cannot settle on a cycle, so the answer must be null. Now the boundary
    run, inside the settled band, fails the limit-cycle test: from half the disturbance the same
    speed ends at about half the amplitude (not_confirmed), recorded in the JSON."""
    import json

    from exurail.cli.parser import main
    sets = ["conicity=0.15", "contact_angle_rad=0", "ky_Npm=5e4", "kpsi_Nmprad=2e5",
            "axle_load_N=92000"]
    rc = main(["critical-speed", str(MODEL), "--method", "conicity", *sum(
        (["--set", s] for s in sets), []), "--tolerance", "0.5", "--json", "--quiet"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert doc["nonlinear_mps"] is None, doc["nonlinear_note"]
    assert "limit cycle persists" not in doc["nonlinear_note"]
    c = doc["nonlinear_confirmation"]
    print(f"soft springs: linear {doc['linear_mps']:.3f} m/s, boundary "
          f"{doc['nonlinear_boundary_mps']:.3f} m/s, {doc['nonlinear_null_reason']}; "
          f"confirmation {c}")
    assert doc["nonlinear_null_reason"] == "not_confirmed" and not c["agrees"]
    assert c["y_d_m"] == pytest.approx(0.0025)


@pytest.mark.parametrize("ky, kpsi", [(5e5, 2e6), (5e6, 2e7)])
def test_rigid_bogie_against_its_large_creep_closed_form(creep, ky, kpsi):
    """MODEL.md §19: a rigid two-axle bogie on k_y, k_psi to ground,
    V_c^2 = (r0 s / (b0 lambda)) (gamma k_psi + s k_y) / (gamma J + s M), s = gamma a^2 + b0^2,
    against the eigenvalues of exurail's rigid-bogie model with the same f11, f22; Manchester
    bogie (frame 2615 kg, I_z 3067 kg m^2, semi-wheelbase 1.28 m, wheelsets 1813 kg, 1120 kg m^2),
    lambda 0.15, the issue's springs and ten times stiffer ones (issue 13: within 3 %)."""
    from exurail.methods.stability import RigidBogie, rigid_bogie_large_creep_speed
    f11, f22 = creep
    m_ws, i_ws, m_f, i_f, a = 1813.0, 1120.0, 2615.0, 3067.0, 1.28
    mass, inertia = m_f + 2 * m_ws, i_f + 2 * i_ws + 2 * m_ws * a * a
    bogie = RigidBogie(mass, inertia, f11, f22, LAM, R0, B0, a, ky, kpsi)
    closed = rigid_bogie_large_creep_speed(mass, inertia, ky, kpsi, LAM, R0, B0, a, f22 / f11)
    got = critical_speed(bogie).speed
    print(f"rigid bogie k_y {ky:g}, k_psi {kpsi:g}: eigenvalues {got:.3f} m/s, closed form "
          f"{closed:.3f} m/s")
    assert got == pytest.approx(closed, rel=0.03)
