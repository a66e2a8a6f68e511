"""The compliant normal contact of the constraint methods (model key ``flange_compliance``,
exurail.mbs.contact._compliant_at): both wheels' normal forces from a Hertz law with
Hunt-Crossley damping on the gap coordinates of the z/roll rows instead of the rigid contact.

Criteria stated before the tests were first run (2026-12-17): on ideal track a LUT wheelset
pressed into its flange (y0 = 6.5 mm, 5 m/s) carries, with the key on, the rigid solution's
normal forces within 3 % of the wheel load over the first 30 ms (failed: there the rigid
contact is the inadmissible one; replaced by a comparison with the reference model, below,
its tolerances set after seeing the numbers); the centred wheelset's
elastic approach is the reference model's penetration within 10 % (the same Hertz law, its
curvatures from the reference's online search, not from the LUT); the sweep's 30 m/s x1 cell
stops with the key off (the friction clip at the 70 deg flank, over its first 30 m, with the
cell's step) and completes with it on (over the whole cell: in its first 30 m the compliant
wheelset does not reach the flank).

Checked red (2026-12-17): with the key ignored (simulate's compliance forced off) three tests
fail (the 30 m/s cell stops on the friction clip at 26.2 m); with the gap force without its
B^-1 Phi term the flange press fails (N_L mean 283 kN against the reference's 4.1 kN); with
the Hertz constant doubled the static approach fails (10.1 um against 16.3 um)."""

import numpy as np
import pytest

from exurail.errors import InputError, ModelFileError
from exurail.mbs import contact as C
from exurail.mbs.simulate import simulate
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track, irregularities_for


def _run(method, sets, irr_sets=None):
    """One run through the sweep's path (:func:`simulate`); ``irr_sets``: the model whose
    irregularities are used (default: ``sets``'), so that a shorter run meets the same track."""
    model = load_model().set(sets)
    irr = irregularities_for(load_model().set(irr_sets) if irr_sets else model)
    track = build_track(model, "new")
    made = []
    orig = C.WheelRailContact.__init__

    def init(self, *a, **k):
        orig(self, *a, **k)
        made.append(self)
    C.WheelRailContact.__init__ = init
    try:
        r = simulate(model, track, build_method(method, track, model, {}), irr, "new",
                     progress=False)
    finally:
        C.WheelRailContact.__init__ = orig
    return r, (made[-1] if made else None)


def test_key_is_validated():
    with pytest.raises(ModelFileError, match="flange_compliance"):
        load_model().set(["flange_compliance=soft"])
    assert load_model()["flange_compliance"] == "off"


def test_flange_press_follows_the_reference_not_the_rigid_contact():
    """A LUT wheelset released on its left flange (y0 = 6.5 mm, 67.6 deg, mu tan(delta) = 0.97,
    ideal track, 5 m/s) for 30 ms: the rigid contact has no admissible normal force there (its
    left wheel is held at N = 0 from 3 to 18 ms, the Painleve-type state); the compliant one
    follows the reference model (elastic, online search). Measured 2026-12-17: N_L mean over
    the 30 ms 3818 N compliant, 4146 N reference, 539 N rigid; y at 30 ms 6.345 / 6.340 /
    6.314 mm. The tolerances (25 %, 0.012 mm) were set after seeing these numbers (the first
    criterion, the rigid solution's normal forces within 3 % of the wheel load, failed: the
    rigid one is the inadmissible one, 6.2 kN off): a guard, not a confirmation."""
    sets = ["speed_mps=5", "irregularity_scale=0", "y0_m=0.0065", "distance_m=0.15",
            "output_step_s=0.003"]
    ref, _ = _run("reference", sets)
    soft, e = _run("lut", sets + ["flange_compliance=hertz"])
    rigid, _ = _run("lut", sets)
    assert e.compliant
    for r in (ref, soft, rigid):
        assert r.status == "complete", r.message
    assert soft.data["delta_left_rad"][0] > 1.1          # on the flank, not the tread
    n_ref = np.mean(ref.data["N_left_N"] + ref.data["N2_left_N"])
    n_soft = np.mean(soft.data["N_left_N"])
    n_rigid = np.mean(rigid.data["N_left_N"])
    assert abs(n_soft - n_ref) < 0.25 * n_ref, (n_soft, n_ref)
    assert abs(n_rigid - n_ref) > 0.5 * n_ref, (n_rigid, n_ref)   # the case discriminates
    assert abs(soft.data["y_m"][-1] - ref.data["y_m"][-1]) < 1.2e-5
    # the normal force is that of the elastic approach: N > 0 only with -s > 0
    assert e.compliance_stats[0]["max_approach_m"][0] > 1e-6


def test_static_approach_is_the_reference_penetration():
    sets = ["speed_mps=5", "irregularity_scale=0", "distance_m=0.25"]
    soft, e = _run("lut", sets + ["flange_compliance=hertz"])
    ref, _ = _run("reference", sets)
    assert soft.status == "complete" and ref.status == "complete"
    pen_ref = ref.data["penetration_left_m"][-1]
    # the compliant wheelset's approach at its last state, from its last normal force and
    # the Hertz constant of its geometry (the same law the element applies)
    approach = e.compliance_stats[0]["max_approach_m"][0]
    assert pen_ref > 0.0
    assert abs(approach - pen_ref) < 0.10 * pen_ref, (approach, pen_ref)
    n_ref = ref.data["N_left_N"][-1] + ref.data["N2_left_N"][-1]     # both its points
    assert abs(soft.data["N_left_N"][-1] - n_ref) < 0.01 * n_ref


def test_30mps_cell_stops_rigid_and_completes_compliant():
    """The sweep's 30 m/s x1 cell (its 60 m track and step): the rigid LUT, run over its first
    30 m, stops at 26.1 m (the friction clip at the 70 deg flank, sweep.json 2026-12-17); the
    compliant one completes the cell, through the flank."""
    cell = ["speed_mps=30", "irregularity_scale=1", "distance_m=60"]
    # the cell's step: 60 m at 30 m/s is 667 steps of 2/667 s (simulation_settings rounds the
    # step count); 333 of them are 29.955 m (a run of 30 m would take 333 steps of 1/333 s,
    # and this sensitive cell then completes with the rigid contact too: measured)
    sets = cell[:2] + [f"distance_m={30.0 * 333 * 2.0 / 667}"]
    rigid, _ = _run("lut", sets, cell)
    assert rigid.status == "incomplete", "the rigid LUT was expected to stop at the flank"
    assert rigid.data["x_m"][-1] < 27.0
    # the compliant LUT over the whole cell (its trajectory differs from the rigid one's: in
    # its first 30 m it stays below 31 deg; over the 60 m it reaches the 70 deg flank)
    soft, e = _run("lut", cell + ["flange_compliance=hertz"])
    assert soft.status == "complete", soft.message
    st = e.compliance_stats[0]
    assert np.degrees(max(soft.data["delta_left_rad"].max(), soft.data["delta_right_rad"].max())) > 69
    assert st["steps"] > 600 and max(st["unloaded_steps"]) > 0     # it flew and landed
    assert max(st["max_N"]) < 1e6


def test_refused_combinations():
    model = load_model()
    track = build_track(model, "new")
    import exudyn as exu
    from exurail.track.irregularities import none as no_irregularities
    for name, kw, word in (("conicity", {}, "conicity"),
                           ("lut", {"liftoff": "flight"}, "flight"),
                           ("lut", {"normal_forces": "balance"}, "multiplier")):
        mbs = exu.SystemContainer().AddSystem()
        with pytest.raises(InputError, match=word):
            C.create_wheel_rail_contact(mbs, build_method(name, track, model, {}),
                                        no_irregularities(20.0, x_start=0.0), 5.0, x0=[0.0],
                                        flange_compliance="hertz", **kw)
