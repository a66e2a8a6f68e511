"""Suspension elements as Exudyn's own connectors (no Python user function in the solve):

* :func:`create_primary_suspension`: one ``ObjectConnectorCartesianSpringDamper`` per axlebox
  between a point on the wheelset's axle axis and the coincident point of the bogie frame
  (stiffness and damping along the track axes X, Y, Z; no rotational stiffness, so the spin
  does not enter: a point on the axle axis does not move with the spin);
* :func:`create_secondary_suspension`: per bogie side a Cartesian spring-damper, car body to
  frame, and per bogie one ``ObjectConnectorRigidBodySpringDamper`` with rotational stiffness
  only: roll = the anti-roll bar, yaw = the two sides' yaw ("bending") stiffness in parallel;
* :func:`create_lateral_bump_stop`: a Cartesian spring-damper whose lateral force is the bump
  stop's piecewise-linear table as a compiled Exudyn symbolic expression (a sum of ramps
  ``s_i max(0, |u| - d_i)``; evaluated in C++, no Python per step).

Co-rotating springs (``corotating=True``, the vehicle on a curved layout, issue 12): the
Cartesian spring-damper acts along the global axes, which for the vehicle are those of the level
moving frame F (:mod:`exurail.mbs.curve`): with cant its "vertical" preloads stay vertical and
the centripetal loads are carried by lateral deflection. Real springs turn with the bodies. The
co-rotating connector is an ``ObjectConnectorRigidBodySpringDamper`` (non-intrinsic
formulation: displacement, velocity and force in the frame of marker 0) with translational
stiffness and damping only, its marker 0 on the *guide* body (the bogie frame, for the primary
and the secondary alike), so the springs act along the bogie frame's axes X, Y, Z wherever it
rolls and yaws. The primary's marker on the wheelset is a rigid marker on the axle axis; the
connector frame (marker 0's ``localHT`` rotation) is the wheelset's initial orientation relative to the frame,
so the spin is the third Tait-Bryan angle of the relative rotation (never singular); its
rotational stiffness is zero, so the spin does not enter (no rotational stiffness about the
axle). Exudyn applies ``+J0 f`` to marker 0 and ``-J0 f`` to marker 1 (measured), ``f = K (u -
offset) + D v`` in J0's axes. The bump stop is the same connector with a compiled symbolic
force (lateral along the frame's Y).

Preloads: a connector's ``offset`` is set so that, at the bodies' initial positions, it carries
``preload_N`` [N] upward on its upper body (the static load of the load path, so the vehicle
starts in static equilibrium; :mod:`exurail.mbs.vehicle`). Sign convention of Exudyn's Cartesian
spring-damper (measured): it reports ``f = k (u - offset) + d v`` with ``u = p1 - p0`` and applies
``-f`` to marker 1, ``+f`` to marker 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import exudyn as exu
from exudyn.itemInterface import (MarkerBodyPosition, MarkerBodyRigid,
                                  ObjectConnectorCartesianSpringDamper,
                                  ObjectConnectorRigidBodySpringDamper)
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

from ..errors import InputError
from ..vehicle.description import BumpStop, PrimarySuspension, SecondarySuspension


@dataclass
class SpringDamperIndices:
    """Items of one connector: its object and its two markers (0: lower body, 1: upper).

    Parameters
    ----------
    object : int
        the connector's object number
    markers : tuple of int
        its two marker numbers ``(lower, upper)``
    side : str
        a label: ``"left"``, ``"right"``, ``"rotational"``, ``"bump stop"`` or empty
    corotating : bool
        ``True``: an ``ObjectConnectorRigidBodySpringDamper`` whose stiffness and damping act
        along the guide body's axes (:func:`create_spring_damper` with ``corotating=True``);
        Exudyn's marker 0 is then the guide's marker (``markers`` stays ``(lower, upper)``)
    guide_marker : int
        the guide body's marker (Exudyn's marker 0) of a co-rotating connector; -1: none
    rotation0 : ndarray or None
        the rotation ``R0`` of the co-rotating connector's frame in the guide body (the
        marker's ``localHT``), shape (3, 3)
    """

    object: int
    markers: tuple
    side: str = ""
    corotating: bool = False
    guide_marker: int = -1
    rotation0: object = None


@dataclass
class PrimaryIndices:
    """The two axlebox connectors of one wheelset (left, right).

    Parameters
    ----------
    left : SpringDamperIndices
        the left axlebox's connector (at ``+Y``)
    right : SpringDamperIndices
        the right axlebox's connector (at ``-Y``)
    """

    left: SpringDamperIndices
    right: SpringDamperIndices

    @property
    def objects(self):
        """The object numbers of both connectors, ``[left, right]``."""
        return [self.left.object, self.right.object]


@dataclass
class SecondaryIndices:
    """The secondary suspension of one bogie and its lateral bump stop.

    Parameters
    ----------
    left : SpringDamperIndices
        the left side's Cartesian spring-damper (at ``+Y``)
    right : SpringDamperIndices
        the right side's Cartesian spring-damper (at ``-Y``)
    rotational : SpringDamperIndices
        the rotational connector (anti-roll bar and yaw stiffness)
    bump_stop : SpringDamperIndices or None
        the lateral bump stop; None: none
    keep : list
        the bump stop's symbolic expression and its function, which must stay alive as long as
        the system
    """

    left: SpringDamperIndices
    right: SpringDamperIndices
    rotational: SpringDamperIndices
    bump_stop: SpringDamperIndices | None = None
    keep: list = field(default_factory=list)   # symbolic expressions that must stay alive

    @property
    def objects(self):
        """The object numbers: left, right, rotational and, if any, the bump stop."""
        out = [self.left.object, self.right.object, self.rotational.object]
        return out + ([self.bump_stop.object] if self.bump_stop is not None else [])


def _body_and_node(mbs, item):
    """(body, node) of ``item``: an object with ``.body`` and ``.node`` (the indices of
    :mod:`exurail.mbs.vehicle`, a :class:`~exurail.mbs.wheelset.WheelsetContact`) or a body
    number."""
    if hasattr(item, "body") and hasattr(item, "node"):
        return int(item.body), int(item.node)
    body = int(item)
    return body, int(mbs.GetObject(body)["nodeNumber"])


def initial_pose(mbs, node):
    """Position and rotation matrix of a rigid-body node at its initial coordinates.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    node : int
        a rigid-body node with Tait-Bryan xyz rotation coordinates (``NodeRigidBodyRxyz``)

    Returns
    -------
    position : ndarray
        the node's position, reference plus initial coordinates, shape (3,) [m]
    rotation : ndarray
        the rotation matrix of its angles (reference plus initial), body to global, shape (3, 3)
        [-]
    """
    ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
    ini = np.asarray(mbs.GetNodeParameter(node, "initialCoordinates"), dtype=float)
    q = ref + ini
    return q[:3], np.asarray(RotXYZ2RotationMatrix(q[3:6]))


def _local_of(mbs, node, point):
    """The body-fixed coordinates of the global ``point`` at the node's initial pose."""
    p, A = initial_pose(mbs, node)
    return A.T @ (np.asarray(point, dtype=float) - p)


def _global_of(mbs, node, local):
    p, A = initial_pose(mbs, node)
    return p + A @ np.asarray(local, dtype=float)


def create_spring_damper(mbs, lower, upper, point, stiffness, damping, preload_N=0.0,
                         lower_local=None, side="", corotating=False, guide="lower"):
    """A Cartesian spring-damper (along the track axes X, Y, Z) between two bodies.

    Placed at the global ``point`` of the initial configuration, or with ``lower_local`` at that
    point of the lower body in its own coordinates (e.g. on an axle axis); the upper body's
    marker is placed at the same global point. The ``offset`` is set so that at the initial
    configuration the connector carries ``preload_N`` vertically upward on ``upper`` (and no
    horizontal force).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    lower : int or object
        the lower body (marker 0): a body number or indices with ``.body`` and ``.node``
    upper : int or object
        the upper body (marker 1), the same kinds
    point : array_like or None
        the global point of the connector at the initial configuration [m]; ignored (may be None)
        when ``lower_local`` is given
    stiffness : array_like
        stiffness along X, Y, Z [N/m]
    damping : array_like
        damping along X, Y, Z [N s/m]
    preload_N : float
        the vertical force it carries upward on ``upper`` at the initial configuration [N]
    lower_local : array_like or None
        the point in the lower body's coordinates instead of ``point`` [m]
    side : str
        the label of the indices returned
    corotating : bool
        ``False``: Exudyn's Cartesian spring-damper (along the global axes); ``True``: a
        co-rotating ``ObjectConnectorRigidBodySpringDamper`` acting along the ``guide`` body's
        axes (stiffness, damping, offset and preload in those axes)
    guide : str
        ``"lower"`` or ``"upper"``: the body whose axes the co-rotating spring follows (Exudyn's
        marker 0; ignored when ``corotating`` is False)

    Returns
    -------
    SpringDamperIndices
        the connector and its markers

    Raises
    ------
    InputError
        if a non-zero preload is asked of a connector without vertical stiffness, or ``guide``
        is neither ``"lower"`` nor ``"upper"``
    """
    b0, n0 = _body_and_node(mbs, lower)
    b1, n1 = _body_and_node(mbs, upper)
    k = np.asarray(stiffness, dtype=float)
    if lower_local is None:
        l0 = _local_of(mbs, n0, point)
        point = np.asarray(point, dtype=float)
    else:
        l0 = np.asarray(lower_local, dtype=float)
        point = _global_of(mbs, n0, l0)
    l1 = _local_of(mbs, n1, point)
    u0 = _global_of(mbs, n1, l1) - _global_of(mbs, n0, l0)     # zero up to round-off
    if preload_N != 0.0 and not k[2] > 0:
        raise InputError(f"a preload of {preload_N} N needs a vertical stiffness > 0")
    if corotating:
        return _corotating(mbs, (b0, n0, l0), (b1, n1, l1), k, damping, preload_N, side, guide)
    offset = u0.copy()
    # force on the upper body (marker 1) is -k (u - offset): +preload at u = u0
    offset[2] += float(preload_N) / k[2] if preload_N != 0.0 else 0.0
    m0 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b0, localPosition=l0.tolist()))
    m1 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b1, localPosition=l1.tolist()))
    o = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[m0, m1], stiffness=k.tolist(), damping=list(map(float, damping)),
        offset=offset.tolist()))
    return SpringDamperIndices(o, (m0, m1), side)


def _corotating(mbs, lower, upper, k, damping, preload_N, side, guide, user=None):
    """The co-rotating connector of :func:`create_spring_damper`: ``lower``, ``upper`` are
    ``(body, node, local point)``; ``user``: a symbolic ``springForceTorqueUserFunction``."""
    if guide not in ("lower", "upper"):
        raise InputError(f"create_spring_damper: guide = {guide!r}: expected 'lower' or 'upper'")
    g, o = (lower, upper) if guide == "lower" else (upper, lower)
    pg, Ag = initial_pose(mbs, g[1])
    po, Ao = initial_pose(mbs, o[1])
    # the connector frame J0 = A_g R0 coincides with the other body's at the start: the
    # relative rotation starts at zero (a wheelset's spin is then its third angle)
    R0 = Ag.T @ Ao
    Kg = np.diag(np.asarray(k, dtype=float))
    Dg = np.diag(np.asarray(damping, dtype=float))
    u_g = Ag.T @ ((po + Ao @ o[2]) - (pg + Ag @ g[2]))          # zero up to round-off
    off_g = u_g.copy()
    if preload_N != 0.0:
        # +J0 f on marker 0 (the guide), -J0 f on marker 1: +preload upward on the upper body
        sgn = 1.0 if guide == "upper" else -1.0
        off_g[2] -= sgn * float(preload_N) / Kg[2, 2]
    K6, D6, off6 = np.zeros((6, 6)), np.zeros((6, 6)), np.zeros(6)
    K6[:3, :3], D6[:3, :3], off6[:3] = R0.T @ Kg @ R0, R0.T @ Dg @ R0, R0.T @ off_g
    # marker 0 carries the connector frame's rotation R0 in the guide body (its localHT)
    mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=g[0], localHT=exu.HT(
        rotation=R0.tolist(), translation=list(map(float, g[2])))))
    mo = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o[0], localPosition=list(map(float, o[2]))))
    obj = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[mg, mo], stiffness=K6.tolist(), damping=D6.tolist(),
        offset=off6.tolist(), useIntrinsicFormulation=False))
    if user is not None:
        mbs.SetObjectParameter(obj, "springForceTorqueUserFunction", user)
    markers = (mg, mo) if guide == "lower" else (mo, mg)
    return SpringDamperIndices(obj, markers, side, corotating=True, guide_marker=mg,
                               rotation0=R0)


def force_on_upper(mbs, ind: SpringDamperIndices):
    """The force a connector applies to its upper body, global axes [N] (either kind).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system, assembled
    ind : SpringDamperIndices
        the connector (Cartesian or co-rotating)

    Returns
    -------
    ndarray
        the force on the upper body at the current state, shape (3,) [N]
    """
    if not ind.corotating:
        return -np.asarray(mbs.GetObjectOutput(ind.object, exu.OutputVariableType.Force))
    A = np.asarray(mbs.GetMarkerOutput(ind.guide_marker, exu.OutputVariableType.RotationMatrix),
                   dtype=float).reshape(3, 3)
    # the marker's rotation matrix is the connector frame J0 = A_guide R0
    f = A @ np.asarray(mbs.GetObjectOutput(ind.object, exu.OutputVariableType.ForceLocal))
    # +J0 f on marker 0 (the guide)
    return f if ind.markers[1] == ind.guide_marker else -f


def create_primary_suspension(mbs, frame, wheelset, desc: PrimarySuspension,
                              preload_N: float = 0.0, corotating: bool = False
                              ) -> PrimaryIndices:
    """The two axlebox spring-dampers of a wheelset to a bogie frame.

    On the axle axis at ``Y = +-desc.lateral_semi_spacing_m`` from the wheelset centre (the axle is
    the wheelset body's local z, pointing to ``-Y``: the wheelset nodes of
    :mod:`exurail.mbs.wheelset`), with ``desc``'s stiffness and damping along X, Y, Z.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    frame : int or object
        the bogie frame (upper body): a body number or indices with ``.body`` and ``.node``
    wheelset : object
        the wheelset (lower body): a :class:`~exurail.mbs.wheelset.WheelsetContact` or anything
        with ``.body`` and ``.node``
    desc : PrimarySuspension
        the primary suspension per axlebox
    preload_N : float
        the static vertical force per axlebox [N] (car body and frames over 8 for the Manchester
        vehicle)
    corotating : bool
        ``True``: the springs act along the bogie frame's axes (co-rotating connectors guided by
        the frame, :func:`create_spring_damper`); ``False``: along the global axes

    Returns
    -------
    PrimaryIndices
        the left and right connectors
    """
    d = desc.lateral_semi_spacing_m
    k = (desc.stiffness_x_Npm, desc.stiffness_y_Npm, desc.stiffness_z_Npm)
    c = (desc.damping_x_Nspm, desc.damping_y_Nspm, desc.damping_z_Nspm)
    # the axle is the body's local z, pointing to -Y: the left axlebox (+Y) at local z = -d
    left = create_spring_damper(mbs, wheelset, frame, None, k, c, preload_N,
                                lower_local=[0.0, 0.0, -d], side="left", corotating=corotating,
                                guide="upper")
    right = create_spring_damper(mbs, wheelset, frame, None, k, c, preload_N,
                                 lower_local=[0.0, 0.0, d], side="right", corotating=corotating,
                                 guide="upper")
    return PrimaryIndices(left, right)


def _rotational(mbs, lower, upper, point, roll, yaw):
    b0, n0 = _body_and_node(mbs, lower)
    b1, n1 = _body_and_node(mbs, upper)
    m0 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b0, localPosition=_local_of(mbs, n0, point).tolist()))
    m1 = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b1, localPosition=_local_of(mbs, n1, point).tolist()))
    K = np.zeros((6, 6))
    K[3, 3], K[5, 5] = float(roll), float(yaw)
    o = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[m0, m1], stiffness=K.tolist(), damping=np.zeros((6, 6)).tolist(),
        useIntrinsicFormulation=False))
    return SpringDamperIndices(o, (m0, m1), "rotational")


def create_lateral_bump_stop(mbs, frame, car_body, bump: BumpStop, x_m: float,
                             z_m: float, corotating: bool = False) -> tuple:
    """The lateral bump stop, car body to bogie frame, at the global point ``(x_m, 0, z_m)``.

    A Cartesian spring-damper without stiffness or damping of its own whose lateral force is
    ``bump``'s table (symmetric in the lateral displacement of the car body relative to the frame,
    restoring), evaluated as a compiled Exudyn symbolic expression (:meth:`BumpStop.ramps`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    frame : int or object
        the bogie frame (lower body): a body number or indices with ``.body`` and ``.node``
    car_body : int or object
        the car body (upper body), the same kinds
    bump : BumpStop
        the force-displacement table
    x_m : float
        longitudinal position of the stop [m]
    z_m : float
        height of the stop in the global frame [m]
    corotating : bool
        ``True``: lateral along the bogie frame's Y (a co-rotating connector guided by the frame,
        the same compiled table); ``False``: along the global Y

    Returns
    -------
    indices : SpringDamperIndices
        the connector
    keep : list
        the symbolic expression and its Python function: keep them alive with the system
    """
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    ramps = bump.ramps()
    esym = exu.symbolic

    def force(mbs_, t, itemNumber, u, v, k, d, offset):
        uy = u[1] - offset[1]
        a = esym.abs(uy)
        f = 0.0
        for di, si in ramps:
            f = f + si * esym.max(0.0, a - di)
        return [0.0, esym.sign(uy) * f, 0.0]

    if corotating:
        def force6(mbs_, t, itemNumber, displacement, rotation, velocity, angularVelocity,
                   stiffness, damping, rotJ0, rotJ1, offset):
            # J0 is the frame's axes (frame and car body start aligned): Y is lateral
            fy = force(mbs_, t, itemNumber, displacement, velocity, stiffness, damping,
                       offset)[1]
            return [0.0, fy, 0.0, 0.0, 0.0, 0.0]

        sym = CreateSymbolicUserFunction(mbs, force6, "springForceTorqueUserFunction",
                                         itemTypeName="ObjectConnectorRigidBodySpringDamper")
        b0, n0 = _body_and_node(mbs, frame)
        b1, n1 = _body_and_node(mbs, car_body)
        point = [x_m, 0.0, z_m]
        ind = _corotating(mbs, (b0, n0, _local_of(mbs, n0, point)),
                          (b1, n1, _local_of(mbs, n1, point)), (0.0, 0.0, 0.0),
                          (0.0, 0.0, 0.0), 0.0, "bump stop", "lower", user=sym)
        return ind, [sym, force, force6]
    sym = CreateSymbolicUserFunction(mbs, force, "springForceUserFunction",
                                     itemTypeName="ObjectConnectorCartesianSpringDamper")
    ind = create_spring_damper(mbs, frame, car_body, [x_m, 0.0, z_m], (0.0, 0.0, 0.0),
                               (0.0, 0.0, 0.0), side="bump stop")
    mbs.SetObjectParameter(ind.object, "springForceUserFunction", sym)
    return ind, [sym, force]


def create_secondary_suspension(mbs, frame, car_body, desc: SecondarySuspension,
                                preload_N: float = 0.0, bump_stop: bool = True,
                                corotating: bool = False) -> SecondaryIndices:
    """The secondary suspension of one bogie, car body to bogie frame.

    Per side a Cartesian spring-damper at ``Y = +-desc.lateral_semi_spacing_m`` from the frame
    centre, ``desc.height_m`` above the top of rail, carrying ``preload_N`` upward on the car body;
    one rotational connector at the bogie centre at that height with the anti-roll bar's roll
    stiffness and the two sides' yaw stiffness in parallel (``2 desc.yaw_stiffness_Nmprad``); the
    lateral bump stop at its own height (``bump_stop=False``: none). The top of rail is taken as
    the frame node's initial height minus the frame's ``cog_height_m``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    frame : object
        the bogie frame: the indices of :func:`exurail.mbs.vehicle.create_bogie_frame` (its
        ``cog_height_m`` places the heights; a bare body number is refused)
    car_body : int or object
        the car body: a body number or indices with ``.body`` and ``.node``
    desc : SecondarySuspension
        the secondary suspension per bogie side
    preload_N : float
        the static vertical force per side [N] (car body weight over 4)
    bump_stop : bool
        add the lateral bump stop
    corotating : bool
        ``True``: the side springs and the bump stop act along the bogie frame's axes
        (co-rotating connectors guided by the frame, :func:`create_spring_damper`); ``False``:
        along the global axes (the rotational connector follows the frame either way)

    Returns
    -------
    SecondaryIndices
        the side, rotational and bump-stop connectors

    Raises
    ------
    InputError
        if ``frame`` has no ``cog_height_m``
    """
    _b, nf = _body_and_node(mbs, frame)
    pf, _A = initial_pose(mbs, nf)
    hf = float(frame.cog_height_m) if hasattr(frame, "cog_height_m") else None
    if hf is None:
        raise InputError("create_secondary_suspension: frame must be the indices of "
                         "create_bogie_frame (its cog_height_m places the heights)")
    z_rail = pf[2] - hf                     # the top of rail in the node's z
    d = desc.lateral_semi_spacing_m
    k = (desc.stiffness_x_Npm, desc.stiffness_y_Npm, desc.stiffness_z_Npm)
    c = (desc.damping_x_Nspm, desc.damping_y_Nspm, desc.damping_z_Nspm)
    z = z_rail + desc.height_m
    left = create_spring_damper(mbs, frame, car_body, [pf[0], pf[1] + d, z], k, c, preload_N,
                                side="left", corotating=corotating)
    right = create_spring_damper(mbs, frame, car_body, [pf[0], pf[1] - d, z], k, c, preload_N,
                                 side="right", corotating=corotating)
    rot = _rotational(mbs, frame, car_body, [pf[0], pf[1], z], desc.anti_roll_stiffness_Nmprad,
                      2.0 * desc.yaw_stiffness_Nmprad)
    out = SecondaryIndices(left, right, rot)
    if bump_stop:
        out.bump_stop, out.keep = create_lateral_bump_stop(
            mbs, frame, car_body, desc.bump_stop, pf[0], z_rail + desc.bump_stop.height_m,
            corotating=corotating)
    return out
