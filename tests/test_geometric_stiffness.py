"""The z/roll constraint's geometric stiffness in the contact element's Jacobian
(:func:`exurail.mbs.contact._geometric_stiffness`): the term equals the derivative in y of the
constraint's reactions ``C_y^T lam`` computed independently from the constraint kernel's own
Jacobian, and with it the vehicle's Newton needs fewer iterations per step."""

from pathlib import Path

import numpy as np
import pytest

import exudyn as exu

import exurail.mbs.contact as C
import exurail.mbs.wheelset as W
from exurail.mbs import vehicle as V
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities
from exurail.track.irregularities import default


@pytest.fixture(scope="module")
def lut():
    model = load_model()
    track = build_track(model, "new")
    return build_method("lut", track, model)


def _reactions_y(e, q_abs, lam):
    """Per wheelset the y entry of ``C_q^T lam`` from the constraint kernel's Jacobian."""
    e._last_q[:] = 0.0                       # no cached evaluation
    e._q_list = None
    e._evaluate_constraints(0.0, q_abs)
    return np.array([e._cj[2 * k, 6 * k + 1] * lam[k, 0] + e._cj[2 * k + 1, 6 * k + 1]
                     * lam[k, 1] for k in range(e.n)])


@pytest.mark.parametrize("y0", [0.0, 0.0021, -0.0043])
def test_term_is_the_derivative_of_the_reactions(lut, y0):
    """jac[y, y] with the term minus without it = f_q d(C_y^T lam)/dy, the derivative taken by
    central differences of the constraint kernel's Jacobian (two wheelsets, irregular track,
    multipliers of a vehicle's size)."""
    irr = default(40.0, 3)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    e = C.create_wheel_rail_contact(mbs, lut, irr, 30.0, x0=[3.0, 7.5], y0=[y0, -y0])
    mbs.Assemble()
    lam = np.array([[-108e3, 900.0], [-95e3, -1500.0]])
    e.lam[:] = lam
    np.negative(e.lam, out=e.loads)
    q, v = e.coordinates(mbs)
    ref = np.concatenate([mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates,
                                            exu.ConfigurationType.Reference) for n in e.nodes])
    f_q = 0.37
    e.geometric_stiffness = False
    j0 = e.jacobian(mbs, 0.0, e.contact_object, q, v, f_q, 0.0).copy()
    e.geometric_stiffness = True
    j1 = e.jacobian(mbs, 0.0, e.contact_object, q, v, f_q, 0.0).copy()
    h = 1e-6
    expected = []
    for k in range(e.n):
        qp, qm = ref + q, ref + q
        qp[6 * k + 1] += h
        qm[6 * k + 1] -= h
        expected.append(f_q * (_reactions_y(e, qp, lam)[k] - _reactions_y(e, qm, lam)[k])
                        / (2 * h))
    diff = j1 - j0
    got = [diff[6 * k + 1, 6 * k + 1] for k in range(e.n)]
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6 * np.max(np.abs(expected)))
    assert np.max(np.abs(expected)) > 1e3          # the term is not trivially zero here
    diff[[1, 7], [1, 7]] = 0.0
    assert np.all(diff == 0.0)                     # nothing else changes


def test_vehicle_newton_needs_fewer_iterations():
    """The Manchester vehicle, LUT, default irregularities, 6 m at 30 m/s: fewer force
    evaluations (Newton iterations) per step with the term than without, the same end state
    to the Newton tolerance."""
    model = load_model(Path(__file__).resolve().parents[1] / "models" / "manchester_vehicle").set(
        ["speed_mps=30.0", "distance_m=6.0"])
    track = build_track(model, "new")
    irr = vehicle_irregularities(model)
    method = build_method("lut", track, model)
    calls, ends = {}, {}
    for on in (False, True):
        saved = C.WheelRailContact.geometric_stiffness
        C.WheelRailContact.geometric_stiffness = on
        try:
            r = V.simulate_vehicle(model, track, method, irr, "new", progress=False)
        finally:
            C.WheelRailContact.geometric_stiffness = saved
        assert r.status == "complete", r.message
        calls[on] = r.vehicle.contact.calls
        ends[on] = np.array([r.data[f"y_{i}_m"][-1] for i in range(1, 5)])
    assert calls[True] < 0.97 * calls[False], calls
    np.testing.assert_allclose(ends[True], ends[False], atol=1e-7)
    assert W.LINEAR_SOLVER == exu.LinearSolverType.EigenDense
