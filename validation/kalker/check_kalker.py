"""Validation: Kalker's creep coefficients against the published table, typed separately.

The reference data are the CSV files beside this check, transcribed from exurail's specification
(DATA.md section 5), not taken from ``exurail/mechanics/kalker.py``: ``kalker_table_e3.csv`` (Table E.3,
Poisson's ratio 0, 0.25, 0.5) and ``kalker_nu030.csv`` (nu = 0.30, interpolated in DATA.md with
CONTACT's rule). The code's own embedded table (``kalker_table()``) is not used here.
"""

import csv
from pathlib import Path

import pytest

from exurail.mechanics.kalker import kalker_coefficients

HERE = Path(__file__).parent
NUS = (0.0, 0.25, 0.5)


def _ab(kind, g):
    return (g, 1.0) if kind == "a/b" else (1.0, g)


def _read(name):
    with open(HERE / name) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _table_e3():
    rows = []
    for r in _read("kalker_table_e3.csv"):
        for k, nu in enumerate(NUS):
            tag = f"nu{round(nu * 100):03d}"
            rows.append((r["ratio_kind"], float(r["g"]), nu,
                         tuple(float(r[f"{c}_{tag}"]) for c in ("c11", "c22", "c23"))))
    return rows


TABLE = _table_e3()


def test_the_typed_table_is_complete():
    """19 rows (a/b 0.1 ... 1.0, b/a 0.9 ... 0.1) x 3 Poisson ratios, the typo fixed."""
    assert len(TABLE) == 57
    kinds = [(k, g) for k, g, nu, _ in TABLE if nu == 0.0]
    assert kinds == [("a/b", g / 10) for g in range(1, 11)] + [("b/a", g / 10)
                                                                 for g in range(9, 0, -1)]
    assert dict(((k, g, nu), c) for k, g, nu, c in TABLE)["a/b", 0.8, 0.25][2] == 1.25


@pytest.mark.parametrize("row", TABLE, ids=lambda r: f"{r[0]}={r[1]},nu={r[2]}")
def test_published_table_points(row):
    """At a table node exurail returns the published value (exactly, up to rounding)."""
    kind, g, nu, want = row
    assert kalker_coefficients(*_ab(kind, g), poisson=nu) == pytest.approx(want, rel=1e-9)


def _neighbours():
    """Pairs of adjacent rows of the same half of the table, same nu."""
    out = []
    for (k0, g0, nu0, c0), (k1, g1, nu1, c1) in zip(TABLE, TABLE[3:]):
        if k0 == k1 and nu0 == nu1:
            out.append((k0, 0.5 * (g0 + g1), nu0, tuple(0.5 * (a + b) for a, b in zip(c0, c1))))
    return out


@pytest.mark.parametrize("row", _neighbours(), ids=lambda r: f"{r[0]}={r[1]:.2f},nu={r[2]}")
def test_linear_in_g_between_rows(row):
    """Half-way between two rows, the mean of the two typed rows (DATA.md: linear in g)."""
    kind, g, nu, want = row
    assert kalker_coefficients(*_ab(kind, g), poisson=nu) == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("row", _read("kalker_nu030.csv"),
                         ids=lambda r: f"{r['ratio_kind']}={r['g']}")
def test_interpolated_nu_030(row):
    """nu = 0.30 as listed in DATA.md (3-4 significant digits)."""
    got = kalker_coefficients(*_ab(row["ratio_kind"], float(row["g"])), poisson=0.30)
    want = (float(row["c11"]), float(row["c22"]), float(row["c23"]))
    assert got == pytest.approx(want, rel=1e-3)


def test_continuous_beyond_the_table():
    """The asymptotes join the table's end rows without a step."""
    for a, b in ((0.1, 1.0), (1.0, 0.1)):
        at = kalker_coefficients(a, b, 0.3)
        just = kalker_coefficients(a * 0.9999 if a < b else a, b * 0.9999 if b < a else b, 0.3)
        assert just == pytest.approx(at, rel=2e-3)
    c11, c22, c23 = kalker_coefficients(1.0, 0.02, 0.3)
    assert c11 > 20 and c22 > 20 and c23 > 50     # growing like 1/g
