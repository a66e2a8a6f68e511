"""Contact mechanics wiring: input errors, lift-off, the method contract, the rig, the
vectorised many-wheelset kernel."""

import json

import numpy as np
import pytest

from exurail.cli import main
from exurail.methods.contact_forces import N_OUT, many_wheelsets, material_vector
from exurail.mechanics.creepage import creepages
from exurail.errors import InputError, LiftOffError, TableRangeError
from exurail.mechanics.hertz import hertz_ellipse
from exurail.mechanics.kalker import kalker_coefficients
from exurail.methods.constrained import GEOMETRY_KEYS
from exurail.methods import make_method
from exurail.mechanics.normal_force import normal_forces
from exurail.mechanics.polach import polach
from exurail.rigs.contact import rig_forces


@pytest.fixture(scope="module")
def methods(track):
    return {name: make_method(name, track) for name in ("lut", "expfit", "conicity")}


def test_nan_is_refused_with_the_argument_name():
    with pytest.raises(InputError, match="'curvature_y'"):
        hertz_ellipse(1e4, 2.0, float("nan"))
    with pytest.raises(InputError, match="'spin'"):
        polach(0.0, 0.0, float("nan"), 1e4, 0.005, 0.004)
    with pytest.raises(InputError, match="semi-axes"):
        kalker_coefficients(float("nan"), 0.004)
    with pytest.raises(InputError, match="'normal'"):
        creepages((5, 0, 0), (0, 10, 0), (0, 0.75, -0.46), (0, float("nan"), 1), 5.0)


def test_lift_off_is_reported_not_nan():
    with pytest.raises(LiftOffError, match="lifts off"):
        hertz_ellipse(-10.0, 2.0, 3.0)
    with pytest.raises(LiftOffError, match="lifts off"):
        polach(1e-3, 0.0, 0.0, 0.0, 0.005, 0.004)
    with pytest.raises(LiftOffError, match="right wheel lifts off"):
        normal_forces((0, 0, 1), (0, 0, 1), (0, 0.75, -0.46), (0, -0.75, -0.46), (0, 0, -1e4),
                      external_moment_x=-2e4)


def test_method_contract(methods):
    y = np.linspace(-0.004, 0.004, 9)
    for name, m in methods.items():
        g = m.geometry(y, 0.001)
        assert set(GEOMETRY_KEYS) <= set(g)
        assert all(np.all(np.isfinite(v)) for v in g.values()), name
        # left-right mirror symmetry of every method on the symmetric set-up
        g0 = m.geometry(y, 0.0)
        assert np.allclose(g0["r_left_m"], g0["r_right_m"][::-1], atol=1e-9), name
        assert np.allclose(g0["roll_rad"], -g0["roll_rad"][::-1], atol=1e-10), name


def test_methods_agree_on_the_conicity_at_3mm(methods):
    """The LUT's and the conicity method's delta_r have about the same equivalent conicity at
    3 mm (S1002/60E1 has a contact jump at 0.2 mm, so they differ point by point near the
    centre)."""
    from exurail.geometry.conicity import equivalent_conicity
    y = np.linspace(-0.006, 0.006, 1201)
    lam = {n: equivalent_conicity(y, m.geometry(y)["dr_m"], 0.003, "harmonic")
           for n, m in methods.items()}
    assert lam["conicity"] == pytest.approx(lam["lut"], rel=0.05)
    # the exponential fit's conicity, on both profiles and at 1 ... 5 mm against EN 15302's
    # tolerance: validation/expfit_en15302


def test_range_errors_name_the_position(methods):
    with pytest.raises(TableRangeError, match="y' = 16.000 mm"):
        methods["lut"].geometry(0.016)
    with pytest.raises(TableRangeError, match="outside"):
        methods["conicity"].geometry(0.0, 0.04)
    with pytest.raises(InputError, match="NaN"):
        methods["expfit"].geometry(float("nan"))


def test_conicity_method_uses_exurails_own_figures(methods, track):
    from exurail.geometry.conicity import conicity_of_track
    lam, _ = conicity_of_track(track, 0.003)
    assert methods["conicity"].conicity == pytest.approx(lam)
    m2 = make_method("conicity", track, conicity=0.2, contact_angle=0.05)
    assert m2.conicity == 0.2 and m2.contact_angle == 0.05


def test_rig_saturates_and_opposes_yaw(methods):
    r = rig_forces(methods["lut"], 0.0, 0.01, speed=5.0, wheel_load=40e3)
    # a yaw of 10 mrad gives lateral creepage about -0.01: forces push back, near mu N
    assert r["left"]["creep_y"] == pytest.approx(-0.01, rel=0.02)
    assert r["left"]["fy_N"] > 0 and r["right"]["fy_N"] > 0
    total = np.hypot(r["left"]["fx_N"], r["left"]["fy_N"])
    assert total <= 0.4 * r["left"]["normal_force_N"] * (1 + 1e-9)


def test_rig_lift_off_and_range(methods):
    with pytest.raises(LiftOffError):
        rig_forces(methods["lut"], 0.0, 0.0, wheel_load=-5.0)
    with pytest.raises(TableRangeError, match="outside"):
        rig_forces(methods["lut"], 0.02, 0.0)


def test_many_wheelsets_equals_single_calls(methods):
    m = methods["lut"]
    mat = material_vector()
    states = np.array([[y, 0.0, 0.01, 0.0, 0.01, 1e-3, 0.0, 10.9, 5.0, -17.8e3, 0.0]
                       for y in np.linspace(-0.005, 0.005, 16)])
    prev = np.zeros((16, 4))
    out = np.zeros((16, N_OUT))
    st = np.zeros(16, dtype=np.int64)
    many_wheelsets(m.kind, m.table, m.params, mat, states, prev, out, st)
    assert np.all(st == 0)
    single = np.zeros((1, N_OUT))
    many_wheelsets(m.kind, m.table, m.params, mat, states[5:6], prev[5:6], single, st[:1])
    assert np.allclose(single[0], out[5])


def test_rig_command_json(capsys):
    rc = main(["rig", "--method", "conicity", "--y", "0.002", "--yaw", "0.0", "--speed", "5",
               "--spin-rate", "10.87", "--wheel-load", "40000", "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    keys = {"contact_angle_rad", "normal_force_N", "fx_N", "fy_N", "creep_x", "creep_y",
            "spin_1pm", "a_m", "b_m"}
    assert keys <= set(res["left"]) and keys <= set(res["right"])
    assert res["left"]["normal_force_N"] + res["right"]["normal_force_N"] > 80000 * 0.99


def test_rig_command_bad_input(capsys):
    rc = main(["rig", "--y", "0.05", "--yaw", "0", "--speed", "5", "--spin-rate", "10",
               "--wheel-load", "4e4"])
    err = capsys.readouterr().err
    assert rc != 0 and "outside" in err and "Traceback" not in err
