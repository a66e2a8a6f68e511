"""Validation: S1002 and 60E1 against their published figures and the Manchester benchmark's
profile files."""

import numpy as np
import pytest

from exurail.geometry.readers import read_profile
from exurail.geometry.profiles import s1002, s1002_function_mm, s1002_shape_figures
from exurail.geometry.placement import WheelsetTrack


def test_s1002_shape_figures():
    """Nominal S1002: flange height 28 mm, flange thickness 32.5 mm, qR 10.8 mm."""
    f = s1002_shape_figures(s1002())
    assert f["flange_height_m"] == pytest.approx(0.028, abs=1e-6)
    assert f["flange_thickness_m"] == pytest.approx(0.0325, abs=1e-5)
    assert f["qr_m"] == pytest.approx(0.0108, abs=5e-5)


def test_simpack_s1002_file_matches_analytic(data_dir):
    w = read_profile(data_dir / "MBench_S1002_v3.prw", "wheel")
    assert w.y[0] < -0.069 and w.y[-1] == pytest.approx(0.060)
    dev = np.abs(w.z - s1002_function_mm(w.y * 1e3) * 1e-3)
    assert dev.max() < 1e-8  # 1e-5 mm


def test_simpack_rail_file_matches_60e1_inclined(data_dir, track):
    """The canted .prr rail, placed with inclination 0, lies on the analytic 60E1 at 1/40."""
    prr = read_profile(data_dir / "MBench_UIC60_v3.prr", "rail")
    t2 = WheelsetTrack(rail_left=prr, inclination=0.0)
    q = np.linspace(0.720, 0.785, 400)
    m = (q > track.left.q_lo) & (q < track.left.q_hi) & (q > t2.left.q_lo) & (q < t2.left.q_hi)
    assert m.sum() > 300
    assert np.max(np.abs(track.left.rail_z(q[m]) - t2.left.rail_z(q[m]))) < 5e-5


def test_inclined_rail_placement(track):
    """Gauge 1435 mm measured 14 mm below the inclined top: crown centre 753.035 mm from the
    track centre."""
    crown_q, _ = track.left.rail_to_side(0.0, 0.0)
    assert crown_q == pytest.approx(0.753035, abs=2e-6)
