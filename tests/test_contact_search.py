"""Offline contact search: its defining conditions, symmetry, the cone limit, tables."""

import numpy as np
import pytest

from exurail.geometry.contact_search import contact_search
from exurail.errors import SetupError, TableRangeError
from exurail.geometry.placement import WheelsetTrack
from exurail.geometry.tables import ContactTable


def _min_gaps(track, y, ga, roll, z, n=20001):
    """Minimum vertical gap of each wheel over its whole profile at the found position."""
    out = []
    for side, o, ph in ((track.left, y - ga / 2, roll), (track.right, -y - ga / 2, -roll)):
        s = np.linspace(side.wheel.y_min, side.wheel.y_max, n)
        eta, zeta = side.b + s, -(side.r0 + side.wheel.height(s))
        q = o + eta * np.cos(ph) - zeta * np.sin(ph)
        zw = z + eta * np.sin(ph) + zeta * np.cos(ph)
        m = (q > side.q_lo) & (q < side.q_hi)
        out.append(np.min(zw[m] - side.rail_z(q[m])))
    return out


@pytest.mark.parametrize("y,ga", [(0.0, 0.0), (0.003, 0.0), (0.0055, 0.002), (-0.004, -0.003),
                                  (0.0068, 0.0), (-0.009, 0.001)])
def test_zero_gap_no_penetration_on_both_wheels(track, y, ga):
    r = contact_search(track, np.array([y]), ga)
    gl, gr = _min_gaps(track, y, ga, r["roll_rad"][0], r["z_m"][0])
    assert abs(gl) < 2e-8 and abs(gr) < 2e-8


def test_left_right_symmetry(sweep):
    y, r = sweep
    assert np.allclose(r["r_left_m"], r["r_right_m"][::-1], atol=1e-9)
    assert np.allclose(r["delta_left_rad"], r["delta_right_rad"][::-1], atol=1e-7)
    assert np.allclose(r["roll_rad"], -r["roll_rad"][::-1], atol=1e-10)
    assert np.allclose(r["dr_m"], -r["dr_m"][::-1], atol=1e-9)


def test_gauge_irregularity_is_symmetric(track):
    """Widening the gauge acts on both sides alike: at y' = 0 the geometry stays symmetric."""
    r = contact_search(track, np.zeros(5), np.linspace(-0.004, 0.004, 5))
    assert np.allclose(r["r_left_m"], r["r_right_m"], atol=1e-9)
    assert np.allclose(r["roll_rad"], 0.0, atol=1e-10)


def test_contact_jumps_and_two_point_contact_are_found(sweep):
    y, r = sweep
    d = r["delta_left_rad"]
    flange = y[np.argmax(d > 1.0)]
    assert 0.005 < flange < 0.0075            # S1002 on 60E1 1/40: flange contact near 6.3 mm
    # flank contact: the contact angle is the S1002 flank angle (70 deg) plus the roll
    k = int(np.argmax(d))
    assert d[k] == pytest.approx(np.arctan(2.747477419) + r["roll_rad"][k], abs=2e-3)
    assert np.sum(r["two_point_left"] > 0) > 5
    # where two-point contact is flagged, the second point has a second, distinct radius
    m = r["two_point_left"] > 0
    assert np.all(np.abs(r["r2_left_m"][m] - r["r_left_m"][m]) > 1e-6)


def test_impossible_setups_are_refused():
    with pytest.raises(SetupError, match="too wide"):
        WheelsetTrack(gauge=1.50)
    with pytest.raises(SetupError, match="too narrow"):
        WheelsetTrack(gauge=1.40)
    with pytest.raises(SetupError, match="edge of a profile"):
        WheelsetTrack(gauge=1.60)


def test_table_build_save_load_and_range(track, tmp_path):
    tab = ContactTable.build(track, y_range=(-0.008, 0.008), ga_range=(-0.002, 0.002),
                             step_y=1e-4, step_ga=1e-3)
    p = tab.save(tmp_path / "t.npz")
    back = ContactTable.load(p)
    assert back.meta["input_hash"] == tab.meta["input_hash"]
    assert back.matches(track)
    v = back.interpolate(0.001, 0.0005)
    assert np.isfinite(v["r_left_m"])
    with pytest.raises(TableRangeError, match="outside the contact table's range"):
        back.interpolate(0.0095, 0.0)
    with pytest.raises(TableRangeError, match="gauge irregularity"):
        back.interpolate(0.0, 0.003)


def test_table_interpolation_matches_search_off_grid(track):
    tab = ContactTable.build(track, y_range=(-0.006, 0.006), ga_range=(-0.002, 0.002),
                             step_y=5e-5, step_ga=1e-3)
    rng = np.random.default_rng(0)
    yq, gq = rng.uniform(-0.004, 0.004, 300), rng.uniform(-0.002, 0.002, 300)
    ref = contact_search(track, yq, gq)
    it = tab.interpolate(yq, gq)
    err = np.abs(it["r_left_m"] - ref["r_left_m"])
    assert np.median(err) < 1e-6
    assert np.mean(err < 1e-5) > 0.9     # away from the jumps
