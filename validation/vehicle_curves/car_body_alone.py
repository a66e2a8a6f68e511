"""The vehicle's moving frame alone (issue 12): a free car body, no suspension and no gravity,
integrated by Exudyn in the vehicle's level frame F with F's fictitious loads on it
(:class:`exurail.mbs.curve.FrameLoads`, the element a curved vehicle run uses), against its exact
inertial motion — a straight line at constant speed and a constant rotation about the vertical —
expressed in F."""

from __future__ import annotations

import numpy as np


def run_car_body_alone(design, speed=20.0, distance=160.0, step=1e-3, yaw_rate=0.05,
                       mass=32000.0, inertia=(56800.0, 1970000.0, 1970000.0)):
    """Integrate the free car body in F and return ``(t, q_exudyn, q_exact)`` (per sample its
    position x, y relative to F's origin [m] and its yaw relative to F [rad])."""
    import exudyn as exu
    from exudyn.itemInterface import NodeRigidBodyRxyz, ObjectRigidBody

    from exurail.mbs.curve import FrameLoads
    from exurail.mbs.wheelset import simulation_settings, state_time

    V = float(speed)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0, 0, 1.8, 0, 0, 0],
                                         initialVelocities=[V, 0, 0, 0, 0, yaw_rate]))
    mbs.AddObject(ObjectRigidBody(mass=mass, inertia=[*inertia, 0, 0, 0], nodeNumber=node))
    FrameLoads(mbs, [node], [(mass, *inertia, 0.0)], V, 0.0, design, (0.0, distance))
    rows = []

    def record(mbs_, t_state):
        rows.append((t_state, *mbs_.GetNodeOutput(node, exu.OutputVariableType.Coordinates)))

    def pre(mbs_, t):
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
    record(mbs, mbs.systemData.GetTime(exu.ConfigurationType.Current))
    a = np.array(rows)
    t = a[:, 0]
    s = V * t
    # the node's x is absolute (F's origin at s = V t): its position in F is x - V t
    num = np.column_stack([a[:, 1] - s, a[:, 2], a[:, 6]])
    # exact: P = (V t, 0) inertial, yaw rate constant; F's origin O(V t), heading theta(V t)
    o = design.position(s)
    th = design.heading(s)
    dx, dy = V * t - o[:, 0], -o[:, 1]
    xr = np.cos(th) * dx + np.sin(th) * dy
    yr = -np.sin(th) * dx + np.cos(th) * dy
    exact = np.column_stack([xr, yr, yaw_rate * t - th])
    return t, num, exact
