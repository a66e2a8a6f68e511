"""Manchester benchmark vehicle 1 with eq. 9 normal forces (``normal_forces = "balance"``), whose
right-hand side gets the primary connectors' own force outputs of the previous step: static wheel
loads in every sample, the mean wheel loads against the multiplier normal forces on irregular
track, the loads eq. 9 reads equal Exudyn's connector outputs, and eq. 9's inadmissible flange
band named. Criteria, bands and measured values: README.md."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

from exurail.mbs.contact import pre_step_hooks
from exurail.mbs.vehicle import create_vehicle, simulate_vehicle
from exurail.mbs.wheelset import simulation_settings
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[2] / "models" / "manchester_vehicle"
#: MODEL.md §16 / issue 11: mean static wheel load 44 482 kg x 9.81 / 8
Q0 = 44482.0 * 9.81 / 8.0
STATIC_TOL = 0.005
#: balance vs multiplier, time mean of each wheel's load on irregular track (README.md: stated
#: before the runs were looked at)
MEAN_TOL_N = 0.005 * Q0
WHEELS = [f"{i}{s}" for i in range(1, 5) for s in "LR"]


def _run(profile, method, sets):
    model = load_model(MODEL).set(["speed_mps=30"] + sets)
    track = build_track(model, profile)
    return simulate_vehicle(model, track, build_method(method, track, model),
                            vehicle_irregularities(model), profile, progress=False)


@pytest.mark.parametrize("method", ["lut", "expfit", "conicity"])
@pytest.mark.parametrize("profile", ["new", "worn"])
def test_balance_every_wheel_carries_its_static_load_in_every_sample(method, profile):
    r = _run(profile, method, ["irregularities=none", "distance_m=25", "output_step_s=0.01",
                               "normal_forces=balance"])
    assert r.status == "complete", r.message
    t = r.data["t_s"]
    assert t[0] == 0.0 and t.size > 80
    q = np.column_stack([r.data[f"Q_{w}_N"] for w in WHEELS])
    dev = np.abs(q / Q0 - 1.0)
    worst = np.unravel_index(int(np.argmax(dev)), dev.shape)
    print(f"{profile}/{method}: largest |Q/Q0 - 1| = {dev.max():.2e}")
    assert dev.max() <= STATIC_TOL, (f"{profile}/{method}: wheel {WHEELS[worst[1]]} at t = "
                                     f"{t[worst[0]]:.3f} s carries {q[worst]:.1f} N, "
                                     f"{dev.max() * 100:.3f} % off {Q0:.1f} N")


@pytest.mark.parametrize("profile", ["new", "worn"])
def test_balance_against_multiplier_mean_wheel_loads_on_irregular_track(profile):
    runs = {nf: _run(profile, "lut", ["distance_m=100", f"normal_forces={nf}"])
            for nf in ("multiplier", "balance")}
    for nf, r in runs.items():
        assert r.status == "complete", (nf, r.message)
    lines = []
    for name, of in (("Q", lambda d, w: d[f"Q_{w}_N"]),
                     ("N + N2", lambda d, w: d[f"N_{w}_N"] + d[f"N2_{w}_N"])):
        m = {nf: np.array([np.mean(of(r.data, w)) for w in WHEELS]) for nf, r in runs.items()}
        s = {nf: np.array([np.std(of(r.data, w)) for w in WHEELS]) for nf, r in runs.items()}
        diff = m["balance"] - m["multiplier"]
        lines.append(f"{profile} {name}: mean balance - multiplier per wheel [N] "
                     f"{np.round(diff, 1).tolist()}; std multiplier "
                     f"{np.round(s['multiplier']).tolist()} balance "
                     f"{np.round(s['balance']).tolist()}")
        assert np.abs(diff).max() <= MEAN_TOL_N, lines[-1]
        # the run is irregular: the wheel loads vary by far more than the band
        assert s["balance"].min() > 4 * MEAN_TOL_N, lines[-1]
    print("\n".join(lines))


def test_the_loads_eq9_reads_are_the_connectors_outputs_of_the_previous_step():
    """On irregular track, after the contact element's pre-step of every step, its load array
    (what the compiled kernel reads) equals gravity plus the axlebox connectors' Force outputs
    at that state, applied at their markers (read here independently of the element); the
    loads vary (not a static preload)."""
    model = load_model(MODEL).set(["speed_mps=30", "distance_m=20"])
    track = build_track(model, "new")
    method = build_method("conicity", track, model)
    irr = vehicle_irregularities(model)
    from exurail.mbs.vehicle import vehicle_start
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, model.vehicle, method, irr, 30.0, vehicle_start(model, irr),
                         normal_forces="balance")
    ws = model.vehicle.wheelset
    F, P = exu.OutputVariableType.Force, exu.OutputVariableType.Position
    seen = []

    def check(mbs_, t):
        exp = np.zeros((4, 2))
        for k, (w, p) in enumerate(zip(veh.wheelsets, veh.primary)):
            c = np.asarray(mbs_.GetNodeOutput(w.node, P))
            exp[k, 0] = -ws.mass * ws.gravity
            for side in (p.left, p.right):
                f = np.asarray(mbs_.GetObjectOutput(side.object, F))
                r = np.asarray(mbs_.GetMarkerOutput(side.markers[0], P)) - c
                exp[k, 0] += f[2]
                exp[k, 1] += np.cross(r, f)[0]
        seen.append((exp, veh.contact.loads.copy()))
        return True

    pre_step_hooks(mbs).hooks.append(check)
    mbs.Assemble()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(simulation_settings(0.3, 3e-3))
    finally:
        exu.config.printToConsole = True
    exp = np.array([e for e, _l in seen])
    got = np.array([g for _e, g in seen])
    assert len(seen) > 90
    np.testing.assert_allclose(got[:, :, 0], exp[:, :, 0], rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(got[:, :, 1], exp[:, :, 1], rtol=1e-9, atol=1e-6)
    spread = got[:, :, 0].max(axis=0) - got[:, :, 0].min(axis=0)
    print(f"axlebox vertical load spread per wheelset over 0.3 s: {np.round(spread).tolist()} N")
    assert spread.min() > 100.0         # a static preload would give 0


def test_balance_on_the_flange_names_eq9_inadmissible():
    """As for the single wheelset: a vehicle whose wheelsets start at y' = 7.0 mm (new S1002:
    eq. 9 inadmissible between 6.3 and 7.7 mm, MODEL.md §12) stops at once and says so; with
    multiplier normal forces the same start runs on."""
    sets = ["irregularities=none", "distance_m=1", "y0_m=0.007"]
    r = _run("new", "lut", sets + ["normal_forces=balance"])
    assert r.status == "incomplete"
    assert "eq. 9 has no admissible solution at y' = 7.000 mm (flange contact)" in r.message, \
        r.message
    r = _run("new", "lut", sets + ["normal_forces=multiplier"])
    assert r.status == "complete", r.message
