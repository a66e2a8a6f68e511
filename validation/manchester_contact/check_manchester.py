"""Validation: the Manchester contact benchmark (case A-2.2) with ``rig --load per-wheel``
against CONTACT's published reference results (see README.md for set-up, source, sign
conventions and tolerances).

Run as a script to print the comparison table of README.md:
``python validation/manchester_contact/check_manchester.py``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from exurail.methods import make_method
from exurail.geometry.readers import read_profile
from exurail.rigs.contact import rig_forces
from exurail.geometry.placement import WheelsetTrack

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / "exurail" / "data" / "profiles"
REFERENCE = HERE / "reference_contact.csv"

# benchmark set-up (CONTACT's input files mbench_a22_left/right.inp, user guide section 5.7)
SPEED = 2.0                  # VS_WS 2000 mm/s
WHEEL_LOAD = 10e3            # FZ 10 kN per wheel
FRICTION = 0.3               # FSTAT = FKIN
POISSON = 0.28
SHEAR = 82e9                 # GG 82000 N/mm^2
YOUNG = 2 * SHEAR * (1 + POISSON)
R_NOM = 0.460                # NOMRAD
GAUGE, GAUGE_DEPTH, FLANGE_BACK = 1.435, 0.014, 1.360
#: A reference contact angle above this [rad] is a flange (root) contact: there the contact
#: point's lead on a yawed wheel (not in exurail's geometry, see README) matters.
FLANGE_ANGLE = 0.35
#: Tolerance = this factor times the spread of the published models (see README).
SPREAD_FACTOR = 2.0
QUANTITIES = ("delta", "r", "creep_x", "creep_y", "spin", "N", "fx", "fy", "Q", "Y")


def read_reference():
    with open(REFERENCE) as f:
        return list(csv.DictReader(ln for ln in f if not ln.startswith("#")))


def to_exurail(row: dict) -> dict:
    """One CONTACT row in exurail's conventions (README, "Sign conventions"): CONTACT's track
    frame (x forward, y right, z down) turned by pi about x into exurail's (X forward, Y left,
    Z up); CONTACT's forces on the rail -> forces on the wheel; CONTACT's creepages (rail
    relative to wheel, over VELOC) -> exurail's (wheel relative to rail, over V)."""
    g = {k: float(v) for k, v in row.items() if k not in ("source_file", "model", "wheel")}
    left = row["wheel"] == "left"
    scale = g["veloc_mmps"] / g["vx_ws_mmps"]
    return {
        "y": -g["y_ws_mm"] * 1e-3, "yaw": -g["yaw_ws_rad"], "spin_rate": -g["vpitch_ws_radps"],
        "roll": g["roll_ws_rad"],
        "delta": g["deltcp_tr_rad"] if left else -g["deltcp_tr_rad"],
        "r": R_NOM + g["zcp_w_mm"] * 1e-3,
        "creep_x": -g["cksi"] * scale, "creep_y": g["ceta"] * scale,
        "spin": g["cphi_radpmm"] * 1e3 * scale,
        "N": g["fn_N"], "fx": -g["fx_N"], "fy": g["fs_N"],
        "Q": g["fz_tr_rail_N"], "Y": -g["fy_tr_rail_N"] if left else g["fy_tr_rail_N"],
    }


def exurail_side(res_side: dict) -> dict:
    return {"delta": res_side["contact_angle_rad"], "r": res_side["rolling_radius_m"],
            "creep_x": res_side["creep_x"], "creep_y": res_side["creep_y"],
            # the wheel's normal force (both points where the LUT's second point shares it)
            "spin": res_side["spin_1pm"],
            "N": res_side["normal_force_N"] + res_side.get("normal_force2_N", 0.0),
            "fx": res_side["fx_N"], "fy": res_side["fy_N"], "Q": res_side["vertical_force_N"],
            "Y": res_side["lateral_force_N"]}


#: Kinematic and geometric quantities: tolerance ``2 (floor + rel |ref|)``.
KINEMATIC = ("delta", "r", "creep_x", "spin")
#: Creep forces and the lateral resultant: tolerance ``2 frac N_ref``.
FORCES = ("fx", "fy", "Y")


def model_spread(rows) -> dict:
    """The published model-to-model spread of the same set-up (KPEC and ANALYN against
    CONTACT at y_ws = 0, 0.5, 5 mm), per quantity: for :data:`KINEMATIC` ``(floor, rel)``, the
    largest absolute difference at y_ws = 0 and the largest relative one at 0.5 and 5 mm; for
    :data:`FORCES` and ``N`` ``frac``, the largest difference over the normal force."""
    spread = {}
    by = {}
    for r in rows:
        if r["source_file"] == "mbench_a22_kpec.ref_out":
            by.setdefault(float(r["y_ws_mm"]), {})[r["model"]] = to_exurail(r)
    if sorted(by) != [0.0, 0.5, 5.0] or any(len(v) != 3 for v in by.values()):
        raise AssertionError("reference_contact.csv: the KPEC/ANALYN/CONTACT rows are missing")
    others = ("kpec", "analyn")
    for q in KINEMATIC:
        floor = max(abs(by[0.0][m][q] - by[0.0]["contact"][q]) for m in others)
        rel = max(abs(by[y][m][q] - by[y]["contact"][q]) / abs(by[y]["contact"][q])
                  for y in (0.5, 5.0) for m in others)
        spread[q] = (floor, rel)
    for q in FORCES + ("N",):
        spread[q] = max(abs(by[y][m][q] - by[y]["contact"][q]) / by[y]["contact"]["N"]
                        for y in by for m in others)
    return spread


def tolerance(spread, q, ref: dict) -> float:
    """Tolerance of quantity ``q`` at the reference point ``ref`` (README, "Tolerances"):
    :data:`SPREAD_FACTOR` times the published spread, for the lateral creepage and the normal
    force (whose published spread is nil: all models share CONTACT's kinematics and load)
    propagated from the spread of the quantities they follow from:
    ``xi_y = -psi / cos(delta)`` and ``N = (Q -+ fy sin(delta)) / cos(delta)``."""
    return _tolerance(spread, q, ref) + PRINT_PRECISION * abs(ref[q])


#: CONTACT prints 4 significant digits (of each value and of VELOC, which normalises the
#: creepages): relative rounding of up to 5e-4 on a compared value.
PRINT_PRECISION = 5e-4


def _tolerance(spread, q, ref: dict) -> float:
    k, d = SPREAD_FACTOR, abs(ref["delta"])
    if q in KINEMATIC:
        floor, rel = spread[q]
        return k * (floor + rel * abs(ref[q]))
    if q in FORCES:
        return k * spread[q] * ref["N"]
    tol_d = tolerance(spread, "delta", ref)
    if q == "creep_y":
        return abs(ref["yaw"]) * math.tan(d) / math.cos(d) * tol_d + 1e-6
    if q == "N":
        return (k * spread["N"] * ref["N"]
                + math.tan(d) * (tolerance(spread, "fy", ref) + ref["N"] * tol_d))
    if q == "Q":
        return 1e-3 * WHEEL_LOAD        # both prescribe it
    raise KeyError(q)


def build_track():
    wheel = read_profile(DATA / "MBench_S1002_v3.prw", "wheel")
    rail = read_profile(DATA / "MBench_UIC60_v3.prr", "rail")
    return WheelsetTrack(wheel_left=wheel, rail_left=rail, r0_left=R_NOM, inclination=0.0,
                         gauge=GAUGE, gauge_depth=GAUGE_DEPTH, flange_back=FLANGE_BACK)


def run_benchmark(method=None):
    """exurail's rig (``--load per-wheel``) at the 21 positions of case A-2.2: a list of
    ``(reference_left, reference_right, exurail_result)``."""
    rows = read_reference()
    method = method or make_method("lut", build_track(), ga_range=(-0.001, 0.001))
    main = [r for r in rows if r["source_file"] != "mbench_a22_kpec.ref_out"]
    out = []
    for case in sorted({int(r["case"]) for r in main}):
        sel = [r for r in main if int(r["case"]) == case]
        ref_l = to_exurail(next(r for r in sel if r["wheel"] == "left"))
        ref_r = to_exurail(next(r for r in sel if r["wheel"] == "right"))
        assert (ref_l["y"], ref_l["yaw"], ref_l["spin_rate"]) == (ref_r["y"], ref_r["yaw"],
                                                                 ref_r["spin_rate"])
        res = rig_forces(method, ref_l["y"], ref_l["yaw"], 0.0, SPEED, ref_l["spin_rate"],
                         WHEEL_LOAD, FRICTION, SHEAR, POISSON, YOUNG, load="per-wheel")
        out.append((ref_l, ref_r, res))
    return out


# -------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def reference():
    return read_reference()


@pytest.fixture(scope="module")
def spread(reference):
    return model_spread(reference)


@pytest.fixture(scope="module")
def results():
    return run_benchmark()


def test_reference_set_up(reference):
    """The reference rows are the benchmark's case A-2.2: 21 positions 0 ... 10 mm, yaw
    2.4 mrad per mm, V = 2 m/s, 10 kN vertical force on each rail, one patch per wheel."""
    main = [r for r in reference if r["source_file"] != "mbench_a22_kpec.ref_out"]
    assert len(main) == 42
    for r in main:
        y = float(r["y_ws_mm"])
        assert float(r["yaw_ws_rad"]) == pytest.approx(2.4e-3 * y, abs=1e-9)
        assert float(r["vx_ws_mmps"]) == 2000.0
        assert float(r["fz_tr_rail_N"]) == pytest.approx(10e3, rel=1e-3)
        assert r["n_patches"] == "1"
    assert sorted({float(r["y_ws_mm"]) for r in main}) == [0.5 * k for k in range(21)]


def test_reference_conventions_are_consistent(reference):
    """The conventions of README.md, checked on the reference itself: CONTACT's lateral
    creepage of the yawed wheelset without lateral velocity is -(Omega r / V) sin(psi) /
    cos(delta) in exurail's frame (closed form, contact point with its lead), its spin is -+ sin(delta) Omega / V on the
    left / right wheel, and its patch forces resolve into its track forces on the rail."""
    for r in reference:
        e = to_exurail(r)
        d = e["delta"]
        rho = 1.0 - e["creep_x"]                 # Omega r cos(psi) / V
        assert e["creep_y"] == pytest.approx(-rho * math.tan(e["yaw"]) / math.cos(d),
                                             rel=0.03 if abs(d) > FLANGE_ANGLE else 2e-3,
                                             abs=2e-6)
        sgn = 1.0 if r["wheel"] == "left" else -1.0
        assert e["spin"] == pytest.approx(-sgn * math.sin(d - sgn * e["roll"]) * e["spin_rate"]
                                          / SPEED, rel=0.03, abs=1e-3)
        # vertical resultant on the rail = N cos d + fy sin d (exurail's t_y has Z = sgn sin d)
        q = e["N"] * math.cos(d) + e["fy"] * sgn * math.sin(d)
        assert q == pytest.approx(e["Q"], rel=0.01)


def test_per_wheel_load_is_the_benchmarks(results):
    """--load per-wheel gives each wheel the benchmark's 10 kN vertical force."""
    for ref_l, ref_r, res in results:
        for side, ref in (("left", ref_l), ("right", ref_r)):
            # exact with one point per wheel; where the LUT's second point shares the load the
            # elastic sharing moves each wheel's total a little
            rel = 2e-2 if res["total"]["two_point_sharing"] else 1e-7
            assert res[side]["vertical_force_N"] == pytest.approx(WHEEL_LOAD, rel=rel)
            assert ref["Q"] == pytest.approx(WHEEL_LOAD, rel=1e-3)


def test_exurail_creepages_follow_its_own_kinematics(results):
    """Internal consistency: exurail's creepages against the closed forms of its geometry
    (contact point without lead): xi_x = 1 - Omega r cos(roll) / V ... to first order,
    xi_y = -psi cos(delta), spin = -+ Omega sin(delta -+ roll) / V."""
    for ref_l, _, res in results:
        psi, om = ref_l["yaw"], ref_l["spin_rate"]
        roll = res["total"]["roll_rad"]
        for side, sgn in (("left", 1.0), ("right", -1.0)):
            e = res[side]
            d, r = e["contact_angle_rad"], e["rolling_radius_m"]
            rho = om * r / SPEED
            assert e["creep_y"] == pytest.approx(-rho * math.sin(psi) * math.cos(d), rel=1e-6,
                                                 abs=1e-12)
            assert e["spin_1pm"] == pytest.approx(-sgn * om * math.sin(d - sgn * roll) / SPEED,
                                                  rel=1e-3, abs=1e-5)
            # where the LUT's second point shares the load, the primary point's arm and radius
            # come from a different table block than the closed form's r: 1e-6 there
            tol = 2e-6 if res["total"]["two_point_sharing"] else 1e-9
            assert e["creep_x"] == pytest.approx(1.0 - om * r * math.cos(psi) / SPEED, abs=tol)


def _flange(ref):
    return abs(ref["delta"]) > FLANGE_ANGLE


def _outside(results, spread, quantity, creep_y_lead_free=False):
    """The (y_ws [mm], wheel) points where exurail and CONTACT differ by more than the
    tolerance or in sign (a sign is compared where the reference is farther from zero than
    the tolerance). With ``creep_y_lead_free`` the reference's lateral creepage is first
    multiplied by cos^2(delta): the creepage of the same wheel without the contact point's
    lead (see README)."""
    bad = {}
    for ref_l, ref_r, res in results:
        for side, ref in (("left", ref_l), ("right", ref_r)):
            ex = exurail_side(res[side])[quantity]
            rv = ref[quantity]
            tol = tolerance(spread, quantity, ref)
            if creep_y_lead_free:
                rv *= math.cos(ref["delta"]) ** 2
            same_sign = np.sign(ex) == np.sign(rv) or abs(rv) <= tol
            if abs(ex - rv) > tol or not same_sign:
                bad[(round(-ref["y"] * 1e3, 1), side)] = (
                    f"y_ws {-ref['y'] * 1e3:.1f} mm {side} {quantity}: exurail {ex:.5g}, "
                    f"CONTACT {rv:.5g}, tolerance {tol:.3g}")
    return bad


_JUMP = {(0.0, "left"), (0.0, "right"), (0.5, "right")}
_RIGHT_FLANGE = {(y, "right") for y in (6.5, 7.0, 7.5, 8.0, 8.5, 9.0, 9.5, 10.0)}
#: The points not reproduced, as measured (README, "Not reproduced"): the tolerances are fixed
#: by the published spread, this list records where exurail stays outside them. The check
#: fails if a point leaves the list or joins it.
NOT_REPRODUCED = {
    # rigid contact point next to its jump at |y'| = 0.2 mm, where CONTACT's elastic patch
    # spans tread and jump region
    "delta": _JUMP, "creep_x": _JUMP, "spin": _JUMP,
    # no lead of the contact point on a yawed wheel: psi cos(delta) instead of psi / cos(delta)
    "creep_y": {(y * 0.5, "right") for y in range(1, 21)} | {(8.5, "left")},
    # ... and its consequences at the flange, where the lateral creep force carries load
    "N": {(6.5, "right"), (7.0, "right"), (7.5, "right")},
    "fx": {(6.5, "right"), (7.0, "right"), (7.5, "right"), (8.0, "right")},
    "fy": _RIGHT_FLANGE, "Y": _RIGHT_FLANGE,
    "r": set(),
    # the LUT's two-point band at the 5 mm jump (4.90-5.15 mm): the elastic sharing between
    # the wheels' points cannot hold each wheel's prescribed 10 kN exactly (17 N, 0.17 %)
    "Q": {(5.0, "left"), (5.0, "right")},
}


@pytest.mark.parametrize("quantity", QUANTITIES)
def test_against_contact(results, spread, quantity):
    """Each quantity at the 21 positions on both wheels, size and sign, within twice the
    published model spread -- except at the points listed in NOT_REPRODUCED, which must stay
    outside (so that the list is the measured truth)."""
    bad = _outside(results, spread, quantity)
    expected = NOT_REPRODUCED[quantity]
    unexpected = {k: v for k, v in bad.items() if k not in expected}
    now_inside = sorted(expected - set(bad))
    assert not unexpected, "outside the tolerance:\n" + "\n".join(unexpected.values())
    assert not now_inside, f"{quantity}: now reproduced at {now_inside}: update NOT_REPRODUCED"


def test_lateral_creepage_differs_only_by_the_lead(results, spread):
    """exurail's lateral creepage equals CONTACT's times cos^2(delta) -- the creepage of the
    wheel without the contact point's lead -- at every point, tread and flange: the one cause
    of the lateral creepage's misses above."""
    bad = _outside(results, spread, "creep_y", creep_y_lead_free=True)
    assert not bad, "\n".join(bad.values())


def test_flange_points_are_flange_contacts(results):
    """The flange-side misses are where the reference has flange contact: the right wheel from
    y_ws = 6 mm on, the left wheel never."""
    flange = {(round(-r["y"] * 1e3, 1), s) for rl, rr, _ in results
              for s, r in (("left", rl), ("right", rr)) if _flange(r)}
    assert flange == {(y * 0.5, "right") for y in range(12, 21)}


def test_roll_reproduced(results):
    """The wheelset roll of exurail's rigid geometry against CONTACT's static roll for equal
    wheel loads: within 5 % + 5e-6 rad (the elastic approach of the two patches differs by
    at most some 0.01 mm over 1.5 m)."""
    for ref_l, _, res in results:
        assert res["total"]["roll_rad"] == pytest.approx(ref_l["roll"], rel=0.05, abs=5e-6)


# -------------------------------------------------------------------------------------------
def table_markdown(results, spread) -> str:
    """The comparison table of README.md (exurail / CONTACT per lateral position)."""
    names = {"delta": ("delta [rad]", 1, ".3f"), "r": ("r [mm]", 1e3, ".2f"),
             "creep_x": ("xi_x [1e-3]", 1e3, ".3f"), "creep_y": ("xi_y [1e-3]", 1e3, ".2f"),
             "spin": ("phi [1/m]", 1, ".3f"), "N": ("N [kN]", 1e-3, ".2f"),
             "fx": ("fx [kN]", 1e-3, ".3f"), "fy": ("fy [kN]", 1e-3, ".3f"),
             "Y": ("Y [kN]", 1e-3, ".3f")}
    outside = {q: _outside(results, spread, q) for q in names}
    lines = []
    for side in ("left", "right"):
        lines.append(f"\n{side} wheel (exurail / CONTACT; * outside the tolerance)\n")
        lines.append("| y_ws [mm] | " + " | ".join(v[0] for v in names.values()) + " |")
        lines.append("|---" * (len(names) + 1) + "|")
        for ref_l, ref_r, res in results:
            ref = ref_l if side == "left" else ref_r
            ex = exurail_side(res[side])
            cells = []
            for q, (_, f, fmt) in names.items():
                bad = (round(-ref["y"] * 1e3, 1), side) in outside[q]
                cells.append(f"{ex[q] * f:{fmt}} / {ref[q] * f:{fmt}}{' *' if bad else ''}")
            lines.append(f"| {-ref['y'] * 1e3:.1f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    rows = read_reference()
    sp = model_spread(rows)
    print("published model spread (KPEC and ANALYN against CONTACT):")
    for q, v in sp.items():
        print(f"  {q:8s} " + (f"floor {v[0]:.4g}, rel {v[1]:.4g}" if isinstance(v, tuple)
                              else f"{v:.4g} N_ref"))
    print(table_markdown(run_benchmark(), sp))
