"""The vehicle's main job (issue 11 items 5, 6): the contract command and its columns, the
assessment columns' signs on a case whose answer is known, the static wheel loads summing to the
vehicle's weight, the several-speed job's file names."""

import json
from pathlib import Path

import numpy as np

from exurail.cli import main
from exurail.modelfile import load_model
from exurail.scenarios.vehicle_run import job_speeds, run_vehicle

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "manchester_vehicle"

#: issue 11: total mass 32 000 + 2 x 2 615 + 4 x 1 813 kg (MODEL.md §16)
MASS_KG = 32000.0 + 2 * 2615.0 + 4 * 1813.0
G = 9.81


def _contract_columns():
    """The columns issue 11's interface names, in its order (t_s, x_m, then wheelsets 1-4)."""
    cols = ["t_s", "x_m"]
    for i in range(1, 5):
        cols += [f"y_{i}_m", f"aoa_{i}_rad", f"Q_{i}L_N", f"Q_{i}R_N", f"Y_{i}L_N", f"Y_{i}R_N",
                 f"YQ_{i}L", f"YQ_{i}R", f"SumY_{i}_N", f"Tgamma_{i}L_N", f"Tgamma_{i}R_N"]
    return cols


def test_contract_command_writes_the_columns_and_the_summary(tmp_path):
    """The interface of issue 11 as written (200 m at 30 m/s, LUT, new wheels) with lateral and
    vertical irregularities (the model's default)."""
    out = tmp_path / "o"
    assert main(["run", str(MODEL), "--method", "lut", "--profile", "new", "--set",
                 "speed_mps=30", "--set", "distance_m=200", "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.glob("*.csv")) == ["new_lut.csv"]   # one speed: no suffix
    head = (out / "new_lut.csv").read_text().splitlines()[0].split(",")
    want = _contract_columns()
    assert [c for c in head if c in want] == want          # all of them, in the contract's order
    assert {"acc_y_cb_mps2", "acc_z_cb_mps2", "nadal_1L", "dQQ0_1R"} <= set(head)
    a = np.genfromtxt(out / "new_lut.csv", delimiter=",", names=True)
    assert np.allclose(a["SumY_1_N"], a["Y_1L_N"] - a["Y_1R_N"])
    assert np.allclose(a["YQ_2R"], a["Y_2R_N"] / a["Q_2R_N"])
    assert np.all(a["Tgamma_3L_N"] >= 0)
    # the irregularities move the wheels and the car body (level and cross level: Q and acc_z)
    assert np.std(a["Q_1L_N"]) > 500.0 and np.std(a["acc_z_cb_mps2"]) > 0.01
    # the car body's accelerations are the second derivatives of its displacements (the car
    # body's motion is mostly below about 6 Hz; np.gradient twice spans 2 samples of ~0.01 s,
    # its gain (sin x / x)^2, x = 2 pi f 2 dt / 2, is above 0.95 up to 6 Hz, so 10 %)
    t = a["t_s"]
    for c in ("y", "z"):
        acc, num = a[f"acc_{c}_cb_mps2"][5:-5], np.gradient(np.gradient(a[f"{c}_cb_m"], t), t)[5:-5]
        assert np.corrcoef(acc, num)[0, 1] > 0.95, c
        assert abs(np.std(num) / np.std(acc) - 1) < 0.1, c
    s = json.loads((out / "summary.json").read_text())
    run = s["runs"][0]
    assert run["status"] == "complete" and run["speed_mps"] == 30.0
    assert run["real_time_factor"] > 0 and run["csv"] == "new_lut.csv"
    assert s["values"]["vertical_irregularities"] == "spectrum"
    e = run["en14363"]["wheelset_1"]
    for k in ("YQ_1L", "YQ_1R", "SumY_1_N"):
        assert 199.0 < e[k]["section_length_m"] <= 200.0 + 1e-9
        assert e[k]["n_sliding_means"] < 700 and "maximum" in e[k]["statistic"]
    assert e["SumY_1_N"]["prudhomme_limit_N"] == 10e3 + 2 * MASS_KG * G / 8 / 3
    for f in ("new_wheelsets.png", "new_leading.png", "new_car_body.png", "summary.md"):
        assert (out / f).stat().st_size > 0
    assert "Y/Q_1L" in (out / "summary.md").read_text()


def test_sum_y_sign_on_a_displaced_wheelset(tmp_path):
    """Every wheelset displaced 5 mm to the left (+Y) on ideal track, friction nearly off: the
    left wheel runs on its steeper contact angles (with new S1002 a second point on the flange
    root), the normal forces push the wheelset back to the right, so it pushes the track to the
    left: ΣY > 0. Without creep forces each wheel's Y is the lateral force the z/roll constraint
    applies through its contact points, ``-sum_i N_i (n_iz dz/dy' + m_i droll/dy')`` with the
    table's slopes at y' and each point's normal, lever ``m_i = (u_i x n_i)_x`` and normal force
    (the creep forces, at most μ N, bound the difference). (In this two-point band the normals'
    own lateral components, ``(Q - N2 cos δ2) tan δ + N2 sin δ2``, differ from it by 2.2 kN on
    the left wheel: the table's quasi-elastic z and roll are those of the nominal 8.9 kN.)
    Mirrored (-5 mm): ΣY < 0, the same magnitude."""
    from exurail.scenarios.run import build_method, build_track
    mu = 0.01
    base = load_model(MODEL).set(["irregularities=none", "distance_m=0.3", f"friction={mu}",
                                  "speed_mps=30"])
    meth = build_method("lut", build_track(base, "new"), base)
    got = {}
    for y0 in (0.005, -0.005):
        r = run_vehicle(base.set([f"y0_m={y0}"]), ["lut"], ["new"], tmp_path / f"y{y0}",
                        progress=False)[0]
        assert r.status == "complete", r.message
        d = {k: v[0] for k, v in r.data.items()}             # t = 0: the displaced state
        got[y0] = d["SumY_1_N"]
        g = {k: float(np.asarray(v).ravel()[0]) for k, v in meth.geometry(d["y_1_m"]).items()}
        pred = {}
        for s, side, sgn in (("L", "left", 1.0), ("R", "right", -1.0)):
            w = f"1{s}"
            q = d[f"Q_{w}_N"]
            # the table's points of the wheel (primary, second) by their angles
            pts = [(g[f"delta_{side}_rad"], g[f"cy_{side}_m"], g[f"cz_{side}_m"])]
            if g[f"has2_{side}"] > 0.5:
                pts.append((g[f"delta2_{side}_rad"], g[f"cy2_{side}_m"], g[f"cz2_{side}_m"]))
            y_rail = 0.0                      # on the rail, positive outward: -sgn (on the wheel)
            for n, dl in ((d[f"N_{w}_N"], d[f"delta_{w}_rad"]),
                          (d[f"N2_{w}_N"], d[f"delta2_{w}_rad"])):
                if n == 0.0:
                    continue
                dt, cy, cz = min(pts, key=lambda p: abs(p[0] - dl))
                assert abs(dt - dl) < 1e-9
                nz, ny = np.cos(dl), -sgn * np.sin(dl)
                lever = cy * nz - cz * ny
                y_rail += sgn * n * (nz * g["dz_dy"] + lever * g["droll_dy"])
            pred[s] = y_rail
            assert abs(d[f"Y_{w}_N"] - pred[s]) <= 1.5 * mu * q
        tol = 1.5 * mu * (d["Q_1L_N"] + d["Q_1R_N"])
        assert abs(got[y0] - (pred["L"] - pred["R"])) <= tol
        assert abs(got[y0]) > 3 * tol                        # the sign is no accident
    assert got[0.005] > 0 and got[-0.005] < 0
    assert abs(got[0.005] + got[-0.005]) < 0.01 * abs(got[0.005])


def test_static_wheel_loads_sum_to_the_weight_with_every_method(tmp_path):
    """No irregularities: in every sample the 8 wheels' Q sum to M g within 0.5 %, each method."""
    m = load_model(MODEL).set(["irregularities=none", "distance_m=2", "output_step_s=0.03"])
    res = run_vehicle(m, ["lut", "expfit", "conicity", "reference"], ["new"], tmp_path,
                      progress=False)
    for r in res:
        assert r.status == "complete", (r.method, r.message)
        q = sum(r.data[f"Q_{i}{s}_N"] for i in range(1, 5) for s in "LR")
        assert np.abs(q / (MASS_KG * G) - 1).max() < 0.005, r.method


def test_two_speeds_file_names_and_summary(tmp_path):
    """The model's main job runs 30 and 48 m/s (``speeds_mps``), the files named by speed;
    --set speed_mps=V runs V alone."""
    m = load_model(MODEL)
    assert job_speeds(m) == [30.0, 48.0]
    assert job_speeds(m.set(["speed_mps=20"]), speed_given=True) == [20.0]
    out = tmp_path / "s"
    assert main(["run", str(MODEL), "--method", "conicity", "--profile", "worn", "--set",
                 "distance_m=3", "--out", str(out), "--quiet"]) == 0
    assert sorted(p.name for p in out.glob("*.csv")) == ["worn_conicity_30mps.csv",
                                                         "worn_conicity_48mps.csv"]
    s = json.loads((out / "summary.json").read_text())
    assert [r["speed_mps"] for r in s["runs"]] == [30.0, 48.0]
    assert s["speeds_mps"] == [30.0, 48.0]
    t30 = np.genfromtxt(out / "worn_conicity_30mps.csv", delimiter=",", names=True)
    t48 = np.genfromtxt(out / "worn_conicity_48mps.csv", delimiter=",", names=True)
    assert abs(t30["t_s"][-1] - 3 / 30) < 1e-9 and abs(t48["t_s"][-1] - 3 / 48) < 1e-9
    assert (out / "worn_30mps_leading.png").exists() and (out / "worn_48mps_car_body.png").exists()
