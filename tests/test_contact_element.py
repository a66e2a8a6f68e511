"""The contact element over N wheelsets (exurail.mbs.contact): the same numerics as N separate
wheelsets, Python callbacks per step not growing with N, the pre-step owned by the element with
user hooks appended, bad input refused."""

import numpy as np
import pytest

import exudyn as exu

import exurail.mbs.wheelset as W
from exurail.errors import InputError
from exurail.mbs.contact import create_wheel_rail_contact, pre_step_hooks
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import default

T_END = 0.6            # 200 steps of 3 ms


@pytest.fixture(scope="module")
def setup():
    model = load_model()
    track = build_track(model, "new")
    return build_method("lut", track, model), default(40.0, 1)


def _state(mbs, node):
    return np.r_[mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates),
                 mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t)]


def _separate(method, irr, x0, y0):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    c = W.add_wheelset(mbs, method, irr, 5.0, y0=y0, x0=x0)
    W.install_pre_step(mbs, [c])
    mbs.Assemble()
    mbs.SolveDynamic(W.simulation_settings(T_END))
    return _state(mbs, c.node), c.last.copy()


def test_element_reproduces_separate_wheelsets(setup):
    """Three wheelsets (different x0 on irregular track, different y0) in one element: each
    ends where the same wheelset alone (add_wheelset) ends, outputs included."""
    method, irr = setup
    x0s, y0s = [2.0, 5.0, 11.0], [0.003, -0.002, 0.0]
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    e = create_wheel_rail_contact(mbs, method, irr, 5.0, x0=x0s, y0=y0s)
    mbs.Assemble()
    mbs.SolveDynamic(W.simulation_settings(T_END))
    for k, (x0, y0) in enumerate(zip(x0s, y0s)):
        ref, last = _separate(method, irr, x0, y0)
        got = _state(mbs, e.nodes[k])
        # one Newton for all wheelsets stops at another iterate than each alone (relative
        # tolerance 1e-6 on the whole system): agreement to a small fraction of that
        assert np.max(np.abs(got[1:5] - ref[1:5])) < 1e-8, (k, got - ref)
        assert np.all(np.abs(got[6:] - ref[6:]) < 1e-7 * np.maximum(1.0, np.abs(ref[6:]))), \
            (k, got - ref)
        assert np.max(np.abs(e.wheelsets[k].last - last)) < 1e-5 * np.max(np.abs(last))
    assert e.wheelsets[0].last[10] > 0                    # a loaded left wheel, outputs kept


def test_callbacks_do_not_grow_and_hooks_are_appended(setup):
    method, irr = setup
    per_step = {}
    for n in (1, 4):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        calls = []
        pre_step_hooks(mbs).hooks.append(lambda mbs_, t: calls.append(t))
        e = create_wheel_rail_contact(mbs, method, irr, 5.0, x0=[2.0 + 3 * k for k in range(n)],
                                      y0=0.002)
        e.hooks.append(lambda mbs_, t: calls.append(-t))
        mbs.Assemble()
        mbs.SolveDynamic(W.simulation_settings(0.3))
        steps = 100
        assert len(calls) == 2 * steps              # both hooks, every step, none replaced
        per_step[n] = (e.calls + e.jacobian_calls) / steps
    assert per_step[4] < 1.3 * per_step[1]


def test_bad_input(setup):
    method, irr = setup
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(InputError, match="y0 has 2 entries"):
        create_wheel_rail_contact(mbs, method, irr, 5.0, x0=[1.0, 4.0, 7.0], y0=[0.0, 0.0])
    with pytest.raises(InputError, match="x0 = 1000"):
        create_wheel_rail_contact(mbs, method, irr, 5.0, x0=[1.0, 1000.0])
