"""``integration = linear_implicit``: the contact element's forces and z/roll rows linearised once
per step (exurail.mbs.contact.WheelRailContact._linearise), Exudyn solving a linear step.

What is checked here: the multipliers keep their meaning (symmetric static equilibrium, both
wheels at the static load, as with ``newton``), Exudyn holds exactly the matrices the element set
(not the sum of every step's), the smooth case follows ``newton`` (expfit, no irregularities),
no Exudyn user function of the element exists in this mode, a vehicle stands on its static
loads, and the refusals name the key. The accuracy criteria L1/L2 are in
validation/linear_implicit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

from exurail.cli import main
from exurail.errors import ExurailError
from exurail.mbs.contact import create_wheel_rail_contact, pre_step_hooks, state_time
from exurail.mbs.simulate import simulate
from exurail.mbs.vehicle import simulate_vehicle
from exurail.mbs.wheelset import simulation_settings
from exurail.modelfile import ModelFileError, load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.scenarios.vehicle_run import vehicle_irregularities

VEHICLE = Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle"
LIN = "integration=linear_implicit"


def _run(sets, method="expfit", profile="new"):
    model = load_model().set(sets)
    track = build_track(model, profile)
    return simulate(model, track, build_method(method, track, model),
                    irregularities_for(model), profile, progress=False)


@pytest.mark.parametrize("method", ["lut", "conicity"])
def test_symmetric_static_equilibrium_as_with_newton(method):
    """Centred, no irregularities: every sample's normal forces equal newton's (the static load)
    to 1e-6 relative. Seen red (2026-12-18) with the rows written +C q + (c0 - C q0) instead of
    their negative: Exudyn's multipliers of the built-in rows then have the other sign and the
    run stops at 30 ms as a lift-off of both wheels."""
    sets = ["irregularities=none", "distance_m=3"]
    a, b = _run(sets, method), _run(sets + [LIN], method)
    assert a.status == b.status == "complete", (a.message, b.message)
    for k in ("N_left_N", "N_right_N", "N2_left_N", "N2_right_N"):
        assert np.allclose(b.data[k], a.data[k], rtol=1e-6, atol=0.0), (k, b.data[k][:3],
                                                                        a.data[k][:3])
    assert np.all(b.data["N_left_N"] + b.data["N2_left_N"] > 8000.0)


def test_smooth_run_follows_newton():
    """expfit from y0 = 3 mm without irregularities, 20 m: y(t) within 1 % (RMS of the
    difference over the RMS of y) of newton at the same step (study.json, L1 over 40 m: 0.0007
    against the 0.75 ms solution, newton 0.0035). Seen red (2026-12-18): without the D v0 term
    of the force vector the spin rate decays to 0 within 10 ms (the run leaves the table);
    with Exudyn's damping summed over the steps (one MatrixContainer refilled) likewise."""
    sets = ["irregularities=none", "y0_m=0.003", "distance_m=20"]
    a, b = _run(sets), _run(sets + [LIN])
    assert a.status == b.status == "complete", (a.message, b.message)
    ya, yb = a.data["y_m"], b.data["y_m"]
    err = np.sqrt(np.mean((yb - ya) ** 2)) / np.sqrt(np.mean(ya ** 2))
    assert err <= 0.01, err


def _element(integration, method="lut"):
    model = load_model()
    track = build_track(model, "new")
    meth = build_method(method, track, model)
    irr = irregularities_for(model)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    el = create_wheel_rail_contact(mbs, meth, irr, 5.0, x0=[float(irr.x[0])], y0=0.002,
                                   integration=integration)
    mbs.Assemble()
    return SC, mbs, el


def test_exudyn_holds_the_matrices_the_element_set():
    """After 0.3 s the contact object's stiffness, damping and force and the rows' scaling and
    offset are those of the element's last linearisation (Exudyn 1.13.6 adds a refilled
    MatrixContainer's triplets to the ones it held: the damping of every step summed); and the
    element has no Exudyn user function in this mode (the solve calls no Python but the
    pre-step). Seen red (2026-12-18) with the matrices set through one MatrixContainer
    refilled by SetWithDenseMatrix."""
    SC, mbs, el = _element("linear_implicit")
    ss = simulation_settings(0.3, unknowns=9)
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
    finally:
        exu.config.printToConsole = True
    obj = mbs.GetObject(el.contact_object)
    assert obj["forceUserFunction"] == 0 and obj["jacobianUserFunction"] == 0
    con = mbs.GetObject(el.constraint_object)
    assert con["constraintUserFunction"] == 0 and con["jacobianUserFunction"] == 0

    def dense(v):
        if hasattr(v, "Convert2DenseMatrix"):        # the solver's view: triplets summed
            return np.asarray(v.Convert2DenseMatrix(), dtype=float)
        if isinstance(v, dict):
            m = np.zeros((v["numberOfRows"], v["numberOfColumns"]))
            for i, j, x in v["triplets"]:
                m[int(i), int(j)] += x
            return m
        return np.asarray(v, dtype=float)
    np.testing.assert_allclose(dense(obj["dampingMatrix"]), el._jac_v, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(dense(obj["stiffnessMatrix"]), el._jac, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(np.asarray(obj["forceVector"]), el._f_lin, rtol=1e-12)
    np.testing.assert_allclose(dense(con["scalingMarker0"]), el._s_lin, rtol=1e-12)
    np.testing.assert_allclose(np.asarray(con["offset"]), el._off_lin, rtol=1e-12, atol=1e-15)
    assert np.abs(el._jac_v).max() > 1e4      # the creep damping is there, not zeros


def test_vehicle_stands_on_its_static_loads():
    """The Manchester vehicle without irregularities, 10 m at 30 m/s, LUT: every wheel's Q
    within 0.5 % of 44 482 kg x 9.81 / 8 in every sample (issue 11's static check)."""
    model = load_model(VEHICLE).set(["irregularities=none", "speed_mps=30", "distance_m=10",
                                     LIN])
    track = build_track(model, "new")
    r = simulate_vehicle(model, track, build_method("lut", track, model),
                         vehicle_irregularities(model), "new", progress=False)
    assert r.status == "complete", r.message
    q = np.column_stack([r.data[f"Q_{i}{s}_N"] for i in range(1, 5) for s in "LR"])
    assert np.abs(q / (44482.0 * 9.81 / 8.0) - 1.0).max() <= 0.005


@pytest.mark.parametrize("sets,words", [
    (["integration=gauss"], ["integration", "gauss", "newton or linear_implicit"]),
    ([LIN, "normal_forces=balance"], ["--set normal_forces=balance", "multiplier"]),
    ([LIN, "liftoff=flight"], ["--set liftoff=flight", "stop"]),
    ([LIN, "flange_compliance=hertz"], ["--set flange_compliance=hertz", "off"]),
])
def test_refused_combinations_name_the_key(sets, words):
    with pytest.raises(ModelFileError) as e:
        load_model().set(sets)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_curved_track_is_refused_by_name():
    with pytest.raises(ExurailError) as e:
        _run([LIN, "curve_radius_m=1200", "tangent_m=5", "transition_m=5", "distance_m=20"], "lut")
    msg = str(e.value)
    assert "--set integration=linear_implicit" in msg and "curved track" in msg, msg


def test_the_step_is_the_kernels_first_order_model_about_the_prediction():
    """At a pre-step of a solve (conicity, y0 = 2 mm, default irregularities, the 40th step):
    (a) the linearisation point is the step-end prediction q + h q_t; (b) the contact object's
    stiffness and damping are the newton path's Jacobian user function at that point (the
    geometric stiffness of the rows included); (c) its force model reproduces the kernel's
    forces at the point moved by 1 um in y and by 1e-4 m/s in y_t to first order; (d) the
    rows S q + offset give -c at the point (c the rows' kernel there). Seen red (2026-12-18):
    (a) with the predictor off (h = 0); (b) with the geometric stiffness dropped from the
    linear path; (c) with K q0 left out of the force vector."""
    SC, mbs, el = _element("linear_implicit", "conicity")
    seen = {}

    def hook(mbs_, t):
        seen["n"] = seen.get("n", 0) + 1
        if seen["n"] != 40:
            return True
        q, v = el.coordinates(mbs_)
        h = t - state_time(mbs_)
        q0, v0 = el._q_lin.copy(), el._v_lin.copy()
        seen["pred"] = (np.max(np.abs(q0 - (q + h * v))), h)
        k, d, f = el._jac.copy(), el._jac_v.copy(), el._f_lin.copy()
        s_lin, off, qr0 = el._s_lin.copy(), el._off_lin.copy(), el._qr_lin.copy()
        el.force(mbs_, t, 0, list(q0), list(v0))
        kn = el.jacobian(mbs_, t, 0, list(q0), list(v0), 1.0, 0.0).copy()
        el.force(mbs_, t, 0, list(q0), list(v0))
        dn = el.jacobian(mbs_, t, 0, list(q0), list(v0), 0.0, 1.0).copy()
        seen["kd"] = (np.max(np.abs(k - kn)) / np.max(np.abs(kn)),
                      np.max(np.abs(d - dn)) / np.max(np.abs(dn)))
        f0 = np.array(el.force(mbs_, t, 0, q0.copy(), v0.copy()))
        errs = []
        for dq, dv in ((1e-6, 0.0), (0.0, 1e-4)):
            qq, vv = q0.copy(), v0.copy()
            qq[1] += dq
            vv[1] += dv
            fk = np.array(el.force(mbs_, t, 0, qq, vv))
            fl = f - k @ qq - d @ vv
            errs.append(np.max(np.abs(fl - fk)) / np.max(np.abs(fk - f0)))
        seen["first_order"] = errs
        el.constraint(mbs_, t, 0, qr0.copy(), v0, False)
        seen["rows"] = np.max(np.abs(s_lin @ qr0 + off + el._c))
        return True
    pre_step_hooks(mbs).hooks.append(hook)
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(simulation_settings(0.15, unknowns=9))
    finally:
        exu.config.printToConsole = True
    err, h = seen["pred"]
    assert h > 1e-3 and err <= 1e-12, seen["pred"]
    assert max(seen["kd"]) <= 1e-9, seen["kd"]
    assert max(seen["first_order"]) <= 0.02, seen["first_order"]
    assert seen["rows"] <= 1e-12, seen["rows"]


@pytest.mark.parametrize("argv,words", [
    (["modes", "models/single_wheelset", "--json"], ["exurail modes", "eigenvalue"]),
    (["critical-speed", "models/restrained_wheelset", "--json"],
     ["exurail critical-speed", "validated with newton"]),
])
def test_analyses_without_a_linear_step_refuse_it(argv, words, capsys):
    """modes (no time steps) and critical-speed (no criterion for it) refuse the key by name
    (the review of 2026-12-18 found both accepting it without effect or check)."""
    assert main(argv + ["--set", LIN]) == 1
    err = capsys.readouterr().err
    for w in ["--set integration=linear_implicit", "set integration = newton", *words]:
        assert w in err, (w, err)


def test_the_reference_says_it_does_not_use_it(tmp_path, capsys):
    """The reference model integrates its own element with newton steps: a warning on stderr,
    not a silent key."""
    assert main(["run", "--method", "reference", "--profile", "new", "--set", LIN, "--set",
                 "distance_m=0.5", "--out", str(tmp_path / "o"), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "integration = linear_implicit is not used by the reference model" in err, err
