"""The LUT's z(y') and roll(y') are interpolated without overshoot (issue 8).

With central-difference node slopes the cubic Hermite interpolant dipped 22 um below its node
values just before new S1002's flange-root contact jump (dz/dy' from 0.4 to 12 within one
0.05 mm cell): a potential well that held the wheelset at y' = 6.23 mm while its yaw ran away
(10 of 20 seeded runs stopped there). Monotone (Fritsch-Butland) slopes keep every cell's values
within its two node values."""

import numpy as np
import pytest

from exurail.geometry.interpolation import hermite, hermite_monotone
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track


def _cells(fun, v, h, k=50):
    n = v.size
    lo = hi = 0.0
    for i in range(n - 1):
        a, b = min(v[i], v[i + 1]), max(v[i], v[i + 1])
        vals = np.array([fun(v, i, t, h, n)[0] for t in np.linspace(0.0, 1.0, k)])
        lo = min(lo, float(np.min(vals) - a))
        hi = max(hi, float(np.max(vals) - b))
    return lo, hi


def test_monotone_hermite_has_no_overshoot_at_a_kink():
    # a tread (slope 0.4) meeting a flange (slope 12) at a node: the shape of the LUT's z(y')
    h = 5e-5
    x = np.arange(20) * h
    v = np.where(x < 10 * h, 0.4 * x, 0.4 * 10 * h + 12.0 * (x - 10 * h))
    lo, hi = _cells(hermite_monotone, v, h)
    assert lo > -1e-15 and hi < 1e-15
    # the central-difference interpolant overshoots here (the check can see it)
    lo_c, _ = _cells(hermite, v, h)
    assert lo_c < -1e-6
    # C1: the slopes from both sides of each node agree
    for i in range(1, v.size - 1):
        d_left = hermite_monotone(v, i - 1, 1.0, h, v.size)[1]
        d_right = hermite_monotone(v, i, 0.0, h, v.size)[1]
        assert d_left == pytest.approx(d_right, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("profile", ["new", "worn"])
def test_lut_height_and_roll_stay_within_their_node_values(profile):
    """On the whole table (ga = 0), between every two grid points, the LUT's z and roll (the
    rigid and quasi-elastic parts together) stay within the two node values, to 1 nm / 1e-9 rad
    (the well was 22 um)."""
    model = load_model()
    track = build_track(model, profile)
    lut = build_method("lut", track, model)
    yn = lut.contact_table.y
    yn = yn[(yn >= -0.015) & (yn <= 0.015)]
    nodes = lut.geometry(yn, 0.0)
    k = 11
    fine = np.concatenate([np.linspace(yn[i], yn[i + 1], k) for i in range(yn.size - 1)])
    g = lut.geometry(fine, 0.0)
    for key, tol in (("z_m", 1e-9), ("roll_rad", 1e-9)):
        v = nodes[key]
        lo = np.minimum(v[:-1], v[1:]).repeat(k)
        hi = np.maximum(v[:-1], v[1:]).repeat(k)
        below = float(np.max(lo - g[key]))
        above = float(np.max(g[key] - hi))
        assert below < tol and above < tol, (key, below, above)
