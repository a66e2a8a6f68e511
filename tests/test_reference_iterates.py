"""A Newton iterate the reference kernel cannot evaluate does not stop the run (issue 12: the
Manchester vehicle's reference run in R 300 m stopped at t = 14.04 s because one diverging
iterate carried wheelset 1 to y = -2.5 m, where its forward speed came out negative): the
curved and the tangent reference elements give such an iterate zero contact forces and a zero
Jacobian block (counted in ``failed_iterates``), so Exudyn's Newton goes on or halves the step;
the converged state is judged in the pre-step, where the same status still stops the run."""

import numpy as np
import pytest

import exudyn as exu

from exurail.errors import SimulationError
from exurail.mbs.curve import create_curved_contact, jacobian_to_frame
from exurail.mbs.wheelset import simulation_settings
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.track.design import TrackDesign
from exurail.vehicle.wheelset import WheelsetParameters

V = 10.0


@pytest.fixture(scope="module")
def curved():
    """A curved reference wheelset (R 300 m, 50 mm cant) after 10 ms of solve."""
    m = load_model().set(["irregularities=none", "distance_m=50"])
    meth = build_method("reference", build_track(m, "new"), m)
    params = WheelsetParameters(mass=m["mass_kg"], inertia_roll=m["inertia_roll_kgm2"],
                                inertia_yaw=m["inertia_yaw_kgm2"],
                                inertia_spin=m["inertia_spin_kgm2"],
                                gravity=m["gravity_mps2"], axle_load=m["axle_load_N"])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    design = TrackDesign.standard(300.0, 0.05, 10.0, 20.0, 30.0)
    el = create_curved_contact(mbs, meth, irregularities_for(m), V, design, params, x0=[0.0],
                               distance=50.0)
    mbs.Assemble()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(simulation_settings(0.01, 5e-4, spectral_radius=0.8,
                                             initial_accelerations=False))
    finally:
        exu.config.printToConsole = True
    return SC, mbs, el


def _backwards(el, mbs):
    """The element's state with the wheelset's forward speed in its rail frame negative."""
    q, v = el.coordinates(mbs)
    v = np.array(v, dtype=float)
    v[0] = -V - 1.0
    return np.array(q, dtype=float), v


def test_curved_iterate_with_negative_forward_speed_goes_on(curved):
    """Force and Jacobian at an iterate with a negative forward speed: no stop, the status
    recorded, finite, and the contact part zero (the force there is F's fictitious loads
    alone: switching them off leaves nothing)."""
    SC, mbs, el = curved
    q, v = _backwards(el, mbs)
    n0 = el.failed_iterates
    f = np.array(el.force(mbs, 0.01, 0, q, v)).copy()
    assert int(el.status[0]) == 11
    assert el.failed_iterates == n0 + 1
    assert np.all(np.isfinite(f))
    jac = np.array(el.jacobian(mbs, 0.01, 0, q, v, 1.0, 0.01)).copy()
    assert el.failed_iterates == n0 + 2
    assert np.all(np.isfinite(jac))
    fict = el.fictitious
    try:
        el.fictitious = False
        f0 = np.array(el.force(mbs, 0.01, 0, q, v)).copy()
        jac0 = np.array(el.jacobian(mbs, 0.01, 0, q, v, 1.0, 0.01)).copy()
    finally:
        el.fictitious = fict
    assert np.all(f0 == 0.0), f0
    # the Jacobian's contact block is zero as in the tangent test: the rail-frame block the
    # kernel maps to F, and the Jacobian itself is F's fictitious loads' part alone
    # (jacobian_to_frame of a zero contact block at the same state)
    assert int(el.status[0]) == 11
    assert np.all(el._jac_c == 0.0), el._jac_c
    want = np.zeros_like(jac0)
    jacobian_to_frame(np.zeros_like(el._jac_c), want, el._rot, q, v, el._inertia, 1.0, 0.01)
    np.testing.assert_array_equal(jac0, want)
    # at an ordinary iterate the contact forces carry the wheelset (about its weight in z)
    q1, v1 = el.coordinates(mbs)
    f1 = np.array(el.force(mbs, 0.01, 0, q1, v1)).copy()
    assert int(el.status[0]) in (0, 5, 9)
    assert f1[2] > 0.5 * 1813 * 9.81


def test_curved_converged_state_with_negative_forward_speed_still_stops(curved):
    """The pre-step judges the converged state: with the forward speed negative there the run
    stops with the kernel's message, as before."""
    SC, mbs, el = curved
    v = np.array(mbs.systemData.GetODE2Coordinates_t(exu.ConfigurationType.Current))
    i = mbs.GetNodeODE2Index(el.nodes[0])
    keep = v.copy()
    v[i] = -V - 1.0
    mbs.systemData.SetODE2Coordinates_t(v, exu.ConfigurationType.Current)
    try:
        with pytest.raises(SimulationError, match="the forward speed is not positive"):
            el.pre_step(mbs, 0.01)
    finally:
        mbs.systemData.SetODE2Coordinates_t(keep, exu.ConfigurationType.Current)


def test_tangent_iterate_with_negative_forward_speed_goes_on():
    """The tangent-track reference element alike: no stop at such an iterate, zero forces and
    Jacobian there; the pre-step still stops."""
    from exurail.mbs.wheelset import add_reference_wheelset
    m = load_model().set(["irregularities=none", "distance_m=20"])
    meth = build_method("reference", build_track(m, "new"), m)
    irr = irregularities_for(m)
    params = WheelsetParameters(mass=m["mass_kg"], inertia_roll=m["inertia_roll_kgm2"],
                                inertia_yaw=m["inertia_yaw_kgm2"],
                                inertia_spin=m["inertia_spin_kgm2"],
                                gravity=m["gravity_mps2"], axle_load=m["axle_load_N"])
    mbs = exu.SystemContainer().AddSystem()
    c = add_reference_wheelset(mbs, meth, irr, V, params, x0=irr.x0 + 1.0)
    mbs.Assemble()
    q = np.array(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates))
    v = np.array(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates_t))
    assert v[0] == pytest.approx(V)
    f1 = np.array(c.force(mbs, 0.0, 0, q, v)).copy()
    assert f1[2] > 0.5 * 1813 * 9.81
    v[0] = -1.0
    n0 = c.failed_iterates
    f = np.array(c.force(mbs, 0.0, 0, q, v)).copy()
    jac = np.array(c.jacobian(mbs, 0.0, 0, q, v, 1.0, 0.01)).copy()
    assert c.failed_iterates == n0 + 2
    assert np.all(f == 0.0) and np.all(jac == 0.0)
    vs = np.array(mbs.systemData.GetODE2Coordinates_t(exu.ConfigurationType.Current))
    vs[mbs.GetNodeODE2Index(c.node)] = -1.0
    mbs.systemData.SetODE2Coordinates_t(vs, exu.ConfigurationType.Current)
    with pytest.raises(SimulationError, match="the forward speed is not positive"):
        c.pre_step(mbs, 0.0)
