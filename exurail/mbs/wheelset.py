"""The Exudyn adapter: a railway wheelset as an Exudyn rigid body whose wheel-rail forces come
from a Python user function. Exudyn is imported only in :mod:`exurail.mbs`.

:func:`add_wheelset` adds to an existing ``mbs``:

* a ``NodeRigidBodyRxyz`` with the axle on the body's local z and the reference rotation
  ``RotationMatrixX(pi/2)``: coordinates ``x, y, z, roll, yaw, spin`` with the spin as the
  *third* Tait-Bryan angle, so the singular second angle is the yaw (EXUDYN.md: a spin on the
  second angle passes the singularity every quarter turn). The axle points along ``-Y``, so the
  spin coordinate *decreases* when rolling forward (spin rate ``Omega = -d(spin)/dt``);
* an ``ObjectRigidBody`` (mass, inertias roll/yaw/spin) and gravity (plus an optional static
  axle load) as loads;
* ``x = V t`` as a ``CoordinateConstraint`` with offset user functions (exact with
  generalized-alpha);
* ``z`` and roll following the contact geometry, ``z = z(y', ga)``, ``roll = roll(y', ga)``, as an
  ``ObjectConnectorCoordinateVector`` with constraint and Jacobian user functions (its Lagrange
  multipliers carry what the geometry constraint needs beyond eq. 9: the inertia of the
  prescribed z and roll motion; for every method z and roll are consistent with the contact
  normals, :mod:`exurail.methods`);
* the contact element: an ``ObjectGenericODE2`` over the node whose ``forceUserFunction`` returns
  the generalised wheel-rail forces (normal forces from the z/roll constraint's reactions, the
  default ``normal_forces="multiplier"``, or by eq. 9 with every non-contact force on the
  wheelset on its right-hand side, ``"balance"``; creep forces by Polach) from the compiled
  kernel of :mod:`exurail.methods.contact_forces`, with an analytic-structure Jacobian computed
  by finite differences inside the kernel (one Python call instead of twelve).

The same contact element serves a wheelset in a bogie: connect the node with ordinary Exudyn
connectors; with the default ``multiplier`` normal forces their forces enter the normal forces
through the constraint reactions. With ``balance`` pass ``external_force_z`` /
``external_moment_x`` callables that return the suspension's vertical force and roll moment on
the wheelset (they enter eq. 9; ``multiplier`` refuses them).

This module builds the wheelsets (:func:`add_wheelset`, :func:`add_reference_wheelset`) and
holds the solver settings (:func:`simulation_settings`, :data:`LINEAR_SOLVER`,
:func:`system_unknowns`); the parts are
split by concern and re-exported here, so every name stays importable from this module:
:mod:`~exurail.mbs.wheelset_element` (:class:`WheelsetContact`),
:mod:`~exurail.mbs.element_kernels` (its compiled forces, Jacobian and z/roll constraint),
:mod:`~exurail.mbs.reference_element` (:class:`ReferenceContact`,
:class:`ReferenceTrackContact`), :mod:`~exurail.mbs.reference_kernels` (their compiled
kernels), :mod:`~exurail.mbs.criteria` (lift-off and derailment criteria),
:mod:`~exurail.mbs.initial_state` (the consistent t = 0 states; :func:`_create_wheelset` calls
``_initial_loads`` through this module's attribute) and :mod:`~exurail.mbs.pre_step`
(:func:`install_pre_step`, :func:`pre_step_hooks`, :func:`state_time`).
"""

from __future__ import annotations

import math

import numpy as np

import exudyn as exu
from exudyn.itemInterface import (CoordinateConstraint, Force, MarkerNodeCoordinate,
                                  MarkerNodeCoordinates, MarkerNodePosition, NodePointGround,
                                  NodeGenericODE2, NodeRigidBodyRxyz,
                                  ObjectConnectorCoordinateVector,
                                  ObjectGenericODE2, ObjectRigidBody)

from ..errors import InputError
from ..methods.constrained import ContactMethod
from ..methods.contact_forces import NORMAL_FORCE_MODES, material_vector
from ..methods.registry import spec_of
from ..track.irregularities import CROSS_LEVEL_BASE_M, Irregularities, lookup_kernel
from ..vehicle.wheelset import WheelsetParameters
# the parts by concern, re-exported: every name stays importable from exurail.mbs.wheelset
from .criteria import (CLIMB_LIFT, FLANGE_ANGLE, LIFTOFF_MODES, NADAL_DISTANCE,  # noqa: F401
                       TimeWindow, nadal_limit, steepest_flange, steepest_flange_angle)
from .element_kernels import (CLAMPED, HALF_PI, _constraint, _constraint_rows,  # noqa: F401
                              _constraint_vertical, _generalized, _generalized_at,
                              _generalized_cached, _generalized_clamped, _geometry_cached,
                              _geometry_clamped, _hard, _jacobian, _jacobian_work,
                              _to_generalized, _track_state, _vertical_rows)
from .initial_state import (_initial_loads, _initial_state,  # noqa: F401
                            _initial_track_state, _rigid_slopes)
from .pre_step import install_pre_step, pre_step_hooks, state_time  # noqa: F401
from .reference_element import ReferenceContact, ReferenceTrackContact  # noqa: F401
from .reference_kernels import (N_TRACK, _RAIL_DOF, _rails, _ref_generalized,  # noqa: F401
                                _ref_generalized_velocity, _ref_jacobian, _reft_generalized,
                                _reft_generalized_velocity, _reft_jacobian, _reft_search)
from .wheelset_element import WheelsetContact  # noqa: F401

__all__ = ["CLAMPED", "CLIMB_LIFT", "FLANGE_ANGLE", "HALF_PI", "LIFTOFF_MODES", "LINEAR_SOLVER",
           "NADAL_DISTANCE", "N_TRACK", "ReferenceContact", "ReferenceTrackContact",
           "SPARSE_ABOVE", "SPARSE_SOLVER", "TimeWindow", "WheelsetContact",
           "add_reference_wheelset", "add_wheelset", "install_pre_step", "nadal_limit",
           "pre_step_hooks", "simulation_settings", "state_time", "steepest_flange",
           "steepest_flange_angle", "system_unknowns"]


def _start(irr: Irregularities, x0):
    """The start x (default: the first x of the irregularity data), checked against them."""
    x0 = irr.x0 if x0 is None else float(x0)
    end = irr.x0 + irr.length
    if not (math.isfinite(x0) and irr.x0 - 1e-9 <= x0 <= end + 1e-9):
        raise InputError(f"x0 = {x0!r} m: the wheelset must start within the irregularity data "
                         f"({irr.source}: {irr.x0:g} ... {end:g} m)")
    return x0


def _material(young, poisson, friction, polach):
    """The material and friction vector of both builders
    (:func:`~exurail.methods.contact_forces.material_vector`) from the Polach options
    ``polach`` (``friction_ratio``, ``friction_decay``, ``ka``, ``ks``, ``creep_law``); an
    unknown option is refused."""
    pk = dict(polach or {})
    mat = material_vector(young, poisson, None, friction, pk.pop("friction_ratio", 1.0),
                          pk.pop("friction_decay", 0.0), pk.pop("ka", 1.0), pk.pop("ks", 1.0),
                          pk.pop("creep_law", "polach"))
    if pk:
        raise InputError(f"unknown Polach parameter(s) {sorted(pk)}")
    return mat


def _add_body(mbs, c, x0, params, speed, z_ref, initial, spin0, vz0=0.0, vroll0=0.0,
              x_constraint=True):
    """Node, rigid body, gravity and the x = V t constraint of a wheelset; returns the ground
    node (for further constraints). ``vz0``, ``vroll0``: initial vertical and roll rates (those
    of the z/roll constraint at the start, so that the initial state is consistent)."""
    c.x_ref = float(x0)
    c.node = mbs.AddNode(NodeRigidBodyRxyz(
        referenceCoordinates=[x0, 0.0, z_ref, HALF_PI, 0.0, 0.0], initialCoordinates=initial,
        initialVelocities=[speed, 0.0, float(vz0), float(vroll0), 0.0, -spin0]))
    c.body = mbs.AddObject(ObjectRigidBody(
        mass=params.mass, inertia=[params.inertia_roll, params.inertia_yaw, params.inertia_spin,
                                   0.0, 0.0, 0.0], nodeNumber=c.node))
    m_pos = mbs.AddMarker(MarkerNodePosition(nodeNumber=c.node))
    mbs.AddLoad(Force(markerNumber=m_pos, loadVector=[0.0, 0.0, -(params.mass * params.gravity
                                                                   + params.axle_load)]))
    n_ground = mbs.AddNode(NodePointGround())
    m_ground_c = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    m_x = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=c.node, coordinate=0))
    v = float(speed)
    if x_constraint == "velocity":
        # dx/dt = V at velocity level: no Python callback (x = x0 + V t up to round-off)
        c.x_constraint = mbs.AddObject(CoordinateConstraint(
            markerNumbers=[m_ground_c, m_x], offset=v, velocityLevel=True))
        return n_ground
    c.x_constraint = mbs.AddObject(CoordinateConstraint(
        markerNumbers=[m_ground_c, m_x],
        offsetUserFunction=lambda mbs_, t, i, lOffset: v * t,
        offsetUserFunction_t=lambda mbs_, t, i, lOffset: v))
    return n_ground


def add_wheelset(mbs, method: ContactMethod, irregularities: Irregularities, speed: float,
                 params: WheelsetParameters = WheelsetParameters(), y0: float = 0.0,
                 yaw0: float = 0.0, spin_rate0: float | None = None, friction: float = 0.4,
                 young: float = 2.1e11, poisson: float = 0.3, polach: dict | None = None,
                 external_force_z=None, external_moment_x=None,
                 normal_forces: str = "multiplier", liftoff_window: float = 0.03,
                 x0: float | None = None) -> WheelsetContact:
    """Add a wheelset with its contact element to ``mbs`` and return it.

    The item numbers are in ``.node``, ``.body``, ``.contact_object``, ``.x_constraint``,
    ``.zroll_constraint``. Call :func:`install_pre_step` once with all wheelsets of ``mbs``
    before solving (or use :func:`exurail.mbs.contact.create_wheel_rail_contact`, which owns its
    pre-step).

    A method whose z and roll are free (the registry's ``constrained`` flag,
    :mod:`exurail.methods.registry`: the ``reference``) is handed to
    :func:`add_reference_wheelset` with the same ``params``, ``y0``, ``yaw0``, ``spin_rate0``,
    ``friction``, ``young``, ``poisson``, ``polach``, ``liftoff_window`` and ``x0`` and returns
    its :class:`ReferenceContact` (no z/roll constraint: ``.zroll_constraint`` stays -1). These
    differ: its normal forces follow from the elastic penetration, so ``normal_forces`` is not
    used (``"balance"`` is refused) and ``external_force_z`` / ``external_moment_x`` are refused
    (a suspension acts on its free z and roll through ordinary Exudyn connectors);
    ``liftoff_window`` is not used (the reference flies and lands, :meth:`ReferenceContact._flight`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    method : ContactMethod or ReferenceModel
        the contact method (:func:`exurail.methods.make_method`)
    irregularities : Irregularities
        alignment and gauge over x [m]
    speed : float
        forward speed V [m/s]
    params : WheelsetParameters
        mass and inertias
    y0 : float
        initial lateral position [m], absolute (the track centre line at ``x0`` is at ``al(x0)``),
        positive to the left
    yaw0 : float
        initial yaw [rad]
    spin_rate0 : float or None
        initial spin rate [rad/s] (default ``V / r0``), positive rolling forward
    friction : float
        friction coefficient mu0 [-]
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    polach : dict or None
        optional ``ka``, ``ks``, ``friction_ratio``, ``friction_decay`` of the Polach (2005) model,
        and ``creep_law`` (``polach`` or ``kalker_linear``, model key ``creep_law``)
    external_force_z : callable or None
        ``f(t)``: a suspension's vertical force on the wheelset [N] (``balance`` only)
    external_moment_x : callable or None
        ``f(t)``: its roll moment about the centre of mass [N m] (``balance`` only)
    normal_forces : str
        ``"multiplier"`` (default: the normal forces follow from the z/roll constraint's
        reactions, which include the inertia of the prescribed z and roll motion and every force
        on the wheelset, suspension included) or ``"balance"`` (the source study's eq. 9, with
        every non-contact force on its right-hand side)
    liftoff_window : float
        a normal force <= 0 on its mean over this window is a lift-off [s]
    x0 : float or None
        start position along the track, absolute x [m] (default: the first x of the
        irregularity data; it must lie within them): the node's reference x, so that the absolute
        x is ``x0 + V t`` and ``GetNodeOutput(node, Coordinates)[0]`` is the displacement ``V t``

    Returns
    -------
    WheelsetContact
        the element and its items (a :class:`ReferenceContact` for the reference)
    """
    if not spec_of(method).constrained:
        if normal_forces != "multiplier" or external_force_z is not None \
                or external_moment_x is not None:
            raise InputError(f"add_wheelset: the {method.name} method leaves z and roll free "
                             "and takes its normal forces from the elastic contact: "
                             "normal_forces, external_force_z and external_moment_x do not "
                             "apply (connect a suspension with Exudyn connectors)")
        return add_reference_wheelset(mbs, method, irregularities, speed, params, y0=y0,
                                      yaw0=yaw0, spin_rate0=spin_rate0, friction=friction,
                                      young=young, poisson=poisson, polach=polach, x0=x0,
                                      liftoff_window=liftoff_window)
    c, n_ground = _create_wheelset(mbs, method, irregularities, speed, params, y0, yaw0,
                                   spin_rate0, friction, young, poisson, polach,
                                   external_force_z, external_moment_x, normal_forces,
                                   liftoff_window, x0)
    m_all = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=c.node))
    m_ground = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=n_ground))
    c.zroll_constraint = mbs.AddObject(ObjectConnectorCoordinateVector(
        markerNumbers=[m_all, m_ground], scalingMarker0=np.zeros((2, 1)),
        constraintUserFunction=c.constraint, jacobianUserFunction=c.constraint_jacobian))
    c.contact_object = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[c.node], massMatrix=exu.MatrixContainer(), forceUserFunction=c.force,
        jacobianUserFunction=c.jacobian))
    return c


def _create_wheelset(mbs, method, irregularities, speed, params, y0, yaw0, spin_rate0,
                     friction, young, poisson, polach, external_force_z, external_moment_x,
                     normal_forces, liftoff_window, x0, x_constraint=True, static_load=0.0):
    """The checks, the :class:`WheelsetContact`, the node and body (with a consistent initial
    state and the t = 0 load) of :func:`add_wheelset`, without its z/roll constraint and
    contact element; returns ``(contact, ground node)``. ``static_load`` [N]: the vertical
    load the wheelset carries at t = 0 beyond its weight and axle load (a preloaded
    suspension's, :mod:`exurail.mbs.vehicle`): it enters only the t = 0 multipliers."""
    if normal_forces not in NORMAL_FORCE_MODES:
        raise InputError(f"normal_forces = {normal_forces!r}: expected one of "
                         f"{', '.join(NORMAL_FORCE_MODES)}")
    if normal_forces == "multiplier" and (external_force_z is not None
                                          or external_moment_x is not None):
        raise InputError("external_force_z / external_moment_x are for normal_forces = "
                         "'balance' only: with 'multiplier' the constraint reactions already "
                         "carry every force on the wheelset")
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r} m/s must be positive")
    for name, v in (("y0", y0), ("yaw0", yaw0)):
        if not math.isfinite(v):
            raise InputError(f"{name} = {v!r} must be finite")
    x0 = _start(irregularities, x0)
    mat = _material(young, poisson, friction, polach)
    al0, ga0 = irregularities.at(x0)
    g0 = method.geometry(0.0, 0.0)
    gi = method.geometry(y0 - float(al0), float(ga0))
    z_ref = float(g0["z_m"])
    r0 = method.track.r0_left
    spin0 = speed / r0 if spin_rate0 is None else spin_rate0
    c = WheelsetContact(method=method, irregularities=irregularities, params=params,
                        speed=float(speed), material=mat, external_force_z=external_force_z,
                        external_moment_x=external_moment_x, normal_forces=normal_forces,
                        liftoff_window=float(liftoff_window))
    # consistent initial rates: z and roll follow (y - al(x), ga(x)) as x = V t moves on
    _al, _ga, dal, dga, _ok = lookup_kernel(*irregularities.arrays(), float(x0))
    vl0, cl0, dvl, dcl, _ok = lookup_kernel(*irregularities.vertical_arrays(), float(x0))
    vz0 = (-float(gi["dz_dy"]) * dal + float(gi["dz_dga"]) * dga + dvl) * speed
    vroll0 = (-float(gi["droll_dy"]) * dal + float(gi["droll_dga"]) * dga
              + dcl / CROSS_LEVEL_BASE_M) * speed
    n_ground = _add_body(mbs, c, x0, params, speed, z_ref,
                         [0.0, y0, float(gi["z_m"]) - z_ref + vl0,
                          float(gi["roll_rad"]) + cl0 / CROSS_LEVEL_BASE_M, yaw0, 0.0],
                         spin0, vz0, vroll0, x_constraint)
    # the load the contacts carry at t = 0 (multiplier normal forces): the rigid wheelset
    # released laterally at rest with the start's creep forces (_initial_loads; MODEL.md §12).
    # (Exudyn's initial-acceleration solve was measured to return 34 W with irregularities at
    # the start: its constraint lacks the velocity terms.)
    weight = params.mass * params.gravity + params.axle_load + float(static_load)
    q_start = np.array([float(x0), float(y0), float(gi["z_m"]) - z_ref + vl0,
                        float(gi["roll_rad"]) + cl0 / CROSS_LEVEL_BASE_M, float(yaw0), 0.0])
    v_start = np.array([float(speed), 0.0, vz0, vroll0, 0.0, -float(spin0)])
    lz, lm, c.initial_status = _initial_loads(c, q_start, v_start, weight,
                                              float(gi["dz_dy"]), float(gi["droll_dy"]))
    c._lam[0], c._lam[1] = -lz, -lm
    return c, n_ground


#: the linear solver of :func:`simulation_settings` for systems of up to :data:`SPARSE_ABOVE`
#: unknowns (the single wheelset: 9, the Manchester vehicle: 57)
LINEAR_SOLVER = exu.LinearSolverType.EigenDense
#: the linear solver above :data:`SPARSE_ABOVE` unknowns (trains, benchmarks/bench_scaling.py)
SPARSE_SOLVER = exu.LinearSolverType.EigenSparse
#: systems with more unknowns than this (ODE2 and algebraic coordinates) are solved with
#: :data:`SPARSE_SOLVER`. Measured 2026-12-17 (docs/benchmarks.md, process CPU per step, best of
#: 6 alternating rounds): wheelsets on ideal track in one contact element, 9 unknowns each, tie
#: at 8 wheelsets (72 unknowns; engine floor 213 against 251 us, LUT 787 against 773 us) and
#: sparse ahead at 16 (144; floor 470 against 699 us); the vehicle (57) is faster dense
#: (docs/benchmarks.md, vspeed2: 233 against 286 us).
SPARSE_ABOVE = 100


def system_unknowns(mbs) -> int:
    """The number of unknowns of an assembled system: its ODE2 and algebraic coordinates.

    ODE1 and data coordinates are not counted (exurail's models have none).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system, after ``mbs.Assemble()``

    Returns
    -------
    int
        the number of unknowns [-]
    """
    sd = mbs.systemData
    return len(sd.GetODE2Coordinates()) + len(sd.GetAECoordinates())


def simulation_settings(end_time: float, step: float = 3e-3, newton_tol: float = 1e-6,
                        initial_accelerations: bool = True,
                        spectral_radius: float = 0.0, verbose: int = 0,
                        jacobian_every_step: bool = True, contractivity: float = 0.95,
                        unknowns: int = 0):
    """Generalized-alpha settings suited to constraint-based contact.

    Fixed step (3 ms resolves the 1.8 s kinematic period at 5 m/s by 600 steps; the implicit
    scheme is stable for the creep relaxation time of about 0.7 ms, which it damps; with the
    conicity method 3 ms and 2 ms agree within 0.02 mm over 20 s), modified Newton with the
    Jacobian renewed every step and a relative tolerance of 1e-6, no solution file.

    Parameters
    ----------
    end_time : float
        simulated time [s]
    step : float
        time step h [s]
    newton_tol : float
        relative Newton tolerance [-]
    initial_accelerations : bool
        solve for consistent initial accelerations
    spectral_radius : float
        generalized-alpha spectral radius at infinity [-]
    verbose : int
        Exudyn's verbosity
    jacobian_every_step : bool
        renew the Jacobian at the start of every step (False: keep it across steps, renewed
        only when modified Newton contracts too slowly)
    contractivity : float
        modified Newton renews the Jacobian where an iteration reduces the residual by less
        than this factor [-]
    unknowns : int
        the system's unknowns (:func:`system_unknowns`); above :data:`SPARSE_ABOVE` the linear
        solver is :data:`SPARSE_SOLVER` (the same solution to round-off), else
        :data:`LINEAR_SOLVER`; 0 (default) when not known: :data:`LINEAR_SOLVER`

    Returns
    -------
    exudyn.SimulationSettings
        the settings
    """
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = end_time
    ti.numberOfSteps = max(1, int(round(end_time / step)))
    ti.verboseMode = verbose
    ti.newton.useModifiedNewton = True
    ti.newton.modifiedNewtonJacUpdatePerStep = jacobian_every_step   # single wheelset: 3.8
    # instead of 6.6 iterations per step with the Jacobian renewed every step
    ti.newton.relativeTolerance = newton_tol
    # Newton needs two or three iterations per step on smooth stretches (the multipliers that
    # load the contacts are those of the last step); the steps of an impact at a contact jump
    # converge more slowly, so modified Newton is allowed to go on contracting there
    ti.newton.modifiedNewtonContractivity = contractivity
    ti.newton.maxModifiedNewtonIterations = 40
    ti.newton.absoluteTolerance = 1e-8
    ti.generalizedAlpha.spectralRadius = spectral_radius
    # consistent initial accelerations and constraint multipliers (with multiplier normal
    # forces the t = 0 normal forces come from this solve, not from an eq. 9 kick)
    ti.generalizedAlpha.computeInitialAccelerations = initial_accelerations
    # Eigen's dense LU: the same solution as Exudyn's own dense solver (the default) to
    # round-off, its factorisation about 5x faster at the vehicle's 57 unknowns; Eigen's sparse
    # LU above SPARSE_ABOVE unknowns (a train)
    ss.linearSolver.solverType = SPARSE_SOLVER if unknowns > SPARSE_ABOVE else LINEAR_SOLVER
    ss.solution.file.write = False
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


def add_reference_wheelset(mbs, ref, irregularities: Irregularities, speed: float,
                           params: WheelsetParameters = WheelsetParameters(), y0: float = 0.0,
                           yaw0: float = 0.0, spin_rate0: float | None = None,
                           friction: float = 0.4, young: float = 2.1e11, poisson: float = 0.3,
                           polach: dict | None = None,
                           x0: float | None = None,
                           liftoff_window: float = 0.03,
                           static_load: float = 0.0, x_constraint=True,
                           element: bool = True) -> ReferenceContact:
    """Add a wheelset with the reference (online elastic) contact; ``z`` and roll free.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    ref : ReferenceModel
        the reference model
    irregularities : Irregularities
        alignment and gauge over x [m]
    speed : float
        forward speed V [m/s]
    params : WheelsetParameters
        mass and inertias
    y0 : float
        initial lateral position [m], absolute, positive to the left
    yaw0 : float
        initial yaw [rad]
    spin_rate0 : float or None
        initial spin rate [rad/s] (default ``V / r0``)
    friction : float
        friction coefficient mu0 [-]
    young : float
        Young's modulus [Pa]
    poisson : float
        Poisson's ratio [-]
    polach : dict or None
        optional Polach (2005) parameters (``ka``, ``ks``, ``friction_ratio``, ``friction_decay``)
        and ``creep_law``
    x0 : float or None
        start position along the track, absolute x [m] (as in :func:`add_wheelset`)
    liftoff_window : float
        the constraint methods' lift-off window [s]; kept in the signature, not used by the
        reference since 2026-12-17: it flies and lands and stops only on a derailment; its
        opt-in flight stop is the model's ``max_flight`` (model key ``reference_max_flight_s``,
        :meth:`ReferenceContact._flight`)
    static_load : float
        the vertical load the wheelset carries at the start beyond its weight and axle load
        (a preloaded suspension's, :mod:`exurail.mbs.vehicle`) [N]: the initial penetration
        carries it; it is not applied
    x_constraint : bool or str
        as :func:`_add_body` (``"velocity"``: ``dx/dt = V`` at velocity level, no Python)
    element : bool
        add the wheelset's own contact element (False: an element over several wheelsets
        evaluates it, :class:`exurail.mbs.curve.CurvedReferenceContact`)

    Returns
    -------
    ReferenceContact
        the element and its items
    """
    from dataclasses import replace
    from ..geometry.contact_search import contact_search
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r} m/s must be positive")
    x0 = _start(irregularities, x0)
    mat = _material(young, poisson, friction, polach)
    al0, ga0 = irregularities.at(x0)
    rigid = contact_search(ref.track, np.array([y0 - float(al0)]), float(ga0))
    rigid0 = contact_search(ref.track, np.array([0.0]), 0.0)
    z_ref = float(rigid0["z_m"][0])
    roll0 = float(rigid["roll_rad"][0])
    spin0 = speed / ref.track.r0_left if spin_rate0 is None else spin_rate0
    loaded = replace(params, axle_load=params.axle_load + float(static_load))
    moving = getattr(ref, "moving_track", None)
    if moving is not None:
        if not element:
            raise InputError("reference_track = moving_mass: available for a wheelset with its "
                             "own contact element (tangent track), not on curved track")
        z_static, roll0, info, track0 = _initial_track_state(
            moving, ref, mat, irregularities, loaded, y0, yaw0, speed, spin0, z_ref,
            float(rigid["z_m"][0]), roll0, x0)
        c = ReferenceTrackContact(method=ref, irregularities=irregularities, params=params,
                                  speed=float(speed), material=mat, z_ref=z_ref,
                                  liftoff_window=float(liftoff_window))
    else:
        z_static, roll0, info = _initial_state(ref, mat, irregularities, loaded, y0, yaw0, speed,
                                               spin0, z_ref, float(rigid["z_m"][0]), roll0, x0)
        c = ReferenceContact(method=ref, irregularities=irregularities, params=params,
                             speed=float(speed), material=mat, z_ref=z_ref,
                             liftoff_window=float(liftoff_window))
    c.initial = info
    _vl0, _rl0, vvl0, vrl0 = _rails(*irregularities.vertical_arrays(), np.array([float(x0)]),
                                    float(speed))
    _add_body(mbs, c, x0, params, speed, z_ref,
              [0.0, y0, z_static - z_ref, roll0, yaw0, 0.0], spin0, vvl0, vrl0, x_constraint)
    if not element:
        return c
    nodes = [c.node]
    if moving is not None:
        m_t, d_t, k_t = moving.matrices()
        c.track_node = mbs.AddNode(NodeGenericODE2(
            referenceCoordinates=[0.0] * N_TRACK, initialCoordinates=[float(v) for v in track0],
            initialCoordinates_t=[0.0] * N_TRACK, numberOfODE2Coordinates=N_TRACK))
        c.track_state[:] = track0
        c.track_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[c.track_node], massMatrix=exu.MatrixContainer(m_t),
            stiffnessMatrix=exu.MatrixContainer(k_t), dampingMatrix=exu.MatrixContainer(d_t)))
        nodes.append(c.track_node)
    c.contact_object = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=nodes, massMatrix=exu.MatrixContainer(), forceUserFunction=c.force,
        jacobianUserFunction=c.jacobian))
    return c
