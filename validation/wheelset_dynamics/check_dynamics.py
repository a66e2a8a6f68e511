"""Validation: the Exudyn wheelset against Klingel's wavelength, the three methods against each
other, static equilibrium, spin settling and boundedness on the source study's scenario."""

import math

import numpy as np
import pytest

from exurail.geometry.expfit import FIT_PAST_FLANGE
from exurail.methods import make_method
from exurail.modelfile import load_model
from exurail.scenarios.run import PROFILES, build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate


#: (track, method) by profile, method name and the model's non-scenario values: built once in
#: this file (a build takes up to 1.6 s; the product reuses built methods across runs the same
#: way, exurail.scenarios.run.build_method's cache)
_BUILT: dict = {}


def _method(name, prof, model):
    """The track of ``prof`` and the method ``name`` on it for ``model``, built once per
    profile, method and non-scenario model values (``conicity-constant``: the conicity method
    with constant contact angles)."""
    from exurail.modelfile import SCHEMA
    key = (prof, name) + tuple((k, repr(model[k])) for k, spec in SCHEMA.items()
                               if spec[0] != "scenario")
    if key not in _BUILT:
        tkey = ("track",) + key[:1] + key[2:]
        if tkey not in _BUILT:
            _BUILT[tkey] = build_track(model, prof)
        track = _BUILT[tkey]
        m = (make_method("conicity", track, contact_angles="constant")
             if name == "conicity-constant" else build_method(name, track, model))
        _BUILT[key] = (track, m)
    return _BUILT[key]


def wavelengths(x, y):
    s = np.sign(y)
    i = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    xc = x[i] - y[i] * (x[i + 1] - x[i]) / (y[i + 1] - y[i])
    return np.diff(xc)


@pytest.fixture(scope="module")
def ideal():
    model = load_model().set(["irregularities=none", "distance_m=60", "y0_m=0.003"])
    runs = {}
    for prof in PROFILES:
        for name in ("lut", "expfit", "conicity", "conicity-constant"):
            track, m = _method(name, prof, model)
            r = simulate(model, track, m, irregularities_for(model), prof, progress=False)
            assert r.status == "complete", r.message
            wl = wavelengths(r.data["x_m"], r.data["y_m"])
            runs[prof, name] = (track, m, r, float(np.mean(wl)), float(wl[0]))
    return runs


@pytest.mark.parametrize("variant", ["conicity", "conicity-constant"])
@pytest.mark.parametrize("profile", PROFILES)
def test_klingel_wavelength_of_the_conicity_method(ideal, profile, variant):
    """L = 2 pi sqrt(b0 r0 / lambda) (Klingel); the wheelset's roll sigma*lambda*y/b0 adds the
    lateral creepage r0 * d(roll)/dt, which lengthens it by sqrt(1 + sigma r0 lambda / b0).
    With rolled contact angles (the default) sigma = (droll/dy' at the centre) b0 / lambda,
    about delta0 / lambda; with constant contact angles the wheelset does not roll (sigma = 0)."""
    track, m, r, L, _first = ideal[profile, variant]
    klingel = 2 * math.pi * math.sqrt(track.b0 * track.r0_left / m.conicity)
    with_roll = klingel * math.sqrt(1 + m.roll_coefficient * track.r0_left * m.conicity / track.b0)
    print(f"{profile} {variant}: L = {L:.3f} m, Klingel {klingel:.3f} m, with roll "
          f"{with_roll:.3f} m")
    assert L == pytest.approx(with_roll, rel=0.01)
    assert L == pytest.approx(klingel, rel=0.06)


@pytest.mark.parametrize("profile,method", [
    ("new", "conicity"), ("worn", "conicity"), ("worn", "expfit"),
    pytest.param("new", "expfit", marks=pytest.mark.xfail(
        strict=True, reason="new S1002's exponential fit is too flat at the centre (its "
        "equivalent conicity at 3 mm is 0.123 against 0.18): its wavelength is longer (about "
        "21 % longer: first cycle 10.73 m against the LUT's 8.89 m, same 60 m run, y0 = 3 mm, "
        "measured by review 2026-12-17 on the fit with its flange branch); see README.md and "
        "validation/expfit_en15302"))])
def test_methods_agree_at_3mm_amplitude(ideal, profile, method):
    """At the amplitude where the conicity method takes its conicity (3 mm), every method runs
    with the LUT's wavelength on both profiles (the new profile's exponential fit does not).
    The first cycle is the one at 3 mm amplitude (the LUT's amplitude then drifts, and its
    wavelength with it: worn 8.92 ... 8.58 m over 60 m)."""
    assert ideal[profile, method][4] == pytest.approx(ideal[profile, "lut"][4], rel=0.06)


def test_static_equilibrium_at_rest_in_the_centre():
    model = load_model().set(["irregularities=none", "distance_m=10"])
    for name in ("lut", "expfit", "conicity"):
        track, m = _method(name, "new", model)
        r = simulate(model, track, m, irregularities_for(model), "new", progress=False)
        assert r.status == "complete", (name, r.message)
        d = r.data
        assert np.max(np.abs(d["y_m"])) < 1e-7 and np.max(np.abs(d["yaw_rad"])) < 1e-7
        # the wheel's load: with the LUT's two-point band at the centre (new S1002, 0-0.49 mm)
        # a second point carries part of it (symmetric to the sharing's tolerance)
        nl, nr = d["N_left_N"] + d["N2_left_N"], d["N_right_N"] + d["N2_right_N"]
        assert np.allclose(nl, nr, rtol=2e-4)
        delta0 = float(m.geometry(0.0)["delta_left_rad"])
        # with friction (spin creep) the balance differs from m g / (2 cos delta0) by < 1 %
        assert nl[-1] == pytest.approx(1813 * 9.81 / (2 * math.cos(delta0)), rel=0.01)


def test_spin_rate_settles_to_v_over_r():
    import exudyn as exu

    from exurail.track.irregularities import none
    from exurail.mbs.wheelset import add_wheelset, install_pre_step, simulation_settings
    model = load_model()
    track = build_track(model, "new")
    m = build_method("lut", track, model)
    speed = 5.0
    r_centre = float(m.geometry(0.0)["r_left_m"])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    c = add_wheelset(mbs, m, none(30.0), speed, spin_rate0=1.02 * speed / track.r0_left)
    install_pre_step(mbs, [c])
    mbs.Assemble()
    mbs.SolveDynamic(simulation_settings(3.0, 0.002))
    spin = -mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates_t)[5]
    g0 = m.geometry(0.0)
    if float(g0["has2_left"]) > 0.5 and float(g0["gap2_left_m"]) < 1e-4:
        # new S1002 has a second contact point at the centre (the LUT's two-point band): the
        # wheel rolls on both, so the free-rolling spin lies between V / r of the two points
        r2 = float(g0["r2_left_m"])
        lo, hi = sorted((speed / r_centre, speed / r2))
        assert lo - 1e-9 <= spin <= hi + 1e-9, (spin, lo, hi)
    else:
        assert spin == pytest.approx(speed / r_centre, rel=1e-5)


def test_bounded_on_the_scenario(scenario_run):
    """The source study's scenario (150 m, 5 m/s, default irregularities): every run completes
    (multiplier normal forces hold through flange contact, issue 8) and keeps |yaw| < 10 mrad.
    The lateral bound is each
    method's flange: LUT and expfit stay within 2 mm past the search's flange contact (where
    the search's flange is steepest within that window; the fit follows it, 2026-12-17); the
    conicity method has no flange, only its range
    (+-15 mm, which a complete run respects). This does not rely on a realisation that keeps
    the runs on the tread (the default seed is not selected). The runs are the default model's
    (irregularity_seed 1 is its default: checked), through the session fixture ``scenario_run``
    (validation/flange_contact/ensemble_completion.py), which keeps them: seed 1 of
    check_flange_runs.py's three realisations is the same run (same model values, profile and
    method), computed once when the two files share a worker (conftest.py groups them)."""
    model = load_model()
    assert model.values == load_model().set(["irregularity_seed=1"]).values
    for prof in PROFILES:
        # 2 mm past the search's flange contact (geometry/expfit.py, FIT_PAST_FLANGE)
        flange_end = (scenario_run(1, prof, "expfit", keep=True)[1].fit.left.flange_contact_u
                      + FIT_PAST_FLANGE)
        for name in ("lut", "expfit", "conicity"):
            _track, _meth, r = scenario_run(1, prof, name, keep=True)
            assert r.status == "complete", r.message
            if name != "conicity":
                assert np.max(np.abs(r.data["y_rel_m"])) < flange_end
            assert np.max(np.abs(r.data["yaw_rad"])) < 0.010
