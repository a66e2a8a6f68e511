"""The track-following frame alone (issue 12): a free spinning wheelset, no contact and no
gravity, integrated by Exudyn in the moving level frame F with F's fictitious loads
(:func:`exurail.mbs.curve.fictitious_loads`), against its exact motion — a straight line at
constant speed and a constant spin about an inertially fixed axle — expressed in F."""

from __future__ import annotations

import math

import numpy as np


def run_frame_alone(design, speed=20.0, distance=160.0, step=1e-3, radius=0.46,
                    mass=1813.0, inertia=(1120.0, 1120.0, 112.0)):
    """Integrate the free wheelset in F and return ``(t, q_exudyn, q_exact)`` (per sample x, y
    [m], yaw [rad], spin rate [rad/s] in F)."""
    import exudyn as exu
    from exudyn.itemInterface import NodeRigidBodyRxyz, ObjectGenericODE2, ObjectRigidBody

    from exurail.mbs.curve import _track_at, fictitious_loads
    from exurail.mbs.wheelset import simulation_settings, state_time

    V, w0 = float(speed), float(speed) / radius
    s0, ds, kap, phi = design.arrays(-10.0, distance + 10.0, 0.05)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0, 0, 0, math.pi / 2, 0, 0],
                                         initialVelocities=[0, 0, 0, 0, 0, -w0]))
    mbs.AddObject(ObjectRigidBody(mass=mass, inertia=[*inertia, 0, 0, 0], nodeNumber=node))
    res = np.zeros(6)

    def force(mbs_, t, i, q, q_t):
        q, v = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        k, _ph, dk, _dph = _track_at(s0, ds, kap, phi, V * t)
        res[:] = 0.0
        fictitious_loads(mass, inertia[0], inertia[1], inertia[2], q[0], v[0], V, q, v, k, dk,
                         res)
        return res

    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(),
                                    forceUserFunction=force))
    rows = []

    def record(mbs_, t_state):
        rows.append((t_state,
                     *mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates),
                     *mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates_t)))

    def pre(mbs_, t):
        # Exudyn hands the pre-step the end time of the coming step and the state at its start;
        # a repeated step calls it again with an earlier end time: the state's own time
        record(mbs_, state_time(mbs_))
        return True
    mbs.SetPreStepUserFunction(pre)
    mbs.Assemble()
    ss = simulation_settings(distance / V, step, initial_accelerations=True)
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
    finally:
        exu.config.printToConsole = True
    record(mbs, mbs.systemData.GetTime(exu.ConfigurationType.Current))   # the final state
    a = np.array(rows)
    t = a[:, 0]
    num = np.column_stack([a[:, 1], a[:, 2], a[:, 5], -a[:, 12]])
    # exact: P = (V t, 0) inertial; F's origin O(V t), heading theta(V t); r = R(theta)^T (P - O)
    s = V * t
    o = design.position(s)
    th = design.heading(s)
    dx, dy = V * t - o[:, 0], -o[:, 1]
    xr = np.cos(th) * dx + np.sin(th) * dy
    yr = -np.sin(th) * dx + np.cos(th) * dy
    exact = np.column_stack([xr, yr, -th, np.full_like(t, w0)])
    return t, num, exact
