"""The reference model and the comparison wiring: a short reference run, the sweep on a small
case, the sweep's executor interface (the ensemble compare: test_compare_ensemble.py)."""

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from exurail.scenarios.compare import run_sweep, sweep_case
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate


def test_short_reference_run_has_free_z_roll_and_contact_columns():
    model = load_model().set(["distance_m=3"])
    track = build_track(model, "new")
    r = simulate(model, track, build_method("reference", track, model),
                 irregularities_for(model), "new", progress=False)
    assert r.status == "complete", r.message
    d = r.data
    for k, v in d.items():
        assert np.all(np.isfinite(v)), k
    assert np.all(d["n_contacts_left"] >= 1) and np.all(d["n_contacts_right"] >= 1)
    assert np.all((d["penetration_left_m"] > 0) & (d["penetration_left_m"] < 1e-4))
    weight = 1813 * 9.81
    assert np.mean(d["N_left_N"] + d["N_right_N"]) == pytest.approx(weight, rel=0.02)


def test_sweep_case_and_any_executor():
    """A sweep case is a plain function of plain data: any concurrent.futures-style executor
    (a thread pool here; a process pool by default; a Dask client the same way) runs it."""
    with ThreadPoolExecutor(max_workers=1) as ex:
        res = run_sweep([8.0], [1.0], distance_m=4.0, executor=ex, progress=False)
    assert len(res) == 1 and res[0]["params"]["speed_mps"] == 8.0
    assert set(res[0]["errors"]) == {"lut", "expfit", "conicity"}
    json.dumps(res)    # plain data, serialisable for a distributed engine
    one = sweep_case({"speed_mps": 8.0, "scale": 1.0, "distance_m": 4.0})
    assert one["errors"]["lut"]["y_m"] == pytest.approx(res[0]["errors"]["lut"]["y_m"])


def test_reference_fits_the_method_contract(track):
    from exurail.methods.constrained import GEOMETRY_KEYS
    from exurail.methods import make_method
    ref = make_method("reference", track)
    lut = make_method("lut", track, y_range=(-0.005, 0.005), ga_range=(0.0, 0.0))
    y = np.linspace(-0.004, 0.004, 9)
    g, gl = ref.geometry(y, 0.0), lut.geometry(y, 0.0)
    assert set(GEOMETRY_KEYS) <= set(g)
    assert np.allclose(g["r_left_m"], gl["r_left_m"], atol=2e-5)
    assert np.allclose(g["roll_rad"], gl["roll_rad"], atol=1e-6)
