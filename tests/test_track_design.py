"""Track design as data (issue 12, deliverable 1): layouts against hand values, the model keys,
the track files, and bad input refused naming the key."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.special import fresnel

from exurail.errors import InputError, ModelFileError
from exurail.modelfile import load_model
from exurail.track.design import Segment, TrackDesign, design_from_model

ROOT = Path(__file__).resolve().parents[1]


def test_clothoid_heading_position_and_arc():
    R, L, arc, t0 = 300.0, 50.0, 200.0, 50.0
    d = TrackDesign.standard(R, 0.12, t0, L, arc)
    # end of the clothoid: heading L / (2 R); arc: + arc / R; both transitions: L / R + arc / R
    th = d.heading([t0 + L, t0 + L + arc, t0 + 2 * L + arc, 1000.0])
    assert th[0] == pytest.approx(L / (2 * R), rel=1e-12)
    assert th[1] == pytest.approx(L / (2 * R) + arc / R, rel=1e-12)
    assert th[2] == pytest.approx(L / R + arc / R, rel=1e-12)
    assert th[3] == pytest.approx(th[2], rel=1e-12)            # tangent to the end
    # clothoid end position from the Fresnel integrals: x = a C(s/a), y = a S(s/a) (scipy's
    # normalisation: a = sqrt(pi R L))
    a = math.sqrt(math.pi * R * L)
    S, C = fresnel(L / a)
    p = d.position([t0 + L])[0]
    assert p[0] == pytest.approx(t0 + a * C, abs=1e-9)
    assert p[1] == pytest.approx(a * S, abs=1e-9)
    assert p[1] == pytest.approx(L ** 2 / (6 * R), rel=2e-3)  # the classical approximation
    # on the arc: the centre of the circle is at distance R from every point
    centre = p + R * np.array([-math.sin(th[0]), math.cos(th[0])])
    for s in (t0 + L + 10.0, t0 + L + 100.0, t0 + L + arc):
        assert np.linalg.norm(d.position([s])[0] - centre) == pytest.approx(R, abs=1e-8)
    # behind the start: tangent along X
    assert np.allclose(d.position([-25.0])[0], [-25.0, 0.0])
    assert d.curvature([-100.0])[0] == 0.0 and d.cant([-100.0])[0] == 0.0


def test_curvature_cant_ramps_and_rates():
    R, h, L = 300.0, 0.12, 50.0
    for shape in ("clothoid", "cubic"):
        d = TrackDesign.standard(R, h, 50.0, L, 200.0, shape=shape)
        s = np.array([50.0, 62.5, 75.0, 100.0, 200.0, 300.0, 325.0, 350.0, 400.0])
        xi = np.array([0, 0.25, 0.5, 1, 1, 1, 0.5, 0, 0])
        b = xi if shape == "clothoid" else 3 * xi ** 2 - 2 * xi ** 3
        assert np.allclose(d.curvature(s), b / R, atol=1e-15)
        # cant ramped with kappa; a left curve raises the right rail: left-over-right < 0
        assert np.allclose(d.cant(s), -b * h, atol=1e-15)
        assert np.allclose(d.cant_angle(s), -np.arcsin(b * h / 1.5), atol=1e-15)
        # rates against central differences inside the transition
        for si in (55.0, 70.0, 90.0, 310.0):
            e = 1e-4
            assert d.curvature_rate([si])[0] == pytest.approx(
                float(d.curvature([si + e])[0] - d.curvature([si - e])[0]) / (2 * e), rel=1e-6)
            assert d.cant_rate([si])[0] == pytest.approx(
                float(d.cant_angle([si + e])[0] - d.cant_angle([si - e])[0]) / (2 * e),
                rel=1e-6)
    # the cubic heading at the end of its transition is also L / (2 R) (mean of 3x^2 - 2x^3)
    d = TrackDesign.standard(R, h, 50.0, L, 200.0, shape="cubic")
    assert d.heading([100.0])[0] == pytest.approx(L / (2 * R), rel=1e-12)
    assert d.heading([75.0])[0] == pytest.approx(L / R * (0.5 ** 3 - 0.5 ** 4 / 2), rel=1e-12)


def test_signs_right_curve_and_uncompensated_acceleration():
    d = TrackDesign.standard(-1200.0, 0.15, 50.0, 50.0, 200.0)
    assert d.curvature([200.0])[0] == pytest.approx(-1 / 1200.0)
    assert d.cant_angle([200.0])[0] == pytest.approx(math.asin(0.1))    # the left rail up
    assert d.heading([400.0])[0] < 0 and d.position([400.0])[0][1] < 0
    a = d.uncompensated_acceleration([200.0], 48.0)[0]
    # V^2/R cos - g sin, outwards (to the right): -(1.92 cos(0.1002) - 0.981)
    assert d.uncompensated_acceleration([200.0], 48.0)[0] == pytest.approx(
        -TrackDesign.standard(1200.0, 0.15, 50.0, 50.0, 200.0).uncompensated_acceleration(
            [200.0], 48.0)[0], rel=1e-12)
    assert a == pytest.approx(-(48.0 ** 2 / 1200 * math.cos(math.asin(0.1)) - 0.981), rel=1e-12)


def test_tangent_design_and_kernel_arrays():
    d = TrackDesign.standard(math.inf)
    assert d.is_tangent and d.curvature([1e4])[0] == 0.0
    s0, ds, k, phi = TrackDesign.standard(300.0, 0.1, 10.0, 20.0, 5.0).arrays(-30.0, 100.0, 0.1)
    assert s0 <= -30.0 and s0 + ds * (k.size - 1) >= 100.0
    assert k.flags.c_contiguous and np.max(k) == pytest.approx(1 / 300.0)


@pytest.mark.parametrize("setting, key", [
    ("curve_radius_m=0", "curve_radius_m"),
    ("cant_m=0.25", "cant_m"),
    ("cant_m=-0.21", "cant_m"),
    ("tangent_m=-5", "tangent_m"),
    ("curve_radius_m=20", "curve_radius_m"),
    ("transition_shape=spiral", "transition_shape"),
])
def test_bad_layout_refused_naming_the_key(setting, key):
    with pytest.raises(ModelFileError, match=key):
        load_model().set([setting, "curve_radius_m=1200"] if "radius" not in setting
                         else [setting])


def test_curve_must_have_transitions_and_start_on_tangent():
    with pytest.raises(ModelFileError, match="transition_m"):
        load_model().set(["curve_radius_m=1200", "transition_m=0"])
    with pytest.raises(ModelFileError, match="cant_m"):
        load_model().set(["cant_m=0.1"])                     # cant on tangent track
    m = load_model().set(["curve_radius_m=1200", "tangent_m=20", "transition_m=40",
                          "distance_m=50"])
    with pytest.raises(InputError, match="transition_m"):    # longer than the track
        design_from_model(m, distance=50.0)
    with pytest.raises(InputError, match="x0_m"):            # starting inside the curve
        design_from_model(m, distance=100.0, start=30.0)
    design_from_model(m, distance=60.0)
    with pytest.raises(InputError, match="tangent"):
        TrackDesign([Segment("arc", 10.0, 1 / 300.0)])
    with pytest.raises(InputError, match="jump"):
        TrackDesign([Segment("tangent", 10.0), Segment("arc", 10.0, 1 / 300.0)])


def test_track_files_load_and_set_keys(tmp_path):
    files = sorted((ROOT / "models" / "tracks").glob("*.toml"))
    assert len(files) >= 4
    for f in files:
        top = tmp_path / f"{f.stem}.toml"
        top.write_text(f'[model]\nname = "t"\ninclude = ["{f.as_posix()}"]\n')
        m = load_model(top)
        d = design_from_model(m)
        assert not d.is_tangent and math.isfinite(float(m["curve_radius_m"]))
    m = load_model().set(["curve_radius_m=1200", "cant_m=0.00115", "tangent_m=20",
                          "transition_m=40", "arc_m=200", "distance_m=260"])
    d = design_from_model(m, distance=260.0)
    assert d.length == pytest.approx(300.0)
    assert float(load_model().set(["curve_radius_m=inf"])["curve_radius_m"]) == math.inf


def test_vehicle_on_curved_track_refusals():
    """The vehicle runs on curved track (issue 12) with the constraint methods and multiplier
    normal forces; eq. 9's balance normal forces on a curve are refused naming the key."""
    from exurail.mbs.vehicle import simulate_vehicle
    from exurail.scenarios.run import build_method, build_track
    from exurail.scenarios.vehicle_run import vehicle_irregularities
    m = load_model(ROOT / "models" / "manchester_vehicle").set(
        ["curve_radius_m=1200", "cant_m=0.15", "normal_forces=balance", "distance_m=100",
         "irregularities=none"])
    track = build_track(m, "new")
    meth = build_method("conicity", track, m, {})
    with pytest.raises(InputError, match="normal_forces"):
        simulate_vehicle(m, track, meth, vehicle_irregularities(m), "new", progress=False)


@pytest.mark.parametrize("path", sorted((ROOT / "models" / "tracks").glob("*.toml")),
                         ids=lambda p: p.name)
def test_every_track_file_loads(path, tmp_path):
    """Every layout under models/tracks/ loads, alone and through a model's include, into the
    model's keys as written and a layout whose arc has the file's radius and cant."""
    import os
    import tomllib
    keys = tomllib.loads(path.read_text())["curve"]
    (tmp_path / "model.toml").write_text(
        f'[model]\ninclude = ["{os.path.relpath(path, tmp_path)}"]\n')
    for m in (load_model(path), load_model(tmp_path)):
        for k, v in keys.items():
            # curve_radius_m is kept as written (it may be "inf")
            assert (float(m[k]) if isinstance(v, float) else m[k]) == v, k
        total = m["tangent_m"] + 2 * m["transition_m"] + m["arc_m"] + 10.0
        d = design_from_model(m, distance=total)
        mid = m["tangent_m"] + m["transition_m"] + 0.5 * m["arc_m"]
        assert d.curvature([mid])[0] == pytest.approx(1.0 / float(m["curve_radius_m"]), rel=1e-12)
        assert d.cant_angle([mid])[0] == pytest.approx(-math.asin(m["cant_m"] / 1.5), rel=1e-12)
    assert len(list((ROOT / "models" / "tracks").glob("*.toml"))) >= 4


def test_layout_refusal_names_the_set_origin():
    """A layout key given with --set is named as such in the refusal (not only model.toml)."""
    with pytest.raises(ModelFileError, match=r"^--set curve_radius_m \(model .*model\.toml\): "
                                             r"curve_radius_m = 0"):
        load_model().set(["curve_radius_m=0"])
    with pytest.raises(ModelFileError, match=r"^--set cant_m \(model .*\): cant_m = 0\.05 m on "
                                             r"tangent track"):
        load_model().set(["cant_m=0.05"])
    # an earlier --set is remembered by a later one
    with pytest.raises(ModelFileError, match=r"^--set cant_m, curve_radius_m "):
        load_model().set(["curve_radius_m=300"]).set(["cant_m=0.05", "curve_radius_m=inf"])
