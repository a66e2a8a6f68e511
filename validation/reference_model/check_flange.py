"""Validation of the reference model at the flange (issue 8, item 8), against yardsticks built
in flange_rigid.py from the rigid contact search and Newton's laws, independently of the
reference's force law: static equilibrium under a lateral load, the wheelset released on its
flange, no loss of contact where the rigid solution keeps it, bounded energy, and the
sensitivity of its force peaks and impulses to its step and damping."""

import math

import numpy as np
import pytest

from exurail.geometry.contact_search import contact_search
from exurail.modelfile import load_model
from exurail.methods.reference import ReferenceModel
from exurail.scenarios.run import build_track

from flange_rigid import (W, elastic_lateral_equilibrium, energy, flange_episode, hertz_johnson,
                          rigid_balance_along, rigid_lateral_equilibrium, rigid_release,
                          rigid_slide, simulate_every_step)

#: MODEL.md section 12: the released rigid wheelset (new S1002 on 60E1 1/40, frictionless):
#: y' [m], flange normal force, other wheel [N].
MODEL_12 = [(6.4e-3, 780.0, 8940.0), (7.0e-3, 3920.0, 8010.0), (7.5e-3, 5260.0, 7660.0),
            (8.0e-3, 6250.0, 7410.0)]
#: Averaging window of the released wheelset [s]: after the first step, over 4 ms (8 steps of
#: 0.5 ms; the rigid solution moves by 0.03 mm in it).
WINDOW = (1e-3, 5e-3)


@pytest.fixture(scope="module")
def tracks():
    model = load_model()
    return {p: build_track(model, p) for p in ("new", "worn")}


# -- (b0) the check of the check: the rigid released wheelset reproduces MODEL.md section 12 --
@pytest.mark.parametrize("y, flange, other", MODEL_12)
def test_rigid_release_reproduces_model_md(tracks, y, flange, other):
    """Tolerance 30 N: the quoted values are rounded to 10 N; at 6.4 mm the search gives
    0.757 kN against the quoted 0.78 kN (the geometry's kink is 0.1 mm away)."""
    ydd, fl, fr, _z, _roll = rigid_release(tracks["new"], y)
    assert fl == pytest.approx(flange, abs=30.0)
    assert fr == pytest.approx(other, abs=30.0)
    assert ydd < 0.0                      # it slides towards the centre


# -- (a) static equilibrium on the flange under a steady lateral load at the axle ----------
LATERAL = [("new", 6000.0, 6.0e-3, 6.24e-3),       # flange root, delta 0.50 rad
           ("new", 8000.0, 6.0e-3, 6.255e-3),      # flange root, delta 0.60 rad
           ("new", 14183.0, 9e-3, 11e-3),          # up the flange, delta 0.80 rad
           ("worn", 21100.0, 9.6e-3, 11e-3)]       # worn flange, delta 0.92 rad


@pytest.mark.parametrize("profile, fy, lo, hi", LATERAL)
def test_static_equilibrium_on_the_flange_under_a_lateral_load(tracks, profile, fy, lo, hi):
    """Frictionless, F_y at the centre. Rigid: y' from the lateral balance, N_L, N_R from the
    vertical and roll balance. Elastic (the reference kernel, Newton on y', z, roll): normal
    forces within 0.5 % (the Hertz approach moves the contact points by micrometres: the
    contact angles change by a few mrad at most); the axle lower than the rigid one by 0.7 to
    1.2 times the larger Hertz approach (Johnson's formula at the rigid forces); roll and y'
    within twice the larger approach (per half track width for the roll)."""
    track = tracks[profile]
    y, fl, fr, z, roll = rigid_lateral_equilibrium(track, fy, lo, hi)
    c = contact_search(track, np.array([y]), 0.0)
    assert float(c["delta_left_rad"][0]) > 0.5                # on the flange
    ref = ReferenceModel(track, alpha=0.0)
    ye, ze, re_, out, extra = elastic_lateral_equilibrium(ref, fy, y, z, roll)
    assert extra[6] >= 1 and extra[7] >= 1
    assert out[10] == pytest.approx(fl, rel=5e-3)
    assert out[24] == pytest.approx(fr, rel=5e-3)
    approach = []
    for side, f in (("left", fl), ("right", fr)):
        cx = math.cos(float(c[f"delta_{side}_rad"][0])) / float(c[f"r_{side}_m"][0])
        ky = float(c[f"curv_wheel_{side}_1pm"][0] + c[f"curv_rail_{side}_1pm"][0])
        approach.append(hertz_johnson(f, cx, ky))
    dmax = max(approach)
    assert 0.7 * dmax < z - ze < 1.2 * dmax
    assert abs(re_ - roll) < 2 * dmax / 0.75
    assert abs(ye - y) < 2 * dmax


# -- (b) released from rest on its flange: accelerations and forces ------------------------
@pytest.mark.parametrize("y0", [y for y, _f, _o in MODEL_12])
def test_released_on_the_flange_follows_the_consistent_rigid_solution(tracks, y0):
    """Frictionless, default damping and step. Over WINDOW the reference's lateral
    acceleration (least-squares slope of its lateral velocity) and its mean normal forces
    (N + N2 per side) against the rigid slide over the same window: y'' within 3 % + 0.02 m/s^2,
    forces within 1 % of the weight. The initial state itself carries the rigid forces."""
    r = simulate_every_step("new", y0, distance=5.0 * WINDOW[1], friction=1e-9)
    assert r["message"] == ""
    t, v, o, e = r["t"], r["v"], r["out"], r["extra"]
    w = (t >= WINDOW[0]) & (t <= WINDOW[1])
    ydd = np.polyfit(t[w], v[w, 1], 1)[0]
    hist = []
    rigid_slide(r["track"], y0, 5.8e-3, history=hist, t_max=WINDOW[1] + 1e-4)
    h = np.array(hist)
    wr = (h[:, 0] >= WINDOW[0]) & (h[:, 0] <= WINDOW[1])
    rydd = np.polyfit(h[wr, 0], h[wr, 2], 1)[0]
    assert ydd == pytest.approx(rydd, abs=0.03 * abs(rydd) + 0.02)
    assert np.mean(o[w, 10]) == pytest.approx(np.mean(h[wr, 4]), abs=0.01 * W)
    assert np.mean(o[w, 24]) == pytest.approx(np.mean(h[wr, 5]), abs=0.01 * W)
    assert np.all(e[:, 6] >= 1) and np.all(e[:, 7] >= 1)
    # the consistent initial state: the released rigid wheelset's forces at t = 0
    _ydd0, fl0, fr0, _z, _roll = rigid_release(r["track"], y0)
    assert o[0, 10] == pytest.approx(fl0, abs=0.002 * W)
    assert o[0, 24] == pytest.approx(fr0, abs=0.002 * W)


# -- (c) no loss of contact where the rigid solution keeps it -------------------------------
@pytest.mark.parametrize("profile, y0", [("new", 7.5e-3), ("worn", 9e-3)])
def test_no_loss_of_contact_before_the_rigid_solution_loses_it(tracks, profile, y0):
    """Frictionless, default damping and step, recorded at every step. The rigid wheelset
    sliding down its flange (flange_rigid.rigid_slide) leaves the flange when the path's
    curvature term exceeds what gravity supplies (new: 24.9 ms at y' = 6.87 mm; worn: 23.7 ms
    at 8.44 mm). Until then the reference keeps both wheels in contact at every step; it leaves
    the flange no earlier than the rigid solution and at most 5 ms later (the Hertzian contact
    unloads with a vanishing stiffness)."""
    t_r, y_r, _fl, _fr, why = rigid_slide(tracks[profile], y0, 0.0)
    assert why == "left"
    r = simulate_every_step(profile, y0, distance=5.0 * (t_r + 0.01), friction=1e-9)
    t, e = r["t"], r["extra"]
    lost = (e[:, 6] < 1) | (e[:, 7] < 1)
    assert not np.any(lost[t < t_r]), f"contact lost at t = {t[lost][0]:.4f} s < {t_r:.4f} s"
    assert np.any(lost), "the reference never leaves the flange"
    assert t[lost][0] < t_r + 5e-3


# -- (d) energy bounded without friction and damping ----------------------------------------
@pytest.mark.parametrize("profile, y0", [("new", 7.5e-3), ("worn", 9e-3)])
def test_energy_is_bounded_without_friction_and_damping(tracks, profile, y0):
    """Frictionless, alpha = 0, 0.5 s from the flange (the slide, the flight off the flange,
    the impacts on the tread and the first crossings). The total energy from the state (kinetic
    + W z + sum (2/5) K d^2.5 with Johnson's K, flange_rigid.energy) may not grow by more than
    5 % of the potential energy the slide releases (W times the drop of the rigid axle height
    to the centre, about 100 J); measured 1.5 / 0.0 J (new / worn, 0.5 ms), 2.9 / 1.2 J at
    0.25 ms: the integration error at the impacts. The code before this check gained 66-89 J at
    the first impact. Loss: the generalized-alpha's numerical dissipation (spectral radius 0.8)
    at the impacts, at most 25 % (measured 11 / 18 J). Over longer undamped runs the repeated
    impacts of up to 300 kN random-walk the energy by some 10-35 J (README)."""
    r = simulate_every_step(profile, y0, distance=2.5, friction=1e-9, alpha=0.0)
    assert r["message"] == ""
    k, p, el = energy(r)
    de = k + p + el - (k[0] + p[0] + el[0])
    c0 = contact_search(r["track"], np.array([y0, 0.0]), 0.0)
    released = W * float(c0["z_m"][0] - c0["z_m"][1])
    assert 80.0 < released < 120.0
    assert de.max() < 0.05 * released, f"energy gained {de.max():.1f} J"
    assert de.min() > -0.25 * released, f"energy lost {-de.min():.1f} J"


# -- (e) peaks and impulses against step and damping ----------------------------------------
def test_flange_impulse_does_not_depend_on_step_and_damping():
    """Default friction, new, from y0 = 7.5 mm: the impulse of N_L + N2_L - N_L,static from the
    start until 0.1 s after the wheel first leaves its flange, for steps 0.25 / 0.5 / 1 ms (damping
    0.5 s/m) and damping 0.25 / 1 s/m (step 0.5 ms), within 15 % of the absolute impulse of
    the 0.5 ms / 0.5 s/m run (the issue's tolerance between methods); the time it leaves the
    flange within 2 ms. Peaks are reported, not bounded (see the README's table)."""
    static = simulate_every_step("new", 0.0, distance=0.01)["out"][0, 10]
    runs = {}
    for step, alpha in ((5e-4, 0.5), (2.5e-4, 0.5), (1e-3, 0.5), (5e-4, 0.25), (5e-4, 1.0)):
        r = simulate_every_step("new", 7.5e-3, distance=5.0 * 0.3, step=step, alpha=alpha)
        assert r["message"] == ""
        runs[(step, alpha)] = flange_episode(r, static)
    base = runs[(5e-4, 0.5)]
    for key, ep in runs.items():
        assert abs(ep["impulse_Ns"] - base["impulse_Ns"]) < 0.15 * base["abs_impulse_Ns"], key
        assert abs(ep["t_leave_s"] - base["t_leave_s"]) < 2e-3, key


# -- (f) with friction: the initial state, and where the wheel leaves its flange -------------
@pytest.fixture(scope="module")
def friction_runs():
    """Default friction (0.4), damping and step, from the issue's flange starts, 70 ms (the
    slide down the flange, the flight off it, the landing on the tread), every step."""
    return {(p, y): simulate_every_step(p, y, distance=5.0 * 0.07)
            for p, y in (("new", 7.5e-3), ("worn", 9e-3))}


@pytest.mark.parametrize("profile, y0", [("new", 7.5e-3), ("worn", 9e-3)])
def test_initial_state_carries_the_creep_forces_of_the_start(friction_runs, profile, y0):
    """With friction the consistent initial state includes the creep forces acting at t = 0
    (the rolling-radius difference's longitudinal creep, about 2 / 1.4 kN new, and their
    vertical and roll components): at t = 0 the reference's normal forces (N + N2 per side)
    equal the rigid balance at rest with those friction forces applied
    (flange_rigid.rigid_balance_along) within 0.05 % of W (8.9 N: the elastic state's contact
    angles differ from the rigid ones by the Hertz approach, about 20 um on profile curvatures
    up to 50 1/m, 1 mrad, 0.1 % of N), so no step load meets the roll mode at release.
    Measured (2026-12-17): new 5236.4 / 7682.0 N against 5237.4 / 7682.0 N, worn 4956.7 /
    7604.3 N against 4958.0 / 7604.2 N. Seen red once each: the initial state solved without
    friction (a temporary edit of _initial_state) starts new at 5255.2 / 7658.1 N (right 24 N
    off), worn 4960.8 / 7582.4 N (22 N); started 10 um high (a temporary edit of
    add_reference_wheelset) 3154.8 / 2765.1 N."""
    r = friction_runs[profile, y0]
    o, e = r["out"], r["extra"]
    b = rigid_balance_along({k: v[:1] for k, v in r.items() if k in ("out", "q", "v")}
                            | {"track": r["track"]})
    assert abs(o[0, 11]) > 500.0            # creep forces act at t = 0 (longitudinal, left)
    print(f"{profile}: t = 0 N_L, N_R {o[0, 10] + e[0, 0]:.1f} / {o[0, 24] + e[0, 2]:.1f} N, rigid "
          f"{b['N_left'][0]:.1f} / {b['N_right'][0]:.1f} N")
    assert o[0, 10] + e[0, 0] == pytest.approx(b["N_left"][0], abs=0.0005 * W)
    assert o[0, 24] + e[0, 2] == pytest.approx(b["N_right"][0], abs=0.0005 * W)


@pytest.mark.parametrize("profile, y0", [("new", 7.5e-3), ("worn", 9e-3)])
def test_the_wheel_leaves_its_flange_where_the_rigid_balance_needs_tension(friction_runs,
                                                                          profile, y0):
    """The reference's loss of contact on the flange (README, 'Flights at the flange start')
    against the rigid wheelset along the same trajectory with the same friction forces
    (flange_rigid.rigid_balance_along: the exact search geometry and Newton's laws, not the
    reference's normal-force law). Approaching the flange's steepest angle (1.225 rad, new
    y' = 6.40 mm) the rigid path z(y'), roll(y') is convex (new: dz/dy' 4.1 at 6.60 mm, 12.8 at
    6.40 mm), and at the sliding speed of 18-26 mm/s its curvature terms need more than
    gravity: the rigid flange force turns negative. The reference must lose its flange contact
    there, not before: no earlier than 2 ms before the rigid force first turns negative (the
    roll mode's ringing, +-1.9 kN, over the rigid force's fall of about 500 N/ms) and no later
    than 5 ms after it (a Hertzian contact unloads with a vanishing stiffness; check (c)).
    Measured (2026-12-17): new rigid < 0 from 43.0 ms, contact lost at 44.5 ms; worn 40.0 /
    42.0 ms (alpha = 10 s/m: 44.0 / 47.5 ms and 40.5 / 43.5 ms). Seen red once: the wheelset
    started 10 um above its consistent height (a temporary edit of add_reference_wheelset, a
    drop at release) rings harder: worn rigid < 0 from 36.5 ms, contact lost at 42.0 ms (new
    41.0 / 41.5 ms stays within). Not seen by it: a 10 % error in the contact forces' roll
    moment (the run then keeps its flange contact, and so does the rigid balance along it)."""
    r = friction_runs[profile, y0]
    t, e = r["t"], r["extra"]
    b = rigid_balance_along(r)
    lost = e[:, 6] < 1
    assert np.any(lost), "the reference never loses its flange contact"
    t_loss = t[lost][0]
    tension = (b["N_left"] < 0.0) & (t > 5e-3)
    assert np.any(tension[t <= t_loss + 5e-3]), "lost where the rigid balance keeps contact"
    t_rigid = t[tension][0]
    print(f"{profile}: rigid flange force < 0 from {t_rigid * 1e3:.1f} ms, contact lost at "
          f"{t_loss * 1e3:.1f} ms")
    assert t_rigid - 2e-3 <= t_loss <= t_rigid + 5e-3, (t_rigid, t_loss)


SLOW = __import__("os").environ.get("EXURAIL_SLOW", "") == "1"


@pytest.mark.skipif(not SLOW, reason="two 30 m reference runs, about 40 s: EXURAIL_SLOW=1")
@pytest.mark.parametrize("profile, y0", [("new", "0.0075"), ("worn", "0.009")])
def test_contract_command_completes_with_the_calibrated_damping(tmp_path, profile, y0):
    """A record of a calibration, not a validation (README, 'Flights at the flange start',
    option (a)): with reference_damping_spm = 5 s/m (ten times steel's upper value; a
    restitution of 0.47 at 0.13 m/s) the issue's contract command for the reference exits 0,
    writes DIR/<profile>_reference.csv, starts in flange contact (delta > 0.5 rad) and the
    calibration's effect holds: no flight of either wheel lasts 30 ms (summary.json
    ``flights``: ``longest_s`` < 0.03 s; the old stop's limit, which the calibration was chosen
    to pass). Measured (2026-12-17): both complete (new 18 s, worn 15 s of solve); longest
    flight (left wheel) 24.5 ms new, 25.5 ms worn. Seen red once (2026-12-17): at the default
    damping 0.5 s/m in the command the longest flights are 53.0 / 57.5 ms. Seen red once, while
    the reference still stopped on any flight over 30 ms: with 0.5 s/m in the
    command both exited 1 (lift-off at 0.0925 / 0.09 s). Since 2026-12-17 the reference flies
    and lands and the contract completes at the default damping as well
    (tests/test_reference_flights.py): the longest-flight bound is what tells the calibration
    from the default."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    cmd = [sys.executable, "-m", "exurail", "run", "--method", "reference", "--profile", profile,
           "--set", f"y0_m={y0}", "--set", "irregularities=none", "--set", "distance_m=30",
           "--set", "reference_damping_spm=5", "--out", str(tmp_path)]
    env = dict(__import__("os").environ, PYTHONPATH=str(root))
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=root)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
    import csv
    with open(tmp_path / f"{profile}_reference.csv") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head = rows[0]
    assert float(rows[1][head.index("delta_left_rad")]) > 0.5
    import json
    flights = json.loads((tmp_path / "summary.json").read_text())["runs"][0]["flights"]
    longest = {side: flights[side]["longest_s"] for side in ("left", "right")}
    print(f"{profile}, alpha = 5 s/m: longest flight {longest}")
    assert max(longest.values()) < 0.03, longest
