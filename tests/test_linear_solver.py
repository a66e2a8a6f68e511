"""The linear solver chosen by the system's size (exurail.mbs.wheelset.SPARSE_ABOVE): Eigen's
dense LU for the single wheelset and the vehicle, Eigen's sparse LU for a train-sized system,
with the same solution to round-off; the runs pass their size."""

from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

import exurail.mbs.wheelset as W
from exurail.mbs.contact import create_wheel_rail_contact
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.track.irregularities import default


def test_solver_by_size():
    assert W.simulation_settings(1.0).linearSolver.solverType == W.LINEAR_SOLVER
    assert W.simulation_settings(1.0, unknowns=57).linearSolver.solverType == W.LINEAR_SOLVER
    assert (W.simulation_settings(1.0, unknowns=W.SPARSE_ABOVE).linearSolver.solverType
            == W.LINEAR_SOLVER)
    assert (W.simulation_settings(1.0, unknowns=W.SPARSE_ABOVE + 1).linearSolver.solverType
            == exu.LinearSolverType.EigenSparse)
    assert W.LINEAR_SOLVER == exu.LinearSolverType.EigenDense


def _train(method, irr, n, unknowns):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    e = create_wheel_rail_contact(mbs, method, irr, 5.0, x0=[2.0 + 3 * k for k in range(n)],
                                  y0=[0.003 * (-1) ** k for k in range(n)])
    mbs.Assemble()
    size = W.system_unknowns(mbs)
    mbs.SolveDynamic(W.simulation_settings(0.3, unknowns=unknowns(size)))
    q = np.array([mbs.GetNodeOutput(nd, exu.OutputVariableType.Coordinates) for nd in e.nodes])
    return size, q, mbs.sys["dynamicSolver"].it.newtonStepsCount


def test_sparse_and_dense_agree_on_a_train():
    """12 wheelsets on irregular track (108 unknowns: sparse), solved once with the chosen
    sparse solver and once forced dense: the same trajectory to round-off (the Newton
    iterations alike)."""
    model = load_model()
    method = build_method("lut", build_track(model, "new"), model)
    irr = default(60.0, 1)
    size, q_sparse, it_sparse = _train(method, irr, 12, lambda s: s)
    assert size == 12 * 9 and size > W.SPARSE_ABOVE
    _, q_dense, it_dense = _train(method, irr, 12, lambda s: 0)
    assert it_sparse == it_dense
    assert np.max(np.abs(q_sparse[:, 1:5] - q_dense[:, 1:5])) < 1e-10, q_sparse - q_dense
    assert np.max(np.abs(q_sparse[:, 1])) > 1e-4              # the wheelsets moved


@pytest.mark.parametrize("vehicle,method,size", [(False, "lut", 9), (False, "reference", 7),
                                                 (True, "lut", 57), (True, "reference", 49)])
def test_runs_pass_their_size(monkeypatch, vehicle, method, size):
    """The single wheelset's and the vehicle's runs, constraint method and reference, give
    simulation_settings their unknowns (9 / 7 and 57 / 49: dense)."""
    from exurail.mbs.simulate import simulate
    from exurail.mbs.vehicle import simulate_vehicle
    seen = []
    original = W.simulation_settings

    def spy(*a, **k):
        seen.append(k.get("unknowns", 0))
        return original(*a, **k)
    monkeypatch.setattr(W, "simulation_settings", spy)
    root = Path(__file__).resolve().parents[1]
    model = load_model(root / "models" / "manchester_vehicle" / "model.toml" if vehicle
                       else None).set(["distance_m=0.3", "irregularities=none"])
    track = build_track(model, "new")
    from exurail.scenarios.vehicle_run import vehicle_irregularities
    run = simulate_vehicle if vehicle else simulate
    irr = vehicle_irregularities(model) if vehicle else irregularities_for(model)
    r = run(model, track, build_method(method, track, model), irr, "new", progress=False)
    assert r.status == "complete", r.message
    assert seen == [size], seen
