"""A railway vehicle's Exudyn items from its description, built in Exudyn's style.

``create_*(mbs, description, ...)`` adds items and returns their indices: the car body and the
bogie frames (:func:`create_car_body`, :func:`create_bogie_frame`: a rigid body on a
Tait-Bryan node, gravity, ``dx/dt = V``), and all of it with the wheelsets, their contact and
the suspension (:func:`create_vehicle`); the indices :class:`BodyIndices`,
:class:`VehicleIndices`. The module docstring of :mod:`exurail.mbs.vehicle` describes the
vehicle; re-exported there.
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
                   corotating_suspension: bool | None = None,
                   integration: str = "newton") -> VehicleIndices:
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
    integration : str
        ``"newton"`` (default) or ``"linear_implicit"``: the contact element's step
        (:class:`exurail.mbs.contact.WheelRailContact`; tangent track, constraint methods)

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
        if integration != "newton":
            raise InputError(f"create_vehicle: integration = {integration!r} is not available "
                             "on a curved layout (the curved contact element has no "
                             "linearised step); use integration = 'newton'")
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
            normal_forces=normal_forces, liftoff_window=liftoff_window, static_load=static,
            integration=integration)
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
