"""Critical-speed maps (exurail.scenarios.stability_map): the same numbers serially and in the
process executor (the Dask executor is tested with the sweep, tests/test_sweep_dask.py); the restrained
wheelset's map over conicity crosses its own critical speed at the model's conicity; a vehicle's
map over the primary yaw stiffness at the model's value gives the vehicle's linear V_c; bad
parameters are refused."""

from pathlib import Path

import numpy as np
import pytest

from exurail.errors import ExurailError
from exurail.methods.stability import critical_speed
from exurail.modelfile import load_model
from exurail.scenarios.executors import make_executor
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.stability_map import critical_speed_map

ROOT = Path(__file__).resolve().parents[1]
SETS = ["conicity=0.15", "contact_angle_rad=0", "ky_Npm=5e5", "kpsi_Nmprad=2e6",
        "axle_load_N=92000"]


@pytest.fixture(scope="module")
def restrained():
    m = load_model(ROOT / "models" / "restrained_wheelset").set(SETS)
    return m, build_method("conicity", build_track(m, "new"), m)


def _same(a, b):
    assert a["values"] == b["values"] and a["speeds_mps"] == b["speeds_mps"]
    assert a["linear_mps"] == b["linear_mps"] and a["frequency_Hz"] == b["frequency_Hz"]
    assert np.array_equal(np.array(a["damping_ratio"]), np.array(b["damping_ratio"]))


def test_process_and_serial_maps_agree(restrained):
    m, meth = restrained
    vals, speeds = [0.05, 0.15, 0.3], np.linspace(5, 100, 12)
    serial = critical_speed_map(m, meth, "conicity", vals, speeds, progress=False)
    with make_executor("process", 2) as ex:
        proc = critical_speed_map(m, meth, "conicity", vals, speeds, executor=ex,
                                  progress=False)
    _same(serial, proc)
    from exurail.scenarios.stability import linear_of_model
    own = critical_speed(linear_of_model(m, meth))
    assert serial["linear_mps"][1] == pytest.approx(own.speed, rel=1e-9)
    # higher conicity, lower critical speed (V_c ~ lambda^-1/2 in the large-creep limit)
    assert serial["linear_mps"][0] > serial["linear_mps"][1] > serial["linear_mps"][2]


def test_vehicle_map_over_primary_yaw_stiffness():
    from exurail.scenarios.modes import vehicle_linear_critical_speed
    m = load_model(ROOT / "models" / "manchester_vehicle")
    meth = build_method("lut", build_track(m, "new"), m)
    k = m.vehicle.primary.yaw_stiffness_Nmprad()
    doc = critical_speed_map(m, meth, "primary_yaw_stiffness_Nmprad", [0.25 * k, k],
                             [40.0, 80.0], progress=False)
    cs, _ = vehicle_linear_critical_speed(m, meth)
    assert doc["linear_mps"][1] == pytest.approx(cs.speed, rel=1e-6)
    assert doc["linear_mps"][0] < doc["linear_mps"][1]      # a softer primary yaw: lower V_c
    with pytest.raises(ExurailError, match="not a parameter of a wheelset"):
        lm = load_model(ROOT / "models" / "restrained_wheelset").set(SETS)
        critical_speed_map(lm, None, "primary_yaw_stiffness_Nmprad", [1e6], [10.0])
    with pytest.raises(ExurailError, match="unknown"):
        critical_speed_map(m, meth, "kx", [1e6], [10.0])


def test_map_options_refused_before_the_executor_starts(capsys, monkeypatch):
    """--map-speeds with N < 2, N not whole or LOW > HIGH, and an unknown --map key, are refused
    with a clear message; options the map ignores are named (review 2026-12-16)."""
    import exurail.cli.critical_speed as cs
    from exurail.cli.parser import main

    def no_executor(*a, **k):
        raise AssertionError("the executor must not start")
    monkeypatch.setattr("exurail.scenarios.executors.make_executor", no_executor)
    base = ["critical-speed", "--method", "conicity", "--map", "conicity"]
    for bad, word in ((["5", "120", "1"], "N = 1"), (["5", "120", "2.5"], "N = 2.5"),
                      (["120", "5", "10"], "LOW = 120")):
        with pytest.raises(ExurailError, match=word):
            cs._check_map_speeds(tuple(float(v) for v in bad))
        rc = main(base + ["--map-speeds", *bad])
        assert rc != 0 and word in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["critical-speed", "--method", "conicity", "--map", "conicty"])
    assert "invalid choice" in capsys.readouterr().err
    monkeypatch.undo()
    main(base + ["--map-speeds", "5", "120", "3", "--tolerance", "1", "--linear-only", "--quiet"])
    assert "ignored (the map is linear): --linear-only, --tolerance" in capsys.readouterr().err


def test_vehicle_map_and_root_locus_follow_the_eigenvalue_of_linear_mps():
    """The review of 2026-12-16: the map's damping ratio and the root locus followed the
    hunting candidates while linear_mps follows the least damped of all modes. Worn S1002 with
    the Polach 2005 wet slope: a car-body upper sway crosses at 19.67 m/s, the hunting modes at
    35.2 m/s. The map's damping ratio of the model's own value changes sign at its linear_mps
    (red on the old code: still positive at 25 and 30 m/s), and the hunting crossing is given
    apart."""
    from dataclasses import replace

    from exurail.methods.stability import root_locus
    from exurail.scenarios.modes import vehicle_contact_model
    from exurail.scenarios.stability_map import map_case
    from exurail.scenarios.vehicle_stability import polach_creep_scales
    from exurail.vehicle.modes import linear_vehicle
    m = load_model(ROOT / "models" / "manchester_vehicle").set(["polach=wet"])
    meth = build_method("lut", build_track(m, "worn"), m)
    lm = vehicle_contact_model(m, meth, 0.003)
    lm = replace(lm, **{c: getattr(lm, c) * f for c, f in polach_creep_scales(m).items()})
    speeds = [10.0, 15.0, 19.0, 21.0, 25.0, 30.0]
    out = map_case({"parameter": "primary_yaw_stiffness_Nmprad", "speeds_mps": speeds,
                    "value": m.vehicle.primary.yaw_stiffness_Nmprad(), "contact": lm,
                    "vehicle": m.vehicle})
    assert out["linear_mps"] == pytest.approx(19.67, abs=0.05)
    assert out["hunting_mps"] == pytest.approx(35.2, abs=0.1)
    z = np.array(out["damping_ratio"])
    assert np.all(z[:3] > 0) and np.all(z[3:] < 0), z
    lv = linear_vehicle(m.vehicle, lm)
    rl = root_locus(lv, speeds)
    assert np.allclose(rl["damping_ratio"], z, rtol=0, atol=1e-12)
