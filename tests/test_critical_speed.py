"""exurail critical-speed (issue 13): the command's contract, the linear model's building blocks,
the growth measure and the non-linear search's logic (the latter with synthetic runs, so the
suite stays fast; validation/critical_speed has the Exudyn runs)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from exurail.cli.parser import main
from exurail.errors import ExurailError, InputError, ModelFileError
from exurail.mbs.restrained import StabilityRun, growth_rate
from exurail.methods.stability import (LinearWheelset, critical_speed, describing_slope,
                                       large_creep_critical_speed)
from exurail.modelfile import load_model

ROOT = Path(__file__).resolve().parents[1]
RESTRAINED = ROOT / "models" / "restrained_wheelset"
CONTRACT = [str(RESTRAINED), "--method", "conicity", "--set", "conicity=0.15", "--set",
            "contact_angle_rad=0", "--set", "ky_Npm=5e5", "--set", "kpsi_Nmprad=2e6", "--set",
            "axle_load_N=92000", "--json"]


def _run_cli(capsys, argv):
    rc = main(["critical-speed", *argv])
    out = capsys.readouterr().out
    return rc, json.loads(out)


def test_contract_linear_only(capsys):
    rc, doc = _run_cli(capsys, CONTRACT + ["--linear-only", "--quiet"])
    assert rc == 0
    for key in ("linear_mps", "frequency_Hz", "nonlinear_mps", "nonlinear_note"):
        assert key in doc
    assert doc["linear_mps"] == pytest.approx(47.7, rel=0.02)
    assert doc["frequency_Hz"] == pytest.approx(5.0, rel=0.03)
    assert doc["nonlinear_mps"] is None and "linear-only" in doc["nonlinear_note"]
    assert doc["linear_model"]["weight_N"] == pytest.approx(1813 * 9.81 + 92000)
    curve = doc["conicity_curve"]
    assert [c["amplitude_m"] for c in curve][0] == pytest.approx(0.001)
    assert all(c["conicity"] == pytest.approx(0.15) for c in curve)   # a cone at every A


def test_free_single_wheelset_is_unstable_at_every_speed(capsys):
    rc, doc = _run_cli(capsys, [str(ROOT / "models" / "single_wheelset"), "--method",
                                "conicity", "--linear-only", "--quiet", "--json"])
    assert rc == 0
    assert doc["linear_mps"] == 0 and doc["frequency_Hz"] is None
    assert "unstable at every speed" in doc["linear_note"]


def test_model_folder_and_suspension_keys():
    m = load_model(RESTRAINED)
    assert m.name == "restrained_wheelset"
    assert (m["ky_Npm"], m["kpsi_Nmprad"], m["cy_Nspm"], m["cpsi_Nmsprad"]) == (5e5, 2e6, 0, 0)
    free = load_model(ROOT / "models" / "single_wheelset")
    assert free["ky_Npm"] == 0 and free["kpsi_Nmprad"] == 0
    with pytest.raises(ModelFileError, match="ky_Npm"):
        m.set(["ky_Npm=-1"])


def test_reference_method_is_refused_with_a_clear_message(capsys):
    rc = main(["critical-speed", str(RESTRAINED), "--method", "reference", "--linear-only",
               "--quiet"])
    assert rc == 1
    assert "constrained contact method" in capsys.readouterr().err


def _wheelset(**kw):
    base = dict(mass=1813.0, inertia_yaw=1120.0, f11=12.7e6, f22=10.1e6, conicity=0.15,
                r0=0.46, b0=0.75, ky=5e5, kpsi=2e6)
    base.update(kw)
    return LinearWheelset(**base)


def test_free_wheelset_and_large_creep_limit():
    free = _wheelset(ky=0.0, kpsi=0.0)
    assert critical_speed(free).speed == 0.0
    big = _wheelset(f11=12.7e10, f22=10.1e10)
    closed = large_creep_critical_speed(1813, 1120, 5e5, 2e6, 0.15, 0.46, 0.75, 10.1 / 12.7)
    assert critical_speed(big).speed == pytest.approx(closed, rel=1e-3)
    # MODEL.md §19: 49.5 m/s for gamma = 1
    assert large_creep_critical_speed(1813, 1120, 5e5, 2e6, 0.15, 0.46, 0.75, 1.0) == \
        pytest.approx(49.5, abs=0.05)


def test_critical_speed_is_a_root_not_a_grid_point():
    m = _wheelset()
    cs = critical_speed(m, n_scan=20)                 # a coarse scan only brackets
    assert abs(m.kinematic_eigenvalue(cs.speed).real) < 1e-6
    assert critical_speed(m, n_scan=400).speed == pytest.approx(cs.speed, abs=1e-5)


def test_describing_slope():
    y = np.linspace(-0.01, 0.01, 4001)
    assert describing_slope(y, 3.0 * y, 0.003) == pytest.approx(3.0, rel=1e-6)
    # cubic: first harmonic of (A sin t)^3 is (3/4) A^3 sin t
    assert describing_slope(y, y ** 3, 0.004) == pytest.approx(0.75 * 0.004 ** 2, rel=1e-4)
    with pytest.raises(InputError):
        describing_slope(y, y, 0.02)


@pytest.mark.parametrize("rate", [-0.5, 0.0, 0.3])
def test_growth_rate_recovers_an_exponential(rate):
    t = np.arange(0.0, 3.0, 1e-3)
    y = 1e-3 * np.exp(rate * t) * np.cos(2 * math.pi * 5.0 * t + 0.3)
    got, n = growth_rate(t, y, 0.5)
    assert n >= 20
    assert got == pytest.approx(rate, abs=2e-3)


# ---- the non-linear search with synthetic runs -------------------------------------------
class _Method:
    name = "synthetic"

    def range_text(self):
        return "|u| within 15 mm"


def _fake_runner(v_boundary, limit_cycle, gain=0.8, jump=0.0):
    """Constant-speed runs of a synthetic system: below v_boundary the disturbance decays;
    above it the oscillation grows at jump + gain x (V - v_boundary) [1/s], then either
    settles at 6 mm (limit_cycle) or leaves the range at 15 mm (or is still inside it at the
    end)."""
    def run(model, method, speed, duration, y_d, **_kw):
        t = np.arange(0.0, duration, 1e-3)
        rate = gain * (speed - v_boundary) + (jump if speed >= v_boundary else 0.0)
        if rate < 0 or not limit_cycle:
            a = y_d * np.exp(rate * t)
        else:
            a = 0.006 - (0.006 - y_d) * np.exp(-2.0 * t)   # settles at 6 mm
        y = a * np.sin(2 * math.pi * 5 * t)
        if np.any(np.abs(y) > 0.015):
            k = int(np.argmax(np.abs(y) > 0.015))
            return StabilityRun(speed, t[:k], y[:k], 0 * y[:k], "incomplete",
                                "lateral position outside the contact method's range", 0.0)
        return StabilityRun(speed, t, y, 0 * y, "complete", "", 0.0)
    return run


@pytest.mark.parametrize("limit_cycle, jump", [(True, 0.0), (False, 0.0), (False, 0.5)])
def test_nonlinear_bisection_logic(monkeypatch, limit_cycle, jump):
    """Since the review of 2026-12-16 the vehicle search's classification, repeats and
    limit-cycle test: a settled 6 mm cycle reached from both disturbances is a limit cycle at
    the boundary speed itself; an oscillation still growing by 2.3 %/s after the repeats is
    not settled (the former test, 2 % above the boundary, saw it leave the range); one growing
    fast leaves the range: no limit cycle inside it."""
    import exurail.mbs.restrained as restrained
    from exurail.scenarios.stability import nonlinear_critical_speed
    monkeypatch.setattr(restrained, "run_constant_speed", _fake_runner(41.3, limit_cycle,
                                                                       jump=jump))
    res = nonlinear_critical_speed(None, _Method(), 40.0, progress=False)
    assert res.boundary == pytest.approx(41.3, abs=0.1)
    if limit_cycle:
        assert res.speed == pytest.approx(41.3, abs=0.1) and res.speed >= 41.3
        assert "limit cycle persists" in res.note and res.null_reason is None
        assert res.confirmation["agrees"] and res.confirmation["y_d_m"] == 0.0025
        assert res.confirmation["amplitude_m"] == pytest.approx(0.006, rel=0.01)
    elif jump == 0.0:
        assert res.speed is None and res.null_reason == "not_settled"
        assert "growing" in res.note
    else:
        assert res.speed is None and res.null_reason == "no_limit_cycle"
        assert "no limit cycle inside the model's valid range" in res.note
        assert "15 mm" in res.note
    # the bisection's speeds (the slowly decaying ones and the boundary run repeated)
    assert len({r["speed_mps"] for r in res.runs}) <= 2 + math.ceil(math.log2(40.0 / 0.1))


def test_nonlinear_search_without_a_bracket(monkeypatch):
    import exurail.mbs.restrained as restrained
    from exurail.scenarios.stability import nonlinear_critical_speed
    monkeypatch.setattr(restrained, "run_constant_speed", _fake_runner(1000.0, False))
    res = nonlinear_critical_speed(None, _Method(), 40.0, progress=False)
    assert res.speed is None and "decays" in res.note
    res0 = nonlinear_critical_speed(None, _Method(), 0.0, progress=False)
    assert res0.speed is None and "no bracket" in res0.note
    with pytest.raises(ExurailError):
        nonlinear_critical_speed(None, _Method(), 40.0, y_d=0.05, progress=False)


def test_slow_growth_is_no_limit_cycle(monkeypatch):
    """Growing at <= 1 %/s at the boundary (inside the settled band, |r| <= ln 1.02): the run
    from half the disturbance ends at half the amplitude, so the limit-cycle test disagrees
    and nothing is claimed (not_confirmed; review of 2026-12-16: the soft-spring restrained
    wheelset grew +0.61 %/s and was called a limit cycle)."""
    import exurail.mbs.restrained as restrained
    from exurail.scenarios.stability import nonlinear_critical_speed
    monkeypatch.setattr(restrained, "run_constant_speed", _fake_runner(41.3, False, gain=0.05))
    res = nonlinear_critical_speed(None, _Method(), 40.0, progress=False, tolerance=0.2)
    assert res.runs[-1]["outcome"] == "persists" and res.runs[-1]["bounded"]
    assert res.speed is None and res.null_reason == "not_confirmed"
    assert "no confirmed limit cycle" in res.note
    c = res.confirmation
    assert not c["agrees"] and c["y_d_m"] == 0.0025
    assert c["amplitude_m"] == pytest.approx(0.5 * res.runs[-1]["amplitude_m"], rel=0.05)


def test_a_run_shrinking_onto_a_smaller_cycle_is_judged_on_its_rate(monkeypatch):
    """Above 41.3 m/s the 5 mm disturbance shrinks by 1.5 %/s onto a 1 mm cycle far away (a
    slow approach): the former criterion (last window >= the one before) called it decaying;
    now it persists (rate >= ln 0.98) and, as it is not yet on its cycle, the run from 2.5 mm
    ends elsewhere: no limit cycle claimed (red on the old code: 'decays' at the top)."""
    import exurail.mbs.restrained as restrained
    from exurail.mbs.restrained import StabilityRun
    from exurail.scenarios.stability import nonlinear_critical_speed

    def run(model, method, speed, duration, y_d, **_kw):
        t = np.arange(0.0, duration, 1e-3)
        a = (0.001 + (y_d - 0.001) * np.exp(-0.015 * t) if speed >= 41.3
             else y_d * np.exp(-1.0 * t))
        y = a * np.sin(2 * math.pi * 5 * t)
        return StabilityRun(speed, t, y, 0 * y, "complete", "", 0.0)
    monkeypatch.setattr(restrained, "run_constant_speed", run)
    res = nonlinear_critical_speed(None, _Method(), 40.0, progress=False, tolerance=0.2)
    assert res.boundary == pytest.approx(41.3, abs=0.2)
    assert res.speed is None and res.null_reason == "not_confirmed"


def test_exurail_run_applies_the_springs():
    """``exurail run`` (mbs.simulate) on the restrained model adds the same spring-dampers as
    the critical-speed runs: the lateral motion from the 1 mm offset agrees with
    run_constant_speed's (same step; spectral radius 0 against 0.9) and differs from the free
    wheelset's."""
    from exurail.mbs.restrained import run_constant_speed
    from exurail.mbs.simulate import simulate
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    model = load_model(RESTRAINED).set(["distance_m=20", "speed_mps=40", "conicity=0.15",
                                        "contact_angle_rad=0"])
    method = build_method("conicity", build_track(model, "new"), model)
    res = simulate(model, build_track(model, "new"), method, irregularities_for(model), "new",
                   progress=False)
    assert res.status == "complete", res.message
    t, y = res.data["t_s"], res.data["y_m"]
    ref = run_constant_speed(model, method, 40.0, 0.5, 0.001)
    assert np.max(np.abs(y - np.interp(t, ref.t, ref.y))) < 0.02 * 0.001
    free = simulate(model.set(["ky_Npm=0", "kpsi_Nmprad=0"]), build_track(model, "new"),
                    method, irregularities_for(model), "new", progress=False)
    assert np.max(np.abs(free.data["y_m"] - y)) > 0.2 * 0.001


def test_closed_forms_refuse_a_zero_conicity():
    """The large-creep closed forms name a zero conicity instead of dividing by it."""
    import pytest
    from exurail.errors import InputError
    from exurail.methods.stability import large_creep_critical_speed, rigid_bogie_large_creep_speed
    with pytest.raises(InputError, match="conicity"):
        large_creep_critical_speed(1813.0, 1120.0, 5e5, 2e6, 0.0, 0.46, 0.75, 0.795)
    with pytest.raises(InputError, match="conicity"):
        rigid_bogie_large_creep_speed(2615.0, 1476.0, 5e5, 2e6, 0.0, 0.46, 0.75, 1.28, 0.795)
    assert large_creep_critical_speed(1813.0, 1120.0, 5e5, 2e6, 0.15, 0.46, 0.75,
                                      0.795) > 0


def test_creep_coefficients_sum_both_contact_points_of_the_lut_at_the_centre():
    """The review of 2026-12-16: the LUT of new S1002 on 60E1 1/40 has a second contact point at
    y' = 0 (gap ~8.5 um) that carries about 15.7 of the 54.5 kN wheel load in the vehicle; f11,
    f22 came from the primary point carrying all of it. The load shares are recomputed here
    independently (Hertz N_i = K_i <p_i>^1.5 of each point, vertical and roll balance solved by
    scipy), then each point's Kalker coefficients G a b C_jj summed per wheel (red on the old
    code: no points, f11 of the primary point alone, ~8 % lower)."""
    from scipy.optimize import fsolve

    from exurail.mechanics.hertz import hertz_ellipse
    from exurail.mechanics.kalker import kalker_coefficients
    from exurail.methods.stability import creep_coefficients_at_centre
    from exurail.scenarios.run import build_method, build_track
    m = load_model(ROOT / "models" / "manchester_vehicle")
    meth = build_method("lut", build_track(m, "new"), m)
    W = 2 * m.vehicle.static_wheel_load_N()
    E, nu = m["young_Pa"], m["poisson"]
    f11, f22, gamma, det = creep_coefficients_at_centre(meth, W, E, nu)
    g = meth.geometry(0.0, 0.0)
    pts = []
    for sgn, s in ((1.0, "left"), (-1.0, "right")):
        for t in ("", "2"):
            if t and not (g[f"has2_{s}"] > 0.5 and g[f"gap2_{s}_m"] < 1e-4):
                continue
            d, r = float(g[f"delta{t}_{s}_rad"]), float(g[f"r{t}_{s}_m"])
            ky = float(g[f"curv_y{t}_{s}_1pm"])
            K = hertz_ellipse(1e4, math.cos(d) / r, ky, E, nu).stiffness
            lever = float(g[f"cy{t}_{s}_m"]) * math.cos(d) + sgn * float(g[f"cz{t}_{s}_m"]) * math.sin(d)
            pts.append((K, math.cos(d), lever, float(g[f"gap2_{s}_m"]) if t else 0.0, d, r, ky))
    assert len(pts) == 4                                  # two points on each wheel

    def forces(x):
        return [K * max(-(nz * x[0] + lev * x[1]) - gap, 0.0) ** 1.5
                for K, nz, lev, gap, *_ in pts]

    def balance(x):
        n = forces(x)
        return [sum(f * p[1] for f, p in zip(n, pts)) / W - 1.0,
                sum(f * p[2] for f, p in zip(n, pts)) / W]
    x = fsolve(balance, [-1e-4, 0.0], xtol=1e-13)
    n = forces(x)
    assert det["contact_points"] == 4
    got = sorted(p["normal_force_N"] for p in det["points"])
    assert got == pytest.approx(sorted(n), rel=1e-5)
    assert 10e3 < min(n) < 25e3                           # the second points carry ~16 kN
    G = E / (2 * (1 + nu))
    f = [0.0, 0.0]
    for (K, nz, lev, gap, d, r, ky), nf in zip(pts, n):
        e = hertz_ellipse(nf, math.cos(d) / r, ky, E, nu)
        c11, c22, _c23 = kalker_coefficients(e.a, e.b, nu)
        f[0] += 0.5 * G * e.a * e.b * c11
        f[1] += 0.5 * G * e.a * e.b * c22
    assert f11 == pytest.approx(f[0], rel=1e-5) and f22 == pytest.approx(f[1], rel=1e-5)
    # one point per wheel (the conicity method): eq. 9's W / 2 per wheel at a contact angle 0
    c = build_method("conicity", build_track(m.set(["contact_angle_rad=0"]), "new"),
                     m.set(["contact_angle_rad=0"]))
    _a, _b, _g, dc = creep_coefficients_at_centre(c, W, E, nu)
    assert dc["contact_points"] == 2 and dc["normal_force_N"] == pytest.approx(W / 2, rel=1e-9)
