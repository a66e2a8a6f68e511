"""Irregularities: model keys x0_m and irregularity_seed, the start position of a wheelset,
several wheelsets at their own x, the generator's range."""

import math

import numpy as np
import pytest

from exurail.errors import InputError, ModelFileError
from exurail.track.irregularities import Irregularities, band_rms, generate, none, read_csv
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate


def test_model_keys_parse_and_refuse():
    m = load_model()
    assert m["irregularity_seed"] == 1 and m["x0_m"] == "auto"
    assert m.set(["irregularity_seed=7"])["irregularity_seed"] == 7
    assert m.set(["x0_m=-12.5"])["x0_m"] == -12.5
    for bad, key in (("irregularity_seed=1.5", "irregularity_seed"),
                     ("irregularity_seed=-1", "irregularity_seed"),
                     ("x0_m=abc", "x0_m"), ("x0_m=nan", "x0_m"), ("x0_m=1e9", "x0_m")):
        with pytest.raises(ModelFileError, match=key):
            m.set([bad])


def test_start_outside_the_csv_is_refused(tmp_path):
    p = Irregularities(-20.0, 0.5, np.zeros(81), np.zeros(81)).to_csv(tmp_path / "i.csv")
    assert read_csv(p).x0 == -20.0
    m = load_model().set([f"irregularities={p}", "distance_m=10"])
    assert irregularities_for(m).x0 == -20.0                     # auto: the file's first x
    with pytest.raises(InputError, match="x0_m = -30 m lies outside"):
        irregularities_for(m.set(["x0_m=-30"]))
    with pytest.raises(InputError, match="beyond the irregularity data"):
        irregularities_for(m.set(["x0_m=15"]))                    # 15 + 10 > 20
    irregularities_for(m.set(["x0_m=10"]))                        # 10 + 10 = 20: fits


def test_generated_from_x0_with_fade_in():
    g = generate(40.0, "low", 3, x_start=250.0)
    assert g.x0 == 250.0 and g.x[-1] >= 290.0
    assert g.al[0] == 0.0 and g.ga[0] == 0.0
    assert band_rms("gauge") == pytest.approx(0.3312e-3, rel=1e-3)
    assert band_rms("alignment") == pytest.approx(2.0758e-3, rel=1e-3)


def test_add_wheelset_outside_the_data_is_refused():
    import exudyn as exu
    from exurail.methods import make_method
    from exurail.geometry.placement import WheelsetTrack
    from exurail.mbs.wheelset import add_wheelset
    mbs = exu.SystemContainer().AddSystem()
    with pytest.raises(InputError, match="within the irregularity data"):
        add_wheelset(mbs, make_method("conicity", WheelsetTrack()), none(20.0), 5.0, x0=25.0)


def test_two_wheelsets_at_their_own_x_behave_as_each_alone():
    """Two independent (unconnected) wheelsets in one system, at x0 = 3 m and 40 m on one
    irregularity set, move as each does alone: a wheelset can be placed at any x."""
    import exudyn as exu
    from exurail.methods import make_method
    from exurail.geometry.placement import WheelsetTrack
    from exurail.mbs.wheelset import add_wheelset, install_pre_step, simulation_settings
    irr = generate(80.0, "low", 5)
    method = make_method("conicity", WheelsetTrack())

    def solve(x0s):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        cs = [add_wheelset(mbs, method, irr, 5.0, x0=x0) for x0 in x0s]
        install_pre_step(mbs, cs)
        mbs.Assemble()
        mbs.SolveDynamic(simulation_settings(6.0))
        return [(c.x_ref + mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates)[0],
                 mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates)[1]) for c in cs]
    both = solve([3.0, 40.0])
    alone = [solve([3.0])[0], solve([40.0])[0]]
    for (xb, yb), (xa, ya), x0 in zip(both, alone, (3.0, 40.0)):
        assert xb == pytest.approx(x0 + 30.0, abs=1e-9) and xa == pytest.approx(xb, abs=1e-9)
        assert yb == pytest.approx(ya, abs=1e-6)
    assert abs(both[0][1] - both[1][1]) > 1e-4       # different track, different motion


def test_output_x_is_absolute(tmp_path):
    m = load_model().set(["irregularities=none", "distance_m=2", "x0_m=1000"])
    track = build_track(m, "new")
    r = simulate(m, track, build_method("conicity", track, m), irregularities_for(m), "new",
                 progress=False)
    assert r.status == "complete", r.message
    assert r.data["x_m"][0] == pytest.approx(1000.0, abs=1e-9)
    assert r.data["x_m"][-1] == pytest.approx(1002.0, abs=1e-6)
    assert math.isfinite(r.data["y_m"][-1])
