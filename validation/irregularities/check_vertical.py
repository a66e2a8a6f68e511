"""Validation: a wheelset on a rigid track follows the level ``vl`` and the cross level ``cl``
(positive = left rail higher; the rails rolled by ``cl / 1.5 m``).

* Sinusoidal level ``vl = A sin(k x)`` (A = 2 mm, wavelength 6 m, V = 10 m/s: 1.67 Hz), ideal
  lateral track, every method through ``exurail.mbs.simulate`` (the run's own path): the
  wheels' vertical forces on the rails sum to ``W + m z''`` with ``z'' = -A k^2 V^2 sin(k x)``
  (Newton's law for a wheelset whose axle follows the rails: the constraint methods' reactions
  carry the inertia only if the node moves along vl; the reference's elastic contacts only if
  the rails are shifted); the reference's axle height follows vl.
* The same level through :func:`exurail.mbs.wheelset.add_wheelset` (the other adapter path),
  reading the node's z from Exudyn: ``z - z(0) = vl - vl(0)``.
* Constant cross level cl = 3 mm from the start: the node's roll is ``cl / 1.5`` (add_wheelset
  path, every constraint method; reference through simulate).
"""

import math

import numpy as np
import pytest

from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate
from exurail.track.irregularities import Irregularities

A, WAVELENGTH, SPEED, DISTANCE = 2e-3, 6.0, 10.0, 40.0
K = 2 * math.pi / WAVELENGTH
CL = 3e-3
METHODS = ("lut", "expfit", "conicity", "reference")


def _csv(path, vl=None, cl=None, length=DISTANCE + 5.0):
    x = np.arange(0.0, length + 1e-9, 0.05)
    z = np.zeros_like(x)
    irr = Irregularities(0.0, 0.05, z, z, vl=vl(x) if vl else None, cl=cl(x) if cl else None)
    return irr.to_csv(path)


#: (track, method) by method name and the model's non-scenario values: the runs of this file
#: differ only in scenario keys (irregularities, speed, distance), so each method is built once
#: (a build takes up to 1.6 s, and a new reference method sweeps its flange again,
#: exurail.mbs.wheelset.steepest_flange); the product reuses built methods the same way
_BUILT: dict = {}


def _built(name, m):
    """The new profile's track and the method ``name`` for model ``m``, built once per method
    and non-scenario model values."""
    from exurail.modelfile import SCHEMA
    key = (name,) + tuple((k, repr(m[k])) for k, spec in SCHEMA.items() if spec[0] != "scenario")
    if key not in _BUILT:
        track = build_track(m, "new")
        _BUILT[key] = (track, build_method(name, track, m))
    return _BUILT[key]


def _model(csv, distance, speed):
    return load_model().set([f"irregularities={csv}", "vertical_irregularities=file",
                             f"speed_mps={speed}", f"distance_m={distance}"])


@pytest.fixture(scope="module")
def level_runs(tmp_path_factory):
    csv = _csv(tmp_path_factory.mktemp("vl") / "level.csv", vl=lambda x: A * np.sin(K * x))
    m = _model(csv, DISTANCE, SPEED)
    irr = irregularities_for(m)
    out = {}
    for name in METHODS:
        track, meth = _built(name, m)
        r = simulate(m, track, meth, irr, "new", progress=False)
        assert r.status == "complete", r.message
        out[name] = r.data
    return m, out


def _interpolant_curvature_error():
    """Largest relative error of the track's own curvature: the second derivative of the
    cubic Hermite interpolant of vl on the 0.05 m grid (:func:`lookup_kernel`, central-difference
    node slopes; it is piecewise linear and jumps at the nodes) against ``-A k^2 sin(k x)``."""
    from exurail.track.irregularities import lookup_kernel
    x = np.arange(0.0, 20.0, 0.05)
    vl = A * np.sin(K * x)
    xs = np.linspace(5.0, 15.0, 20001)
    slope = np.array([lookup_kernel(0.0, 0.05, vl, vl, v)[2] for v in xs])
    curv = np.gradient(slope, xs)
    return float(np.max(np.abs(curv + A * K**2 * np.sin(K * xs))[10:-10]) / (A * K**2))


@pytest.mark.parametrize("name", METHODS)
def test_level_inertia_in_the_wheel_loads(level_runs, name):
    """Sum of Q - W against m z'' = -m A k^2 V^2 sin(k x) (amplitude 400 N; W = 17.8 kN).

    The least-squares sinusoid at k through sum Q - W: amplitude within 1 % (the
    interpolant's mean curvature error (k dx)^2 / 12 ~ 0.02 %, generalized-alpha at 200
    (reference 1200) steps per period ~ 0.1 %, the reference's contact resonance at ~ 90 Hz
    amplifies 1.67 Hz by 1 + 4e-4) and phase within w h + 0.005 rad (the constraint methods'
    contact loads are the multipliers of the last step, h = 3 ms). Sample by sample within
    (e_c + w h) of the amplitude, with e_c the largest curvature error of the track's own
    interpolant (computed here, about 5 %: the rigid track's curvature is the interpolant's)."""
    m, runs = level_runs
    d = runs[name]
    mass, g = m["mass_kg"], m["gravity_mps2"]
    weight = mass * g + m["axle_load_N"]
    x = d["x_m"]
    amp = mass * A * K**2 * SPEED**2
    sq = d["Q_left_N"] + d["Q_right_N"] - weight
    use = x > 1.0           # past the first samples (the start's consistent-acceleration solve)
    basis = np.column_stack([-np.sin(K * x), -np.cos(K * x)])[use]
    coef, *_ = np.linalg.lstsq(basis, sq[use], rcond=None)
    fit_amp, phase = math.hypot(*coef), math.atan2(coef[1], coef[0])
    wh = K * SPEED * (m["step_s"] if name != "reference" else m["reference_step_s"])
    e_c = _interpolant_curvature_error()
    err = float(np.max(np.abs(sq + amp * np.sin(K * x))[use]))
    print(f"{name}: fitted amplitude {fit_amp:.2f} N against m A k^2 V^2 = {amp:.2f} N "
          f"({(fit_amp / amp - 1) * 100:+.2f} %), phase {phase:+.4f} rad (w h = {wh:.4f}); "
          f"max sample error {err:.2f} N ({err / amp * 100:.2f} % against e_c + w h = "
          f"{(e_c + wh) * 100:.2f} %)")
    assert amp > 300.0
    assert abs(fit_amp / amp - 1) < 0.01
    assert abs(phase) < wh + 0.005
    assert err < (e_c + wh) * amp


def test_reference_axle_follows_the_level(level_runs):
    """The reference's free axle height follows vl within 3 um: the Hertz approach changes by
    about (2/3) d0 (m z'' / W) ~ 0.75 um with the inertia (d0 ~ 0.05 mm the static approach)."""
    _m, runs = level_runs
    d = runs["reference"]
    dz = d["z_m"] - d["z_m"][0]
    dv = A * np.sin(K * d["x_m"]) - A * np.sin(K * d["x_m"][0])
    err = float(np.max(np.abs(dz - dv)))
    print(f"reference: max |z - z0 - (vl - vl0)| = {err * 1e6:.3f} um, vl amplitude "
          f"{A * 1e3:.1f} mm")
    assert err < 3e-6


def _node_history(method_name, irr, speed, end_time, model):
    """add_wheelset path: the node's (x, z, roll) every step, read from Exudyn."""
    import exudyn as exu
    from exurail.mbs.wheelset import add_wheelset, install_pre_step, simulation_settings
    _track, method = _built(method_name, model)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    c = add_wheelset(mbs, method, irr, speed)
    rows = []

    def rec(mbs_, t):
        q = mbs_.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates)
        rows.append((c.x_ref + q[0], q[2], q[3]))
        return True
    install_pre_step(mbs, [c], rec)
    mbs.Assemble()
    mbs.SolveDynamic(simulation_settings(end_time))
    return np.array(rows)


@pytest.mark.parametrize("name", ("lut", "expfit", "conicity"))
def test_node_follows_level_and_cross_level(tmp_path, name):
    """The node's own coordinates (not a derived column): z - z0 = vl - vl0 within 1e-8 m
    (the constraint holds to Newton's tolerance), roll = cl / 1.5 within 1e-9 rad."""
    m = load_model()
    x = np.arange(0.0, 25.0, 0.05)
    zero = np.zeros_like(x)
    irr = Irregularities(0.0, 0.05, zero, zero, vl=A * np.sin(K * x), cl=zero + CL)
    h = _node_history(name, irr, 5.0, 3.0, m)
    ideal = _node_history(name, Irregularities(0.0, 0.05, zero, zero), 5.0, 3.0, m)
    dz = h[:, 1] - ideal[:, 1]
    err_z = float(np.max(np.abs(dz - A * np.sin(K * h[:, 0]))))
    err_r = float(np.max(np.abs(h[:, 2] - ideal[:, 2] - CL / 1.5)))
    print(f"{name}: node z against vl {err_z:.2e} m, roll against cl/1.5 {err_r:.2e} rad "
          f"({CL / 1.5 * 1e3:.1f} mrad)")
    assert err_z < 1e-8
    assert err_r < 1e-9


def test_reference_roll_follows_cross_level(tmp_path):
    """Reference (free roll): a constant cross level of 3 mm rolls the wheelset by cl / 1.5 =
    2 mrad from the start, within 1e-6 rad (the two sides' approaches differ by less than
    0.75 um). In this model the rolled rails carry no lateral gravity component (the contact
    geometry in y' is that of the level track), so the wheelset stays centred."""
    csv = _csv(tmp_path / "cl.csv", cl=lambda x: CL + 0 * x, length=10.0)
    m = _model(csv, 4.0, 5.0)
    track, ref = _built("reference", m)
    r = simulate(m, track, ref, irregularities_for(m), "new",
                 progress=False)
    assert r.status == "complete", r.message
    d = r.data
    err = float(np.max(np.abs(d["roll_rad"] - CL / 1.5)))
    print(f"reference: max |roll - cl/1.5| = {err:.2e} rad; "
          f"max |y| {np.max(np.abs(d['y_m'])):.2e} m")
    assert err < 1e-6
