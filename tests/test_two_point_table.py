"""The contact table's second-point columns, packed layout, quasi-elastic z and roll and the
LUT kernel's second-point outputs."""

import numpy as np
import pytest

from exurail.geometry.contact_search import contact_search
from exurail.errors import InputError
from exurail.methods.constrained import GEOMETRY_KEYS, LUTMethod
from exurail.geometry.tables import (GAP2_NONE, N_LUT_OUT, NOMINAL_WHEEL_LOAD, SECOND_COLUMNS,
                                     SIDE_COLUMNS, ContactTable, lut_output_keys, lut_point_forces,
                                     packed_layout)


@pytest.fixture(scope="module")
def table(track):
    return ContactTable.build(track, y_range=(-0.008, 0.008), ga_range=(-0.002, 0.002),
                              step_y=5e-5, step_ga=1e-3)


def test_second_point_columns_are_defined_everywhere(table, track):
    d = table.data
    for nm in ("left", "right"):
        has2 = d[f"has2_{nm}"] > 0
        assert has2.any() and (~has2).any()
        for c2, c1 in zip(SECOND_COLUMNS[:8], SIDE_COLUMNS):
            v2, v1 = d[c2.format(s=nm)], d[c1.format(s=nm)]
            assert np.all(np.isfinite(v2))
            assert np.array_equal(v2[~has2], v1[~has2])          # copies of the primary
        g2 = d[f"g2_{nm}_m"]
        assert np.all(g2[~has2] == GAP2_NONE) and np.all((g2[has2] >= 0) & (g2[has2] < 0.01))
    # the second point agrees with a direct search on the grid
    j = 2
    ref = contact_search(track, table.y, table.ga[j])
    m = d["has2_left"][j] > 0
    for c in ("r2_left_m", "delta2_left_rad", "cy2_left_m", "cz2_left_m", "g2_left_m",
              "curv_wheel2_left_1pm", "curv_rail2_left_1pm", "yrail2_left_m"):
        assert d[c][j][m] == pytest.approx(ref[c][m], abs=1e-12)
    # the normal gap is the vertical one times cos(delta2); the search's sampled gap is larger
    assert np.all(ref["g2_left_m"][m] <= ref["gap2_left_m"][m] + 1e-12)
    packed, cols = table.packed()
    assert np.all(np.isfinite(packed)) and cols == packed_layout()
    assert packed.shape[2] == 46 and len(lut_output_keys()) == N_LUT_OUT == 42


def test_quasi_elastic_z_only_in_the_two_point_band(table):
    d = table.data
    j = 2                                                     # ga = 0
    dz = d["z_m"][j] - d["z_rigid_m"][j]
    loaded = (d["N2_left_N"][j] > 0) | (d["N2_right_N"][j] > 0)
    assert np.all(dz[~loaded] == 0.0)
    band = (table.y > 0.00488) & (table.y < 0.00517)
    assert np.all(loaded[band]) and 1e-6 < np.max(np.abs(dz[band])) < 2e-5
    # per-side parts add up
    assert np.allclose(d["z_m"], d["z_rigid_m"] + d["dz_qe_left_m"] + d["dz_qe_right_m"],
                       atol=1e-15)
    # the shares carry the nominal load
    w = 2 * NOMINAL_WHEEL_LOAD
    ok = d["qe_status"] <= 1
    for nm in ("left", "right"):
        assert np.all(d[f"N1_{nm}_N"][ok] > 0)
    vert = sum(d[f"N1_{nm}_N"] * np.cos(d[f"delta_{nm}_rad"])
               + d[f"N2_{nm}_N"] * np.cos(d[f"delta2_{nm}_rad"]) for nm in ("left", "right"))
    assert vert[ok] == pytest.approx(w, rel=1e-9)


def test_interpolation_never_blends_a_missing_second_point(table):
    rng = np.random.default_rng(3)
    y = rng.uniform(-0.0075, 0.0075, 4000)
    ga = rng.uniform(-0.002, 0.002, 4000)
    it = table.interpolate(y, ga)
    for nm in ("left", "right"):
        h = it[f"has2_{nm}"]
        assert np.all((h == 0.0) | (h == 1.0))
        g2 = it[f"g2_{nm}_m"]
        assert np.all(g2[h == 0.0] == GAP2_NONE) and np.all(g2[h == 1.0] < 0.01)
        # without a second point the columns hold a primary point's value (of the cell end
        # without a second point where one appears within the cell)
        assert it[f"r2_{nm}_m"][h == 0.0] == pytest.approx(it[f"r_{nm}_m"][h == 0.0], abs=2e-3)


def test_geometry_kernel_reads_the_quasi_elastic_roll_and_z(table, track):
    lut = LUTMethod(track, table=table)
    y = np.linspace(0.0047, 0.0053, 61) + 1.7e-5       # off the grid nodes
    geo = lut.geometry(y, 0.0005)
    it = table.interpolate(y, 0.0005)
    for k in ("roll_rad", "z_m", "dz_dy", "droll_dy", "dz_dga", "droll_dga", "r_left_m",
              "cy_right_m"):
        assert geo[k] == pytest.approx(it[k], abs=1e-15)
    assert GEOMETRY_KEYS[:2] == ("roll_rad", "z_m")
    # the derivatives are those of the interpolated z (one-sided at the cell)
    h = 1e-9
    zp = table.interpolate(y + h, 0.0005)["z_m"]
    zm = table.interpolate(y - h, 0.0005)["z_m"]
    assert it["dz_dy"] == pytest.approx((zp - zm) / (2 * h), abs=2e-5)
    gp = table.interpolate(y, 0.0005 + h)["z_m"]
    gm = table.interpolate(y, 0.0005 - h)["z_m"]
    assert it["dz_dga"] == pytest.approx((gp - gm) / (2 * h), abs=2e-5)


def test_point_forces_from_the_lut_vector(table):
    it = table.interpolate(np.array([0.005, 0.003]), 0.0)
    keys = lut_output_keys()
    w = 2 * NOMINAL_WHEEL_LOAD
    for q, n_loaded in ((0, 3), (1, 2)):
        v = np.array([float(it[k][q]) for k in keys])
        n = np.zeros(4)
        st, dz, dphi = lut_point_forces(v, len(SIDE_COLUMNS), w, 0.0, 2.1e11, 0.3, n)
        assert st == 0 and np.sum(n > 0) == n_loaded and -5e-5 < dz < 0
        nz = np.cos([v[1], v[2 * 8 + 6 + 1], v[8 + 1], v[2 * 8 + 6 + 10 + 1]])
        assert np.dot(n, nz) == pytest.approx(w, rel=1e-10)


def test_nominal_load_is_a_table_parameter(track):
    kw = dict(y_range=(0.0045, 0.0055), ga_range=(0.0, 0.0), step_y=5e-5)
    a = ContactTable.build(track, **kw)
    b = ContactTable.build(track, nominal_wheel_load=50e3, **kw)
    assert a.meta["input_hash"] != b.meta["input_hash"]
    assert a.meta["two_point"]["nominal_wheel_load_N"] == pytest.approx(1813 * 9.81 / 2)
    assert np.max(np.abs(b.data["z_m"] - a.data["z_m"])) > 1e-7
    assert "g2_left_m" in a.meta["columns"] and "has2_right" in a.meta["columns"]
    with pytest.raises(InputError, match="nominal_wheel_load"):
        ContactTable.build(track, nominal_wheel_load=-1.0, **kw)
    with pytest.raises(InputError, match="poisson"):
        ContactTable.build(track, poisson=0.6, **kw)
