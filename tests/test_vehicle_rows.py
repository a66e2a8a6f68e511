"""What a vehicle run records per row (:func:`exurail.mbs.vehicle.simulate_vehicle`'s ``row``,
its per-wheelset output indices precomputed once, vprestep): every recorded column is, bit for
bit, the quantity its name says, read by name from the wheelsets' outputs and Exudyn's node
outputs at the run's last state (the last row is written after the last pre-step)."""

import numpy as np
import exudyn as exu

import exurail.mbs.vehicle as V
from exurail.methods.contact_forces import OUT_KEYS
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_last_row_is_each_columns_quantity(monkeypatch):
    model = load_model(ROOT / "models" / "manchester_vehicle").set(
        ["speed_mps=30", "distance_m=1.5"])
    track = build_track(model, "new")
    method = build_method("lut", track, model, {})
    systems = []
    real = V.pre_step_hooks

    def keep(mbs):
        systems.append(mbs)
        return real(mbs)
    monkeypatch.setattr(V, "pre_step_hooks", keep)
    r = V.simulate_vehicle(model, track, method, vehicle_irregularities(model), "new",
                           progress=False)
    assert r.status == "complete", r.message
    mbs, ws = systems[0], r.vehicle.wheelsets
    coords = exu.OutputVariableType.Coordinates
    node_b = r.vehicle.car_body.node
    qb = mbs.GetNodeOutput(node_b, coords)
    ab = mbs.GetNodeOutput(node_b, exu.OutputVariableType.Acceleration)
    K = {k: i for i, k in enumerate(OUT_KEYS)}
    want = {"t_s": model["distance_m"] / model["speed_mps"],
            "x_m": r.vehicle.car_body.x_m + float(qb[0]),
            "acc_y_cb_mps2": float(ab[1]), "acc_z_cb_mps2": float(ab[2]),
            "y_cb_m": float(qb[1]), "z_cb_m": float(qb[2])}
    for i, c in enumerate(ws, start=1):
        q, o = mbs.GetNodeOutput(c.node, coords), c.last
        want[f"y_{i}_m"], want[f"aoa_{i}_rad"] = float(q[1]), float(q[4])
        for s, side in (("L", "left"), ("R", "right")):
            want[f"Q_{i}{s}_N"] = float(o[K[f"force_Z_{side}"]])
            # the lateral force on the rail, positive outward: the left wheel's sign changed
            want[f"Y_{i}{s}_N"] = (-1.0 if s == "L" else 1.0) * float(o[K[f"force_Y_{side}"]])
            for key, fmt in V.RAW_SIDE:
                want[fmt.format(w=f"{i}{s}")] = float(o[K[f"{key}_{side}"]])
    cols = V.recorded_columns(len(ws))
    assert sorted(want) == sorted(cols)
    got = {c: float(r.data[c][-1]) for c in cols}
    bad = {c: (got[c], want[c]) for c in cols if not got[c] == want[c]}
    assert not bad, bad
    # the wheelsets' outputs differ between wheels and wheelsets (the check can see a swap)
    assert len({want[f"fy_{i}{s}_N"] for i in range(1, 5) for s in "LR"}) == 8
    assert np.isfinite(list(got.values())).all()
