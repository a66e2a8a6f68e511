"""The car body's lateral offset relative to the bogie frames at secondary height in a canted
arc (issue 12: the suspension under cant), from a vehicle run with the co-rotating or the
Cartesian suspension, and its quasi-static hand estimate (README.md beside this file)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
VEHICLE = ROOT / "models" / "manchester_vehicle"


def offsets_run(settings, corotating, method="lut"):
    """A vehicle run (``simulate_vehicle``) recording per output step, for each bogie, the
    lateral displacement of the car body's point at secondary height above the bogie centre
    relative to the frame's point there, in the frame's axes [m] (positive to the left), and
    the frames' and wheelsets' roll angles (Exudyn's, in F) [rad].

    Returns ``(model, data, rec)``: the run CSV's columns and ``rec`` with ``t_s``,
    ``u_front_m``, ``u_rear_m``, ``roll_f_front``, ``roll_f_rear``, ``roll_cb``,
    ``roll_ws_1 ... 4`` over time."""
    import exudyn as exu
    from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

    import exurail.mbs.vehicle as V
    from exurail.mbs.contact import pre_step_hooks
    from exurail.mbs.suspension import initial_pose
    from exurail.mbs.wheelset import state_time
    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track
    from exurail.scenarios.vehicle_run import vehicle_irregularities

    m = load_model(VEHICLE).set(settings)
    track = build_track(m, "new")
    meth = build_method(method, track, m, {})
    irr = vehicle_irregularities(m)
    rows = []
    orig = V.create_vehicle
    C = exu.OutputVariableType.Coordinates
    REF = exu.ConfigurationType.Reference

    def pose(mbs_, n):
        q = (np.asarray(mbs_.GetNodeOutput(n, C, REF), dtype=float)
             + np.asarray(mbs_.GetNodeOutput(n, C), dtype=float))
        return q[:3], np.asarray(RotXYZ2RotationMatrix(q[3:6])), q

    def create(mbs, *a, **k):
        k["corotating_suspension"] = corotating
        veh = orig(mbs, *a, **k)
        v = veh.vehicle
        state = {"next": 0.0}
        z_sec = v.secondary.height_m
        # the secondary's point above each bogie centre: local coordinates in the car body and
        # in the frame at the design position (both bodies level, the frame under the point)
        pc0, Ac0 = initial_pose(mbs, veh.car_body.node)
        locs = []
        for f in veh.frames:
            pf0, Af0 = initial_pose(mbs, f.node)
            pt = np.array([pf0[0], pf0[1], pf0[2] - f.cog_height_m + z_sec])
            locs.append((f.node, Af0.T @ (pt - pf0), Ac0.T @ (pt - pc0)))

        def hook(mbs_, t):
            ts = state_time(mbs_)
            if ts + 1e-12 < state["next"]:
                return True
            state["next"] += m["output_step_s"]
            pc, Ac, qc = pose(mbs_, veh.car_body.node)
            row = [ts]
            rolls = []
            for n, lf, lc in locs:
                pf, Af, qf = pose(mbs_, n)
                d = Af.T @ ((pc + Ac @ lc) - (pf + Af @ lf))
                row.append(d[1])
                rolls.append(qf[3])
            row += rolls + [qc[3]]
            for w in veh.wheelsets:
                row.append(pose(mbs_, w.node)[2][3] - math.pi / 2)
            rows.append(row)
            return True
        pre_step_hooks(mbs).hooks.append(hook)
        return veh

    V.create_vehicle = create
    try:
        r = V.simulate_vehicle(m, track, meth, irr, "new", progress=False)
    finally:
        V.create_vehicle = orig
    assert r.status == "complete", r.message
    a = np.array(rows)
    names = ["u_front_m", "u_rear_m", "roll_f_front", "roll_f_rear", "roll_cb"] + [
        f"roll_ws_{i}" for i in range(1, 5)]
    rec = {"t_s": a[:, 0]}
    for j, nm in enumerate(names):
        rec[nm] = np.interp(r.data["t_s"], a[:, 0], a[:, j + 1])
    return m, r.data, rec


def hand_offset(m, phi_f=None):
    """The quasi-static lateral offset of the car body relative to the bogie frames at
    secondary height in the arc [m] (positive to the left; a left curve: outwards is negative):
    the in-plane load on the car body along the frames' lateral axes, ``F = M_c (V^2 kappa
    cos(phi_f) - g sin(phi_f))``, carried by the four side springs' lateral stiffness,
    ``u = -F / (4 k_y)`` (no bump stop contact: the caller asserts |u| below its clearance).

    ``phi_f``: the frames' roll towards the inside of the curve [rad] (their roll relative to
    the level frame F, sign turned); None: the cant's ``asin(h / 1.5)`` (frames rolled with the
    track plane exactly)."""
    v = m.vehicle
    R, h, V = float(m["curve_radius_m"]), float(m["cant_m"]), float(m["speed_mps"])
    if phi_f is None:
        phi_f = math.asin(h / 1.5)
    F = v.car_body.mass_kg * (V * V / R * math.cos(phi_f) - 9.81 * math.sin(phi_f))
    return -F / (4.0 * v.secondary.stiffness_y_Npm)
