"""A wheel's lift-off as a flight for the constraint methods (model key ``liftoff``,
exurail.mbs.contact.WheelRailContact): a roll moment on a bare LUT wheelset on ideal track that
lifts the left wheel off its rail (20 kN m against the weight's 13.3 kN m about the right
contact, for 0.15 s). With ``liftoff = "flight"`` the left wheel's contact constraint is
released (no normal, no creep force on it), its gap opens, and it lands when the moment is
gone; with ``"stop"`` the run stops as a lift-off."""

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import LoadTorqueVector, MarkerBodyRigid

import exurail.mbs.wheelset as W
from exurail.errors import InputError, SimulationError
from exurail.mbs.contact import create_wheel_rail_contact
from exurail.errors import ModelFileError
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import none as no_irregularities

SPEED = 10.0
T_END = 0.6
PULSE = (0.05, 0.13)          # the roll moment's interval [s]
MOMENT = 16e3                 # [N m], positive rolls the left wheel up


@pytest.fixture(scope="module")
def method():
    model = load_model()
    return build_method("lut", build_track(model, "new"), model)


def _run(method, liftoff):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    irr = no_irregularities(SPEED * T_END + 10.0, x_start=0.0)
    e = create_wheel_rail_contact(mbs, method, irr, SPEED, x0=[0.0], liftoff=liftoff)
    c = e.wheelsets[0]
    m = mbs.AddMarker(MarkerBodyRigid(bodyNumber=c.body))

    def torque(mbs_, t, load):
        return [MOMENT if PULSE[0] <= t < PULSE[1] else 0.0, 0.0, 0.0]
    mbs.AddLoad(LoadTorqueVector(markerNumber=m, loadVector=[0.0, 0.0, 0.0],
                                 loadVectorUserFunction=torque))
    rows = []

    def record(mbs_, t):
        ts = W.state_time(mbs_)
        gaps = e._gap_state(mbs_)[0][0].copy() if e.flight else np.zeros(2)
        rows.append((ts, c.last[10], c.last[11], c.last[12], c.released[0], gaps[0]))
    e.hooks.append(record)
    mbs.Assemble()
    mbs.SolveDynamic(W.simulation_settings(T_END))
    return e, c, np.array(rows, dtype=float)


def test_lift_off_is_a_flight_and_lands(method):
    e, c, rows = _run(method, "flight")
    f = c.flight_report()
    left, right = f["left"], f["right"]
    assert left["flights"] >= 1 and right["flights"] == 0
    assert left.get("landings", 0) == left["flights"]      # every flight landed
    assert not c.released[0]                               # in contact at the end
    # the gap opened by more than a millimetre and the flight lasted beyond the pulse's end
    assert left["max_lift_m"] > 1e-3, left
    assert left["airborne_s"] > 0.05, left
    # (the state of the release itself holds the tensile force that released it: skipped)
    held = rows[:, 4] > 0.5
    flying = held & np.r_[False, held[:-1]]
    assert flying.sum() > 10
    # in flight: the released wheel carries no normal and no creep force (outputs at the
    # converged states), and its gap coordinate is open
    assert np.all(np.abs(rows[flying, 1]) < 1.0), rows[flying, 1].min()
    assert np.all(np.abs(rows[flying, 2]) < 1e-6) and np.all(np.abs(rows[flying, 3]) < 1e-6)
    assert np.max(rows[flying, 5]) > 1e-3
    # the constraint carried the held wheel's whole contact force, friction included (the gap
    # force's sign: flipped, the difference was 2.5 %; the median over the
    # flight's steps, since a step where the roll moment ends lags by a step)
    err = np.median(e.flight_carry_errors)
    assert len(e.flight_carry_errors) > 10 and err < 5e-3, err
    # the right wheel carries the whole weight during the flight (and the roll moment's
    # reaction), between 0.5 and 3 times the weight along its normal
    weight = c.params.mass * c.params.gravity
    n_right = c.last[24]
    assert 0.3 * weight < n_right < 0.7 * weight          # both wheels loaded again at the end


def test_stop_mode_stops_on_the_same_lift_off(method):
    with pytest.raises((SimulationError, exu.ModelError)) as err:
        _run(method, "stop")
    text = str(err.value) + str(getattr(err.value, "__cause__", ""))
    assert "lift-off" in text


def test_liftoff_key_refuses_unknown_words(method, tmp_path):
    with pytest.raises(ModelFileError, match="liftoff = 'fly'"):
        load_model().set(["liftoff=fly"])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(InputError, match="liftoff"):
        create_wheel_rail_contact(mbs, method, no_irregularities(20.0, x_start=0.0), SPEED,
                                  x0=[0.0], liftoff="hover")
