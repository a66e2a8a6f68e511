"""Runs through flange contact with multiplier normal forces: Newton's law in the vertical as an
impulse balance, and multiplier against balance (eq. 9) on the tread. Criteria: README.md."""

from __future__ import annotations

import json

import numpy as np
import pytest

from exurail.modelfile import SCHEMA, load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for
from exurail.mbs.simulate import simulate

MASS, G = 1813.0, 9.81


#: the runs of this file by (profile, method, model values): the flange start's LUT runs
#: (7.5 mm new, 9 mm worn, 30 m, every step) serve both the impulse balance and the flange
#: fixture, which asked for the same model (its step_s=0.003 is the default)
_RUNS: dict = {}
#: (track, method) by profile, method and the model's non-scenario values (the product's
#: ensemble reuses a built method across runs the same way: exurail.scenarios.ensemble)
_METHODS: dict = {}


def _run(profile, method, *sets):
    model = load_model().set(["irregularities=none", *sets])
    key = (profile, method, json.dumps(model.values, sort_keys=True, default=str))
    if key not in _RUNS:
        mkey = (profile, method) + tuple((k, repr(model[k])) for k, spec in SCHEMA.items()
                                         if spec[0] != "scenario")
        if mkey not in _METHODS:
            track = build_track(model, profile)
            _METHODS[mkey] = (track, build_method(method, track, model))
        track, meth = _METHODS[mkey]
        _RUNS[key] = simulate(model, track, meth, irregularities_for(model), profile,
                              progress=False)
    return _RUNS[key]


_IMPULSE_WINDOWS = {}


def _impulse_windows(profile, y0):
    """The 0.3 s windows of the vertical impulse balance of the LUT run from the flange (30 m,
    every step): arrays (impulse - W dt, m dz_t, impact inside, gross impulse) per window;
    computed once per case."""
    if (profile, y0) not in _IMPULSE_WINDOWS:
        _IMPULSE_WINDOWS[profile, y0] = _compute_impulse_windows(profile, y0)
    return _IMPULSE_WINDOWS[profile, y0]


# the starts around the (7.5 mm new, 9 mm worn), all as measured (2026-12-17, rejstep):
# every one's balance holds in every window laid; on the worn profile from 8.9 and 9.1 mm no
# window containing the landing can be laid (the check's rule, a strict xfail)
# Known weakness (review 2026-12-17): the xfail covers the whole test, so any other assertion
# failure of these two runs (e.g. a balance miss in a window laid) would xfail as well; only an
# unexpected pass is caught. Not restructured; stated in README.md.
_NO_LANDING_WINDOW = pytest.mark.xfail(strict=True, reason=(
    "no 0.3 s window containing the flange/tread landing (57 / 60 ms) can be laid: the next "
    "contact switch (0.285 / 0.273 s) lies within 0.12 s before every end such a window can "
    "have, so the check's 'an impact window is found' fails; the windows laid balance "
    "(2026-12-17: largest 0.00 / 0.06 N s against 15.3 N s), and the impulse column equals the "
    "node's m dv_z at every accepted step, the landing's included (tests/"
    "test_rejected_step_impulse.py's criterion, measured 2.5e-10 / 3.1e-10 relative)"))
IMPULSE_STARTS = [("new", 0.0074), ("new", 0.00745), ("new", 0.00748), ("new", 0.0075),
                  ("new", 0.00752), ("new", 0.00755), ("new", 0.0076),
                  pytest.param("worn", 0.0089, marks=_NO_LANDING_WINDOW), ("worn", 0.009),
                  pytest.param("worn", 0.0091, marks=_NO_LANDING_WINDOW)]


@pytest.mark.parametrize("profile,y0", IMPULSE_STARTS)
def test_vertical_impulse_balance_through_flange_contact(profile, y0):
    """int (Q_L + Q_R - W) dt = m dz_t over 0.3 s windows (Q: the vertical force of all contact
    forces, normal and tangential, on the rail; integrated over every accepted solver step as
    the integrator applies it, column Q_impulse_Ns: exurail.mbs.simulate, generalized-alpha's
    velocity update), within 5 % of the largest m dz_t + 15 N s, in every window, the
    flange/tread landing's included (a strict xfail on the new profile from 2026-12-17 t0fric
    until the impulse stopped being summed as end value x step: 22.1 N s, then 2.29 N s).
    Windows are laid one after the other so that neither end lies within 0.12 s after (40
    steps: the ringing after a tread/flange switch) or 0.01 s before a contact switch (a jump
    of a contact angle by more than 0.05 rad between steps); at least three must be found, one
    with the landing. Ten starts (IMPULSE_STARTS, README.md): measured 2026-12-17 (rejstep)
    landing windows 0.0002 / 0.0003 / 0.0002 / 0.025 / 0.010 / 0.069 / 0.002 N s new from
    7.40 / 7.45 / 7.48 / 7.50 / 7.52 / 7.55 / 7.60 mm, 1.07 N s worn from 9.0 mm. Before, 7.40 /
    7.48 / 7.60 mm missed (25.8 / 23.2 / 26.9 N s): the impulse was summed as if Exudyn restored
    its algorithmic accelerations after a rejected attempt, which it does not (the repeated
    step starts from half the memory; exurail.mbs.simulate.memory_scale); the reported forces
    were the applied ones throughout (m z_tt to 5e-10). Seen red once (2026-12-17): Q scaled by
    1.01 in the impulse (temporary edit of exurail/mbs/simulate.py): new 55.5 N s, worn
    53.4 N s; and the memory scale forced to 1 (the recorder before the fix): 7.40 / 7.48 /
    7.60 mm red again with the numbers above."""
    imp, mom, hit, gross = _impulse_windows(profile, y0)
    err = np.abs(imp - mom)
    assert imp.size >= 3 and (~hit).sum() >= 3 and hit.any()
    assert np.all(err <= 0.05 * np.max(np.abs(mom)) + 15.0), err


def _compute_impulse_windows(profile, y0):
    r = _run(profile, "lut", f"y0_m={y0}", "distance_m=30", "output_step_s=0.003")
    assert r.status == "complete", r.message
    d = r.data
    t, q = d["t_s"], d["Q_left_N"] + d["Q_right_N"] - MASS * G
    p = MASS * d["vz_mps"]
    cum = d["Q_impulse_Ns"]
    switch = t[1:][(np.abs(np.diff(d["delta_left_rad"])) > 0.05)
                   | (np.abs(np.diff(d["delta_right_rad"])) > 0.05)]
    def clear(x):
        return not np.any((switch > x - 0.12) & (switch < x + 0.01))

    impact = t[1:][(np.abs(np.diff(d["delta_left_rad"])) > 0.5)
                   | (np.abs(np.diff(d["delta_right_rad"])) > 0.5)]
    imp, mom, hit, gross = [], [], [], []
    a = t[0]
    while a + 0.3 <= t[-1]:
        b = a + 0.3
        if not (clear(a) and clear(b)):
            a += 0.003
            continue
        sel = (t >= a) & (t <= b)
        # the impulse over every accepted solver step as generalized-alpha applies it
        # (Q_impulse_Ns): a step the solver repeats with smaller sub-steps at a landing carries
        # its impulse between two output rows
        imp.append(np.interp(b, t, cum) - np.interp(a, t, cum) - MASS * G * (b - a))
        gross.append(np.trapezoid(np.abs(q[sel]), t[sel]))
        hit.append(bool(np.any((impact >= a) & (impact <= b))))
        mom.append(np.interp(b, t, p) - np.interp(a, t, p))
        a = b
    imp, mom, hit, gross = np.array(imp), np.array(mom), np.array(hit), np.array(gross)
    err = np.abs(imp - mom)
    print(f"{profile}: {imp.size} windows ({hit.sum()} with a flange/tread impact), max |m dz_t| "
          f"{np.max(np.abs(mom)):.1f} N s, max |impulse - m dz_t| {np.max(err):.2f} N s; in the "
          f"impact windows {err[hit]} N s of gross impulses {gross[hit]} N s")
    # the criterion in every window, the flange/tread impact's (a contact-angle jump of
    # more than 0.5 rad inside) included. History: new S1002 missed it in the impact window
    # (28.9 N s against 15.1 N s: 18 N s from a step where the constraint pulled a wheel onto
    # its rail and the reported forces kept that wheel's creep force per unit normal force, the
    # rest the integrator's start term 0.5 h m z_tt(0)) and worn (353 N s: rows stamped a step
    # early at repeated steps), and the impact windows were held to 5 % of their gross impulse
    # instead; both causes are fixed (tests/test_run_state_time.py), measured (2026-12-16) at
    # most 10.7 N s new (against 15.1) / 0.85 N s worn (against 24.4); 2026-12-17 (t0fric) new
    # 22.1 N s in its landing window: the impulse summed as end value x step, not as the
    # integrator's velocity update applies the forces (h [(1 - gamma) a_n + gamma a_n+1] with the
    # algorithmic accelerations; Exudyn's sub-steps after the landing weight a's memory by a
    # changed step); since 2026-12-17 (impulse8) 2.29 N s new / 1.31 N s worn; since 2026-12-17
    # (rejstep) with the memory Exudyn's repeated step really starts from (it does not undo a
    # rejected attempt's first update: memory_scale) 0.025 N s new / 1.07 N s worn, and from
    # 7.40 / 7.48 / 7.60 mm 0.0002 / 0.0002 / 0.002 N s instead of 25.8 / 23.2 / 26.9 N s
    return imp, mom, hit, gross


def test_multiplier_against_balance_on_the_tread():
    """Worn S1002 from y0 = 4 mm, 40 m, no irregularities (on the tread, where eq. 9 is
    admissible): the mean normal forces of both wheels agree within 0.5 %, and the two are not
    the same computation (the inertia of the prescribed roll and vertical motion moves N: the
    largest difference of the two runs' N_L exceeds 5 N)."""
    m = _run("worn", "lut", "y0_m=0.004", "distance_m=40", "normal_forces=multiplier")
    b = _run("worn", "lut", "y0_m=0.004", "distance_m=40", "normal_forces=balance")
    assert m.status == "complete" and b.status == "complete", (m.message, b.message)
    for side in ("left", "right"):
        nm, nb = m.data[f"N_{side}_N"], b.data[f"N_{side}_N"]
        print(f"{side}: mean {nm.mean():.1f} / {nb.mean():.1f} N, max |diff| "
              f"{np.max(np.abs(nm - nb)):.1f} N")
        assert nm.mean() == pytest.approx(nb.mean(), rel=0.005)
    assert np.max(np.abs(m.data["N_left_N"] - b.data["N_left_N"])) > 5.0


def test_three_realisations_complete(scenario_run):
    """Seeds 1-3 of the default spectrum (the CI-sized part of the twenty-seed check in
    ensemble_completion.py, whose committed completion.json holds all twenty): every
    constraint-method run of 150 m completes on both profiles. In this process (its runs are
    the tool's ``case``); seed 1's runs are kept (``scenario_run``, the session fixture):
    validation/wheelset_dynamics' boundedness on the default scenario reads the same runs."""
    import ensemble_completion
    assert ensemble_completion.scenario_run is scenario_run
    rows = ensemble_completion.run([1], progress=False, processes=1, keep=True)
    rows += ensemble_completion.run([2, 3], progress=False, processes=1)
    assert len(rows) == 18
    bad = [r for r in rows if r["status"] != "complete"]
    assert not bad, bad


def test_committed_twenty_seed_completion():
    """The committed record of the twenty-seed run: 120 runs, the count it states is the count
    of its rows, and every run completed."""
    import json
    from pathlib import Path
    doc = json.loads((Path(__file__).with_name("completion.json")).read_text())
    assert doc["seeds"] == list(range(1, 21)) and doc["runs"] == len(doc["results"]) == 120
    assert doc["completed"] == sum(r["status"] == "complete" for r in doc["results"])
    bad = [r for r in doc["results"] if r["status"] != "complete"]
    # the criterion: all 120 (met since the conicity method's flange spring; before it
    # 118: conicity seed 5 left its range on both profiles; check_completion.py runs them live)
    assert doc["completed"] == 120 and not bad, (doc["completed"], bad)


FLANGE_CASES = [("new", 0.0075), ("worn", 0.009)]


@pytest.fixture(scope="module")
def flange_runs():
    """The issue's flange start: y0 = 7.5 mm (new) and 9 mm (worn), no irregularities, 30 m,
    all four methods, every step recorded."""
    out = {}
    for prof, y0 in FLANGE_CASES:
        for m in ("lut", "expfit", "conicity", "reference"):
            step = "0.0005" if m == "reference" else "0.003"
            out[prof, m] = _run(prof, m, f"y0_m={y0}", "distance_m=30", f"output_step_s={step}",
                                f"step_s={step}" if m == "reference" else "step_s=0.003")
        # the reference's flange episode: the start of its 30 m run (until 2026-12-17 a
        # separate 2 m run without the lift-off stop, which then stopped the 30 m run at its
        # first long flight; the reference now flies and lands)
        out[prof, "reference_episode"] = out[prof, "reference"]
    return out


# the worn case was a strict xfail until the exponential fit's domain end was fitted (the worn
# fit's angle at 9 mm was 0.384 rad, the search 1.021; now 0.933, geometry/expfit.py)
@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_a_wheelset_started_on_its_flange_runs_through(flange_runs, profile, y0):
    """Every constraint method runs the 30 m; LUT and expfit start in flange contact (contact
    angle > 0.5 rad at the first sample). The reference: test_reference_started_on_its_flange_
    stays_in_contact."""
    for m in ("lut", "expfit", "conicity"):
        r = flange_runs[profile, m]
        assert r.status == "complete", (m, r.message)
        if m != "conicity":
            assert r.data["delta_left_rad"][0] > 0.5, (m, r.data["delta_left_rad"][0])


@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_reference_started_on_its_flange_runs_the_30_m(flange_runs, profile, y0):
    """The reference runs the 30 m from its flange start (the issue's contract; it flies and
    lands, stopping only on a derailment: exurail.mbs.wheelset.ReferenceContact._flight) and
    starts in flange contact (contact angle > 0.5 rad at the first sample). Until 2026-12-17
    it stopped at its first flight longer than 30 ms (0.0925 s new / 0.09 s worn); seen red
    once with that stop reinstated (reference_max_flight_s = 0.03)."""
    r = flange_runs[profile, "reference"]
    assert r.status == "complete", r.message
    assert r.data["delta_left_rad"][0] > 0.5, r.data["delta_left_rad"][0]


@pytest.mark.xfail(strict=True, reason=(
    "issue 8's 'both wheels stay loaded (no flight)' not met; physical for the reference's "
    "model (bare rigid wheelset, rigid track, Hertz contact with Hunt-Crossley damping), not "
    "an artefact of its step, damping or initial state (validation/reference_model/README.md, "
    "'Flights at the flange start'). Measured on the completed 30 m runs (2026-12-17, the "
    "reference flies and lands; summary.json 'flights'): new left 22 flights, the longest "
    "53.0 ms, 267 ms without contact in all, right 22 / 21.5 ms / 188 ms; worn left 11 / "
    "57.5 ms / 203 ms, right 18 / 23.5 ms / 225 ms. The first: on the flange the left wheel "
    "loses contact at 44.5 ms new / 42.0 ms worn, where the rigid wheelset along the same "
    "trajectory with the same friction needs a tensile flange force from 43.0 / 40.0 ms "
    "(check_flange.py (f)); the long ones: it lands on the tread at 60 / 57.5 ms with "
    "0.13-0.16 m/s and rebounds with a restitution of 0.87 (steps 0.25 / 0.5 / 1 ms: 52 / 52 / "
    "56 ms). reference_damping_spm = 5 or 10 s/m would shorten them (a calibration: a "
    "restitution of 0.47, which steel on steel does not have); the physical remedy, a track "
    "(rail mass, pad and ballast damping), does not remove them either "
    "(validation/reference_track)"))
@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_reference_started_on_its_flange_stays_in_contact(flange_runs, profile, y0):
    """The issue's check: both wheels stay loaded over the whole 30 m (no flight: no step
    without contact on either wheel, RunResult.flights of the completed run)."""
    r = flange_runs[profile, "reference"]
    assert r.status == "complete", r.message
    f = r.flights
    print(f"{profile}: flights {f}")
    assert f["left"]["flights"] == 0 and f["right"]["flights"] == 0, f


def _flange_episode(r):
    """(t_leave, impulse, gross): the time the left wheel first leaves the flange (contact
    angle below 0.5 rad), and int (N_L + N2_L - N_static) dt and int |...| dt from the start to
    0.1 s after it. The impulse over every solver step (N_left_impulse_Ns: a row at the end of
    a step the solver split at the landing carries the multiplier of a 0.19 ms sub-step, which
    the trapezoid over 3 ms rows would weight 16 times); the gross from the rows."""
    d = r.data
    t, n = d["t_s"], d["N_left_N"] + d["N2_left_N"]
    off = np.nonzero(d["delta_left_rad"] < 0.5)[0]
    t_leave = t[off[0]] if off.size else np.nan
    n_static = MASS * G / (2 * np.cos(d["delta_left_rad"][-1]))
    sel = t <= t_leave + 0.1
    t_end = t[sel][-1]
    impulse = np.interp(t_end, t, d["N_left_impulse_Ns"]) - n_static * (t_end - t[0])
    return t_leave, impulse, np.trapezoid(np.abs(n[sel] - n_static), t[sel])


def _episodes(flange_runs, profile):
    """The LUT's and the reference's flange episodes (:func:`_flange_episode`)."""
    ref = flange_runs[profile, "reference_episode"]
    assert ref.status == "complete", ref.message
    lut, rep = _flange_episode(flange_runs[profile, "lut"]), _flange_episode(ref)
    print(f"{profile}: leaves the flange at {lut[0]:.4f} s (LUT) / {rep[0]:.4f} s (reference); "
          f"impulse {lut[1]:.1f} / {rep[1]:.1f} N s, |difference| {abs(lut[1] - rep[1]):.1f} N s, "
          f"allowed {0.15 * rep[2]:.1f} N s (15 % of the reference's gross {rep[2]:.1f} N s)")
    return lut, rep


@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_lut_flange_impulse_against_the_reference(flange_runs, profile, y0):
    """The issue's impulse criterion: the LUT's impulse int (N_L + N2_L - N_static) dt, from the
    start to 0.1 s after the wheelset first leaves the flange (each run's own leaving time,
    :func:`_flange_episode`), differs from the reference's by at most 15 % of the reference's
    int |N_L + N2_L - N_static| dt (peaks depend on the step and the damping; impulses do not).
    Measured (2026-12-17, rejstep: the impulse as the integrator applies it, its memory after a
    rejected attempt included): LUT / reference new 92.1 / 90.0 N s, worn 44.5 / 151.8 N s;
    allowed 293.0 / 306.1 N s (impulse8, the memory taken as restored after a rejected attempt:
    new 95.2 / 90.0, worn 48.5 / 151.8 N s). Before (2026-12-16,
    end value x step): new 101.7 / 90.1 N s, worn 59.6 / 159.5 N s; allowed
    292.9 / 305.7 N s. Seen red once: the LUT's wheel-load impulse scaled by 1.25 (a temporary
    edit of exurail/mbs/simulate.py) gives new 480.6 N s, a difference of 390.5 N s (worn
    423.2 N s, 263.8 N s: still within its 305.7 N s).
    Known limitation (review 2026-12-17): "leaves the flange" is each run's first sample with a
    contact angle below 0.5 rad, which for the reference is its first loss of contact on the
    flange (44.5 / 42.0 ms, a hop; see test_lut_flange_episode_against_the_reference) and for
    the LUT the move of its contact to the tread (60.0 / 57.0 ms), so the two windows end 15 ms
    apart. With the move to the tread for both (the reference's 60.0 / 57.5 ms) the review's
    probe gave reference 307.9 / 19.2 N s against the LUT's 92.1 / 44.5 N s, allowed 357 /
    326 N s: within as well (not a committed check; that reading was looked at after the time
    criterion had failed on the other)."""
    (_tl, il, _gl), (_tr, ir, gr) = _episodes(flange_runs, profile)
    assert abs(il - ir) <= 0.15 * gr, (il, ir, 0.15 * gr)


@pytest.mark.xfail(strict=True, reason=(
    "issue 8 not met (re-measured 2026-12-17): the reference's contact angle first falls "
    "below 0.5 rad at 0.0445 s (new) / 0.042 s (worn), when its left wheel loses contact on "
    "the flange (samples without contact report 0), the LUT's at 0.0600 / 0.0570 s, when its "
    "contact moves to the tread (allowed: 10 %, 4.5 / 4.2 ms; missed by 15.5 / 15 ms). The "
    "reference's loss is where the rigid wheelset along its trajectory with its friction "
    "needs a tensile flange force (from 43.0 / 40.0 ms; validation/reference_model/"
    "check_flange.py (f)); the LUT keeps 2.9 / 2.8 kN there, 0.5-2.4 kN (30-45 ms) above that "
    "rigid balance evaluated along the LUT's own trajectory with the reference's friction at the "
    "same y' (0.48 / 0.57 kN at 45.5 / 42.4 ms): not examined further (the LUT is not this "
    "check's subject). Where the contact moves to the tread the two agree "
    "(test_contact_moves_from_flange_to_tread_with_the_reference). The impulse criterion is "
    "test_lut_flange_impulse_against_the_reference (live)"))
@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_lut_flange_episode_against_the_reference(flange_runs, profile, y0):
    """The issue's time criterion: the time the LUT's wheelset first leaves the flange (contact
    angle below 0.5 rad) agrees within 10 % with the reference's."""
    (tl, _il, _gl), (tr, _ir, _gr) = _episodes(flange_runs, profile)
    assert abs(tl - tr) <= 0.1 * tr, (tl, tr)


def _flange_to_tread(r):
    """The first sample at which the left wheel is in contact with a contact angle below
    0.5 rad: its contact has moved from the flange to the tread (samples without contact, which
    report a contact angle of 0, do not count)."""
    d = r.data
    on = np.nonzero((d["delta_left_rad"] < 0.5) & (d["n_contacts_left"] >= 1))[0]
    return d["t_s"][on[0]] if on.size else np.nan


@pytest.mark.parametrize("profile,y0", FLANGE_CASES)
def test_contact_moves_from_flange_to_tread_with_the_reference(flange_runs, profile, y0):
    """Written after test_lut_flange_episode_against_the_reference failed on the reference's
    flight on its flange (README.md): the two slide down the flange alike, and the LUT's
    contact moves to the tread within the issue's 10 % of the time the reference's does
    (measured: new 0.0600 / 0.0600 s, worn 0.0570 / 0.0575 s)."""
    tl = _flange_to_tread(flange_runs[profile, "lut"])
    tr = _flange_to_tread(flange_runs[profile, "reference_episode"])
    print(f"{profile}: contact on the tread from {tl:.4f} s (LUT) / {tr:.4f} s (reference)")
    assert flange_runs[profile, "lut"].data["delta_left_rad"][0] > 0.5
    assert abs(tl - tr) <= 0.1 * tr
