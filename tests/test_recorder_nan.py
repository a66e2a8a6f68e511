"""The run's recorder stops a run whose state is not finite (NaN), with its message, the row of
that state kept: ``exurail.mbs.simulate.simulate``'s check of the node's coordinates and
velocities at every output row."""

import math
import re

import exudyn as exu
import numpy as np

from exurail.modelfile import load_model
from exurail.mbs.simulate import simulate
from exurail.scenarios.run import build_method, build_track, irregularities_for
from pre_step_probe import record_pre_step


def _nan_at(monkeypatch, t_nan, wheelset, velocity):
    """A probe in the pre-step of the systems built from now on: at the first step starting at
    or after ``t_nan`` [s] it sets the lateral velocity (``velocity``) or position of the
    element's wheelset ``wheelset`` to NaN in the current state; returns the list that receives
    that step's start time."""
    hit = []
    get, put = (("GetODE2Coordinates_t", "SetODE2Coordinates_t") if velocity else
                ("GetODE2Coordinates", "SetODE2Coordinates"))

    def probe(mbs_, d):
        t = mbs_.systemData.GetTime(exu.ConfigurationType.StartOfStep)
        if not hit and t >= t_nan - 1e-9:
            i = mbs_.GetNodeODE2Index(d.contacts[0].wheelsets[wheelset].node) + 1
            x = np.array(getattr(mbs_.systemData, get)())
            x[i] = math.nan
            getattr(mbs_.systemData, put)(x, exu.ConfigurationType.Current)
            hit.append(t)
        return t
    record_pre_step(monkeypatch, probe)
    return hit


def test_a_state_that_is_not_finite_stops_the_run_with_its_message(monkeypatch):
    """LUT, new S1002, no irregularities, 0.3 m with the output at every step (3 ms): a probe in
    the pre-step (before the recorder) sets the node's lateral velocity to NaN in the state at
    30 ms; the run ends incomplete with ``the run stopped at t = 0.0300 s, x = ... m: the state
    is not finite (NaN)``, its last row that state's (t = 30 ms, the NaN in it), every row before
    finite. Passes on the recorder before its float rewrite too (2026-12-17). Seen red
    (2026-12-17) with the recorder's check removed (a temporary edit of
    exurail/mbs/simulate.py): the run went on from the NaN state and the contact element
    stopped it at 33 ms (y = nan mm: non-Hertzian contact)."""
    hit = _nan_at(monkeypatch, 0.03, wheelset=0, velocity=True)
    model = load_model().set(["irregularities=none", "distance_m=0.3", "output_step_s=0.003"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("lut", track, model), irregularities_for(model),
                 "new", progress=False)
    assert hit, "the probe never set the NaN: the test does not test what it says"
    assert r.status == "incomplete"
    assert re.fullmatch(r"the run stopped at t = 0\.0300 s, x = -?\d+\.\d{3} m: the state is "
                        r"not finite \(NaN\)", r.message), r.message
    t = r.data["t_s"]
    assert abs(t[-1] - hit[0]) < 1e-12, (t[-1], hit[0])
    assert math.isnan(r.data["vy_mps"][-1])
    assert np.all(np.isfinite(r.data["vy_mps"][:-1]))


def test_a_vehicle_state_that_is_not_finite_stops_the_run_with_its_message(monkeypatch):
    """The vehicle's recorder (``exurail.mbs.vehicle.simulate_vehicle``): LUT, new S1002, no
    irregularities, 30 m/s over 0.9 m (10 steps of 3 ms), the output at every step; a probe in
    the pre-step (after the element's own, before the recorder) sets the third wheelset's
    lateral position to NaN in the state at 9 ms: the run ends incomplete with ``the run
    stopped at t = 0.0090 s: the state is not finite (NaN)`` and every recorded row before it
    finite. Seen red (2026-12-17) with the check disabled (a temporary edit of
    exurail/mbs/vehicle.py): the status assertion failed (review 2026-12-17: no test covered
    the vehicle's check)."""
    from pathlib import Path

    from exurail.mbs.vehicle import simulate_vehicle
    from exurail.scenarios.vehicle_run import vehicle_irregularities

    hit = _nan_at(monkeypatch, 0.009, wheelset=2, velocity=False)
    root = Path(__file__).resolve().parents[1]
    model = load_model(root / "models" / "manchester_vehicle").set(
        ["irregularities=none", "speed_mps=30", "distance_m=0.9", "output_step_s=0.003"])
    track = build_track(model, "new")
    r = simulate_vehicle(model, track, build_method("lut", track, model),
                         vehicle_irregularities(model), "new", progress=False)
    assert hit, "the probe never set the NaN: the test does not test what it says"
    assert r.status == "incomplete", r.status
    assert r.message == "the run stopped at t = 0.0090 s: the state is not finite (NaN)", \
        r.message
    assert r.data["t_s"].size >= 3 and r.data["t_s"][-1] < hit[0]
    assert np.all(np.isfinite(r.data["y_3_m"]))
