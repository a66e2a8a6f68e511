"""A railway vehicle in Exudyn from its description (:mod:`exurail.vehicle.description`), built
in Exudyn's style: ``create_*(mbs, description, ...)`` adds items and returns their indices.

* :func:`create_car_body`, :func:`create_bogie_frame`: a rigid body on a Tait-Bryan node
  (x, y, z, roll, pitch, yaw; small angles), gravity, and ``dx/dt = V`` as a velocity-level
  coordinate constraint (no traction or braking: x is prescribed, the net longitudinal force
  goes into that constraint; no Python);
* the wheelsets and their contact: :func:`exurail.mbs.contact.create_wheel_rail_contact` (one
  element over all wheelsets; z and roll constrained to the contact geometry, normal forces
  from the constraint multipliers, which carry every force on the wheelset, the primary
  suspension's included; or with ``normal_forces="balance"`` from eq. 9, whose right-hand side
  gets the axlebox connectors' own force outputs of the previous step,
  :meth:`~exurail.mbs.contact.WheelRailContact.add_connector_load`) or, for a method with z and
  roll free (the reference),
  :func:`exurail.mbs.wheelset.add_reference_wheelset` per wheelset;
* the suspension: :mod:`exurail.mbs.suspension` (Exudyn's own connectors);
* :func:`create_vehicle`: all of it for a car body on two two-axle bogies.

Static equilibrium from the first sample: every vertical spring carries its static load at the
design position (the load path: car body weight over the 4 secondary sides, car body and frames
over the 8 axleboxes), and the wheelsets' t = 0 contact loads are their weight plus two
axlebox loads (``static_load``), so nothing moves on ideal track.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from exudyn.itemInterface import (CoordinateConstraint, Force, MarkerNodeCoordinate,
                                  MarkerNodePosition, NodePointGround, NodeRigidBodyRxyz,
                                  ObjectRigidBody)

from ..errors import InputError
from ..methods.registry import spec_of
from ..vehicle.description import BogieFrame, CarBody, Vehicle
from .contact import WheelRailContact, create_wheel_rail_contact, pre_step_hooks
from .suspension import (PrimaryIndices, SecondaryIndices, create_primary_suspension,
                         create_secondary_suspension)
from .wheelset import add_reference_wheelset


@dataclass
class BodyIndices:
    """A rigid body's items, as :func:`create_car_body` and :func:`create_bogie_frame` add them.

    Parameters
    ----------
    node : int
        the body's ``NodeRigidBodyRxyz`` (x, y, z, roll, pitch, yaw)
    body : int
        its ``ObjectRigidBody``
    marker : int
        the marker of its centre of mass (the node's position; gravity acts there)
    x_constraint : int
        the velocity-level coordinate constraint ``dx/dt = V``
    x_m : float
        its start station, absolute x [m]
    cog_height_m : float
        the height of its centre of mass above the top of rail [m]
    """

    node: int
    body: int
    marker: int
    x_constraint: int
    x_m: float
    cog_height_m: float


@dataclass
class VehicleIndices:
    """What :func:`create_vehicle` added to the system.

    Parameters
    ----------
    car_body : BodyIndices
        the car body
    frames : list of BodyIndices
        the bogie frames, front first
    wheelsets : list
        the wheelsets, front first (:class:`~exurail.mbs.wheelset.WheelsetContact` each)
    contact : WheelRailContact or None
        the contact element of a constraint method; None for the reference, whose wheelsets
        carry their own
    primary : list of PrimaryIndices
        the primary suspension per wheelset, front first
    secondary : list of SecondaryIndices
        the secondary suspension per bogie, front first
    vehicle : Vehicle or None
        the description the vehicle was built from
    frame_loads : FrameLoads or None
        on curved track the frame's fictitious loads on the car body and the bogie frames
        (:class:`exurail.mbs.curve.FrameLoads`); None on tangent track
    """

    car_body: BodyIndices
    frames: list
    wheelsets: list
    contact: WheelRailContact | None
    primary: list = field(default_factory=list)
    secondary: list = field(default_factory=list)
    vehicle: Vehicle | None = None
    #: the frame's fictitious loads on the car body and the bogie frames (curved track) or None
    frame_loads: object = None

    @property
    def connectors(self):
        """The object numbers of every suspension connector, primary then secondary."""
        out = []
        for p in self.primary:
            out += p.objects
        for s in self.secondary:
            out += s.objects
        return out


def _rigid_body(mbs, mass, inertia_xyz, x_m, z_m, speed_mps, gravity, height):
    if not speed_mps > 0:
        raise InputError(f"speed_mps = {speed_mps!r} must be positive")
    n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[float(x_m), 0.0, float(z_m), 0.0,
                                                            0.0, 0.0],
                                      initialVelocities=[float(speed_mps), 0, 0, 0, 0, 0]))
    b = mbs.AddObject(ObjectRigidBody(mass=float(mass), inertia=list(inertia_xyz) + [0, 0, 0],
                                      nodeNumber=n))
    m = mbs.AddMarker(MarkerNodePosition(nodeNumber=n))
    mbs.AddLoad(Force(markerNumber=m, loadVector=[0.0, 0.0, -float(mass) * float(gravity)]))
    g = mbs.AddNode(NodePointGround())
    mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0))
    mx = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
    xc = mbs.AddObject(CoordinateConstraint(markerNumbers=[mg, mx], offset=float(speed_mps),
                                            velocityLevel=True))
    return BodyIndices(n, b, m, xc, float(x_m), float(height))


def create_car_body(mbs, desc: CarBody, x_m: float, speed_mps: float, gravity: float = 9.81,
                    z_rail_m: float = 0.0) -> BodyIndices:
    """Add the car body: a rigid body with gravity whose station x moves at a prescribed speed.

    Its centre of mass (the node) starts at station ``x_m``, ``Y = 0``, ``desc.cog_height_m``
    above the top of rail, at rest except ``dx/dt = speed_mps`` (a velocity-level coordinate
    constraint to ground).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    desc : CarBody
        mass, inertias about the centre of mass and its height
    x_m : float
        start station of the centre of mass, absolute x [m]
    speed_mps : float
        the prescribed forward speed [m/s], > 0
    gravity : float
        gravitational acceleration [m/s^2], acting along ``-Z``
    z_rail_m : float
        the height of the top of rail in Exudyn's z [m]

    Returns
    -------
    BodyIndices
        the body's items

    Raises
    ------
    InputError
        if ``speed_mps`` is not positive
    """
    return _rigid_body(mbs, desc.mass_kg, (desc.inertia_roll_kgm2, desc.inertia_pitch_kgm2,
                                           desc.inertia_yaw_kgm2), x_m,
                       z_rail_m + desc.cog_height_m, speed_mps, gravity, desc.cog_height_m)


def create_bogie_frame(mbs, desc: BogieFrame, x_m: float, speed_mps: float,
                       gravity: float = 9.81, z_rail_m: float = 0.0) -> BodyIndices:
    """Add a bogie frame: a rigid body with gravity whose station x moves at a prescribed speed.

    Its centre of mass (the node) starts at station ``x_m`` (the bogie centre), ``Y = 0``,
    ``desc.cog_height_m`` above the top of rail, at rest except ``dx/dt = speed_mps``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    desc : BogieFrame
        mass, inertias about the centre of mass and its height
    x_m : float
        start station of the bogie centre, absolute x [m]
    speed_mps : float
        the prescribed forward speed [m/s], > 0
    gravity : float
        gravitational acceleration [m/s^2], acting along ``-Z``
    z_rail_m : float
        the height of the top of rail in Exudyn's z [m]

    Returns
    -------
    BodyIndices
        the body's items

    Raises
    ------
    InputError
        if ``speed_mps`` is not positive
    """
    return _rigid_body(mbs, desc.mass_kg, (desc.inertia_roll_kgm2, desc.inertia_pitch_kgm2,
                                           desc.inertia_yaw_kgm2), x_m,
                       z_rail_m + desc.cog_height_m, speed_mps, gravity, desc.cog_height_m)


def create_vehicle(mbs, vehicle: Vehicle, method, irregularities, speed_mps: float,
                   x0_m: float, y0_m: float = 0.0, yaw0_rad: float = 0.0,
                   friction: float = 0.4, young: float = 2.1e11, poisson: float = 0.3,
                   polach: dict | None = None, normal_forces: str = "multiplier",
                   liftoff_window: float = 0.03, bump_stops: bool = True,
                   design=None, distance_m: float | None = None,
                   corotating_suspension: bool | None = None) -> VehicleIndices:
    """Add the whole vehicle: car body, two bogie frames, four wheelsets and the suspension.

    The car body at station ``x0_m``, the bogies at ``vehicle.bogie_x_m`` and the wheelsets at
    ``vehicle.wheelset_x_m`` from it (front first); one contact element over the four wheelsets
    (constraint methods) or four reference wheelsets; the primary and secondary suspension with
    their static preloads (each wheelset's t = 0 contact load is its weight plus two axlebox
    loads). Every wheelset starts with the spin rate ``2 V / (r_L + r_R)`` of its start position
    (no longitudinal creepage). The top of rail in Exudyn's z is the wheelsets' axle height minus
    ``vehicle.axle_height_m``. The system's pre-step is the contact element's dispatcher
    (:func:`exurail.mbs.contact.pre_step_hooks`; append hooks to it). The indices are also kept
    alive in ``mbs.variables["exurail_keep"]``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    vehicle : Vehicle
        the vehicle's description
    method : ContactMethod
        the contact method (constraint-based, or the reference)
    irregularities : Irregularities
        alignment and gauge over x [m], covering every wheelset's run
    speed_mps : float
        forward speed V [m/s], > 0
    x0_m : float
        start station of the car body's centre, absolute x [m]
    y0_m : float
        initial lateral position of every wheelset [m], absolute, positive to the left. Only
        the wheelsets are displaced: the car body and the frames stay centred, and the
        suspension connectors are built relaxed at this initial configuration (the primary
        springs' offsets are the initial relative positions plus the static preload,
        :func:`exurail.mbs.suspension.create_spring_damper`), so the primary springs are
        unstretched at t = 0 and their neutral position is the displaced one. ``y0_m`` is a
        displacement of the wheelsets against the track, not against the frames; the frames
        and the car body settle offset by ``y0_m`` relative to the wheelsets. On tangent track
        this is dynamically equivalent to a wheelset disturbance with the primary springs
        relaxed (it is not a stretched suspension)
    yaw0_rad : float
        initial yaw angle of every wheelset [rad]; as ``y0_m``, against the track with the
        primary springs built relaxed at it (no primary yaw moment at t = 0)
    friction : float
        friction coefficient mu0 [-]
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    polach : dict or None
        optional Polach (2005) parameters (:func:`exurail.mbs.contact.create_wheel_rail_contact`)
    normal_forces : str
        ``"multiplier"`` (the z/roll constraint reactions carry every force, the suspension's
        included) or ``"balance"`` (eq. 9 with gravity and the primary connectors' forces and
        roll moments on each wheelset, Exudyn's outputs at the last converged step, written in
        the pre-step; no inertia of the z/roll motion); the reference's normal forces are
        elastic: it takes ``"multiplier"`` only
    liftoff_window : float
        averaging window of the lift-off judgement [s]
    bump_stops : bool
        add the secondary suspension's lateral bump stops
    design : TrackDesign or None
        a curved layout (:mod:`exurail.track.design`; issue 12): every body's coordinates are
        then relative to one level frame F moving along the centre line at the car body's
        station (MODEL.md §17), the wheelsets' contact in their local canted rail frames
        (:class:`exurail.mbs.curve.CurvedWheelRailContact` with one shared frame) and F's
        fictitious loads on the car body and the bogie frames in one more element
        (:class:`exurail.mbs.curve.FrameLoads`); constraint methods with ``multiplier``
        normal forces only. None: tangent track
    distance_m : float or None
        the run's distance [m] (with ``design``: the stations the layout's grids cover)
    corotating_suspension : bool or None
        ``True``: the primary and secondary springs and the bump stops act along the bogie
        frames' axes (co-rotating connectors, :func:`exurail.mbs.suspension.create_spring_damper`);
        ``False``: Exudyn's Cartesian spring-dampers along the global axes (F's axes on a curve);
        None: ``True`` on a curved layout (``design``; with cant the bodies roll by up to 80 mrad
        and the Cartesian springs would carry the centripetal load by lateral deflection),
        ``False`` on tangent track (roll and yaw of milliradians; ``balance`` normal forces read
        the Cartesian connectors' global force outputs and refuse the co-rotating ones)

    Returns
    -------
    VehicleIndices
        what was added

    Raises
    ------
    InputError
        if ``normal_forces`` is not ``"multiplier"`` or ``"balance"`` (``"balance"`` with the
        reference) or ``speed_mps`` is not positive
    """
    if normal_forces not in ("multiplier", "balance") or (
            normal_forces == "balance" and not spec_of(method).constrained):
        raise InputError(f"create_vehicle: normal_forces = {normal_forces!r}: expected "
                         "'multiplier' or 'balance' ('balance', eq. 9, for the constraint "
                         "methods only: the reference's normal forces are elastic)")
    corot = (design is not None) if corotating_suspension is None else bool(corotating_suspension)
    if corot and normal_forces == "balance":
        raise InputError("create_vehicle: corotating_suspension with normal_forces = 'balance': "
                         "eq. 9 reads the Cartesian connectors' global force outputs")
    v = vehicle
    ws = v.wheelset
    g = ws.gravity
    xs = [x0_m + x for x in v.wheelset_x_m]
    # each wheelset carries two axleboxes' static load beyond its own weight
    static = 2.0 * v.primary_static_force_N()
    # start rolling without longitudinal creepage: spin rate V / r at the start position (the
    # worn profile's centred rolling radius is 1.4 mm above r0: V / r0 would start with a
    # creepage of 0.3 %, a saturated creep force and a transient in every force)
    spins = []
    for x in xs:
        al, ga = irregularities.at(x)
        geo = method.geometry(float(y0_m) - float(al), float(ga))
        spins.append(2.0 * speed_mps / (float(geo["r_left_m"]) + float(geo["r_right_m"])))
    if design is not None:
        from .curve import create_curved_contact
        if distance_m is None:
            raise InputError("create_vehicle: a curved layout needs distance_m")
        contact = create_curved_contact(
            mbs, method, irregularities, speed_mps, design, ws, x0=xs, distance=distance_m,
            y0=y0_m, yaw0=yaw0_rad, spin_rate0=spins, friction=friction, young=young,
            poisson=poisson, polach=polach, normal_forces=normal_forces,
            liftoff_window=liftoff_window, static_load=static,
            frame_offsets=list(v.wheelset_x_m))
        wheelsets = list(contact.wheelsets)
    elif spec_of(method).constrained:
        contact = create_wheel_rail_contact(
            mbs, method, irregularities, speed_mps, ws, x0=xs, y0=y0_m, yaw0=yaw0_rad,
            spin_rate0=spins, friction=friction, young=young, poisson=poisson, polach=polach,
            normal_forces=normal_forces, liftoff_window=liftoff_window, static_load=static)
        wheelsets = list(contact.wheelsets)
    else:
        contact = None
        wheelsets = [add_reference_wheelset(mbs, method, irregularities, speed_mps, ws, y0=y0_m,
                                            yaw0=yaw0_rad, spin_rate0=spin, friction=friction,
                                            young=young, poisson=poisson, polach=polach, x0=x,
                                            liftoff_window=liftoff_window, static_load=static)
                     for x, spin in zip(xs, spins)]
        disp = pre_step_hooks(mbs)
        disp.contacts.extend(wheelsets)
    # the top of rail in Exudyn's z: the wheelsets' axle (node z) is axle_height_m above it
    z_axle = float(mbs.GetNodeParameter(wheelsets[0].node, "referenceCoordinates")[2])
    z_rail = z_axle - v.axle_height_m
    body = create_car_body(mbs, v.car_body, x0_m, speed_mps, g, z_rail)
    frames = [create_bogie_frame(mbs, v.bogie_frame, x0_m + xb, speed_mps, g, z_rail)
              for xb in v.bogie_x_m]
    primary = [create_primary_suspension(mbs, frames[k // 2], wheelsets[k], v.primary,
                                         v.primary_static_force_N(), corotating=corot)
               for k in range(4)]
    if contact is not None and normal_forces == "balance":
        # eq. 9's right-hand side: the axlebox connectors' own force outputs (their marker 0 is
        # on the wheelset), read in the pre-step; no second implementation of the suspension
        for k, p in enumerate(primary):
            for side in (p.left, p.right):
                contact.add_connector_load(mbs, k, side.object, side.markers[0])
    secondary = [create_secondary_suspension(mbs, f, body, v.secondary,
                                             v.secondary_static_force_N(), bump_stop=bump_stops,
                                             corotating=corot)
                 for f in frames]
    out = VehicleIndices(body, frames, wheelsets, contact, primary, secondary, v)
    if design is not None:
        from .curve import FrameLoads
        props = [(d.mass_kg, d.inertia_roll_kgm2, d.inertia_pitch_kgm2, d.inertia_yaw_kgm2, 0.0)
                 for d in [v.car_body] + [v.bogie_frame] * len(frames)]
        span = max(abs(x) for x in v.wheelset_x_m)
        out.frame_loads = FrameLoads(mbs, [body.node] + [f.node for f in frames], props,
                                     speed_mps, x0_m, design,
                                     (x0_m - span, x0_m + span + float(distance_m)))
    keep = mbs.variables.setdefault("exurail_keep", [])
    keep.append(out)
    return out


# -------------------------------------------------------------------------------------------
# one simulation of a vehicle model
# -------------------------------------------------------------------------------------------
#: generalized-alpha spectral radius of the reference model (as the single wheelset's)
REFERENCE_RHO = 0.8
#: the constraint methods' Newton policy: the Jacobian renewed at the start of every step,
#: modified Newton allowed to go on contracting by 0.95 per iteration (as the single
#: wheelset's). Kept across steps and renewed below a contraction of 0.1 (False, 0.1) it costs
#: about 20 % less CPU but moved the 60 m comparison beyond its stated tolerance (so did a
#: tighter Newton tolerance with these settings): not adopted; README "The vehicle's speed"
JACOBIAN_EVERY_STEP = True
NEWTON_CONTRACTIVITY = 0.95


#: the curve's columns of a vehicle run on a curved layout (issue 12; the single wheelset's
#: names and units, :func:`exurail.mbs.simulate._curve_columns`), at the car body's station
CURVE_COLUMNS = ("uncompensated_acc_mps2", "curvature_1pm", "cant_angle_rad")


def vehicle_columns(n_wheelsets: int = 4, curve: bool = False) -> list:
    """The run CSV's columns (issue 11's contract, then exurail's additions).

    ``t_s, x_m`` (the car body's station) and per wheelset i (1 the front) ``y_i_m`` (lateral
    displacement relative to the design centre line), ``aoa_i_rad`` (angle of attack: yaw
    relative to the track), ``Q_iL_N, Q_iR_N`` (vertical force on the rail, positive
    downward), ``Y_iL_N, Y_iR_N`` (lateral force on the rail, positive pushing the rail
    outward, away from the track centre; as the single wheelset's ``Q_left_N``, ``Y_left_N``,
    :data:`exurail.outputs.results.COLUMNS`), ``YQ_iL, YQ_iR`` (instantaneous Y/Q, NaN where
    Q <= 0), ``SumY_i_N`` (``Y_iL_N - Y_iR_N``, positive to the left), ``Tgamma_iL_N,
    Tgamma_iR_N`` (wear number of the main contact), ``nadal_iL, nadal_iR`` (Nadal's limit for
    the wheel's steepest loaded contact angle and the friction), ``dQQ0_iL, dQQ0_iR`` (wheel
    unloading ΔQ/Q0 against the static wheel load); then the car body's lateral and vertical
    acceleration at its centre of mass ``acc_y_cb_mps2, acc_z_cb_mps2`` [m/s^2] and its
    lateral and vertical displacement from the design position ``y_cb_m, z_cb_m`` [m]. On a
    curved layout (``curve``) then :data:`CURVE_COLUMNS` at the car body's station ``x_m``:
    ``uncompensated_acc_mps2`` (``V^2 kappa cos phi_t + g sin phi_t`` in the track plane,
    positive to the left, :meth:`exurail.track.design.TrackDesign.uncompensated_acceleration`)
    [m/s^2], ``curvature_1pm`` (positive to the left) [1/m], ``cant_angle_rad`` (the track's
    roll about +X) [rad].

    Parameters
    ----------
    n_wheelsets : int
        number of wheelsets
    curve : bool
        append the curve's columns

    Returns
    -------
    list of str
        the column names
    """
    cols = ["t_s", "x_m"]
    for i in range(1, n_wheelsets + 1):
        cols += [f"y_{i}_m", f"aoa_{i}_rad", f"Q_{i}L_N", f"Q_{i}R_N", f"Y_{i}L_N", f"Y_{i}R_N",
                 f"YQ_{i}L", f"YQ_{i}R", f"SumY_{i}_N", f"Tgamma_{i}L_N", f"Tgamma_{i}R_N",
                 f"nadal_{i}L", f"nadal_{i}R", f"dQQ0_{i}L", f"dQQ0_{i}R"]
    cols += ["acc_y_cb_mps2", "acc_z_cb_mps2", "y_cb_m", "z_cb_m"]
    return cols + list(CURVE_COLUMNS) if curve else cols


#: per wheel quantities recorded by :func:`simulate_vehicle` beyond the CSV's kinematics and
#: forces (inputs of the assessment columns): contact output key and recorded name suffix
RAW_SIDE = (("N", "N_{w}_N"), ("fx", "fx_{w}_N"), ("fy", "fy_{w}_N"), ("creep_x", "creep_x_{w}"),
            ("creep_y", "creep_y_{w}"), ("delta", "delta_{w}_rad"), ("N2", "N2_{w}_N"),
            ("delta2", "delta2_{w}_rad"))


def recorded_columns(n_wheelsets: int = 4) -> list:
    """What :func:`simulate_vehicle` records per output row.

    ``t_s, x_m``, per wheelset
    ``y_i_m, aoa_i_rad, Q_iL_N, Q_iR_N, Y_iL_N, Y_iR_N`` and per wheel w (``1L`` ...) the main
    point's normal force, the creep forces [N], creepages [-], contact angles [rad] and
    second-point normal force [N] of
    :data:`RAW_SIDE`, then ``acc_y_cb_mps2, acc_z_cb_mps2`` (the car body's acceleration at
    its centre of mass [m/s^2]) and ``y_cb_m, z_cb_m`` (its displacement [m]).

    Parameters
    ----------
    n_wheelsets : int
        number of wheelsets

    Returns
    -------
    list of str
        the names
    """
    cols = ["t_s", "x_m"]
    for i in range(1, n_wheelsets + 1):
        cols += [f"y_{i}_m", f"aoa_{i}_rad", f"Q_{i}L_N", f"Q_{i}R_N", f"Y_{i}L_N", f"Y_{i}R_N"]
        for s in "LR":
            cols += [fmt.format(w=f"{i}{s}") for _k, fmt in RAW_SIDE]
    return cols + ["acc_y_cb_mps2", "acc_z_cb_mps2", "y_cb_m", "z_cb_m"]


def on_curve(model) -> bool:
    """Whether the model's layout is curved (``curve_radius_m`` finite; ``inf``: tangent).

    Parameters
    ----------
    model : Model
        the model (its ``curve_radius_m``)

    Returns
    -------
    bool
        True on a curved layout
    """
    import math
    return math.isfinite(float(model["curve_radius_m"]))


def vehicle_start(model, irr) -> float:
    """The car body's start station.

    Parameters
    ----------
    model : Model
        a vehicle model (its ``x0_m``, ``curve_radius_m`` and ``model.vehicle``)
    irr : Irregularities
        the track irregularities of the run

    Returns
    -------
    float
        ``x0_m`` [m]; with ``x0_m = "auto"`` on tangent track the station at which the rearmost
        wheelset (the largest ``|wheelset_x_m|`` behind the car body's centre) starts at the
        first x of the irregularity data, ``irr.x0 + max |wheelset_x_m|``; on a curved layout
        (issue 12) station 0, the layout's start: the car body's ``x_m`` is the station along
        the centre line from there, the rear wheelsets start on the tangent's extension behind
        it (negative stations) and the leading one ``max(wheelset_x_m)`` (10.78 m for the
        Manchester vehicle) into the tangent before the curve
    """
    from ..modelfile import AUTO
    if model["x0_m"] != AUTO:
        return float(model["x0_m"])
    if on_curve(model):
        return 0.0
    span = max(abs(x) for x in model.vehicle.wheelset_x_m)
    return irr.x0 + span


def vehicle_design(model, x0: float):
    """The vehicle model's curved layout, or None for tangent track (``curve_radius_m = inf``).

    :func:`exurail.track.design.design_from_model`, checked with the car body's start and the
    run's distance, then with the leading wheelset's start: every wheelset must start on
    tangent track, so the leading one's station ``x0 + max(wheelset_x_m)`` must not lie beyond
    ``tangent_m`` (the others start behind it, on the tangent, which extends behind station 0).

    Parameters
    ----------
    model : Model
        the vehicle model (its ``[curve]`` keys, ``distance_m``)
    x0 : float
        the car body's start station [m]

    Returns
    -------
    TrackDesign or None
        the layout

    Raises
    ------
    InputError
        naming ``x0_m`` and ``tangent_m`` when the leading wheelset starts beyond the tangent;
        the refusals of :func:`exurail.track.design.design_from_model`
    """
    from ..modelfile import AUTO
    from ..track.design import design_from_model
    if not on_curve(model):
        return None
    d = design_from_model(model, distance=model["distance_m"], start=x0)
    lead = max(model.vehicle.wheelset_x_m)
    tangent = float(model["tangent_m"])
    if x0 + lead > tangent + 1e-9:
        raise InputError(f"{d.source}: the leading wheelset starts at station {x0 + lead:g} m "
                         f"(x0_m = {x0:g} m{' (auto)' if model['x0_m'] == AUTO else ''}, "
                         f"the car body's station, + {lead:g} m), beyond "
                         f"tangent_m = {tangent:g} m: every wheelset must start on tangent track "
                         "(curvature and cant start from tangent track); lower x0_m (the rear "
                         "wheelsets may start at negative stations: the tangent extends behind "
                         "the start) or lengthen tangent_m")
    return d


def simulate_vehicle(model, track, method, irr, profile: str = "", progress: bool = True):
    """One simulation of a vehicle model.

    Builds the vehicle of ``model.vehicle`` (:func:`create_vehicle`) with ``method`` on ``irr``,
    starting at :func:`vehicle_start`, at the model's ``speed_mps`` over its ``distance_m``, and
    records a row every ``output_step_s`` (the constraint methods with ``step_s``; the reference
    with ``reference_step_s`` and the spectral radius :data:`REFERENCE_RHO`). Never raises for a
    run that stops early: the result is ``incomplete`` with the cause.

    Parameters
    ----------
    model : Model
        a vehicle model (``model.vehicle`` set)
    track : WheelsetTrack
        the wheelset-track geometry of the run (the method is built on it)
    method : ContactMethod
        the contact method
    irr : Irregularities
        the track irregularities
    profile : str
        the wheel profile's name, for labels and the result
    progress : bool
        show a progress display on stderr

    Returns
    -------
    RunResult
        the columns of :func:`recorded_columns`
        (:func:`exurail.scenarios.vehicle_run.vehicle_assessment` derives the CSV's others);
        its ``vehicle`` attribute holds the :class:`VehicleIndices`
    """
    import time

    import numpy as np

    import exudyn as exu

    from ..errors import SimulationError
    from ..mechanics.polach import creep_law_options
    from ..methods.contact_forces import OUT_KEYS
    from ..outputs.progress import Progress
    from ..outputs.results import RunResult
    from .simulate import (_warm_up, flight_line, stop_message, warn_initial_status,
                           warn_liftoff_window)
    from .wheelset import simulation_settings, state_time

    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "vehicles (exurail run of a vehicle model)")
    K = {k: i for i, k in enumerate(OUT_KEYS)}
    t_setup = time.perf_counter()
    polach, friction = creep_law_options(model["polach"], model["creep_law"], model["friction"])
    speed = model["speed_mps"]
    end_time = model["distance_m"] / speed
    x0 = vehicle_start(model, irr)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    constrained = spec_of(method).constrained
    design = vehicle_design(model, x0)
    veh = create_vehicle(mbs, model.vehicle, method, irr, speed, x0, y0_m=model["y0_m"],
                         yaw0_rad=model["yaw0_rad"], friction=friction,
                         young=model["young_Pa"], poisson=model["poisson"], polach=polach,
                         normal_forces=model["normal_forces"] if constrained else "multiplier",
                         liftoff_window=model["liftoff_window_s"], design=design,
                         distance_m=model["distance_m"])
    ws = veh.wheelsets
    label = f"run {profile}/{method.name}"
    initial_status = [int(getattr(c, "initial_status", 0)) for c in ws]
    warn_initial_status(label, initial_status)
    if not constrained:
        warn_liftoff_window(label, model)
    i_q = (K["force_Z_left"], K["force_Z_right"])
    i_y = (K["force_Y_left"], K["force_Y_right"])
    coords = exu.OutputVariableType.Coordinates
    acc = exu.OutputVariableType.Acceleration
    node_b = veh.car_body.node
    x_b = veh.car_body.x_m
    rows = []
    state = {"next": 0.0}
    prog = Progress(f"run {profile}/{method.name}", enabled=progress)

    def row(mbs_, t):
        r = [t, x_b + float(mbs_.GetNodeOutput(node_b, coords)[0])]
        if design is not None:
            # in the canted local rail frames: y in the track plane relative to the local centre
            # line, the yaw relative to the local tangent (the angle of attack)
            qc = veh.contact.rail_state(*veh.contact.coordinates(mbs_))[0]
        for k, c in enumerate(ws):
            q = mbs_.GetNodeOutput(c.node, coords)
            if design is not None:
                q = [0.0, qc[6 * k + 1], 0.0, 0.0, qc[6 * k + 4]]
            o = c.last
            # y relative to the design centre line (tangent track: y = 0); aoa the yaw
            r += [float(q[1]), float(q[4]), float(o[i_q[0]]), float(o[i_q[1]]),
                  -float(o[i_y[0]]), float(o[i_y[1]])]
            for side in ("left", "right"):
                r += [float(o[K[f"{k}_{side}"]]) for k, _f in RAW_SIDE]
        a = mbs_.GetNodeOutput(node_b, acc)
        qb = mbs_.GetNodeOutput(node_b, coords)
        r += [float(a[1]), float(a[2]), float(qb[1]), float(qb[2])]
        if not np.all(np.isfinite(r)):
            raise SimulationError(f"the run stopped at t = {t:.4f} s: the state is not finite "
                                  "(NaN)")
        return r

    def record(mbs_, t_call):
        # the pre-step gets the time at the end of the coming step, the state at its start
        # (whose time is the step's start: a repeated step calls again with an earlier end)
        t = state_time(mbs_)
        if t + 1e-12 < state["next"]:
            return True
        state["next"] += model["output_step_s"]
        rows.append(row(mbs_, t))
        prog(t / end_time)
        return True

    pre_step_hooks(mbs).hooks.append(record)
    mbs.Assemble()
    if constrained:
        ss = simulation_settings(end_time, model["step_s"],
                                 jacobian_every_step=JACOBIAN_EVERY_STEP,
                                 contractivity=NEWTON_CONTRACTIVITY)
        _warm_up(mbs, veh.contact, constrained=True)
    else:
        ss = simulation_settings(end_time, model["reference_step_s"],
                                 spectral_radius=REFERENCE_RHO, initial_accelerations=False)
        for c in ws:
            _warm_up(mbs, c, constrained=False)
    setup_s = time.perf_counter() - t_setup
    status, message = "complete", ""
    t0 = time.perf_counter()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
        # the last state's outputs and checks, judged like every step's (a bad final state
        # ends the run incomplete with the rows recorded, as a stop during the solve)
        for c in (ws if veh.contact is None else [veh.contact]):
            c.pre_step(mbs, end_time)
        rows.append(row(mbs, end_time))
    except Exception as exc:  # Exudyn wraps user-function errors in ModelError
        status = "incomplete"
        message = stop_message(exc, rows[-1][0] if rows else 0.0)
    finally:
        exu.config.printToConsole = True
    wall = time.perf_counter() - t0
    elements = {id(e): e for e in [*ws, veh.contact] if e is not None}.values()
    jams = [x for e in elements for x in getattr(e, "jam_x", ())]     # friction-clip steps
    clips = f" ({len(jams)} friction-clip steps)" if jams else ""
    if status == "complete":
        prog(1.0, clips.strip())
    elif progress:
        prog.stream.write(f"\n{prog.label}: stopped: {message}{clips}\n")
    cols = recorded_columns(len(ws))
    arr = np.array(rows) if rows else np.zeros((0, len(cols)))
    data = {c: arr[:, j] for j, c in enumerate(cols)}
    if design is not None:
        # the curve's columns at the car body's station (the single wheelset's names)
        xb, grav = data["x_m"], model.vehicle.wheelset.gravity
        data["uncompensated_acc_mps2"] = design.uncompensated_acceleration(xb, speed, grav)
        data["curvature_1pm"] = design.curvature(xb)
        data["cant_angle_rad"] = design.cant_angle(xb)
    simulated = float(data["t_s"][-1]) if arr.size else 0.0
    res = RunResult(profile, method.name, data, status, message, wall, simulated, setup_s,
                    failed_iterates=sum(int(getattr(e, "failed_iterates", 0)) for e in elements),
                    initial_status=initial_status, jam_x_m=jams)
    # the reference: per wheelset (a constraint method's vehicle stops on a lift-off: None)
    if all(hasattr(c, "flight_report") and c.flight_report() is not None for c in ws):
        res.flights = [c.flight_report() for c in ws]
        if progress:
            for k, f in enumerate(res.flights):
                prog.stream.write(f"{prog.label}: wheelset {k}: {flight_line(f)}\n")
    res.vehicle = veh
    res.friction = float(friction)          # the friction of the Nadal limits
    res.speed_mps = float(speed)
    return res
