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
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numba import njit

import exudyn as exu
from exudyn.itemInterface import (CoordinateConstraint, Force, MarkerNodeCoordinate,
                                  MarkerNodeCoordinates, MarkerNodePosition, NodePointGround,
                                  NodeGenericODE2, NodeRigidBodyRxyz,
                                  ObjectConnectorCoordinateVector,
                                  ObjectGenericODE2, ObjectRigidBody)

from ..methods.contact_forces import I_FLANGE
from ..methods.contact_forces import (BALANCE, I_LEFT, I_RIGHT, I_TAIL, N_TAIL, MULTIPLIER, N_OUT,
                                      NORMAL_FORCE_MODES, SOFT_STATUS, STATUS, contact_kernel,
                                      JAM_STATUS, contact_kernel_geo,
                                      material_vector)
from ..errors import InputError, SimulationError
from ..track.irregularities import CROSS_LEVEL_BASE_M, Irregularities, lookup_kernel
from ..vehicle.wheelset import WheelsetParameters
from ..methods.constrained import N_GEOMETRY, ContactMethod, geometry_kernel
from ..methods.registry import spec_of
from ..methods.reference import (EXTRA_KEYS, MAX_PENETRATION, reference_forces, reference_kernel,
                                 reference_search)
from ..methods.reference import MAX_CONTACTS as _REF_MAX_CONTACTS, N_COL as _REF_N_COL
from ..methods.reference import reference_forces_rails, reference_search_rails
from ..methods.reference import side_gap

HALF_PI = 0.5 * math.pi
#: what the constraint methods do where a wheel's normal force from the full balance is tensile
#: on the lift-off window's mean (model key ``liftoff``): stop the run, or release that wheel's
#: contact constraint until its gap closes (a flight; :class:`exurail.mbs.contact.WheelRailContact`)
LIFTOFF_MODES = ("flight", "stop")
#: a contact angle above this is called a flange contact in messages [rad]
FLANGE_ANGLE = 0.5
#: flange climb: lift of the wheel beyond its height at the flange's steepest angle [m]
CLIMB_LIFT = 0.005
#: flange climb: distance over which Y/Q above Nadal's limit means derailment [m] (EN 14363)
NADAL_DISTANCE = 2.0


# -------------------------------------------------------------------------------------------
# compiled per-step functions
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _to_generalized(q, out, res):
    """Force and torque (track frame, ``out[0:6]``) -> generalised forces of (x, y, z, roll,
    yaw, spin): ``Q = G^T tau`` with the columns of G ``X, Rx(a) Y, Rx(a) Ry(b) Z`` for
    ``a = pi/2 + roll``, ``b = yaw``."""
    a = HALF_PI + q[3]
    ca, sa = math.cos(a), math.sin(a)
    cb, sb = math.cos(q[4]), math.sin(q[4])
    tx, ty, tz = out[3], out[4], out[5]
    res[0] = out[0]
    res[1] = out[1]
    res[2] = out[2]
    res[3] = tx
    res[4] = ty * ca + tz * sa
    res[5] = tx * sb - ty * sa * cb + tz * ca * cb


@njit(cache=True)
def _track_state(ix0, idx, ial, iga, q, q_t):
    """Irregularities at the wheelset's x and its forward speed: (status, al, ga, dal/dx,
    dga/dx, speed); status 10 beyond the irregularity data, 11 for a speed <= 0. ``q[0]`` is the
    absolute x (the node's reference x plus its displacement), as in every kernel here."""
    al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, q[0])
    if not ok:
        return 10, 0.0, 0.0, 0.0, 0.0, 0.0
    if q_t[0] <= 0.0:
        return 11, 0.0, 0.0, 0.0, 0.0, 0.0
    return 0, al, ga, dal, dga, q_t[0]


@njit(cache=True)
def _generalized(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                 load_mx, prev, geo, out, res):
    """Generalised contact forces on (x, y, z, roll, yaw, spin) into ``res``; returns the
    kernel's status (10: beyond the irregularity data, 11: forward speed <= 0).

    With :data:`MULTIPLIER` normal forces the z/roll constraint carries the contacts' vertical
    force and roll moment (its multipliers are ``load_z, load_mx``) and, through its Jacobian,
    the lateral force of the normal forces, ``-(dz/dy' F_z + droll/dy' M_x)``: the element
    applies no z and roll force, and in y only the friction forces' lateral component plus the
    part of that constraint force which belongs to the friction forces, ``dz/dy' F_z,fric +
    droll/dy' M_x,fric`` (so the normal forces enter once, through the constraint, and the
    friction forces once, here), plus the conicity method's flange springs (lateral, at the
    centre of mass: ``flange_right - flange_left``, :func:`~exurail.methods.contact_forces.contact_kernel_geo`)."""
    return _generalized_at(True, mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                           load_z, load_mx, prev, geo, out, res)


@njit(cache=True)
def _generalized_at(lookup, mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                    load_z, load_mx, prev, geo, out, res):
    """:func:`_generalized`; with ``lookup`` False ``geo`` already holds the geometry of this
    ``q``'s (y', ga) and is not looked up again (a Jacobian's yaw and rate columns)."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    y_rel = q[1] - al
    vy_rel = q_t[1] - dal * speed
    vga = dga * speed
    if lookup:
        st = contact_kernel(mode, kind, table, params, material, y_rel, ga, vy_rel, vga, q_t[1],
                            q[4], q_t[4], -q_t[5], speed, load_z, load_mx, prev, geo, out)
    else:
        st = contact_kernel_geo(mode, kind, params, material, vy_rel, vga, q_t[1], q[4], q_t[4],
                                -q_t[5], speed, load_z, load_mx, prev, geo, out)
    if _hard(st):
        return st
    _to_generalized(q, out, res)
    if mode == MULTIPLIER:
        fy = out[I_LEFT + 10] + out[I_RIGHT + 10]
        fz = out[I_LEFT + 11] + out[I_RIGHT + 11]
        mx = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
        res[1] = fy + geo[3] * fz + geo[2] * mx + out[I_FLANGE + 1] - out[I_FLANGE]
        res[2] = 0.0
        res[3] = 0.0
    return st


@njit(cache=True)
def _geometry_cached(kind, table, params, y_rel, ga, key, cache, geo, clamp):
    """The geometry of (y', ga) into ``geo``, from ``cache`` when ``key = (1, y', ga)`` holds
    exactly these values, else looked up (and a successful look-up stored): the force, the
    constraint, the Jacobian's base point and the pre-step of a Newton iterate share one
    look-up. With ``clamp`` (a Newton iterate) :func:`_geometry_clamped` (not stored). Returns
    the look-up's status (negative: clamped)."""
    if key[0] == 1.0 and key[1] == y_rel and key[2] == ga:
        for i in range(geo.size):
            geo[i] = cache[i]
        return 0
    if clamp:
        st = _geometry_clamped(kind, table, params, y_rel, ga, geo)
    else:
        st = geometry_kernel(kind, table, params, y_rel, ga, geo)
    if st == 0:
        for i in range(geo.size):
            cache[i] = geo[i]
        key[0] = 1.0
        key[1] = y_rel
        key[2] = ga
    return st


@njit(cache=True)
def _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                        load_mx, prev, geo, out, res, key, cache, clamp):
    """:func:`_generalized` with the geometry from :func:`_geometry_cached` (the same result);
    with ``clamp``, outside the range as :func:`_generalized_clamped`."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    sg = _geometry_cached(kind, table, params, q[1] - al, ga, key, cache, geo, clamp)
    if sg > 0:
        return sg
    st = _generalized_at(False, mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                         load_z, load_mx, prev, geo, out, res)
    if sg < 0 and not _hard(st):
        return CLAMPED
    return st


@njit(cache=True)
def _hard(st):
    return (st != 0 and st != 3 and st != 4 and st != 12 and st != 13 and st != 14 and st != 15
            and st != 16 and st != 17)


#: status of an evaluation at a Newton iterate outside the method's range, evaluated at the
#: range's edge (:func:`_geometry_clamped`; soft: judged at the converged state)
CLAMPED = 15


@njit(cache=True)
def _geometry_clamped(kind, table, params, y_rel, ga, geo):
    """The geometry of (y', ga) into ``geo``; outside the method's range (status 1 or 2), the
    geometry at the range's edge instead: ga moved towards 0 (at y' = 0) until in range, then
    y' towards 0 (at that ga), by bisection to 1e-12 of the distance. For a Newton iterate
    only: the converged state is judged unclamped (the pre-step). Returns 0, ``-st`` (clamped;
    st the unclamped status 1 or 2) or another look-up status."""
    st = geometry_kernel(kind, table, params, y_rel, ga, geo)
    if st != 1 and st != 2:
        return st
    if geometry_kernel(kind, table, params, 0.0, 0.0, geo) != 0:
        return st                                  # no point in range to move to
    g = ga
    if geometry_kernel(kind, table, params, 0.0, ga, geo) != 0:
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if geometry_kernel(kind, table, params, 0.0, mid * ga, geo) == 0:
                lo = mid
            else:
                hi = mid
        g = lo * ga
    y = y_rel
    if geometry_kernel(kind, table, params, y_rel, g, geo) != 0:
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if geometry_kernel(kind, table, params, mid * y_rel, g, geo) == 0:
                lo = mid
            else:
                hi = mid
        y = lo * y_rel
    if geometry_kernel(kind, table, params, y, g, geo) != 0:
        return st
    return -st


@njit(cache=True)
def _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                         load_z, load_mx, prev, geo, out, res):
    """:func:`_generalized` with the geometry of :func:`_geometry_clamped`: status
    :data:`CLAMPED` where the iterate is outside the range (unless the kernel fails hard)."""
    st, al, ga, dal, dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    sg = _geometry_clamped(kind, table, params, q[1] - al, ga, geo)
    if sg > 0:
        return sg
    st = _generalized_at(False, mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                         load_z, load_mx, prev, geo, out, res)
    if sg < 0 and not _hard(st):
        return CLAMPED
    return st


@njit(cache=True)
def _jacobian(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
              load_mx, prev, geo, out, f_q, f_qt, jac):
    """``jac = -(f_q dQ/dq + f_qt dQ/dq_t)`` by one-sided differences (the multipliers held).

    Every perturbed evaluation's status is checked: one that fails is replaced by the
    difference on the other side, and the status returned if both fail. For y (the only
    coordinate whose perturbation can cross a contact-point switch of the LUT, where the
    geometry jumps) both sides are evaluated and the smaller difference taken, so no 1/h spike
    from a switch enters the Jacobian."""
    return _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t,
                          load_z, load_mx, prev, geo, out, f_q, f_qt, jac, np.empty(6),
                          np.empty(6), np.empty(6), q.copy(), q_t.copy(), np.empty(geo.size),
                          np.empty(6), np.zeros(3), np.empty(geo.size), False)


@njit(cache=True)
def _jacobian_work(mode, kind, table, params, material, ix0, idx, ial, iga, q, q_t, load_z,
                   load_mx, prev, geo, out, f_q, f_qt, jac, base, pert, pert2, qq, vv, geo_b,
                   prev_w, key, cache, clamp, given=-1):
    """:func:`_jacobian` with its work arrays passed in (no allocation): ``base, pert, pert2``
    of length 6, ``qq``, ``vv`` copies of ``q``, ``q_t``, ``geo_b`` of ``geo``'s length,
    ``prev_w`` of length 6, ``key`` (3) and ``cache`` (``geo``'s length) the geometry cache of
    :func:`_generalized_cached` (``key[0] = 0``: empty); ``clamp`` True: a Newton iterate
    outside the method's range is evaluated at the range's edge (:func:`_geometry_clamped`,
    status :data:`CLAMPED`), in the base point and the y' columns. ``given >= 0``: the caller
    has evaluated the base point at this very state (its forces in ``base``, its outputs in
    ``out``, ``given`` its status: the force user function's call just before), so it is not
    evaluated again; only its geometry is taken (from the cache).

    The geometry depends on y' and ga only: the yaw and rate columns reuse the base point's
    (``geo_b``, no look-up). With multiplier normal forces the perturbed evaluations start
    the joint normal/creep iteration from the base point's converged forces per unit normal
    force, or of the two-point sharing from its friction forces' vertical force and roll moment
    (``prev_w``): the same fixed point, reached in fewer iterations."""
    if given >= 0:
        st = given
        _s, al, ga, _dal, _dga, _v = _track_state(ix0, idx, ial, iga, q, q_t)
        sg = _geometry_cached(kind, table, params, q[1] - al, ga, key, cache, geo, clamp)
        if _s != 0 or sg > 0:
            return _s if _s != 0 else sg
    else:
        st = _generalized_cached(mode, kind, table, params, material, ix0, idx, ial, iga, q,
                                 q_t, load_z, load_mx, prev, geo, out, base, key, cache, clamp)
    if _hard(st):
        return st
    for i in range(geo.size):
        geo_b[i] = geo[i]
    for i in range(4):
        prev_w[i] = prev[i]
    prev_w[4] = 0.0
    prev_w[5] = 0.0
    if mode == MULTIPLIER:
        prev_w[4] = out[I_LEFT + 11] + out[I_RIGHT + 11]
        prev_w[5] = out[I_TAIL + 5] + out[I_TAIL + N_TAIL + 5]
        if out[I_LEFT] > 0.0:
            prev_w[0] = out[I_LEFT + 10] / out[I_LEFT]
            prev_w[1] = out[I_LEFT + 11] / out[I_LEFT]
        if out[I_RIGHT] > 0.0:
            prev_w[2] = out[I_RIGHT + 10] / out[I_RIGHT]
            prev_w[3] = out[I_RIGHT + 11] / out[I_RIGHT]
    for i in range(6):
        for j in range(6):
            jac[i, j] = 0.0
    for j in range(6):
        if j != 0 and j != 2 and j != 3 and j != 5:      # forces do not depend on x, z, roll, spin
            h = 1e-7
            qq[j] = q[j] + h
            look = j == 1                                  # yaw: the base point's geometry
            if look and clamp:
                s1 = _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial,
                                          iga, qq, q_t, load_z, load_mx, prev_w, geo, out, pert)
            else:
                s1 = _generalized_at(look, mode, kind, table, params, material, ix0, idx, ial,
                                     iga, qq, q_t, load_z, load_mx, prev_w,
                                     geo if look else geo_b, out, pert)
            use = 1
            if _hard(s1) or j == 1:
                qq[j] = q[j] - h
                if look and clamp:
                    s2 = _generalized_clamped(mode, kind, table, params, material, ix0, idx, ial,
                                              iga, qq, q_t, load_z, load_mx, prev_w, geo, out,
                                              pert2)
                else:
                    s2 = _generalized_at(look, mode, kind, table, params, material, ix0, idx,
                                         ial, iga, qq, q_t, load_z, load_mx, prev_w,
                                         geo if look else geo_b, out, pert2)
                if _hard(s2):
                    if _hard(s1):
                        return s1
                else:
                    d1 = 0.0
                    d2 = 0.0
                    for i in range(6):
                        d1 += (pert[i] - base[i]) ** 2
                        d2 += (pert2[i] - base[i]) ** 2
                    if _hard(s1) or d2 < d1:
                        use = -1
            qq[j] = q[j]
            for i in range(6):
                if use == 1:
                    jac[i, j] -= f_q * (pert[i] - base[i]) / h
                else:
                    jac[i, j] -= f_q * (base[i] - pert2[i]) / h
        if j != 0 and j != 2 and j != 3:                   # z_t, roll_t follow the geometry
            h = 1e-6 * max(1.0, abs(q_t[j]))
            vv[j] = q_t[j] + h
            s1 = _generalized_at(False, mode, kind, table, params, material, ix0, idx, ial, iga,
                                 q, vv, load_z, load_mx, prev_w, geo_b, out, pert)
            sgn = 1.0
            if _hard(s1):
                vv[j] = q_t[j] - h
                sgn = -1.0
                s1 = _generalized_at(False, mode, kind, table, params, material, ix0, idx, ial,
                                     iga, q, vv, load_z, load_mx, prev_w, geo_b, out, pert)
                if _hard(s1):
                    return s1
            vv[j] = q_t[j]
            for i in range(6):
                jac[i, j] -= f_qt * sgn * (pert[i] - base[i]) / h
    return 0


@njit(cache=True)
def _constraint(kind, table, params, ix0, idx, ial, iga, q, geo, c, jac):
    """z and roll constraints ``c = [z - z(y', ga), roll - roll(y', ga)]`` and their Jacobian;
    ``q`` includes the reference coordinates. Returns a status."""
    al, ga, dal, dga, ok = lookup_kernel(ix0, idx, ial, iga, q[0])
    if not ok:
        return 10
    st = geometry_kernel(kind, table, params, q[1] - al, ga, geo)
    if st != 0:
        return st
    _constraint_rows(q, geo, dal, dga, c, jac)
    return 0


@njit(cache=True)
def _constraint_rows(q, geo, dal, dga, c, jac):
    """:func:`_constraint`'s residuals and Jacobian from the geometry ``geo`` at ``q``."""
    c[0] = q[2] - geo[1]
    c[1] = q[3] - HALF_PI - geo[0]
    for j in range(6):
        jac[0, j] = 0.0
        jac[1, j] = 0.0
    jac[0, 0] = -(-geo[3] * dal + geo[5] * dga)
    jac[0, 1] = -geo[3]
    jac[0, 2] = 1.0
    jac[1, 0] = -(-geo[2] * dal + geo[4] * dga)
    jac[1, 1] = -geo[2]
    jac[1, 3] = 1.0


@njit(cache=True)
def _constraint_vertical(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, jac):
    """:func:`_constraint` on rails shifted by the level and rolled by the cross level:
    ``c = [z - vl(x) - z(y', ga), roll - cl(x) / 1.5 - roll(y', ga)]`` (``ivl``, ``icl`` on the
    grid of ``ial``, :meth:`~exurail.track.irregularities.Irregularities.vertical_arrays`).
    The contact geometry in y' is that of the level track: the lateral shift ``r0 cl / 1.5`` of
    the axle and the lateral component of gravity on the rolled track are not modelled."""
    st = _constraint(kind, table, params, ix0, idx, ial, iga, q, geo, c, jac)
    if st != 0:
        return st
    return _vertical_rows(ix0, idx, ivl, icl, q, c, jac)


@njit(cache=True)
def _vertical_rows(ix0, idx, ivl, icl, q, c, jac):
    """The level and cross-level terms of :func:`_constraint_vertical` added to ``c``, ``jac``."""
    vl, cl, dvl, dcl, ok = lookup_kernel(ix0, idx, ivl, icl, q[0])
    if not ok:
        return 10
    c[0] -= vl
    c[1] -= cl / CROSS_LEVEL_BASE_M
    jac[0, 0] -= dvl
    jac[1, 0] -= dcl / CROSS_LEVEL_BASE_M
    return 0


# -------------------------------------------------------------------------------------------
class TimeWindow:
    """Samples over the last seconds of a run, each weighted by the time since the one before.

    The pre-step's criteria over the lift-off window use it
    (:meth:`WheelsetContact._unloading`, :meth:`WheelsetContact._jammed`). ``entries`` holds
    ``(dt, *values)``; ``span`` is their summed dt [s]. The oldest entry is dropped while the
    rest still span the window's length.
    """

    def __init__(self):
        self.entries = deque()
        self.span = 0.0
        self._t = None

    def push(self, t: float, length: float, *values) -> None:
        """Add a sample and trim the window.

        Parameters
        ----------
        t : float
            the sample's time [s]
        length : float
            the window's length [s]
        *values : float
            the sample's values
        """
        dt = t - self._t if self._t is not None else 0.0
        self._t = t
        self.entries.append((dt, *values))
        self.span += dt
        while len(self.entries) > 1 and self.span - self.entries[0][0] >= length:
            self.span -= self.entries.popleft()[0]

    def full(self, length: float) -> bool:
        """Whether the samples span the window.

        Parameters
        ----------
        length : float
            the window's length [s]

        Returns
        -------
        bool
            True once ``span`` reaches ``length``
        """
        return self.span >= length - 1e-12

    def mean(self, k: int) -> float:
        """Time-weighted mean of one of the values over the window.

        Parameters
        ----------
        k : int
            index of the value in ``*values`` of :meth:`push`

        Returns
        -------
        float
            the mean (the values' unit)
        """
        return sum(e[0] * e[1 + k] for e in self.entries) / self.span


@dataclass
class WheelsetContact:
    """The contact element of one wheelset in an Exudyn system, and the items it created.

    ``last`` holds the contact outputs (layout :data:`exurail.methods.contact_forces.OUT_KEYS`)
    at the last converged state (updated by :meth:`pre_step`).

    Parameters
    ----------
    method : ContactMethod
        the contact method (``lut``, ``expfit``, ``conicity``)
    irregularities : Irregularities
        alignment and gauge over x [m]
    params : WheelsetParameters
        mass and inertias
    speed : float
        forward speed V [m/s]
    material : ndarray
        material and friction vector [SI units,
        :func:`~exurail.methods.contact_forces.material_vector`]
    node : int
        the ``NodeRigidBodyRxyz`` (coordinates x, y, z [m], roll, yaw, spin [rad])
    body : int
        the ``ObjectRigidBody``
    contact_object : int
        the ``ObjectGenericODE2`` of the contact forces
    x_constraint : int
        the ``CoordinateConstraint`` of ``x = x0 + V t``
    zroll_constraint : int
        the z/roll geometry constraint (-1: none)
    external_force_z : callable or None
        ``f(t)``: the vertical force of a suspension on the wheelset [N] (``balance`` only)
    external_moment_x : callable or None
        ``f(t)``: its roll moment about the centre of mass [N m] (``balance`` only)
    normal_forces : str
        ``"multiplier"`` or ``"balance"`` (eq. 9)
    liftoff_window : float
        averaging window of the lift-off judgement [s]
    x_ref : float
        the node's reference x [m]: absolute x = x_ref + q[0]
    prev : ndarray
        what the last step passes on: friction vectors [N] (balance) or forces per unit normal
        force [-] (multiplier)
    last : ndarray
        contact outputs at the last converged state [SI units, ``OUT_KEYS``]
    nadal_m : list of float
        per side the distance run with Y/Q above Nadal's limit [m]
    status : int
        the last status (:data:`~exurail.methods.contact_forces.STATUS`)
    jam_steps : int
        pre-step calls (repeated calls at one state counted too) with status 16/17, a friction
        clip (:func:`~exurail.methods.contact_forces.joint_solve`)
    jam_x : list of float
        their absolute x [m]
    calls : int
        number of force evaluations
    jacobian_calls : int
        number of Jacobian evaluations
    initial_status : int
        the status of the t = 0 multiplier solve with friction (:func:`_initial_loads`)
    liftoff : str
        ``"stop"`` (a lift-off stops the run) or ``"flight"`` (the wheel's contact constraint
        is released by the element over the wheelsets,
        :class:`exurail.mbs.contact.WheelRailContact`, which sets it; :data:`LIFTOFF_MODES`)
    released : list of bool
        per side (left, right) whether its contact constraint is released (in flight)
    clip_releases : int
        flights started by the friction-clip rule (``liftoff = "flight"``, :meth:`_jammed`)
    """

    method: ContactMethod
    irregularities: Irregularities
    params: WheelsetParameters
    speed: float
    material: np.ndarray
    node: int = -1
    body: int = -1
    contact_object: int = -1
    x_constraint: int = -1
    zroll_constraint: int = -1
    external_force_z: object = None
    external_moment_x: object = None
    normal_forces: str = "multiplier"
    liftoff_window: float = 0.03
    x_ref: float = 0.0                # the node's reference x: absolute x = x_ref + q[0]
    prev: np.ndarray = field(default_factory=lambda: np.zeros(4))
    last: np.ndarray = field(default_factory=lambda: np.zeros(N_OUT))
    _geo: np.ndarray = field(default_factory=lambda: np.empty(N_GEOMETRY))
    _out: np.ndarray = field(default_factory=lambda: np.zeros(N_OUT))
    _res: np.ndarray = field(default_factory=lambda: np.zeros(6))
    _qa: np.ndarray = field(default_factory=lambda: np.zeros(6))
    _jac: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))
    _c: np.ndarray = field(default_factory=lambda: np.zeros(2))
    _cj: np.ndarray = field(default_factory=lambda: np.zeros((2, 6)))
    _lam: np.ndarray = field(default_factory=lambda: np.zeros(2))
    _started: bool = False
    _t_last: float | None = None
    _t_unl: float | None = None
    _window: TimeWindow = field(default_factory=TimeWindow)
    _n_raw: np.ndarray = field(default_factory=lambda: np.zeros(2))
    nadal_m: list = field(default_factory=lambda: [0.0, 0.0])
    jam_steps: int = 0                # pre-steps with status 16/17 (a friction clip)
    jam_x: list = field(default_factory=list)
    _jam_window: TimeWindow = field(default_factory=TimeWindow)
    status: int = 0
    calls: int = 0
    jacobian_calls: int = 0
    initial_status: int = 0           # the t = 0 load solve's (_initial_loads)
    liftoff: str = "stop"             # "stop" or "flight" (LIFTOFF_MODES)
    released: list = field(default_factory=lambda: [False, False])
    _release_now: list = field(default_factory=lambda: [False, False])
    clip_releases: int = 0            # flights started by the friction-clip rule (flight)
    _t_release: list = field(default_factory=lambda: [-math.inf, -math.inf])
    _clip_release: int = -1           # the side a clip released at the last state (-1: none)

    # -- data handed to the kernels -------------------------------------------------------
    def __post_init__(self):
        m = self.method
        self._kargs = (m.kind, m.table, m.params)
        self._irr = self.irregularities.arrays()
        self._vert = self.irregularities.vertical_arrays()[2:]
        if self.normal_forces not in NORMAL_FORCE_MODES:
            raise InputError(f"normal_forces = {self.normal_forces!r}: expected one of "
                             f"{', '.join(NORMAL_FORCE_MODES)}")
        self.mode = NORMAL_FORCE_MODES[self.normal_forces]
        if self.liftoff not in LIFTOFF_MODES:
            raise InputError(f"liftoff = {self.liftoff!r}: expected one of "
                             f"{', '.join(LIFTOFF_MODES)}")
        if self.liftoff == "flight" and self.mode != MULTIPLIER:
            raise InputError("liftoff = 'flight' needs normal_forces = 'multiplier' (eq. 9's "
                             "balance has no constraint reaction to release)")
        # the flights (a wheel whose contact constraint is released, liftoff = "flight"): per
        # side count, longest, total and the largest vertical gap (the linearised normal gap
        # over the normal's vertical component), as the reference's (flight_report)
        self.flights = {side: {"flights": 0, "longest_s": 0.0, "airborne_s": 0.0,
                               "max_lift_m": 0.0} for side in ("left", "right")}
        self._air = [0.0, 0.0]
        self._steep = steepest_flange(self.method)
        self._steep_angle = steepest_flange_angle(self.method, self._steep)

    def _absolute(self, q):
        """The node's coordinates with the absolute x (Exudyn hands the force, its Jacobian and
        the pre-step the displacement, the z/roll constraint reference + displacement)."""
        qa = self._qa
        qa[:] = q
        qa[0] += self.x_ref
        return qa

    def _loads(self, mbs, t):
        """``(load_z, load_mx)`` for the kernel: in ``balance`` mode every non-contact force on
        the wheelset (gravity, axle load, the user's callables); in ``multiplier`` mode the
        vertical force and roll moment the z/roll constraint carried at the last converged
        state (minus its multipliers, read in the pre-step; at t = 0 from the consistent
        initial-acceleration solve with the start's creep forces, :func:`_initial_loads`).

        Why the converged multipliers of the last step and not those of the current Newton
        iterate: the creep forces scale with the normal forces, so with the current iterate's
        multipliers the element's forces would depend on unknowns whose derivatives the
        Jacobian cannot hold; Newton then converges linearly (contraction 0.3-0.7 per iteration
        at a saturated flange contact, measured) and fails where the coupling gain exceeds one
        (the flange root, where dz/dy' and droll/dy' exceed 10). With the last step's
        multipliers the Jacobian is complete and Newton needs two iterations. What lags is the
        load the contacts carry (by one step, h = 3 ms); normal and creep forces are still
        solved together for it (:func:`exurail.methods.contact_forces.contact_kernel`), so the
        mu tan(delta) instability of a lagged friction force does not arise."""
        if self.mode == MULTIPLIER:
            # Python floats: numba's dispatch types a numpy scalar about 5 us slower
            return -float(self._lam[0]), -float(self._lam[1])
        fz = -(self.params.mass * self.params.gravity + self.params.axle_load)
        mx = 0.0
        if self.external_force_z is not None:
            fz += float(self.external_force_z(t))
        if self.external_moment_x is not None:
            mx += float(self.external_moment_x(t))
        return fz, mx

    def fail(self, status, t, q):
        """Stop the run with a :class:`~exurail.errors.SimulationError` that says why and where.

        Parameters
        ----------
        status : int
            a status of :data:`~exurail.methods.contact_forces.STATUS` (10: beyond the irregularity
            data; 11: non-positive forward speed)
        t : float
            time [s]
        q : array_like
            the wheelset's coordinates x, y, z [m], roll, yaw, spin [rad] (absolute x)

        Raises
        ------
        SimulationError
            always, naming y', the cause and the time
        """
        x, y = float(q[0]), float(q[1])
        try:
            al = float(np.interp(x, self.irregularities.x, self.irregularities.al))
        except Exception:  # pragma: no cover - only for the message
            al = 0.0
        cause = STATUS.get(status, {10: "the run went beyond the irregularity data",
                                    11: "the forward speed is not positive"}.get(
                                        status, f"status {status}"))
        where = f"y' = {(y - al) * 1e3:.3f} mm"
        if status in (12, 13):
            d = max(self._out[I_LEFT + 8], self._out[I_RIGHT + 8])
            cause = (f"eq. 9 has no admissible solution at {where}"
                     + (" (flange contact)" if d > FLANGE_ANGLE else "")
                     + f": the quasi-static balance gives the {'left' if status == 12 else 'right'}"
                       " wheel a normal force <= 0 (normal_forces = 'multiplier' includes the "
                       "constraint reactions and holds through flange contact)")
        self.status = status
        raise SimulationError(f"the run stopped at t = {t:.4f} s, x = {x:.3f} m, y = "
                              f"{y * 1e3:.3f} mm ({where}): {cause}"
                              + (" — derailment (the table range left)"
                                 if status in (1, 2) else ""))

    def _evaluate(self, mbs, t, q, q_t):
        lz, lm = self._loads(mbs, t)
        return _generalized(self.mode, *self._kargs, self.material, *self._irr, np.asarray(q),
                            np.asarray(q_t), lz, lm, self.prev, self._geo, self._out, self._res)

    # -- the kernels and the judgement of a Newton iterate, per contact model -------------
    # (force and jacobian below are the same for every tangent-track element: the reference's
    # override these three)
    def _forces_at(self, mbs, t, qa, q_t):
        """The kernel's generalised forces at ``qa`` (absolute x) into ``self._res``; its status."""
        return self._evaluate(mbs, t, qa, q_t)

    def _jacobian_at(self, mbs, t, qa, q_t, f_q, f_qt):
        """The kernel's Jacobian at ``qa`` (absolute x) into ``self._jac``; its status."""
        lz, lm = self._loads(mbs, t)
        return _jacobian(self.mode, *self._kargs, self.material, *self._irr, qa,
                         np.asarray(q_t), lz, lm, self.prev, self._geo, self._out, float(f_q),
                         float(f_qt), self._jac)

    def _judge_iterate(self, st, t, qa, result):
        """A Newton iterate's status: a hard one stops the run (a soft one, SOFT_STATUS, is
        judged at the converged state, :meth:`pre_step`); returns ``result``."""
        if st != 0 and st not in SOFT_STATUS:
            self.fail(st, t, qa)
        return result

    # -- Exudyn user functions ------------------------------------------------------------
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: the generalised contact forces on the wheelset.

        The same for every tangent-track element: the constraint methods' kernel (a hard status
        stops the run), the reference's elastic one (:class:`ReferenceContact`: an iterate it
        cannot evaluate gets zero forces, judged at the converged state) and the reference's on
        the moving-mass track (:class:`ReferenceTrackContact`: 12 coordinates, the wheelset's
        then the track node's).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements; x, y, z [m], roll, yaw, spin [rad], then
            on the moving-mass track the track node's [m])
        q_t : array_like
            their rates [m/s, rad/s]

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 entries (12 on the moving-mass track)
        """
        self.calls += 1
        qa = self._absolute(q)
        return self._judge_iterate(self._forces_at(mbs, t, qa, q_t), t, qa, self._res)

    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (finite differences inside the kernel).

        The reference's kernels reuse one online search for the velocity columns.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the object's item number
        q : array_like
            the element's coordinates (displacements; as :meth:`force`) [m, rad]
        q_t : array_like
            their rates [m/s, rad/s]
        f_q : float
            factor of the stiffness part (d force / d q) [-]
        f_qt : float
            factor of the damping part (d force / d q_t) [s]

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, 6 x 6 (12 x 12 on the moving-mass track) [N/m, N,
            N s/m, ...]
        """
        self.jacobian_calls += 1
        qa = self._absolute(q)
        return self._judge_iterate(self._jacobian_at(mbs, t, qa, q_t, f_q, f_qt), t, qa,
                                   self._jac)

    def _evaluate_constraint(self, t, q):
        """Fill the residuals ``_c`` and their Jacobian ``_cj`` at ``q`` (one compiled call)."""
        st = _constraint_vertical(*self._kargs, *self._irr, *self._vert, np.asarray(q),
                                  self._geo, self._c, self._cj)
        if st != 0:
            self.fail(st, t, q)

    def constraint(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        # q: reference + displacement (MarkerNodeCoordinates), so q[0] is the absolute x already
        """Exudyn constraint user function: ``z - z(y', ga)`` and ``roll - roll(y', ga)``.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the connector's item number
        q : array_like
            the marked coordinates (reference + displacement) [m, rad]
        q_t : array_like
            their rates [m/s, rad/s]
        velocityLevel : bool
            Exudyn's flag for a velocity-level constraint (position level here)

        Returns
        -------
        ndarray
            the two residuals [m, rad]
        """
        self._evaluate_constraint(t, q)
        return self._c

    def constraint_jacobian(self, mbs, t, itemNumber, q, q_t, velocityLevel):
        """Exudyn Jacobian user function of :meth:`constraint`.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]
        itemNumber : int
            the connector's item number
        q : array_like
            the marked coordinates (reference + displacement) [m, rad]
        q_t : array_like
            their rates [m/s, rad/s]
        velocityLevel : bool
            Exudyn's flag for a velocity-level constraint (position level here)

        Returns
        -------
        ndarray
            2 x 6 Jacobian of the residuals [-, 1/m, rad/m, ...]
        """
        self._evaluate_constraint(t, q)
        return self._cj

    def pre_step(self, mbs, t):
        """Evaluate the contact at the converged state of the last step.

        Stores its outputs and what enters the next step (``balance``: the lateral friction force
        vectors for eq. 9; ``multiplier``: the friction forces per unit normal force, the start of
        the joint solution of normal and creep forces), and checks for derailment. A soft status of
        a Newton iterate is judged here, at a converged state: eq. 9 inadmissible stops a
        ``balance`` run, a normal force <= 0 from the full balance (``multiplier``) is a lift-off: a
        rigid-contact constraint cannot follow a wheel that leaves its rail.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]

        Returns
        -------
        bool
            True to go on (a stop raises :class:`~exurail.errors.SimulationError`)
        """
        q = self._absolute(mbs.GetNodeOutput(self.node, exu.OutputVariableType.Coordinates))
        q_t = mbs.GetNodeOutput(self.node, exu.OutputVariableType.Coordinates_t)
        if self.mode == MULTIPLIER:
            lam = mbs.GetObjectOutput(self.zroll_constraint, exu.OutputVariableType.Force)
            # exactly zero multipliers are not a solved state (Exudyn reports them before its
            # first solve and after a step that was repeated): keep the last converged ones
            if self._started and not (float(lam[0]) == 0.0 and float(lam[1]) == 0.0):
                self._lam[0], self._lam[1] = float(lam[0]), float(lam[1])
            self._started = True
        st = self._evaluate(mbs, t, q, q_t)
        self._after_evaluation(t, q, q_t, st)
        return True

    def _after_evaluation(self, t, q, q_t, st):
        """What the pre-step does with the contact evaluated at the converged state (in
        ``self._out``, status ``st``; ``q`` absolute): store the outputs, judge the status,
        lift-off (``multiplier``), the lagged friction of the next step, derailment. Shared by
        this adapter and the element over N wheelsets (:mod:`exurail.mbs.contact`)."""
        o = self._out
        self.last[:] = o
        self._n_raw[0], self._n_raw[1] = o[I_TAIL + 4], o[I_TAIL + N_TAIL + 4]
        if st != 0 and not (self.mode == MULTIPLIER and st in (3, 4) + JAM_STATUS):
            self.fail(st, t, q)
        if self.mode == MULTIPLIER:
            self._unloading(t, q, st)
            self._jammed(t, q, st)
            for k, base in ((0, I_LEFT), (2, I_RIGHT)):
                nf = o[base]
                self.prev[k] = o[base + 10] / nf if nf > 0 else 0.0
                self.prev[k + 1] = o[base + 11] / nf if nf > 0 else 0.0
        else:
            self.prev[0] = o[I_LEFT + 10]
            self.prev[1] = o[I_LEFT + 11]
            self.prev[2] = o[I_RIGHT + 10]
            self.prev[3] = o[I_RIGHT + 11]
        self._check_state(t, q, q_t)

    def _unloading(self, t, q, st):
        """Lift-off with ``multiplier`` normal forces. Where a wheel's normal force from the
        full balance comes out negative, the rigid z/roll constraint is pulling the wheel onto
        its rail; the kernel clamps the force at zero (no creep force). A step or two of it is
        the integrator's rendering of an impact: at a kink of z(y') or roll(y') (a contact
        jump) the multipliers are impulsive and alternate in sign for a few steps. So the run
        stops as lift-off when the balance's normal force of a wheel, averaged over the last
        ``liftoff_window`` seconds (default 0.03 s: ten steps of 3 ms, long against the
        ringing, and short against the kinematic period of about 1.8 s), is negative (one or
        both wheels)."""
        w = self._window
        w.push(t, self.liftoff_window, self._n_raw[0], self._n_raw[1])
        if getattr(self, "liftoff", "stop") == "flight":
            self._judge_release(w)
            return
        if st == 0 or not w.full(self.liftoff_window):
            return
        means = [w.mean(side) for side in range(2)]
        if means[0] < 0.0 and means[1] < 0.0:
            self._stop(t, q, "lift-off: both wheels are unloaded on a 30 ms mean (the wheelset "
                             "leaves the rails)")
        for side in range(2):
            mean = means[side]
            if mean < 0.0:
                name = "left" if side == 0 else "right"
                self._stop(t, q, f"lift-off: the {name} wheel's normal force from the full "
                                 "balance (constraint reactions included) averages "
                                 f"{mean:.0f} N over the last {w.span:.3f} s",
                           status=3 + side)

    def _judge_release(self, w):
        """``liftoff = "flight"``: mark a wheel in contact for release (``_release_now``; the
        element releases its contact constraint, :class:`exurail.mbs.contact.WheelRailContact`)
        where the lift-off criterion of the stop holds for it: its normal force from the full
        balance, averaged over the last ``liftoff_window`` seconds (the window full), is
        negative, and so is its value at this state. The mean was stated before any flight was
        measured: the one that stopped the run, so that a run the stop let through is
        unchanged (no flight starts), and a single ringing step after a contact jump (the
        multipliers alternate in sign for tens of steps; their mean over ten steps carries the
        impulse's sign) starts none. The condition on the current value was added after the
        first measurement (LUT, 30 m/s x1: a wheel released on a negative mean while its
        current normal force was +4.9 kN closed its gap at the next step): a wheel the
        balance presses onto its rail now cannot leave it. A landed wheel's window starts
        empty (:meth:`land`): it must carry a full window before it can lift again."""
        self._release_now[0] = self._release_now[1] = False
        if not w.full(self.liftoff_window):
            return
        for side in range(2):
            if not self.released[side] and w.mean(side) < 0.0 and self._n_raw[side] < 0.0:
                self._release_now[side] = True

    def release(self, side, t):
        """Record the release of a wheel's contact constraint (the start of a flight).

        Parameters
        ----------
        side : int
            0 left, 1 right
        t : float
            the state's time [s]
        """
        self.released[side] = True
        self._t_release[side] = float(t)
        self._air[side] = 0.0
        self.flights["left" if side == 0 else "right"]["flights"] += 1

    def land(self, side, t, q):
        """Record a landing (the wheel's gap closed; the element holds it again).

        A wheel the friction-clip rule released (:meth:`_jammed`) that lands at the first
        state after its release stops the run (the clip's stop of ``liftoff = "stop"``).

        Parameters
        ----------
        side : int
            0 left, 1 right
        t : float
            the state's time [s]
        q : array_like
            the wheelset's coordinates (absolute x) [m, rad]

        Raises
        ------
        SimulationError
            for a clip's release whose gap did not open
        """
        if self._clip_release == side:
            # a wheel released by the friction-clip rule whose gap did not open: the flight
            # does not resolve the clip; the run stops on it as with liftoff = "stop"
            self._clip_release = -1
            self.released[side] = False
            self._stop(t, q, "friction clip: no admissible normal forces with the creep "
                                   "law's forces (the rigid contact's Painleve-type case), "
                                   "clip steps over half of the lift-off window; the less "
                                   f"loaded ({'left' if side == 0 else 'right'}) wheel, "
                                   "released, did not leave its rail (its gap closed at the "
                                   "next step): no flight resolves it")
        self.released[side] = False
        self._air[side] = 0.0
        self._window = TimeWindow()      # the landed wheel carries a full window before a lift
        self._jam_window = TimeWindow()

    def fly(self, side, dt, gap_vertical):
        """Add ``dt`` of flight of a released wheel and its vertical gap.

        Parameters
        ----------
        side : int
            0 left, 1 right
        dt : float
            time since the last state [s]
        gap_vertical : float
            the wheel's gap to its rail, vertical (linearised normal gap over the normal's
            vertical component) [m]
        """
        rec = self.flights["left" if side == 0 else "right"]
        self._air[side] += dt
        rec["airborne_s"] += dt
        rec["longest_s"] = max(rec["longest_s"], self._air[side])
        rec["max_lift_m"] = max(rec["max_lift_m"], float(gap_vertical))

    def flight_report(self):
        """The flights recorded so far, per side (``liftoff = "flight"``; None with ``"stop"``).

        Returns
        -------
        dict or None
            ``{"left": {...}, "right": {...}}`` with ``flights`` (number), ``longest_s``,
            ``airborne_s`` (total time with the wheel's contact released) [s] and
            ``max_lift_m`` (the largest vertical gap to the rail in a flight: the linearised
            normal gap of the released wheel over its normal's vertical component) [m], as
            :meth:`ReferenceContact.flight_report`
        """
        if self.liftoff != "flight":
            return None
        return {k: dict(v) for k, v in self.flights.items()}

    def _jammed(self, t, q, st):
        """Statuses 16/17 at a converged state: a friction clip (the joint normal/creep
        equations have no admissible solution with the creep law's forces; the kernel scales
        the creep forces down by a factor s so that the balance has one,
        :func:`~exurail.methods.contact_forces.joint_solve`: a regularisation that keeps the
        wheelset on its rail, not sticking). The lift-off mean reads the full balance's signed
        normal force there (kernel output ``N_balance``), not the clip's. Each such step is
        counted (``jam_steps``, its absolute x in ``jam_x``; a pre-step repeated at the same
        state counts again). Rule: each step stands for the interval since the previous one;
        the run stops where the clip steps fill at least half of the last ``liftoff_window``
        seconds (the lift-off criterion's window; a clip every other step, a period-2
        alternation, stops too): the rigid contact model does not hold there."""
        w = self._jam_window
        w.push(t, self.liftoff_window, 1.0 if st in JAM_STATUS else 0.0)
        if st not in JAM_STATUS:
            return
        self.jam_steps += 1
        self.jam_x.append(float(q[0]))
        if not w.full(self.liftoff_window):
            return
        share = w.mean(0)
        if share >= 0.5 - 1e-12 and getattr(self, "liftoff", "stop") == "flight":
            # a flight instead of the stop: the clip's less loaded wheel (the one the creep
            # forces unload) is released; it lands at once where its gap does not open. The
            # clip window starts empty again (a full window of clips before the next release)
            side = 0 if st == 16 else 1
            if not self.released[side]:
                self._release_now[side] = True
                self._clip_release = side
                self.clip_releases += 1
            self._jam_window = TimeWindow()
            return
        if share >= 0.5 - 1e-12:
            name = "left" if st == 16 else "right"
            self._stop(t, q, "friction clip: no admissible normal forces with the creep law's "
                             "forces (the rigid contact's Painleve-type case; the creep forces "
                             f"scaled down, the {name} wheel the less loaded) at "
                             f"{100.0 * share:.0f} % of the last {w.span:.3f} s (the "
                             "lift-off window; the run stops at 50 %)")

    def _check_state(self, t, q, q_t):
        """Derailment criteria at a converged state (MODEL.md §18, issue 8):

        * flange climb: a contact beyond the flange's steepest angle with y' still increasing
          and the wheel lifted by more than :data:`CLIMB_LIFT` above its height at the steepest
          angle, or Y/Q above Nadal's limit (actual contact angle and friction) over
          :data:`NADAL_DISTANCE` of travel."""
        dt = t - self._t_last if self._t_last is not None else 0.0
        self._t_last = t
        if dt <= 0.0:
            return
        o = self._out
        mu = float(self.material[3])
        al, _ga, dal, _dga, _ok = lookup_kernel(*self._irr, float(q[0]))
        y_rel = float(q[1]) - al
        vy_rel = float(q_t[1]) - dal * float(q_t[0])
        for side, base, tail, sgn in ((0, I_LEFT, I_TAIL, 1.0), (1, I_RIGHT, I_TAIL + N_TAIL, -1.0)):
            name = "left" if side == 0 else "right"
            # a wheel in the air (the reference's flights) has no contact to judge: the climb
            # is judged from its landing on (by the same criterion: a wheel moving inward or
            # lifted <= CLIMB_LIFT as it lands is not stopped), its Nadal distance held (neither run nor reset: Y/Q
            # is not defined without contact)
            touching = self._side_in_contact(side)
            # flange climb by lift beyond the steepest flange angle
            ys, lift0 = self._steep[side]
            lift = float(o[7]) + sgn * self.method.track.b0 * float(o[6]) - lift0
            if (touching and sgn * y_rel > sgn * ys and sgn * vy_rel > 0.0
                    and lift > CLIMB_LIFT):
                self._stop(t, q, f"flange climb: the {name} wheel's contact is beyond the "
                                 f"flange's steepest angle (y' = {ys * 1e3:.2f} mm), y' still "
                                 f"increasing, and the wheel is lifted by {lift * 1e3:.2f} mm > "
                                 f"{CLIMB_LIFT * 1e3:.0f} mm")
            if not touching:
                continue
            # Y/Q against Nadal's limit for the actual contact angle
            qv = o[tail + 1]
            yv = -sgn * o[tail]
            delta = o[base + 8]
            if qv > 0.0 and delta > FLANGE_ANGLE:
                # Nadal's limit for the flange's steepest angle (the angle a climbing wheel must
                # pass; at the flange root, delta ~ 0.6 rad, the limit of the actual angle would
                # be 0.24 and call every flange-root contact a climb)
                lim = nadal_limit(self._steep_angle[side], mu)
                if yv / qv > lim:
                    self.nadal_m[side] += self.speed * dt
                    if self.nadal_m[side] > NADAL_DISTANCE:
                        self._stop(t, q, f"flange climb: the {name} wheel's Y/Q = {yv / qv:.3f} "
                                         f"has been above Nadal's limit {lim:.3f} (flange angle "
                                         f"{self._steep_angle[side]:.3f} rad, friction {mu}; "
                                         f"contact angle {delta:.3f} rad) for more than "
                                         f"{NADAL_DISTANCE:.0f} m")
                    continue
            self.nadal_m[side] = 0.0

    def _side_in_contact(self, side):
        """Whether a wheel touches its rail (the constraint methods' wheels do unless their
        contact constraint is released, ``liftoff = "flight"``)."""
        return not self.released[side]

    def _stop(self, t, q, cause, status=20):
        """Stop the run with a :class:`~exurail.errors.SimulationError` naming ``cause``;
        ``status`` (:data:`~exurail.methods.contact_forces.STATUS`, default 20: a criterion
        without a status of its own) is kept as the wheelset's."""
        self.status = status
        al = lookup_kernel(*self._irr, float(q[0]))[0]
        raise SimulationError(f"the run stopped at t = {t:.4f} s, x = {float(q[0]):.3f} m, y = "
                              f"{float(q[1]) * 1e3:.3f} mm (y' = {(float(q[1]) - al) * 1e3:.3f} "
                              f"mm): {cause}")


def steepest_flange(method):
    """Per side the lateral position of the flange's steepest contact angle and the wheel's lift there.

    On ideal track; the lift is the wheel's height ``z +- b0 roll`` (left: ``+``).

    Parameters
    ----------
    method : ContactMethod
        the contact method

    Returns
    -------
    tuple
        per side ``(y', lift)`` [m, m]
    """
    lo, hi = -0.015, 0.015
    rng = getattr(method, "u_range", None)
    if rng is not None:
        lo, hi = max(lo, rng[0]), min(hi, rng[1])
    ct = getattr(method, "contact_table", None)
    if ct is not None:
        lo, hi = max(lo, float(ct.y[0])), min(hi, float(ct.y[-1]))
    y = np.linspace(lo, hi, 1201)
    g = method.geometry(y, 0.0)
    out = []
    for sgn, key in ((1.0, "delta_left_rad"), (-1.0, "delta_right_rad")):
        # the first maximum from the centre outwards (a fit's held flange angle is a plateau:
        # its start, on both sides)
        idx = np.flatnonzero(sgn * y > 0)
        idx = idx[np.argsort(np.abs(y[idx]), kind="stable")]
        i = idx[int(np.argmax(g[key][idx]))]
        out.append((float(y[i]), float(g["z_m"][i] + sgn * method.track.b0 * g["roll_rad"][i])))
    return tuple(out)


def steepest_flange_angle(method, steep):
    """Per side the contact angle at the flange's steepest point (ideal track).

    Parameters
    ----------
    method : ContactMethod
        the contact method
    steep : tuple
        :func:`steepest_flange` of the method

    Returns
    -------
    tuple of float
        left and right contact angle [rad]
    """
    g = method.geometry(np.array([steep[0][0], steep[1][0]]), 0.0)
    return (float(g["delta_left_rad"][0]), float(g["delta_right_rad"][1]))


def nadal_limit(delta, friction):
    """Nadal's limit of Y/Q for a flange contact angle and a friction coefficient.

    ``(tan(delta) - mu) / (1 + mu tan(delta))`` (1.12 at 70 deg, mu 0.4).

    Parameters
    ----------
    delta : float
        flange contact angle [rad]
    friction : float
        friction coefficient mu [-]

    Returns
    -------
    float
        the limit of Y/Q [-]

    References
    ----------
    M.J. Nadal, "Théorie de la stabilité des locomotives", Annales des Mines 10 (1896); EN 14363.
    """
    t = math.tan(delta)
    return (t - friction) / (1.0 + friction * t)


def _start(irr: Irregularities, x0):
    """The start x (default: the first x of the irregularity data), checked against them."""
    x0 = irr.x0 if x0 is None else float(x0)
    end = irr.x0 + irr.length
    if not (math.isfinite(x0) and irr.x0 - 1e-9 <= x0 <= end + 1e-9):
        raise InputError(f"x0 = {x0!r} m: the wheelset must start within the irregularity data "
                         f"({irr.source}: {irr.x0:g} ... {end:g} m)")
    return x0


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
    pk = dict(polach or {})
    mat = material_vector(young, poisson, None, friction, pk.pop("friction_ratio", 1.0),
                          pk.pop("friction_decay", 0.0), pk.pop("ka", 1.0), pk.pop("ks", 1.0),
                          pk.pop("creep_law", "polach"))
    if pk:
        raise InputError(f"unknown Polach parameter(s) {sorted(pk)}")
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


def _initial_loads(c, q, q_t, weight, zp, rp, tol=1e-9, max_iter=50):
    """The vertical force and roll moment the contacts carry at t = 0 (the z/roll constraint's
    multipliers, negated) for multiplier normal forces: the consistent initial-acceleration
    solve with friction. Returns ``(load_z, load_mx, status)``.

    The rigid wheelset at its initial state (``q`` absolute x, node coordinates otherwise;
    ``q_t`` the initial rates, spin included) on ``z = z(y')``, ``roll = roll(y')`` with
    ``y'' `` unknown carries ``load_z = weight + m z' y''``, ``load_mx = I_x roll' y''``,
    and ``m y'' = Q_y - z' load_z - roll' load_mx``, with ``Q_y`` the element's lateral
    generalised force (friction forces and their share of the constraint force, conicity
    flange springs) from the kernel's joint normal/creep solve at that load
    (:func:`_generalized`, the same call as every step's). Solved for ``y''`` by secant steps
    from the frictionless release (``Q_y = 0``: ``m y'' (1 + z'^2) + I_x roll'^2 y'' = -z'
    weight``) to ``tol`` of the weight. Forces on the wheelset other than gravity, axle load
    and ``weight``'s static load (a suspension's lateral force at t = 0) are not known here and
    left out, as before.

    The velocity terms of the constraint's acceleration are left out as well (as in the steps'
    lag): ``z_{y'y'} y'_t^2`` (and roll's) with ``y'_t = y_t - al'(x) V``, and the
    irregularities' ``-z' al'' V^2``, ``vl'' V^2``, ``cl'' V^2 / (2 b)``. They vanish only where
    the irregularities are straight and level under the wheelset at t = 0 (``al' = al'' =
    vl'' = cl'' = 0`` at ``x0``, with ``y_t = 0``); a wheelset placed inside the irregularity
    (``x0_m`` inside the data, a vehicle's rear axles) starts with ``y'_t = -al'(x0) V`` and
    the curvatures at ``x0``, and its t = 0 loads miss these terms (not estimated here).

    ``status``: the kernel's at the solution (0; 3 / 4 a wheel the constraint pulls, 16 / 17
    a friction clip: the pre-step at t = 0 judges it as any step's) or -1 where the secant steps do not converge (then the frictionless release's
    loads are returned). ``balance`` runs do not read the multipliers: the frictionless
    release is returned with status 0."""
    m, ix = c.params.mass, c.params.inertia_roll
    d0 = m * (1.0 + zp * zp) + ix * rp * rp
    a_free = -zp * weight / d0
    if c.mode != MULTIPLIER:
        return weight + m * zp * a_free, ix * rp * a_free, 0
    geo, out, res, prev = np.empty(N_GEOMETRY), np.zeros(N_OUT), np.zeros(6), np.zeros(4)
    st = [0]

    def residual(a):
        lz, lm = weight + m * zp * a, ix * rp * a
        st[0] = _generalized(MULTIPLIER, *c._kargs, c.material, *c._irr, q, q_t, lz, lm, prev,
                             geo, out, res)
        if _hard(st[0]):
            return math.nan
        return m * a - float(res[1]) + zp * lz + rp * lm

    a0, r0 = a_free, residual(a_free)
    if not math.isfinite(r0):
        return weight + m * zp * a_free, ix * rp * a_free, int(st[0])
    a1 = a0 - r0 / d0                    # the frictionless part's derivative to start
    for _ in range(max_iter):
        r1 = residual(a1)
        if not math.isfinite(r1):
            break
        if abs(r1) <= tol * weight:
            return weight + m * zp * a1, ix * rp * a1, int(st[0])
        den = r1 - r0
        a0, r0, a1 = a1, r1, (a1 - r1 * (a1 - a0) / den if den != 0.0 else a1 - r1 / d0)
    return weight + m * zp * a_free, ix * rp * a_free, -1


def install_pre_step(mbs, contacts, extra=None):
    """One pre-step user function for all wheelsets (Exudyn has one per system).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    contacts : list of WheelsetContact
        every wheelset of ``mbs``
    extra : callable or None
        ``extra(mbs, t)``, called after them (for recording and progress); may return False to stop

    Returns
    -------
    callable
        the pre-step function installed
    """
    contacts = list(contacts)

    def pre_step(mbs_, t):
        for c in contacts:
            c.pre_step(mbs_, t)
        return True if extra is None else bool(extra(mbs_, t))
    mbs.SetPreStepUserFunction(pre_step)
    return pre_step


def state_time(mbs) -> float:
    """The time of the state a pre-step user function sees: the start of the coming step.

    Exudyn passes the pre-step the step's end time; a step it repeats with a smaller size calls
    the pre-step again from the same state with an earlier end time, so the previous call's
    time is not the state's time.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system

    Returns
    -------
    float
        time of the current state [s]
    """
    return float(mbs.systemData.GetTime(exu.ConfigurationType.StartOfStep))


#: the linear solver of :func:`simulation_settings`
LINEAR_SOLVER = exu.LinearSolverType.EigenDense


def simulation_settings(end_time: float, step: float = 3e-3, newton_tol: float = 1e-6,
                        initial_accelerations: bool = True,
                        spectral_radius: float = 0.0, verbose: int = 0,
                        jacobian_every_step: bool = True, contractivity: float = 0.95):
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
    # round-off, its factorisation about 5x faster at the vehicle's 57 unknowns
    ss.linearSolver.solverType = LINEAR_SOLVER
    ss.solution.file.write = False
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


# -------------------------------------------------------------------------------------------
# the reference model: elastic contact, z and roll free
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _rails(ix0, idx, ivl, icl, q, speed):
    """The rails' level and cross-level angle at x and their rates: ``(vl, cl / 1.5,
    d vl/dx V, d cl/dx V / 1.5)`` (the reference model's z and roll relative to the rails)."""
    vl, cl, dvl, dcl, _ok = lookup_kernel(ix0, idx, ivl, icl, q[0])
    return (vl, cl / CROSS_LEVEL_BASE_M, dvl * speed, dcl * speed / CROSS_LEVEL_BASE_M)


@njit(cache=True)
def _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                     icl, z_ref, q, q_t, out, extra, res):
    """Generalised elastic contact forces; the rails shifted by the level ``vl`` and rolled by
    the cross level ``cl / 1.5`` (the search sees z and roll relative to them; as for the
    constraint methods the lateral geometry is that of the level track,
    :func:`_constraint_vertical`)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    from_ref = reference_kernel(wheel, nwheel, rail, nrail, sp, alpha, material, q[1] - al, ga,
                                z_ref + q[2] - vl, q[3] - rl, q_t[1], q_t[2] - vvl,
                                q_t[3] - vrl, q[4], q_t[4], -q_t[5], speed, out, extra)
    _to_generalized(q, out, res)
    return from_ref


@njit(cache=True)
def _ref_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl, icl, z_ref,
                              q, q_t, out, extra, res):
    """:func:`_ref_generalized` with the contacts of a previous search at the same positions
    (only the velocities differ)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    from_ref = reference_forces(found, ncont, alpha, material, z_ref + q[2] - vl, q[3] - rl,
                                q_t[1], q_t[2] - vvl, q_t[3] - vrl, q[4], q_t[4], -q_t[5],
                                speed, out, extra)
    _to_generalized(q, out, res)
    return from_ref


@njit(cache=True)
def _ref_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl, icl,
                  z_ref, q, q_t, out, extra, f_q, f_qt, jac):
    base = np.empty(6)
    pert = np.empty(6)
    st = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                          ivl, icl, z_ref, q, q_t, out, extra, base)
    if st != 0 and st != 5 and st != 9:
        return st
    # the contacts at q (the velocity columns reuse them: the search depends on positions only)
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    _s, al, ga, _dal, _dga, _v = _track_state(ix0, idx, ial, iga, q, q_t)
    vl, rl, _vvl, _vrl = _rails(ix0, idx, ivl, icl, q, _v)
    reference_search(wheel, nwheel, rail, nrail, sp, q[1] - al, ga, z_ref + q[2] - vl, q[3] - rl,
                     found, ncont)
    for i in range(6):
        for j in range(6):
            jac[i, j] = 0.0
    qq = q.copy()
    vv = q_t.copy()
    for j in range(6):
        if 1 <= j <= 4:
            h = 1e-8
            qq[j] = q[j] + h
            sp_ = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx,
                                   ial, iga, ivl, icl, z_ref, qq, q_t, out, extra, pert)
            qq[j] = q[j]
            if sp_ != 0 and sp_ != 5 and sp_ != 9:
                return sp_                    # a failed perturbed evaluation: no stale column
            for i in range(6):
                jac[i, j] -= f_q * (pert[i] - base[i]) / h
        h = 1e-6 * max(1.0, abs(q_t[j]))
        vv[j] = q_t[j] + h
        sp_ = _ref_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                        icl, z_ref, q, vv, out, extra, pert)
        vv[j] = q_t[j]
        if sp_ != 0 and sp_ != 5 and sp_ != 9:
            return sp_
        for i in range(6):
            jac[i, j] -= f_qt * (pert[i] - base[i]) / h
    return st


@dataclass
class ReferenceContact(WheelsetContact):
    """The contact element of the reference model (no z/roll constraint; z and roll free).

    The fields of :class:`WheelsetContact`, and:

    Parameters
    ----------
    z_ref : float
        the node's reference height [m]
    extra : ndarray
        extra outputs of the current evaluation [SI units,
        :data:`~exurail.methods.reference.EXTRA_KEYS`]
    last_extra : ndarray
        the same at the last converged state
    initial : dict
        what the solve for a consistent initial state found (``error`` if there is none)
    failed_iterates : int
        force and Jacobian calls at Newton iterates the kernel could not evaluate (status 7, 8,
        10, 11: zero contact forces there, judged at the converged state in the pre-step)
    """

    z_ref: float = 0.0
    extra: np.ndarray = field(default_factory=lambda: np.zeros(len(EXTRA_KEYS)))
    last_extra: np.ndarray = field(default_factory=lambda: np.zeros(len(EXTRA_KEYS)))
    initial: dict = field(default_factory=dict)
    #: force and Jacobian calls at Newton iterates the kernel could not evaluate (not raised)
    failed_iterates: int = 0

    def __post_init__(self):
        self._kargs = self.method.kernel_args()
        self._irr = self.irregularities.arrays()
        self._vert = self.irregularities.vertical_arrays()[2:]
        # the flange's steepest point depends on the profiles alone: once per model object
        steep = getattr(self.method, "_steepest_flange", None)
        if steep is None:
            s = steepest_flange(self.method)
            steep = (s, steepest_flange_angle(self.method, s))
            self.method._steepest_flange = steep
        self._steep, self._steep_angle = steep
        self._air = [0.0, 0.0]
        # the flights (a wheel without any contact): per side count, longest, total, and the
        # largest vertical gap between wheel and rail profile (max_lift_m: a gap, not a lift)
        self._flying = [False, False]
        self.flights = {side: {"flights": 0, "longest_s": 0.0, "airborne_s": 0.0,
                               "max_lift_m": 0.0} for side in ("left", "right")}
        self._t_call = None
        # per side the flange tip (the lowest point of the wheel profile, its largest radius)
        # in the wheel's side frame (eta lateral, zeta vertical from the axle) and the rail's
        # crown (its highest point, side-frame lateral q): the landing criterion of _flight
        m = self.method
        self._tip = []
        for k in range(2):
            n = int(m.nwheel[k])
            i = int(np.argmax(m.wheel[k, 1, :n]))
            b, r0, q0, dq = (float(v) for v in m.side_params[k])
            j = int(np.argmax(m.rail[k, 0, :int(m.nrail[k])]))
            self._tip.append((b + float(m.wheel[k, 0, i]), -(r0 + float(m.wheel[k, 1, i])),
                              q0 + dq * j))

    # -- the kernels of WheelsetContact.force / jacobian and the judgement of an iterate ----
    def _forces_at(self, mbs, t, qa, q_t):
        return _ref_generalized(*self._kargs, self.material, *self._irr, *self._vert,
                                self.z_ref, qa, np.asarray(q_t), self._out, self.extra,
                                self._res)

    def _jacobian_at(self, mbs, t, qa, q_t, f_q, f_qt):
        return _ref_jacobian(*self._kargs, self.material, *self._irr, *self._vert, self.z_ref,
                             qa, np.asarray(q_t), self._out, self.extra, float(f_q),
                             float(f_qt), self._jac)

    def _judge_iterate(self, st, t, qa, result):
        """5 and 9 at a Newton iterate are judged at the converged state; so is every other
        status of an iterate (a diverging one's: 7, 8, 10, 11), with no contact forces (and no
        Jacobian) there: Exudyn goes on or halves the step (:data:`exurail.mbs.curve._SOFT`)."""
        if st not in (0, 5, 9):
            result[:] = 0.0
            self.failed_iterates += 1
        return result

    def _state(self, mbs):
        """The node's coordinates (absolute x) and rates at the current state."""
        q = self._absolute(mbs.GetNodeOutput(self.node, exu.OutputVariableType.Coordinates))
        return q, np.asarray(mbs.GetNodeOutput(self.node, exu.OutputVariableType.Coordinates_t))

    def pre_step(self, mbs, t):
        """Evaluate the contact at the converged state: store the outputs and check for flight.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            time [s]

        Returns
        -------
        bool
            True to go on
        """
        q, q_t = self._state(mbs)
        self._judge_converged(self._forces_at(mbs, t, q, q_t), t, q, q_t,
                              lambda: self.judged_time(mbs, t))
        return True

    def _judge_converged(self, st, t, q, q_t, state_time_of):
        """What every reference element's pre-step does with the contact evaluated at a
        converged state (outputs in ``_out``, ``extra``; status ``st``; ``q`` absolute, the
        wheelset's six coordinates first): judge the status and the initial state, store the
        outputs, the flights (at the time ``state_time_of()``, :meth:`judged_time`) and the
        derailment criteria. Shared by :class:`ReferenceTrackContact` and
        :class:`exurail.mbs.curve.CurvedReferenceContact` (per wheelset, in its rail frame)."""
        if st != 0:
            self.fail(st, t, q)
        if "error" in self.initial:         # no consistent initial state (after falling through)
            self.status = 12
            raise SimulationError(self.initial["error"])
        self.last[:] = self._out
        self.last_extra[:] = self.extra
        self._flight(state_time_of(), q[:6])
        self._check_state(t, q[:6], q_t[:6])

    def judged_time(self, mbs, t):
        """The time of the state a pre-step judges.

        Exudyn passes the pre-step the end time of the coming step and a repeated step an
        earlier one; the state is that of the step's start (:func:`state_time`). The call
        after the solve (:func:`exurail.mbs.simulate.simulate`'s judgement of the final state:
        the same ``t`` and step start as the last step's call) judges the end state, at ``t``.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system
        t : float
            the time the pre-step was called with [s]

        Returns
        -------
        float
            time of the judged state [s]
        """
        ts = state_time(mbs)
        prev, self._t_call = self._t_call, (float(t), ts)
        if prev is not None and abs(prev[0] - t) < 1e-9 and prev[1] == ts:
            return float(t)
        return ts

    def _side_in_contact(self, side):
        """Whether the wheel touches its rail: any elastic normal force on it."""
        return self._out[I_TAIL + side * N_TAIL + 4] > 0.0

    def _rails_now(self):
        """The rails' displacements ``(u_L, w_L, u_R, w_R)`` [m] at the judged state (rigid: 0)."""
        return (0.0, 0.0, 0.0, 0.0)

    def _flight(self, t, q):
        """Flights of the elastic model and the failures of a wheel in the air.

        A wheel without any contact force is in flight: the elastic normal force cannot be
        negative, and a bare wheelset on Hertz springs flies after a flange loss or a tread
        impact (validation/reference_model/README.md, 'Flights at the flange start'); the
        model simulates the flight and its landing, and records it (:attr:`flights`: per side
        their number, the longest, the total time without contact and the largest lift, the
        smallest vertical gap between wheel and rail during a flight). It stops only on a
        failure:

        * a wheel that cannot land back on its rail (every state, in contact or not): its
          flange tip (the wheel profile's lowest point: s = -55 mm, 28 mm below the nominal
          rolling circle on new S1002) laterally at or beyond the rail's crown (the rail
          head's highest point in the side frame: 43 mm from the gauge point on 60E1 at
          1/40, reached at y' = 65.5 mm on level rails). There the rail falls away under the
          tip towards the field side, so the landing pushes the wheel outward, off its rail:
          a derailment (status 8). From the profiles alone, stated before any run.
        * the derailment criteria of :meth:`WheelsetContact._check_state` (flange climb,
          Nadal), as for the constraint methods, on the states with contact: a landing wheel
          is judged from its first step in contact on, by the same criteria as any other.
          Not covered (a gap between the two): a wheel landing between the gauge corner and
          the crown, on the flange tip region or the rail head, while it moves inward (y'
          decreasing) or lifted by no more than 5 mm above its height at the steepest angle
          is not stopped by either; it goes on as a landed wheel, and the Nadal criterion
          needs its Y/Q over 2 m. No criterion of its own (e.g. a flange tip on the rail head
          lifted by the profile's flange height) is stated for it;
        * opt-in: a flight longer than the model's ``max_flight`` (model key
          ``reference_max_flight_s``, default 0: off).

        ``liftoff_window`` (the constraint methods' lift-off mean) is not used here."""
        dt = t - self._t_unl if self._t_unl is not None else 0.0
        dt = max(dt, 0.0)
        self._t_unl = t
        al, ga, _dal, _dga, _ok = lookup_kernel(*self._irr, float(q[0]))
        vl, rl, _vvl, _vrl = _rails(self._irr[0], self._irr[1], *self._vert,
                                    np.asarray(q, dtype=float), self.speed)
        rails = self._rails_now()
        m = self.method
        max_flight = float(getattr(m, "max_flight", 0.0))
        for side in range(2):
            sgn = 1.0 if side == 0 else -1.0
            name = "left" if side == 0 else "right"
            o_side = sgn * (float(q[1]) - al - rails[2 * side]) - 0.5 * ga
            z_side = self.z_ref + float(q[2]) - vl - rails[2 * side + 1]
            phi = sgn * (float(q[3]) - rl)
            gap, _s_min = side_gap(m.wheel, m.nwheel, m.rail, m.nrail, m.side_params, side,
                                   o_side, z_side, phi)
            eta, zeta, q_crown = self._tip[side]
            q_tip = o_side + eta * math.cos(phi) - zeta * math.sin(phi)
            if q_tip >= q_crown:
                self.status = 8
                raise SimulationError(
                    f"the run stopped at t = {t:.4f} s, x = {float(q[0]):.3f} m, y = "
                    f"{float(q[1]) * 1e3:.3f} mm (y' = {(float(q[1]) - al) * 1e3:.3f} mm): "
                    f"derailment: the {name} wheel cannot land back on its rail — its flange "
                    f"tip is {(q_tip - q_crown) * 1e3:.1f} mm beyond the rail's crown (the "
                    f"rail head's highest point) towards the field side")
            rec = self.flights[name]
            if self._side_in_contact(side):
                self._air[side] = 0.0
                self._flying[side] = False
                continue
            if not self._flying[side]:
                self._flying[side] = True
                rec["flights"] += 1
            self._air[side] += dt
            rec["airborne_s"] += dt
            rec["longest_s"] = max(rec["longest_s"], self._air[side])
            if gap < 1e29:      # the vertical gap between the profiles (not the lift)
                rec["max_lift_m"] = max(rec["max_lift_m"], float(gap))
            if max_flight > 0.0 and self._air[side] >= max_flight - 1e-12:
                self._stop(t, q, f"lift-off: the {name} wheel has had no contact for "
                                 f"{self._air[side]:.3f} s (a flight; the opt-in stop "
                                 f"reference_max_flight_s = {max_flight:g} s)",
                           status=3 + side)

    def flight_report(self):
        """The flights recorded so far, per side (:meth:`_flight`).

        Returns
        -------
        dict
            ``{"left": {...}, "right": {...}}`` with ``flights`` (number), ``longest_s``,
            ``airborne_s`` (total time without contact) [s] and ``max_lift_m`` (the largest
            vertical gap between wheel and rail profile in a flight, the height the wheel would
            drop vertically to touch; not its lift above the rigid contact height, which on a
            flange flank is smaller) [m]
        """
        return {k: dict(v) for k, v in self.flights.items()}

    def fail(self, status, t, q):
        """Stop the run with a :class:`~exurail.errors.SimulationError` (off the rail, falling through).

        Parameters
        ----------
        status : int
            a status of :data:`~exurail.methods.contact_forces.STATUS` (8: off the rail; 9:
            penetration beyond the limit)
        t : float
            time [s]
        q : array_like
            the wheelset's coordinates x, y, z [m], roll, yaw, spin [rad]

        Raises
        ------
        SimulationError
            always
        """
        if status == 9:
            self.status = 9
            raise SimulationError(
                f"the run stopped at t = {t:.4f} s, x = {float(q[0]):.3f} m, y = "
                f"{float(q[1]) * 1e3:.3f} mm: the penetration exceeds "
                f"{MAX_PENETRATION * 1e3:.1f} mm — the wheel is falling through the rail")
        if status == 8:
            self.status = 8
            raise SimulationError(
                f"the run stopped at t = {t:.4f} s, x = {float(q[0]):.3f} m, y = "
                f"{float(q[1]) * 1e3:.3f} mm: a wheel has left its rail (derailment)")
        super().fail(status, t, q)


# -- the reference model on a moving-mass track (reference_track = moving_mass) ------------------
#: The track node's coordinates: per side the rail's lateral and vertical displacement and the
#: sleeper's vertical one (u_L, w_L, s_L, u_R, w_R, s_R) [m], track frame (+ left, + up).
N_TRACK = 6
#: Indices of (u_L, w_L, u_R, w_R) among the 12 coordinates (wheelset 6, track 6).
_RAIL_DOF = (6, 7, 9, 10)


@njit(cache=True)
def _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                 found, ncont):
    """The online search with the rails displaced by the track node's coordinates (q[6:12])."""
    _s, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    vl, rl, _vvl, _vrl = _rails(ix0, idx, ivl, icl, q, speed)
    rails = np.array([q[6], q[7], q[9], q[10]])
    return reference_search_rails(wheel, nwheel, rail, nrail, sp, q[1] - al, ga,
                                  z_ref + q[2] - vl, q[3] - rl, rails, found, ncont)


@njit(cache=True)
def _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl, icl,
                               z_ref, q, q_t, out, extra, res):
    """Generalised forces of the wheelset (res[0:6]) and of the track node (res[6:12]: each
    side's contact force on its rail, equal and opposite to that on the wheel; none on the
    sleepers) for the contacts ``found`` at q and the velocities q_t (12 coordinates)."""
    st, al, ga, _dal, _dga, speed = _track_state(ix0, idx, ial, iga, q, q_t)
    if st != 0:
        return st
    vl, rl, vvl, vrl = _rails(ix0, idx, ivl, icl, q, speed)
    rails_t = np.array([q_t[6], q_t[7], q_t[9], q_t[10]])
    from_ref = reference_forces_rails(found, ncont, alpha, material, z_ref + q[2] - vl,
                                      q[3] - rl, q_t[1], q_t[2] - vvl, q_t[3] - vrl, q[4],
                                      q_t[4], -q_t[5], speed, rails_t, out, extra)
    _to_generalized(q, out, res)
    for side in range(2):
        tail = I_TAIL + side * N_TAIL
        res[6 + 3 * side] = -out[tail]          # lateral force on the rail (track frame)
        res[7 + 3 * side] = -out[tail + 1]      # vertical
        res[8 + 3 * side] = 0.0
    return from_ref


@njit(cache=True)
def _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                      icl, z_ref, q, q_t, out, extra, res):
    """:func:`_ref_generalized` on the moving-mass track: q, q_t, res have 12 entries (the
    wheelset's six, then the track node's ``N_TRACK``)."""
    st = _track_state(ix0, idx, ial, iga, q, q_t)[0]
    if st != 0:
        return st
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    if _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                    found, ncont) != 0:
        return 8
    return _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                      icl, z_ref, q, q_t, out, extra, res)


@njit(cache=True)
def _reft_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                   icl, z_ref, q, q_t, out, extra, f_q, f_qt, jac):
    """``-(f_q dF/dq + f_qt dF/dq_t)`` of :func:`_reft_generalized` (12 x 12; forward
    differences as :func:`_ref_jacobian`: the wheelset's y, z, roll, yaw and the rails' u, w
    as positions, every velocity that enters; the velocity columns reuse one search)."""
    n = q.size
    base = np.empty(n)
    pert = np.empty(n)
    st = _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                           ivl, icl, z_ref, q, q_t, out, extra, base)
    if st != 0 and st != 5 and st != 9:
        return st
    found = np.zeros((2, _REF_MAX_CONTACTS, _REF_N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    _reft_search(wheel, nwheel, rail, nrail, sp, ix0, idx, ial, iga, ivl, icl, z_ref, q, q_t,
                 found, ncont)
    for i in range(n):
        for j in range(n):
            jac[i, j] = 0.0
    qq = q.copy()
    vv = q_t.copy()
    for j in range(n):
        if j == 8 or j == 11:
            continue                          # the sleepers carry no contact
        if (1 <= j <= 4) or j >= 6:
            h = 1e-8
            qq[j] = q[j] + h
            sp_ = _reft_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx,
                                    ial, iga, ivl, icl, z_ref, qq, q_t, out, extra, pert)
            qq[j] = q[j]
            if sp_ != 0 and sp_ != 5 and sp_ != 9:
                return sp_
            for i in range(n):
                jac[i, j] -= f_q * (pert[i] - base[i]) / h
        h = 1e-6 * max(1.0, abs(q_t[j]))
        vv[j] = q_t[j] + h
        sp_ = _reft_generalized_velocity(found, ncont, alpha, material, ix0, idx, ial, iga, ivl,
                                         icl, z_ref, q, vv, out, extra, pert)
        vv[j] = q_t[j]
        if sp_ != 0 and sp_ != 5 and sp_ != 9:
            return sp_
        for i in range(n):
            jac[i, j] -= f_qt * (pert[i] - base[i]) / h
    return st


@dataclass
class ReferenceTrackContact(ReferenceContact):
    """The reference model's contact element on the moving-mass track.

    :class:`~exurail.methods.reference.MovingMassTrack`: one Exudyn object over the wheelset
    node and the track node (``track_node``: u_L, w_L, s_L, u_R, w_R, s_R); each side's contact
    force acts on the wheelset and, equal and opposite, on its rail. The track's own masses,
    springs and dampers are a linear ObjectGenericODE2 on the track node (``track_object``).

    Parameters
    ----------
    track_node : int
        the track node
    track_object : int
        the track's linear object
    track_state : ndarray
        the track node's coordinates at the last converged state [m]
    """

    track_node: int = -1
    track_object: int = -1
    track_state: np.ndarray = field(default_factory=lambda: np.zeros(N_TRACK))

    def __post_init__(self):
        super().__post_init__()
        self._res = np.zeros(6 + N_TRACK)
        self._jac = np.zeros((6 + N_TRACK, 6 + N_TRACK))

    def _absolute(self, q):
        qa = np.array(q, dtype=float)
        qa[0] += self.x_ref
        return qa

    def _forces_at(self, mbs, t, qa, q_t):
        return _reft_generalized(*self._kargs, self.material, *self._irr, *self._vert,
                                 self.z_ref, qa, np.asarray(q_t, dtype=float), self._out,
                                 self.extra, self._res)

    def _jacobian_at(self, mbs, t, qa, q_t, f_q, f_qt):
        return _reft_jacobian(*self._kargs, self.material, *self._irr, *self._vert, self.z_ref,
                              qa, np.asarray(q_t, dtype=float), self._out, self.extra,
                              float(f_q), float(f_qt), self._jac)

    def _rails_now(self):
        """The rails' displacements ``(u_L, w_L, u_R, w_R)`` [m] at the judged state."""
        ts = self.track_state
        return (float(ts[0]), float(ts[1]), float(ts[3]), float(ts[4]))

    def state(self, mbs):
        """The 12 coordinates (absolute x) and their rates at the current state.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            the system

        Returns
        -------
        tuple of ndarray
            ``(q, q_t)`` [m, rad; m/s, rad/s]
        """
        ot = exu.OutputVariableType
        q = np.concatenate([mbs.GetNodeOutput(self.node, ot.Coordinates),
                            mbs.GetNodeOutput(self.track_node, ot.Coordinates)])
        q_t = np.concatenate([mbs.GetNodeOutput(self.node, ot.Coordinates_t),
                              mbs.GetNodeOutput(self.track_node, ot.Coordinates_t)])
        return self._absolute(q), q_t

    def _state(self, mbs):
        return self.state(mbs)

    def _judge_converged(self, st, t, q, q_t, state_time_of):
        """As :meth:`ReferenceContact._judge_converged`, the track node's state kept first
        (the rails of the flight judgement, :meth:`_rails_now`)."""
        if st == 0 and "error" not in self.initial:
            self.track_state[:] = q[6:]
        super()._judge_converged(st, t, q, q_t, state_time_of)


def _rigid_slopes(track, y_rel, ga, direction):
    """dz/dy' and droll/dy' of the rigid contact search at ``(y_rel, ga)``, one-sided in
    ``direction`` (+1, -1; 0: central), so that a kink of the rigid geometry (the tread-flange
    switch) is differenced on the side the wheelset moves to."""
    from ..geometry.contact_search import contact_search
    h = 1e-6
    lo = y_rel - h if direction <= 0 else y_rel
    hi = y_rel + h if direction >= 0 else y_rel
    c = contact_search(track, np.array([lo, hi]), ga)
    return ((c["z_m"][1] - c["z_m"][0]) / (hi - lo),
            (c["roll_rad"][1] - c["roll_rad"][0]) / (hi - lo))


def _initial_state(ref, material, irr, params, y0, yaw0, speed, spin0, z_ref, z_rigid,
                   roll_rigid, x_start=None, rails=None):
    """Axle height and roll at which the elastic contacts start the wheelset consistently.

    Released at rest at ``y0`` (yaw ``yaw0``, forward speed and spin as given), the contact
    forces ``F(z, roll)`` must give accelerations that keep the wheels on the rigid contact
    geometry: ``z'' = z'(y') y''`` and ``roll'' = roll'(y') y''`` with ``y'' = F_y / m`` and the
    rigid search's slopes ``z'(y'), roll'(y')`` (one-sided towards the side ``F_y`` pushes to).
    Two equations, two unknowns (z, roll):

        F_z - W - m z'(y') F_y / m = 0,     M_x - I_x roll'(y') F_y / m = 0.

    On the tread the slopes are small and this is the static balance (F_z = W, M_x = 0); on the
    flange the static balance has no solution with both wheels in compression (eq. 9's tensile
    force), while this one keeps both loaded with the released rigid wheelset's forces.
    Returns ``(z, roll, info)``; where no consistent state exists ``info["error"]`` says so
    and the run stops with it at its first step (:meth:`ReferenceContact.pre_step`).

    ``rails``: the moving-mass track's rail displacements ``(u_L, w_L, u_R, w_R)`` [m], held
    (the rails at rest; the search sees the wheelset relative to them); ``info["rail_forces"]``
    is then each side's contact force on its rail ``(F_yL, F_zL, F_yR, F_zR)`` [N]."""
    out = np.zeros(N_OUT)
    extra = np.zeros(len(EXTRA_KEYS))
    res = np.zeros(6)
    m, ix = params.mass, params.inertia_roll
    weight = m * params.gravity + params.axle_load
    x0, dx, al, ga = irr.arrays()
    _x0, _dx, vl, cl = irr.vertical_arrays()
    x_start = irr.x0 if x_start is None else float(x_start)
    al0, ga0 = irr.at(x_start)
    y_rel = y0 - float(al0)
    kargs = ref.kernel_args()
    # the rails' level and roll at the start and their rates (the wheelset starts on them)
    vl0, rl0, vvl0, vrl0 = _rails(x0, dx, vl, cl, np.array([x_start]), speed)
    v = np.array([speed, 0.0, vvl0, vrl0, 0.0, -spin0])

    def forces(z, roll):
        q = np.array([x_start, y0, z - z_ref, roll, yaw0, 0.0])
        if rails is not None:
            q12 = np.concatenate([q, [rails[0], rails[1], 0.0, rails[2], rails[3], 0.0]])
            st = _reft_generalized(*kargs, material, x0, dx, al, ga, vl, cl, z_ref, q12,
                                   np.concatenate([v, np.zeros(N_TRACK)]), out, extra, res12)
            res[:] = res12[:6]
            return st, res.copy()
        st = _ref_generalized(*kargs, material, x0, dx, al, ga, vl, cl, z_ref, q, v, out, extra,
                              res)
        return st, res.copy()

    def residual(z, roll, zp, rp):
        st, f = forces(z, roll)
        return st, np.array([f[2] - weight - zp * f[1], f[3] - ix / m * rp * f[1]]), f

    res12 = np.zeros(6 + N_TRACK)
    direction = 0
    slope_at = (y_rel, float(ga0))
    if rails is not None:
        # the displaced rails as the rigid geometry sees them: lateral shifts u_L, u_R are the
        # wheelset at y' - (u_L + u_R)/2 on a gauge wider by u_L - u_R; vertical ones lift the
        # axle by their mean and roll it by their difference over 2 b
        from ..geometry.contact_search import contact_search
        slope_at = (y_rel - 0.5 * (rails[0] + rails[2]), float(ga0) + rails[0] - rails[2])
        rig = contact_search(ref.track, np.array([slope_at[0]]), slope_at[1])
        b = float(ref.side_params[0, 0])
        z_rigid = float(rig["z_m"][0]) + 0.5 * (rails[1] + rails[3])
        roll_rigid = float(rig["roll_rad"][0]) + (rails[1] - rails[3]) / (2.0 * b)
    z_rigid, roll_rigid = z_rigid + vl0, roll_rigid + rl0
    z, roll = z_rigid - 2e-5, roll_rigid
    for attempt in range(3):
        zp, rp = _rigid_slopes(ref.track, slope_at[0], slope_at[1], direction)
        z, roll = z_rigid - 2e-5, roll_rigid
        ok = False
        for _ in range(100):
            st, r, f = residual(z, roll, zp, rp)
            if st not in (0, 9):
                break
            if abs(r[0]) < 1e-7 * weight and abs(r[1]) < 1e-7 * weight:
                ok = True
                break
            hz, hr = 1e-9, 1e-9
            _s1, rz, _f1 = residual(z + hz, roll, zp, rp)
            _s2, rr, _f2 = residual(z, roll + hr, zp, rp)
            jac = np.column_stack([(rz - r) / hz, (rr - r) / hr])
            if not np.all(np.isfinite(jac)) or abs(np.linalg.det(jac)) < 1e-30:
                break
            dz, dr = np.linalg.solve(jac, -r)
            # damped: an approach change of at most 10 um or half the current penetration
            limit = max(1e-5, 0.5 * max(extra[4], extra[5]))
            scale = min(1.0, limit / max(abs(dz), abs(dr) * 0.75, 1e-300))
            norm0 = np.max(np.abs(r))
            for _ls in range(30):
                st2, r2, _f = residual(z + scale * dz, roll + scale * dr, zp, rp)
                if st2 in (0, 9) and np.max(np.abs(r2)) < norm0:
                    break
                scale *= 0.5
            z, roll = z + scale * dz, roll + scale * dr
        if not ok:
            break
        new_dir = int(np.sign(f[1])) if abs(f[1]) > 1e-6 * weight else 0
        if new_dir == direction:
            break
        direction = new_dir
    if not ok:
        return z, roll, {"error": (
            f"reference: no consistent initial state at y0 = {y0 * 1e3:.3f} mm (y' = "
            f"{y_rel * 1e3:.3f} mm): the elastic contacts cannot start the wheelset on the rigid "
            "contact geometry with both wheels in compression")}
    info = {"dz_dy": zp, "droll_dy": rp, "y_acc": f[1] / m, "N_left": out[10],
            "N_right": out[24], "N2_left": extra[0], "N2_right": extra[2],
            "n_contacts_left": extra[6], "n_contacts_right": extra[7]}
    if rails is not None:
        info["rail_forces"] = np.array([-out[I_TAIL], -out[I_TAIL + 1], -out[I_TAIL + N_TAIL],
                                        -out[I_TAIL + N_TAIL + 1]])
    if extra[6] < 1 or extra[7] < 1:
        info["error"] = (f"reference: no consistent initial state at y0 = {y0 * 1e3:.3f} mm "
                         f"(y' = {y_rel * 1e3:.3f} mm): a wheel is out of contact in it")
    return z, roll, info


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
    pk = dict(polach or {})
    mat = material_vector(young, poisson, None, friction, pk.pop("friction_ratio", 1.0),
                          pk.pop("friction_decay", 0.0), pk.pop("ka", 1.0), pk.pop("ks", 1.0),
                          pk.pop("creep_law", "polach"))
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


def _initial_track_state(moving, ref, mat, irr, params, y0, yaw0, speed, spin0, z_ref, z_rigid,
                         roll_rigid, x0):
    """The consistent initial state on the moving-mass track: the wheelset's (z, roll) of
    :func:`_initial_state` on rails at rest where the contact forces hold them, ``K x = F``
    (the track's static stiffness; sleepers included). Newton on the four rail displacements
    (forward-difference Jacobian; a fixed point would diverge where the contact is stiffer
    than the support, as on a flange). Returns ``(z, roll, info, track0)`` with ``track0``
    the track node's six initial coordinates [m]."""
    _m, _d, k = moving.matrices()
    kinv = np.linalg.inv(k)
    dof = [0, 1, 3, 4]                      # u_L, w_L, u_R, w_R among the six

    def static(f):
        full = np.zeros(N_TRACK)
        full[dof] = f
        return kinv @ full

    def residual(r):
        z, roll, info = _initial_state(ref, mat, irr, params, y0, yaw0, speed, spin0, z_ref,
                                       z_rigid, roll_rigid, x0, rails=r)
        if "error" in info or "rail_forces" not in info:
            return None, (z, roll, info)
        return r - static(info["rail_forces"])[dof], (z, roll, info)

    r = np.zeros(4)
    g, sol = residual(r)
    if g is None:
        return (*sol, np.zeros(N_TRACK))
    r = r - g
    for _ in range(20):
        g, sol = residual(r)
        if g is None:
            return (*sol, static(np.zeros(4)))
        if np.max(np.abs(g)) < 1e-11:
            break
        jac = np.empty((4, 4))
        for j in range(4):
            rp = r.copy()
            rp[j] += 1e-8
            gp, _s = residual(rp)
            if gp is None:
                break
            jac[:, j] = (gp - g) / 1e-8
        else:
            r = r - np.linalg.solve(jac, g)
            continue
        break
    z, roll, info = sol
    if np.max(np.abs(g)) >= 1e-11:
        info["error"] = (f"reference: no consistent initial state on the moving-mass track at "
                         f"y0 = {y0 * 1e3:.3f} mm: the rails' static balance did not converge "
                         f"({np.max(np.abs(g)):.2e} m)")
    info["track0_m"] = static(info["rail_forces"])
    return z, roll, info, info["track0_m"]
