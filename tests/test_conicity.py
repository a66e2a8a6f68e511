"""Equivalent conicity: the pure-cone limit for each method, agreement of the two Klingel
implementations, offsets from unequal radii, range errors."""

import numpy as np
import pytest

from exurail.geometry.conicity import conicity_of_track, en15302_tolerance, equivalent_conicity
from exurail.errors import InputError, TableRangeError

Y = np.linspace(-0.012, 0.012, 2401)


def test_sinusoidal_regression_on_cone():
    assert equivalent_conicity(Y, 0.3 * Y, 0.004, "regression", weighting="sinusoidal") == \
        pytest.approx(0.15, rel=1e-9)


def test_offsets_and_shifted_centres():
    """Harmonic and regression ignore a constant delta_r offset; Klingel follows the centre of
    the oscillation, so a delta_r function moved along y (unequal radii that shift the
    running position) keeps its Klingel conicity."""
    def dr(y):
        return 0.3 * y + 0.06 * y**3 / 0.003**2
    for m in ("harmonic", "regression"):
        assert equivalent_conicity(Y, dr(Y) + 2e-4, 0.003, m) == pytest.approx(
            equivalent_conicity(Y, dr(Y), 0.003, m), rel=1e-9)
    y0 = 0.0013
    assert equivalent_conicity(Y, dr(Y - y0), 0.003) == pytest.approx(
        equivalent_conicity(Y, dr(Y), 0.003), rel=1e-6)


def test_s1002_on_60e1_values(track):
    lam, (y, r) = conicity_of_track(track, [0.002, 0.003, 0.004])
    assert 0.15 < lam[1] < 0.21
    i = np.argmin(np.abs(y - 0.003))
    assert 0.07 < r["delta_left_rad"][i] < 0.11


def test_bad_conicity_input():
    with pytest.raises(TableRangeError):
        equivalent_conicity(Y, 0.3 * Y, 0.02)
    with pytest.raises(InputError):
        equivalent_conicity(Y, np.full_like(Y, np.nan), 0.003)
    with pytest.raises(InputError):
        equivalent_conicity(Y, 0.3 * Y, 0.003, method="nonsense")


def test_en15302_tolerance():
    assert en15302_tolerance(0.05) == pytest.approx(0.025)
    assert en15302_tolerance(0.3) == pytest.approx(0.05)


def test_no_bare_error_on_any_delta_r():
    """Random delta_r functions (noise, offset cones, flat centres, quantised steps) and
    amplitudes: every Klingel call returns a finite conicity >= 0 or raises an ExurailError."""
    from exurail.errors import ExurailError
    rng = np.random.default_rng(20261216)
    results = {"value": 0, "refused": 0}
    for k in range(300):
        n = int(rng.integers(3, 300))
        y = np.unique(rng.uniform(-0.015, 0.015, n))
        if y.size < 3:
            continue
        kind = k % 4
        if kind == 0:
            dr = rng.normal(0, 1e-3, y.size)
        elif kind == 1:
            dr = 0.3 * y + rng.normal(0, 1e-4, y.size) + rng.uniform(-2e-3, 2e-3)
        elif kind == 2:
            dr = np.where(np.abs(y) < rng.uniform(0, 0.005), 0.0, 0.3 * y)
        else:
            dr = np.round(0.3 * y * 1e4) / 1e4
        for a in (1e-4, 0.001, 0.003, 0.007):
            try:
                v = equivalent_conicity(y, dr, a)
            except ExurailError:
                results["refused"] += 1
                continue
            assert np.isfinite(v) and v >= 0.0
            results["value"] += 1
    assert results["value"] > 500 and results["refused"] > 20
