"""The vehicle's Exudyn pieces (exurail.mbs.vehicle, exurail.mbs.suspension): a bogie built from
them without the vehicle builder, with the primary suspension's load reaching the wheels' normal
forces through the z/roll constraint multipliers only (no user callable); the bump stop's
compiled force against its table; the axlebox connector independent of the spin; the vehicle
builder's items."""

from pathlib import Path

import numpy as np
import pytest

import exudyn as exu
from exudyn.itemInterface import Force, MarkerNodePosition

from exurail.mbs.contact import create_wheel_rail_contact, pre_step_hooks
from exurail.mbs.suspension import (create_lateral_bump_stop, create_primary_suspension,
                                    create_spring_damper)
from exurail.mbs.vehicle import create_bogie_frame, create_car_body, create_vehicle
from exurail.mbs.wheelset import simulation_settings
from exurail.methods.contact_forces import OUT_KEYS
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.track.irregularities import from_spec

ROOT = Path(__file__).resolve().parents[1]
K = {k: i for i, k in enumerate(OUT_KEYS)}


@pytest.fixture(scope="module")
def setup():
    m = load_model(ROOT / "models" / "manchester_vehicle").set(["irregularities=none"])
    track = build_track(m, "new")
    return m, track, build_method("conicity", track, m)


def test_bogie_from_pieces_suspension_load_enters_normal_forces_via_multipliers(setup):
    """A bogie: frame, two wheelsets with one contact element, four axlebox connectors carrying
    the frame's weight and an extra 80 kN on the frame. The contact element is told nothing
    about the suspension (static_load 0, no callable): its first sample carries the wheelset's
    weight only, and from the first solved step on every wheel carries its weight share plus
    the axleboxes' load, from the constraint multipliers."""
    m, track, meth = setup
    v = m.vehicle
    irr = from_spec("none", 30.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    V, xb, a = 20.0, 10.0, v.bogie_frame.semi_wheelbase_m
    contact = create_wheel_rail_contact(mbs, meth, irr, V, v.wheelset, x0=[xb + a, xb - a])
    z_rail = mbs.GetNodeParameter(contact.wheelsets[0].node, "referenceCoordinates")[2] - 0.46
    frame = create_bogie_frame(mbs, v.bogie_frame, x_m=xb, speed_mps=V, z_rail_m=z_rail)
    extra = 80e3
    mbs.AddLoad(Force(markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=frame.node)),
                      loadVector=[0, 0, -extra]))
    box = (v.bogie_frame.mass_kg * 9.81 + extra) / 4
    prim = [create_primary_suspension(mbs, frame, w, v.primary, preload_N=box)
            for w in contact.wheelsets]
    rows = []
    pre_step_hooks(mbs).hooks.append(lambda mbs_, t: rows.append(
        [w.last[K[f"force_Z_{s}"]] for w in contact.wheelsets for s in ("left", "right")]))
    mbs.Assemble()
    # each axlebox connector carries its preload at the start (upward on the frame)
    for p in prim:
        for o in p.objects:
            f = mbs.GetObjectOutput(o, exu.OutputVariableType.Force)
            assert -f[2] == pytest.approx(box, rel=1e-12)
    mbs.SolveDynamic(simulation_settings(0.15, 3e-3))
    q = np.array(rows)
    w_ws = v.wheelset.mass * 9.81
    assert q[0] == pytest.approx(np.full(4, w_ws / 2), rel=1e-9)       # no suspension known
    expected = (w_ws + 2 * box) / 2
    assert np.abs(q[2:] / expected - 1).max() < 1e-6, q[2:].min()


def test_bump_stop_force_is_the_table(setup):
    m, _t, _me = setup
    bump = m.vehicle.secondary.bump_stop
    for u in (0.0, 0.02, 0.027, -0.031, 0.0449, -0.061, 0.066):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        f = create_bogie_frame(mbs, m.vehicle.bogie_frame, 0.0, 1.0)
        b = create_car_body(mbs, m.vehicle.car_body, 0.0, 1.0)
        ind, keep = create_lateral_bump_stop(mbs, f, b, bump, 0.0, 0.65)
        mbs.SetNodeParameter(b.node, "initialCoordinates", [0.0, u, 0, 0, 0, 0])
        mbs.Assemble()
        fy = mbs.GetObjectOutput(ind.object, exu.OutputVariableType.Force)[1]
        assert fy == pytest.approx(bump.force(u), rel=1e-9, abs=1e-6), u


def test_axlebox_connector_ignores_the_spin(setup):
    """The axlebox markers sit on the axle axis: the connector's force is the same whatever
    the wheelset's spin angle (a marker off the axis would circle with it)."""
    m, _t, meth = setup
    v = m.vehicle
    forces = []
    for spin in (0.0, 0.7, 1234.5):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        c = create_wheel_rail_contact(mbs, meth, from_spec("none", 10.0), 5.0, v.wheelset,
                                      x0=[1.0])
        w = c.wheelsets[0]
        z_rail = mbs.GetNodeParameter(w.node, "referenceCoordinates")[2] - 0.46
        frame = create_bogie_frame(mbs, v.bogie_frame, 1.0 - 1.28, 5.0, z_rail_m=z_rail)
        p = create_primary_suspension(mbs, frame, w, v.primary, preload_N=1000.0)
        ini = list(mbs.GetNodeParameter(w.node, "initialCoordinates"))
        ini[1] += 0.002            # a lateral deflection, so the force is not only the preload
        ini[5] = spin
        mbs.SetNodeParameter(w.node, "initialCoordinates", ini)
        mbs.Assemble()
        forces.append([mbs.GetObjectOutput(o, exu.OutputVariableType.Force) for o in p.objects])
    f = np.array(forces)
    assert abs(f[0, 0, 1]) == pytest.approx(v.primary.stiffness_y_Npm * 0.002, rel=1e-9)
    assert np.abs(f - f[0]).max() < 1e-6


def test_create_vehicle_items(setup):
    m, _t, meth = setup
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, m.vehicle, meth, from_spec("none", 40.0), 30.0, x0_m=15.0)
    assert len(veh.wheelsets) == 4 and len(veh.frames) == 2 and veh.contact is not None
    x = [mbs.GetNodeParameter(w.node, "referenceCoordinates")[0] for w in veh.wheelsets]
    assert x == pytest.approx([25.78, 23.22, 6.78, 4.22])
    assert len(veh.primary) == 4 and len(veh.secondary) == 2
    assert len(veh.connectors) == 4 * 2 + 2 * 4
    # no connector has a Python user function; the bump stops' is a compiled symbolic one
    bumps = [s.bump_stop.object for s in veh.secondary]
    for o in veh.connectors:
        ufs = {k: u for k, u in mbs.GetObject(o).items() if k.endswith("UserFunction")}
        for k, u in ufs.items():
            if o in bumps and k == "springForceUserFunction":
                assert isinstance(u, dict) and u["type"] == "Symbolic", u
            else:
                assert u == 0, (o, k, u)
    mbs.Assemble()
    for s in veh.secondary:
        for o in (s.left.object, s.right.object):
            f = mbs.GetObjectOutput(o, exu.OutputVariableType.Force)
            assert -f[2] == pytest.approx(32000 * 9.81 / 4, rel=1e-12)


def test_balance_normal_forces_are_refused_for_the_reference_and_checked(setup):
    """eq. 9 is for the constraint methods (the reference's normal forces are elastic); the
    connectors eq. 9 reads are checked when they are registered."""
    from exurail.errors import InputError
    m, track, meth = setup
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    with pytest.raises(InputError, match="reference's normal forces are elastic"):
        create_vehicle(mbs, m.vehicle, build_method("reference", track, m),
                       from_spec("none", 40.0), 30.0, x0_m=15.0, normal_forces="balance")
    with pytest.raises(InputError, match="expected 'multiplier' or 'balance'"):
        create_vehicle(mbs, m.vehicle, meth, from_spec("none", 40.0), 30.0, x0_m=15.0,
                       normal_forces="quasi-static")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, m.vehicle, meth, from_spec("none", 40.0), 30.0, x0_m=15.0,
                         normal_forces="balance")
    c, p = veh.contact, veh.primary[0]
    assert [len(x) for x in c.connector_loads] == [2, 2, 2, 2]
    with pytest.raises(InputError, match="not on wheelset 1's body"):
        c.add_connector_load(mbs, 1, p.left.object, p.left.markers[0])
    with pytest.raises(InputError, match="not one of connector"):
        c.add_connector_load(mbs, 0, p.left.object, p.right.markers[0])
    with pytest.raises(InputError, match="only ConnectorCartesianSpringDamper"):
        c.add_connector_load(mbs, 0, veh.secondary[0].rotational.object, p.left.markers[0])
    with pytest.raises(InputError, match="wheelset 7"):
        c.add_connector_load(mbs, 7, p.left.object, p.left.markers[0])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, m.vehicle, meth, from_spec("none", 40.0), 30.0, x0_m=15.0)
    p = veh.primary[0]
    with pytest.raises(InputError, match="multiplier"):
        veh.contact.add_connector_load(mbs, 0, p.left.object, p.left.markers[0])


def test_balance_follows_the_connectors_not_a_law_of_its_own(setup):
    """eq. 9 reads Exudyn's connector outputs: the front wheelset's left axlebox stiffness
    doubled in Exudyn after the vehicle is built (its offset kept, so its force doubles to
    -2 P) changes that wheelset's eq. 9 loads to -(m g + 3 P) and the roll moment -d P, and its
    wheels' vertical forces follow (left more loaded) from the first sample; the other
    wheelsets are unchanged."""
    m, _t, meth = setup
    v = m.vehicle
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, v, meth, from_spec("none", 40.0), 30.0, x0_m=15.0,
                         normal_forces="balance")
    left = veh.primary[0].left.object
    k = np.array(mbs.GetObjectParameter(left, "stiffness"), dtype=float)
    mbs.SetObjectParameter(left, "stiffness", (k * [1.0, 1.0, 2.0]).tolist())
    rows = []
    pre_step_hooks(mbs).hooks.append(lambda mbs_, t: rows.append(
        (veh.contact.loads.copy(), [w.last[K[f"force_Z_{s}"]] for w in veh.wheelsets
                                    for s in ("left", "right")])))
    mbs.Assemble()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(simulation_settings(3e-3, 3e-3))
    finally:
        exu.config.printToConsole = True
    loads, q = rows[0]
    P, d = v.primary_static_force_N(), v.primary.lateral_semi_spacing_m
    w = v.wheelset.mass * v.wheelset.gravity
    assert loads[0] == pytest.approx([-(w + 3 * P), -d * P], rel=1e-9)
    for j in (1, 2, 3):
        assert loads[j] == pytest.approx([-(w + 2 * P), 0.0], rel=1e-9, abs=1e-6)
    assert q[0] + q[1] == pytest.approx(w + 3 * P, rel=1e-6)
    assert q[0] - q[1] > 0.5 * P          # the doubled left axlebox loads the left wheel
    assert q[2:] == pytest.approx(np.full(6, w / 2 + P), rel=1e-6)


def test_corotating_connectors_carry_the_preloads_and_ignore_the_spin(setup):
    """The co-rotating suspension (issue 12): at the start every side spring and axlebox
    carries its preload upward on its upper body (global axes, ``force_on_upper``), and a
    primary connector's force does not depend on the wheelset's spin angle."""
    from exurail.mbs.suspension import force_on_upper
    m, _t, meth = setup
    v = m.vehicle
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    veh = create_vehicle(mbs, v, meth, from_spec("none", 40.0), 30.0, x0_m=15.0,
                         corotating_suspension=True)
    assert all(p.left.corotating and p.right.corotating for p in veh.primary)
    mbs.Assemble()
    for s in veh.secondary:
        for side in (s.left, s.right):
            assert force_on_upper(mbs, side) == pytest.approx(
                [0, 0, v.secondary_static_force_N()], rel=1e-12, abs=1e-6)
        assert np.abs(force_on_upper(mbs, s.bump_stop)).max() < 1e-9
    for p in veh.primary:
        for side in (p.left, p.right):
            assert force_on_upper(mbs, side) == pytest.approx(
                [0, 0, v.primary_static_force_N()], rel=1e-12, abs=1e-6)
    with pytest.raises(Exception, match="corotating_suspension with normal_forces"):
        create_vehicle(exu.SystemContainer().AddSystem(), v, meth, from_spec("none", 40.0),
                       30.0, x0_m=15.0, normal_forces="balance", corotating_suspension=True)
    forces = []
    for spin in (0.0, 0.7, 3.3, 1234.5):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        c = create_wheel_rail_contact(mbs, meth, from_spec("none", 10.0), 5.0, v.wheelset,
                                      x0=[1.0])
        w = c.wheelsets[0]
        z_rail = mbs.GetNodeParameter(w.node, "referenceCoordinates")[2] - 0.46
        frame = create_bogie_frame(mbs, v.bogie_frame, 1.0 - 1.28, 5.0, z_rail_m=z_rail)
        p = create_primary_suspension(mbs, frame, w, v.primary, preload_N=1000.0,
                                      corotating=True)
        ini = list(mbs.GetNodeParameter(w.node, "initialCoordinates"))
        ini[1] += 0.002
        ini[5] = spin
        mbs.SetNodeParameter(w.node, "initialCoordinates", ini)
        mbs.Assemble()
        forces.append([force_on_upper(mbs, s) for s in (p.left, p.right)])
    f = np.array(forces)
    assert np.all(np.isfinite(f))
    assert f[0, 0, 1] == pytest.approx(v.primary.stiffness_y_Npm * 0.002, rel=1e-9)
    assert np.abs(f - f[0]).max() < 1e-6


def test_corotating_spring_turns_with_its_guide(setup):
    """A secondary side spring guided by the bogie frame: the frame rolled by 0.08 rad with the
    car body rolled with it (rigidly, about the spring's point) leaves the spring's force the
    preload along the frame's own (rolled) vertical; the Cartesian spring keeps it along the
    global vertical."""
    from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

    from exurail.mbs.suspension import create_secondary_suspension, force_on_upper
    m, _t, _meth = setup
    v = m.vehicle
    phi = 0.08
    out = {}
    for corot in (False, True):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        f = create_bogie_frame(mbs, v.bogie_frame, 0.0, 1.0)
        b = create_car_body(mbs, v.car_body, 0.0, 1.0)
        s = create_secondary_suspension(mbs, f, b, v.secondary, preload_N=1000.0,
                                        corotating=corot)
        # roll both bodies rigidly about the left spring's point
        pf = np.array(mbs.GetNodeParameter(f.node, "referenceCoordinates")[:3], dtype=float)
        pb = np.array(mbs.GetNodeParameter(b.node, "referenceCoordinates")[:3], dtype=float)
        z = pf[2] - f.cog_height_m + v.secondary.height_m
        c = np.array([0.0, v.secondary.lateral_semi_spacing_m, z])
        A = np.asarray(RotXYZ2RotationMatrix([phi, 0, 0]))
        for node, p in ((f.node, pf), (b.node, pb)):
            mbs.SetNodeParameter(node, "initialCoordinates",
                                 list(c + A @ (p - c) - p) + [phi, 0.0, 0.0])
        mbs.Assemble()
        out[corot] = force_on_upper(mbs, s.left)
    up = np.array([0.0, -np.sin(phi), np.cos(phi)])
    assert out[True] == pytest.approx(1000.0 * up, abs=1e-6)
    assert out[False] == pytest.approx([0.0, 0.0, 1000.0], abs=1e-6)
