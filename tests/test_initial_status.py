"""The t = 0 load solve's status reaches the run's result and stderr (it is not silent).

``exurail.mbs.wheelset._initial_loads`` returns status -1 where its secant steps do not
converge, and the run then starts from the frictionless release's loads (about 650 N off on a
flange wheel, validation/flange_contact/check_t0_multipliers.py). The solve is forced to fail
here (no secant step allowed) and the status must reach ``RunResult.initial_status`` and a
warning on stderr; the same run with the solve as it is has status 0 and no warning."""

from __future__ import annotations

import pytest

import exurail.mbs.simulate as simulate_module
import exurail.mbs.wheelset as wheelset_module
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for


def _run(capsys):
    model = load_model().set(["irregularities=none", "distance_m=0.1", "y0_m=0.0075"])
    track = build_track(model, "new")
    method = build_method("lut", track, model)
    r = simulate_module.simulate(model, track, method, irregularities_for(model), "new",
                                 progress=False)
    return r, capsys.readouterr().err


def test_a_failed_t0_load_solve_is_reported(monkeypatch, capsys):
    r, err = _run(capsys)
    assert r.status == "complete", r.message
    assert r.initial_status == 0 and "warning" not in err
    original = wheelset_module._initial_loads

    def no_steps(*a, **k):
        return original(*a, **{**k, "max_iter": 0})
    monkeypatch.setattr(wheelset_module, "_initial_loads", no_steps)
    r, err = _run(capsys)
    assert r.initial_status == -1
    assert "warning" in err and "status -1" in err and "frictionless" in err


@pytest.mark.parametrize("sets,warned", [([], False), (["liftoff_window_s=0.03"], True),
                                         (["liftoff_window_s=0.05"], True)])
def test_liftoff_window_set_for_the_reference_is_warned(sets, warned, capsys):
    model = load_model().set(sets) if sets else load_model()
    simulate_module.warn_liftoff_window("run new/reference", model)
    err = capsys.readouterr().err
    assert ("liftoff_window_s" in err) is warned
