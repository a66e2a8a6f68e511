"""Curved track in a track-following frame for the contact element (issue 12, MODEL.md §17).

The wheelsets' node coordinates are measured in a **level** frame F that moves along the track
centre line with the wheelset: its origin is on the centre line at the wheelset's station
``s = x0 + V t`` (the node's x coordinate is the station), its X axis is the local tangent
(heading ``theta(s)``), Z is vertical (gravity stays ``-Z``), and it turns with the yaw rate
``Omega = V kappa(s)``, ``dOmega/dt = V^2 dkappa/ds``. So ``y`` is the lateral position of the
wheelset centre relative to the local centre line (exact: F's Y axis is the centre line's
normal at the wheelset, no chord approximation) and the yaw is the angle of attack against the
local tangent. Exudyn integrates the node as if F were inertial; the fictitious loads of F are
added in the same compiled force call as the contact forces (MODEL.md §17, with r, v_rel,
omega_rel relative to F and ``I_g = A I A^T``):

    F_fict = -m [ a_O + dOmega/dt x r + Omega x (Omega x r) + 2 Omega x v_rel ],  a_O = (0, V^2 kappa, 0)
    tau_fict = -[ I_g dOmega/dt + w x (I_g Omega) + Omega x (I_g w) + Omega x (I_g Omega) - I_g (w x Omega) ]

``tau_fict`` holds the gyroscopic roll moment ``I_spin omega Omega`` of the spinning wheelset,
which the z/roll constraint's multipliers then carry into the normal forces.

The contact is evaluated in the **canted rail frame** C at the station: C is F rolled by the cant
angle ``phi_t(s) = asin(h / 1.5 m)`` about the centre line at rail-top level (the pivot; GENSYS
rolls about the low rail). The wheelset's state is expressed in C (``y_c = cos phi y + sin phi z``,
``z_c = -sin phi y + cos phi z`` with z the axle height above rail-top level, ``roll_c = roll -
phi``; yaw and spin unchanged: the node's rotation is ``R_x(phi) A_c`` exactly) and handed to the
tangent-track kernels unchanged, whose geometry constraint ``z_c = z(y_c')``, ``roll_c =
roll(y_c')`` then holds in C; their forces are rotated back into F. The creepage terms (stated
in the README):

* yaw rate: the kernels see the **absolute** yaw rate ``psi_dot + Omega cos phi`` (about C's z),
  so ``b0 (psi_dot + Omega)/V`` enters the longitudinal creepages (the classical ``b0/R`` term)
  and ``Omega cos(delta)/V`` the spin; the component ``Omega sin phi`` of the frame's rotation
  along C's y (the axle) is added to the spin rate;
* forward speed: the wheelset centre moves along the track at ``V (1 - kappa y)`` (F's point at
  lateral offset y), which the kernels use as the forward velocity and the creepages' reference
  speed (the difference in the reference speed is of second order);
* lateral creepage against the local rail tangent: the yaw is measured from F's X, the local
  tangent (for a wheelset at the frame origin, ``x_i = 0``, the term ``Omega x_i`` vanishes);
* roll rate with the cant roll: the rates handed to the kernels are those relative to the
  rotating rail frame (``d y_c/dt`` includes ``phi_dot z_c``); with the geometry's roll rate
  this gives the contact points' absolute velocity up to ``phi_dot`` times the contact points'
  height above the pivot (below 1 mm: < 3e-5 m/s at 0.027 rad/s).

Tangent track (``kappa = phi = 0``) gives exactly the tangent-track element's evaluations.

**A vehicle** (``frame_offsets``, :func:`exurail.mbs.vehicle.create_vehicle` with a layout) has
**one** frame F for all its bodies, its origin on the centre line at the car body's station
(every node's x moves at V; F's station is wheelset 0's less its offset). Wheelset i at
``(X, Y)`` in F is evaluated in the canted local rail frame at the foot of its centre on the
centre line (:func:`_station_of`: exact chord geometry, the local heading ``dtheta`` relative to
F): ``y_l`` its lateral offset from the local centre line, the angle of attack ``psi - dtheta
cos(phi)``, and its centre's absolute velocity ``(V - Omega Y, Omega X + dY/dt)`` in F resolved
along and across the local tangent (so ``Omega x_i`` enters the lateral creepage, and a wheelset
at rest in F on an arc has no lateral velocity against the rail); the absolute yaw rate is
``psi_dot + Omega`` with F's Omega. The forces go back into F with the transpose of the position
map (``M^T``: the local tangent's force has the component ``sin(dtheta)`` along F's Y).
:class:`FrameLoads` adds F's fictitious loads on the car body and the bogie frames (one
compiled call for all of them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import InputError
from ..methods.contact_forces import N_OUT
from ..methods.reference import EXTRA_KEYS
from ..track.irregularity_data import lookup_kernel
from .contact import (WheelRailContact, _constraints_all, _forces_all, _jacobian_all,
                      pre_step_hooks)
from .reference_kernels import _ref_generalized, _ref_jacobian
from .wheelset import add_reference_wheelset
from .user_functions import exudyn_user_function

HALF_PI = 0.5 * math.pi


@njit(cache=True)
def _track_at(cx0, cdx, ck, cphi, s):
    """``(kappa, phi, dkappa/ds, dphi/ds)`` at station s; a station outside the grid raises
    ValueError (no extrapolation: the element checks its stations before, with a
    SimulationError naming them, :meth:`CurvedWheelRailContact._check_stations`)."""
    k, phi, dk, dphi, ok = lookup_kernel(cx0, cdx, ck, cphi, s)
    if not ok:
        raise ValueError("exurail.mbs.curve._track_at: station outside the layout's grid "
                         "(no extrapolation)")
    return k, phi, dk, dphi


@njit(cache=True)
def _plan_at(p0, pdx, px, py, th, kp, s):
    """Centre-line plan position ``(X, Y)`` [m] and heading [rad] at station s: cubic Hermite on
    the grid with the exact slopes ``(cos theta, sin theta)`` and ``kappa`` (error of order
    ``h^4 kappa^3``); a station outside the grid raises ValueError (no extrapolation)."""
    t = (s - p0) / pdx
    i = int(math.floor(t))
    if i < 0 or i >= px.size - 1:
        raise ValueError("exurail.mbs.curve._plan_at: station outside the plan grid "
                         "(no extrapolation)")
    u = t - i
    h00 = (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u)
    h10 = u * (1.0 - u) * (1.0 - u) * pdx
    h01 = u * u * (3.0 - 2.0 * u)
    h11 = u * u * (u - 1.0) * pdx
    a, b = th[i], th[i + 1]
    x = h00 * px[i] + h10 * math.cos(a) + h01 * px[i + 1] + h11 * math.cos(b)
    y = h00 * py[i] + h10 * math.sin(a) + h01 * py[i + 1] + h11 * math.sin(b)
    hd = h00 * a + h10 * kp[i] + h01 * b + h11 * kp[i + 1]
    return x, y, hd


@njit(cache=True)
def _station_of(s_f, big_x, big_y, p0, pdx, px, py, th, kp):
    """The local rail frame at the foot of a point ``(X, Y)`` of the frame F (F's origin at
    station ``s_f``): ``(s_i, dtheta, y_l)``, the foot's station, the local heading relative to
    F and the point's lateral offset from the local centre line (exact chord geometry: the
    point's along-track offset from the foot is driven below 1e-9 m by fixed-point passes)."""
    xf, yf, tf = _plan_at(p0, pdx, px, py, th, kp, s_f)
    cf, sf = math.cos(tf), math.sin(tf)
    s_i = s_f + big_x
    d = 0.0
    y_l = big_y
    for _ in range(6):
        xi, yi, ti = _plan_at(p0, pdx, px, py, th, kp, s_i)
        # the local centre-line point in F
        dx, dy = xi - xf, yi - yf
        pX = cf * dx + sf * dy
        pY = -sf * dx + cf * dy
        d = ti - tf
        cd, sd = math.cos(d), math.sin(d)
        a = cd * (big_x - pX) + sd * (big_y - pY)
        y_l = -sd * (big_x - pX) + cd * (big_y - pY)
        s_i += a
        if abs(a) < 1e-9:
            break
    return s_i, d, y_l


@njit(cache=True)
def _frame_to_rail(q, q_t, x_ref, z_ref, absolute, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   p0, pdx, px, py, th, kp, qc, vc, rot):
    """The element's coordinates (6 per wheelset) in each wheelset's canted local rail frame.

    ``shared`` False: each wheelset's frame F at its own station (the node's x), ``x_i = 0``;
    True: one frame F for all, moving at ``v_f``, its origin at the station of wheelset 0 less
    ``s_c`` (wheelset 0's offset from F's origin), the wheelset at ``X = x - s_F`` in F and its contact in the local rail frame at the foot of its centre on
    the centre line (:func:`_station_of`). ``absolute`` False: ``q`` displacements (the force),
    True: reference + displacement (the constraint). ``rot[k] = (cos phi, sin phi, phi', kappa,
    kappa', z_c height, y_c, cos dtheta, sin dtheta, Omega, dOmega/dt, X, kappa_F,
    kappa_F', V_F)`` with phi, kappa at the wheelset's station, Omega of F."""
    n = x_ref.size
    # the shared frame's station: wheelset 0's station less its offset ``s_c`` from F's
    # origin (every node's x moves at V: x = x0 + V t)
    s_f = q[0] + (0.0 if absolute else x_ref[0]) - s_c
    for k in range(n):
        o = 6 * k
        xa = q[o] + (0.0 if absolute else x_ref[k])
        y = q[o + 1]
        h = q[o + 2] + (0.0 if absolute else z_ref[k])      # axle height above rail-top level
        if shared:
            big_x = xa - s_f
            kf, _pf, dkf, _dpf = _track_at(cx0, cdx, ck, cphi, s_f)
            v = v_f
            s_i, dth, y_l = _station_of(s_f, big_x, y, p0, pdx, px, py, th, kp)
            kap, phi, dkap, dphi = _track_at(cx0, cdx, ck, cphi, s_i)
        else:
            big_x = 0.0
            kap, phi, dkap, dphi = _track_at(cx0, cdx, ck, cphi, xa)
            kf, dkf = kap, dkap
            v = q_t[o]                                     # station rate
            s_i, dth, y_l = xa, 0.0, y
        c, sn = math.cos(phi), math.sin(phi)
        cd, sd = math.cos(dth), math.sin(dth)
        yc = c * y_l + sn * h
        hc = -sn * y_l + c * h
        for i in range(6):
            qc[o + i] = q[o + i]
            vc[o + i] = q_t[o + i]
        qc[o] = s_i - (0.0 if absolute else x_ref[k])
        qc[o + 1] = yc
        qc[o + 2] = hc - (0.0 if absolute else z_ref[k])
        qc[o + 3] = q[o + 3] - phi
        # yaw relative to the local tangent: F's heading difference seen about the rolled
        # vertical (the node's yaw axis; the rest of it is a rotation about the axle)
        qc[o + 4] = q[o + 4] - dth * c
        om = kf * v
        # the centre's absolute velocity in F, then along / across the local tangent
        u = q_t[o] - om * y
        w = om * big_x + q_t[o + 1]
        vt = cd * u + sd * w
        vn = -sd * u + cd * w
        vx = q_t[o]
        vc[o] = vt
        vc[o + 1] = c * vn + sn * q_t[o + 2] + dphi * vx * hc
        vc[o + 2] = -sn * vn + c * q_t[o + 2] - dphi * vx * yc
        vc[o + 3] = q_t[o + 3] - dphi * vx
        vc[o + 4] = q_t[o + 4] + om * c
        vc[o + 5] = q_t[o + 5] - om * sn
        rot[k, 0], rot[k, 1], rot[k, 2] = c, sn, dphi
        rot[k, 3], rot[k, 4], rot[k, 5], rot[k, 6] = kap, dkap, hc, yc
        rot[k, 7], rot[k, 8], rot[k, 9], rot[k, 10] = cd, sd, om, v * v * dkf
        rot[k, 11], rot[k, 12], rot[k, 13], rot[k, 14] = big_x, kf, dkf, v


#: the columns of the rail-frame array ``rot`` (:func:`_frame_to_rail`)
N_ROT = 15
_EMPTY = np.zeros(2)


@njit(cache=True)
def _to_rail(q, q_t, x_ref, z_ref, absolute, cx0, cdx, ck, cphi, speed, qc, vc, rot):
    """:func:`_frame_to_rail` with each wheelset's own frame (the single wheelset's element):
    ``rot[k, :7]`` as there."""
    r = np.zeros((x_ref.size, N_ROT))
    e = np.zeros(2)
    _frame_to_rail(q, q_t, x_ref, z_ref, absolute, cx0, cdx, ck, cphi, False, 0.0, 0.0,
                   0.0, 1.0, e, e, e, e, qc, vc, r)
    for k in range(x_ref.size):
        for i in range(min(rot.shape[1], N_ROT)):
            rot[k, i] = r[k, i]


@njit(cache=True)
def _fictitious(m, ir, iy, isp, q, q_t, rk, res):
    """Generalised fictitious loads of F on one wheelset, into ``res`` (added):
    :func:`fictitious_loads` at the wheelset's position ``X = rk[11]`` in F, F's speed
    ``rk[14]`` (the single wheelset's own frame: its station rate, ``X = 0``) and curvature
    ``rk[12]``, ``rk[13]`` at F's station (the x constraint absorbs the x component)."""
    fictitious_loads(m, ir, iy, isp, rk[11], q_t[0] - rk[14], rk[14], q, q_t, rk[12], rk[13],
                     res)


@njit(cache=True)
def fictitious_loads(m, ir, iy, isp, x_rel, vx_rel, v, q, q_t, kap, dkap, res):
    """Generalised fictitious loads of the frame F on one wheelset, added to ``res``.

    :func:`body_fictitious_loads` of a wheelset node (reference rotation ``Rx(pi/2)``: its
    local x, y, z the roll, yaw and axle axes; compiled).

    Parameters
    ----------
    m, ir, iy, isp : float
        mass [kg] and the inertias about the roll, yaw and axle axes [kg m^2]
    x_rel, vx_rel : float
        the wheelset's position and velocity along F's X relative to F's origin [m, m/s]
    v : float
        F's speed along the centre line [m/s]
    q, q_t : ndarray
        the node's coordinates (y, z [m], roll, yaw, spin [rad] in ``q[1:6]``) and rates in F
    kap, dkap : float
        curvature [1/m] and its rate [1/m^2] at F's station
    res : ndarray
        the six generalised forces, added to [N, N m]
    """
    body_fictitious_loads(m, ir, iy, isp, HALF_PI, x_rel, vx_rel, v, q, q_t, kap, dkap, res)


@njit(cache=True)
def body_fictitious_loads(m, ir, iy, isp, a0, x_rel, vx_rel, v, q, q_t, kap, dkap, res):
    """Generalised fictitious loads of the frame F on one rigid body, added to ``res``.

    F moves along the centre line at speed ``v`` with yaw rate ``Omega = v kappa`` and
    ``dOmega/dt = v^2 dkappa/ds`` (MODEL.md §17; compiled).

    Parameters
    ----------
    m, ir, iy, isp : float
        mass [kg] and the inertias about the body's local x, y and z axes [kg m^2] (a
        wheelset: roll, yaw, axle; a car body or bogie frame: roll, pitch, yaw)
    a0 : float
        the node's reference roll angle [rad] (``pi/2`` for a wheelset, 0 for a car body)
    x_rel, vx_rel : float
        the body's position and velocity along F's X relative to F's origin [m, m/s]
    v : float
        F's speed along the centre line [m/s]
    q, q_t : ndarray
        the node's coordinates (``NodeRigidBodyRxyz``, orientation ``Rx(a0 + q[3]) Ry(q[4])
        Rz(q[5])``: y, z [m] and the three angles [rad] in ``q[1:6]``) and their rates in F
    kap, dkap : float
        curvature [1/m] and its rate [1/m^2] at F's station
    res : ndarray
        the six generalised forces, added to [N, N m]
    """
    om = v * kap
    dom = v * v * dkap
    y = q[1]
    vy = q_t[1]
    # F = -m [a_O + dOmega x r + Omega x (Omega x r) + 2 Omega x v_rel], a_O = (0, v^2 kappa, 0)
    fx = -m * (-dom * y - om * om * x_rel - 2.0 * om * vy)
    fy = -m * (v * v * kap + dom * x_rel - om * om * y + 2.0 * om * vx_rel)
    # orientation A = Rx(a) Ry(b) Rz(c), a = a0 + roll
    a = a0 + q[3]
    b = q[4]
    cc = q[5]
    ca, sa = math.cos(a), math.sin(a)
    cb, sb = math.cos(b), math.sin(b)
    c3, s3 = math.cos(cc), math.sin(cc)
    # A columns (local x, y, z in F)
    a00 = cb * c3
    a10 = ca * s3 + sa * sb * c3
    a20 = sa * s3 - ca * sb * c3
    a01 = -cb * s3
    a11 = ca * c3 - sa * sb * s3
    a21 = sa * c3 + ca * sb * s3
    a02 = sb
    a12 = -sa * cb
    a22 = ca * cb
    # I_g = A diag(ir, iy, isp) A^T
    g00 = ir * a00 * a00 + iy * a01 * a01 + isp * a02 * a02
    g01 = ir * a00 * a10 + iy * a01 * a11 + isp * a02 * a12
    g02 = ir * a00 * a20 + iy * a01 * a21 + isp * a02 * a22
    g11 = ir * a10 * a10 + iy * a11 * a11 + isp * a12 * a12
    g12 = ir * a10 * a20 + iy * a11 * a21 + isp * a12 * a22
    g22 = ir * a20 * a20 + iy * a21 * a21 + isp * a22 * a22
    # relative angular velocity: roll_t X + yaw_t Rx(a)Y + spin_t Rx(a)Ry(b)Z
    wx = q_t[3] + q_t[5] * sb
    wy = q_t[4] * ca - q_t[5] * sa * cb
    wz = q_t[4] * sa + q_t[5] * ca * cb
    # I_g Omega, I_g dOmega, I_g w (Omega along Z)
    io0, io1, io2 = g02 * om, g12 * om, g22 * om
    id0, id1, id2 = g02 * dom, g12 * dom, g22 * dom
    iw0 = g00 * wx + g01 * wy + g02 * wz
    iw1 = g01 * wx + g11 * wy + g12 * wz
    iw2 = g02 * wx + g12 * wy + g22 * wz
    # w x (I_g Omega)
    t0 = wy * io2 - wz * io1
    t1 = wz * io0 - wx * io2
    t2 = wx * io1 - wy * io0
    # Omega x (I_g w) + Omega x (I_g Omega): Omega = (0, 0, om)
    t0 += -om * iw1 - om * io1
    t1 += om * iw0 + om * io0
    # - I_g (w x Omega), w x Omega = (wy om, -wx om, 0)
    u0, u1 = wy * om, -wx * om
    t0 -= g00 * u0 + g01 * u1
    t1 -= g01 * u0 + g11 * u1
    t2 -= g02 * u0 + g12 * u1
    tx = -(id0 + t0)
    ty = -(id1 + t1)
    tz = -(id2 + t2)
    res[0] += fx
    res[1] += fy
    res[3] += tx
    res[4] += ty * ca + tz * sa
    res[5] += tx * sb - ty * sa * cb + tz * ca * cb


@njit(cache=True)
def _to_frame_rows(jac, o, ncol, rk):
    """Rows o..o+5 of ``jac``, derivatives of the rail-frame generalised quantities, into F's:
    ``M^T`` times them, M the position map (x_c, y_c, z_c) of (X, Y, Z) without its station
    terms (:func:`_frame_to_rail`)."""
    c, sn, cd, sd = rk[0], rk[1], rk[7], rk[8]
    for j in range(ncol):
        r0, r1, r2 = jac[o, j], jac[o + 1, j], jac[o + 2, j]
        jac[o + 1, j] = sd * r0 + cd * (c * r1 - sn * r2)
        jac[o + 2, j] = sn * r1 + c * r2


@njit(cache=True)
def _to_frame_cols(jac, o, nrow, rk):
    """Columns o..o+5 of ``jac`` (derivatives by the rail-frame coordinates) times M."""
    c, sn, cd, sd = rk[0], rk[1], rk[7], rk[8]
    for i in range(nrow):
        c0, c1, c2 = jac[i, o], jac[i, o + 1], jac[i, o + 2]
        jac[i, o + 1] = sd * c0 + cd * (c * c1 - sn * c2)
        jac[i, o + 2] = sn * c1 + c * c2


@njit(cache=True)
def _curve_forces(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, z_ref, q, q_t,
                  loads, prev, geo, out, res, qa, status, key, cache, clamp, cx0, cdx, ck, cphi,
                  inertia, qc, vc, rot, res_c, fict, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._forces_all` in each wheelset's canted rail frame, the forces
    carried back into F (``M^T`` of :func:`_to_frame_rows`; F's x component is the x
    constraint's) and F's fictitious loads added (``fict`` False: without them)."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    first = _forces_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, qc, vc,
                        loads, prev, geo, out, res_c, qa, status, key, cache, clamp)
    forces_to_frame(res_c, res, rot, q, q_t, inertia, fict)
    return first


@njit(cache=True)
def forces_to_frame(res_c, res, rot, q, q_t, inertia, fict):
    """The frame hook's way back for the forces (shared by every contact model's element).

    The generalised forces ``res_c`` in the wheelsets' canted rail frames (6 per wheelset, as
    the tangent-track kernels return them at :func:`_frame_to_rail`'s coordinates) into F's
    (``M^T``, :func:`_to_frame_rows`; F's x component is the x constraint's), and F's
    fictitious loads on every wheelset added (compiled).

    Parameters
    ----------
    res_c : ndarray
        generalised forces in the rail frames [N, N m], 6 per wheelset
    res : ndarray
        output: the generalised forces in F [N, N m]
    rot : ndarray
        the rail frames of :func:`_frame_to_rail` (``N_ROT`` columns per wheelset)
    q, q_t : ndarray
        the element's coordinates (displacements) and rates in F [m, rad, m/s, rad/s]
    inertia : ndarray
        the wheelset's mass and inertias (roll, yaw, axle) [kg, kg m^2]
    fict : bool
        add F's fictitious loads (False: without them)
    """
    for k in range(rot.shape[0]):
        o = 6 * k
        c, sn, cd, sd = rot[k, 0], rot[k, 1], rot[k, 7], rot[k, 8]
        for i in range(6):
            res[o + i] = res_c[o + i]
        res[o + 1] = sd * res_c[o] + cd * (c * res_c[o + 1] - sn * res_c[o + 2])
        res[o + 2] = sn * res_c[o + 1] + c * res_c[o + 2]
        if fict:
            qk = q[o:o + 6].copy()
            _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, q_t[o:o + 6],
                        rot[k], res[o:o + 6])


@njit(cache=True)
def _curve_jacobian(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, z_ref, q,
                    q_t, loads, prev, geo, out, f_q, f_qt, jac, block, base, pert, pert2, qa, qq,
                    vv, status, geo_b, prev_w, key, cache, cx0, cdx, ck, cphi, inertia, qc, vc,
                    rot, jac_c, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._jacobian_all` in the rail frames, ``M^T J_c M`` (M the
    position map of :func:`_to_frame_rows`, used for the rates too: an iteration matrix), plus
    the fictitious loads' Jacobian by differences."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    first = _jacobian_all(mode, kind, table, params, material, ix0, idx, ial, iga, x_ref, qc, vc,
                          loads, prev, geo, out, f_q, f_qt, jac_c, block, base, pert, pert2, qa,
                          qq, vv, status, geo_b, prev_w, key, cache,
                          # never a reused base point: the curved element's residual is in the
                          # moving frame with the fictitious loads (the arrays are not read)
                          False, q, out, status)
    jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt)
    return first


@njit(cache=True)
def jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt):
    """The frame hook's way back for the Jacobian (shared by every contact model's element).

    ``M^T J_c M`` of the rail-frame Jacobian ``jac_c`` (M the position map of
    :func:`_to_frame_rows`, used for the rates too: an iteration matrix) plus the fictitious
    loads' ``-(f_q dF/dq + f_qt dF/dq_t)`` by one-sided differences (compiled).

    Parameters
    ----------
    jac_c : ndarray
        the Jacobian in the rail frames' coordinates, (6 N) x (6 N)
    jac : ndarray
        output: the Jacobian in F's coordinates, (6 N) x (6 N)
    rot : ndarray
        the rail frames of :func:`_frame_to_rail`
    q, q_t : ndarray
        the element's coordinates (displacements) and rates in F
    inertia : ndarray
        the wheelset's mass and inertias (roll, yaw, axle) [kg, kg m^2]
    f_q : float
        factor of the stiffness part [-]
    f_qt : float
        factor of the damping part [s]
    """
    n = rot.shape[0]
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = jac_c[i, j]
    for k in range(n):
        _to_frame_rows(jac, 6 * k, 6 * n, rot[k])
    for k in range(n):
        _to_frame_cols(jac, 6 * k, 6 * n, rot[k])
    for k in range(n):
        o = 6 * k
        # fictitious loads: -(f_q dF/dq + f_qt dF/dq_t), one-sided differences
        qk = q[o:o + 6].copy()
        vk = q_t[o:o + 6].copy()
        rk = rot[k]
        f0 = np.zeros(6)
        _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f0)
        for j in range(6):
            if f_q != 0.0 and j != 0:
                h = 1e-7
                qk[j] += h
                f1 = np.zeros(6)
                _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f1)
                qk[j] -= h
                for i in range(6):
                    jac[o + i, o + j] -= f_q * (f1[i] - f0[i]) / h
            if f_qt != 0.0:
                h = 1e-6 * max(1.0, abs(vk[j]))
                vk[j] += h
                f1 = np.zeros(6)
                _fictitious(inertia[0], inertia[1], inertia[2], inertia[3], qk, vk, rk, f1)
                vk[j] -= h
                for i in range(6):
                    jac[o + i, o + j] -= f_qt * (f1[i] - f0[i]) / h


@njit(cache=True)
def _curve_constraints(kind, table, params, ix0, idx, ial, iga, ivl, icl, q, geo, c, cj, c2, cj2,
                       last_q, key, cache, clamped, x_ref, z_ref, cx0, cdx, ck, cphi, qc, vc, rot,
                       cj_c, shared, s_c, v_f, plan):
    """:func:`exurail.mbs.contact._constraints_all` in the rail frames: the residuals of the
    rail-frame coordinates and their Jacobian ``dc/dq_c dq_c/dq`` (the station column with the
    cant rate's and the local heading's terms)."""
    _frame_to_rail(q, q, x_ref, z_ref, True, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    # vc is not used (the constraint is on positions); the cache of _constraints_all compares
    # the rail-frame coordinates, which are a function of q (and of s_c: the shared frame's
    # station, which moves with q's stations)
    st, kk = _constraints_all(kind, table, params, ix0, idx, ial, iga, ivl, icl, qc, geo, c,
                              cj_c, c2, cj2, last_q, key, cache, clamped)
    if st != 0:
        return st, kk
    n = x_ref.size
    for i in range(2 * n):
        for j in range(6 * n):
            cj[i, j] = cj_c[i, j]
    for k in range(n):
        o = 6 * k
        cs, sn, dphi, hc, yc = rot[k, 0], rot[k, 1], rot[k, 2], rot[k, 5], rot[k, 6]
        cd, sd, kap = rot[k, 7], rot[k, 8], rot[k, 3]
        for m in range(2):
            r = 2 * k + m
            jx, jy, jz = cj_c[r, o], cj_c[r, o + 1], cj_c[r, o + 2]
            jr, jw = cj_c[r, o + 3], cj_c[r, o + 4]
            # dq_c/dq: y_c = c y_l + s z, z_c = -s y_l + c z, y_l = cos(dtheta) Y + ...,
            # x_c = X + sin(dtheta) Y; station: d y_c/ds = phi' z_c, ..., d yaw_c/dX = -kappa c
            cj[r, o + 1] = jx * sd + cd * (jy * cs - jz * sn)
            cj[r, o + 2] = jy * sn + jz * cs
            cj[r, o] = jx + jy * dphi * hc - jz * dphi * yc - jr * dphi
            if shared:
                cj[r, o] -= jw * kap * cs
    return 0, -1


_NO_PLAN = (np.array([0.0, 1.0]), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))


def plan_arrays(design, s_start, s_end, step=0.25):
    """The centre line's plan position and heading on a grid, for :func:`_plan_at`.

    Parameters
    ----------
    design : TrackDesign
        the layout
    s_start, s_end : float
        the stations to cover [m] (the grid extends one step beyond both)
    step : float
        grid step [m]

    Returns
    -------
    tuple
        ``(array([s0, ds]), X, Y, theta, kappa)`` [m, m, m, rad, 1/m]
    """
    n = int(math.ceil((s_end - s_start) / step)) + 3
    s = s_start - step + step * np.arange(n)
    p = design.position(s)
    return (np.array([float(s[0]), float(step)]), np.ascontiguousarray(p[:, 0]),
            np.ascontiguousarray(p[:, 1]), np.ascontiguousarray(design.heading(s)),
            np.ascontiguousarray(design.curvature(s)))


class RailFrames:
    """The frame hook shared by the curved-track contact elements of every contact model.

    For the constraint methods' :class:`CurvedWheelRailContact` and the reference's
    :class:`CurvedReferenceContact`: the layout's grids, the frame F (each wheelset's own, or
    one shared), the station checks and the map of the element's
    coordinates into the canted local rail frames (:func:`_frame_to_rail`); the kernels that
    evaluate the contact in those frames are the tangent-track ones, unchanged, and their forces
    go back into F through :func:`forces_to_frame` / :func:`jacobian_to_frame`."""

    def _init_frames(self, wheelsets, speed, design, z_ref, s_range, fictitious, frame_offsets):
        """Set the layout's grids, F and the rail-frame work arrays (``self.n`` wheelsets)."""
        self.design = design
        self.z_ref = np.array([float(z) for z in z_ref])
        lo, hi = float(s_range[0]) - 5.0, float(s_range[1]) + 5.0
        self._track = design.arrays(lo, hi, 0.05)
        p = wheelsets[0].params
        self._inertia = np.array([p.mass, p.inertia_roll, p.inertia_yaw, p.inertia_spin])
        self.fictitious = bool(fictitious)
        self.shared = frame_offsets is not None
        self.frame_offsets = (np.zeros(len(wheelsets)) if frame_offsets is None else
                              np.array([float(x) for x in frame_offsets]))
        self._frame = (bool(self.shared), float(self.frame_offsets[0]), float(speed),
                       plan_arrays(design, lo, hi) if self.shared else _NO_PLAN)
        n = self.n
        self._qc = np.zeros(6 * n)
        self._vc = np.zeros(6 * n)
        self._rot = np.zeros((n, N_ROT))
        self._res_c = np.zeros(6 * n)
        self._jac_c = np.zeros((6 * n, 6 * n))
        s0, ds, ck = self._track[0], self._track[1], self._track[2]
        self._s_grid = (float(s0), float(s0 + ds * (ck.size - 1)))

    def _check_stations(self, t, q, absolute=False):
        """Stop with a SimulationError when a wheelset's station lies outside the layout's grid
        (the run's stations +-5 m): the layout is never extrapolated."""
        s = np.asarray(q, dtype=float)[0::6] + (0.0 if absolute else self.x_ref)
        lo, hi = self._s_grid
        bad = np.nonzero((s < lo) | (s > hi))[0]
        if bad.size:
            from ..errors import SimulationError
            k = int(bad[0])
            raise SimulationError(f"curved track: wheelset {k} at station {s[k]:.3f} m at t = "
                                  f"{t:.4f} s lies outside the layout's grid [{lo:g}, {hi:g}] m "
                                  "(the run's stations +-5 m); the layout is not extrapolated")

    def rail_state(self, q, v):
        """The element's coordinates and rates in each wheelset's canted rail frame.

        Parameters
        ----------
        q : array_like
            per wheelset station, y, z [m], roll, yaw, spin [rad] in F (displacements)
        v : array_like
            their rates

        Returns
        -------
        q_c : ndarray
            the same in the rail frames (y, z, roll relative to the canted track)
        v_c : ndarray
            their rates as the kernels see them (absolute yaw rate, forward speed V (1 - kappa y))
        """
        qc, vc = np.zeros(6 * self.n), np.zeros(6 * self.n)
        self._check_stations(math.nan, q)
        f = self._frame
        _frame_to_rail(np.asarray(q, dtype=float), np.asarray(v, dtype=float), self.x_ref,
                       self.z_ref, False, *self._track, f[0], f[1], f[2], f[3][0][0],
                       f[3][0][1], f[3][1], f[3][2], f[3][3], f[3][4], qc, vc,
                       np.zeros((self.n, N_ROT)))
        return qc, vc

    def _kernel_state(self, q, v):
        return self.rail_state(q, v)

    # -- Exudyn user functions: the same for both curved elements, which give the compiled
    # call over all wheelsets (_frame_forces, _frame_jacobian) and the judgement of its status
    @exudyn_user_function("force", coordinates=(
        "the element's coordinates (displacements; per wheelset station, y, z [m], roll, yaw,"
        ' spin [rad] in the frame F)'))
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: contact forces in the rail frames and F's fictitious loads.

        All wheelsets in one compiled call: the coordinates into the rail frames, the
        tangent-track kernels there, the forces back into F.

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per wheelset
        """
        self.calls += 1
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._check_stations(t, q)
        self._judge_frame_iterate(self._frame_forces(q, q_t), t)
        return self._res

    @exudyn_user_function("jacobian")
    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force` (one compiled call).

        Returns
        -------
        ndarray
            ``f_q df/dq + f_qt df/dq_t``, (6 N) x (6 N)
        """
        self.jacobian_calls += 1
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        self._check_stations(t, q)
        self._judge_frame_iterate(self._frame_jacobian(q, q_t, f_q, f_qt), t)
        return self._jac



class CurvedWheelRailContact(RailFrames, WheelRailContact):
    """:class:`~exurail.mbs.contact.WheelRailContact` on a curved, canted track (module docstring).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    wheelsets : list of WheelsetContact
        the wheelsets (created by :func:`create_curved_contact`)
    grounds : int
        the ground node of the z/roll constraint
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout (:mod:`exurail.track.design`)
    z_ref : sequence of float
        the nodes' reference heights [m] (axle height above rail-top level)
    s_range : tuple of float
        the stations the run covers [m] (the kernels' grid extends beyond them)
    fictitious : bool
        add F's fictitious loads (False only for tests of the contact alone)
    frame_offsets : sequence of float or None
        None: each wheelset in its own frame F at its station (the single wheelset); else one
        frame F for all (a vehicle's, MODEL.md §17), the wheelsets' stations relative to F's
        origin [m] (front positive), their contact in the local rail frame at the foot of
        each centre on the centre line (exact chord geometry)
    """

    def __init__(self, mbs, wheelsets, grounds, speed, design, z_ref, s_range,
                 fictitious=True, frame_offsets=None):
        super().__init__(mbs, wheelsets, grounds, speed)
        self._init_frames(wheelsets, speed, design, z_ref, s_range, fictitious, frame_offsets)
        self._cj_c = np.zeros((2 * self.n, 6 * self.n))

    def _frame_forces(self, q, q_t):
        return _curve_forces(self.mode, *self._kargs, self.material, *self._irr, self.x_ref,
                             self.z_ref, q, q_t, self.loads, self.prev, self._geo, self.out,
                             self._res, self._qa, self.status, self._key, self._cache, True,
                             *self._track, self._inertia, self._qc, self._vc, self._rot,
                             self._res_c, self.fictitious, *self._frame)

    def _frame_jacobian(self, q, q_t, f_q, f_qt):
        w = self._w
        return _curve_jacobian(self.mode, *self._kargs, self.material, *self._irr, self.x_ref,
                               self.z_ref, q, q_t, self.loads, self.prev, self._geo, self.out,
                               float(f_q), float(f_qt), self._jac, self._block, w[0], w[1],
                               w[2], w[3], w[4], w[5], self.status, self._geo_b, self._prev_w,
                               self._key, self._cache, *self._track, self._inertia, self._qc,
                               self._vc, self._rot, self._jac_c, *self._frame)

    def _judge_frame_iterate(self, st, t):
        """As the tangent-track element: clamped iterates counted, a hard status stops."""
        self._count_clamped()
        if st != 0:
            self._fail(t, self._qc, self.status)

    def _evaluate_constraints(self, t, q):
        self._check_stations(t, q, absolute=True)
        st, k = _curve_constraints(*self._kargs, *self._irr, *self._vert, np.asarray(q, dtype=float),
                                   self._geo, self._c, self._cj, self._c2, self._cj2,
                                   self._last_q, self._key, self._cache, self.range_clamps,
                                   self.x_ref, self.z_ref, *self._track, self._qc, self._vc,
                                   self._rot, self._cj_c, *self._frame)
        if st != 0:
            self.wheelsets[k].fail(st, t, np.asarray(self._qc[6 * k:6 * k + 6]))


def _balance_refused(normal_forces):
    """The refusal of a constraint method's ``normal_forces`` other than the multipliers."""
    # eq. 9's right-hand side would be -m g in the canted frame: gravity not rolled by the
    # cant, no centrifugal component, no gyroscopic moment (MODEL.md §17): wrong loads
    return (f"create_curved_contact: normal_forces = {normal_forces!r} on curved "
            "track: expected 'multiplier' (the quasi-static 'balance' of eq. 9 "
            "is not built for curves: it leaves out the cant's rotation of "
            "gravity, the centrifugal force and the gyroscopic moment)")


def _reference_normal_forces_refused(normal_forces):
    """The refusal of ``normal_forces`` other than the default for the reference method."""
    return (f"normal_forces = {normal_forces!r} with the reference method on curved "
            "track: the key does not apply (the reference's normal forces are "
            "elastic, from the penetrations); expected 'multiplier' (the default)")


def _curve_arguments(who, x0, design, kw, refusal):
    """The curved contact builders' shared keyword arguments, checked (consumes ``kw``).

    Parameters
    ----------
    who : str
        the builder's name, for the messages
    x0 : float or sequence of float
        the wheelsets' start stations [m]
    design : TrackDesign
        the layout (every wheelset must start on tangent track)
    kw : dict
        the builder's remaining keyword arguments; emptied, unknown ones refused
    refusal : callable
        ``refusal(normal_forces)``: the message for ``normal_forces`` other than "multiplier"

    Returns
    -------
    tuple
        ``(xs, ys, yaws, spins, loads, liftoff, offsets, friction, young, poisson, polach)``:
        per-wheelset lists of the start station [m], lateral offset [m], yaw [rad], spin rate
        [rad/s] and static load [N], then the lift-off window [s], the frame offsets [m],
        the friction coefficient [-], Young's modulus [Pa], Poisson's ratio [-] and the Polach
        parameters

    Raises
    ------
    InputError
        for per-wheelset lists of the wrong length, ``normal_forces`` other than
        "multiplier", unknown arguments or a wheelset starting inside the curve
    """
    xs = [float(v) for v in np.atleast_1d(x0)]
    n = len(xs)

    def per(name, v):
        a = [v] * n if np.ndim(v) == 0 else list(v)
        if len(a) != n:
            raise InputError(f"{who}: {name} has {len(a)} entries, x0 {n}")
        return a
    ys, yaws = per("y0", kw.pop("y0", 0.0)), per("yaw0", kw.pop("yaw0", 0.0))
    spins = per("spin_rate0", kw.pop("spin_rate0", None))
    loads = per("static_load", kw.pop("static_load", 0.0))
    normal_forces = kw.pop("normal_forces", "multiplier")
    if normal_forces != "multiplier":
        raise InputError(refusal(normal_forces))
    liftoff = kw.pop("liftoff_window", 0.03)
    offsets = kw.pop("frame_offsets", None)
    friction, young = kw.pop("friction", 0.4), kw.pop("young", 2.1e11)
    poisson, polach = kw.pop("poisson", 0.3), kw.pop("polach", None)
    if kw:
        raise InputError(f"{who}: unknown argument(s) {sorted(kw)}")
    for k, s in enumerate(xs):
        if design.curvature([s])[0] != 0.0 or design.cant([s])[0] != 0.0:
            raise InputError(f"{who}: wheelset {k} starts at station {s:g} m "
                             "inside the curve; it must start on tangent track")
    return xs, ys, yaws, spins, loads, liftoff, offsets, friction, young, poisson, polach

def create_curved_contact(mbs, method, irregularities, speed, design, params, x0, distance,
                          fictitious=True, **kw) -> CurvedWheelRailContact:
    """Add N wheelsets on the curved track ``design`` with one contact element (module docstring).

    The wheelsets start centred on the track at rest in the frame F (``y0`` relative to the
    local centre line); the other arguments as
    :func:`exurail.mbs.contact.create_wheel_rail_contact`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    method : ContactMethod
        a constraint-based contact method, or the reference (handed to
        :func:`create_curved_reference`)
    irregularities : Irregularities
        alignment and gauge over the station [m]
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout
    params : WheelsetParameters
        mass and inertias
    x0 : sequence of float
        the wheelsets' start stations [m] (on the tangent before the curve)
    distance : float
        the run's distance [m]
    fictitious : bool
        add the frame's fictitious loads (False: tests of the contact alone)
    **kw : dict
        ``y0``, ``yaw0``, ``spin_rate0``, ``friction``, ``young``, ``poisson``, ``polach``,
        ``normal_forces``, ``liftoff_window``, ``static_load``, ``frame_offsets`` (one frame
        for all wheelsets: :class:`CurvedWheelRailContact`)

    Returns
    -------
    CurvedWheelRailContact or CurvedReferenceContact
        the element; ``.wheelsets[k]`` per wheelset
    """
    from ..errors import InputError
    from ..methods.registry import spec_of
    from .wheelset import _create_wheelset
    if not spec_of(method).constrained:
        # z and roll free (the reference): its own element around the same frame hook
        return create_curved_reference(mbs, method, irregularities, speed, design, params, x0,
                                       distance, fictitious=fictitious, **kw)
    xs, ys, yaws, spins, loads, liftoff, offsets, friction, young, poisson, polach = \
        _curve_arguments("create_curved_contact", x0, design, kw, _balance_refused)
    n = len(xs)
    wheelsets, grounds, z_ref = [], [], []
    g0 = method.geometry(0.0, 0.0)
    for k in range(n):
        c, g = _create_wheelset(mbs, method, irregularities, speed, params, float(ys[k]),
                                float(yaws[k]), spins[k], friction, young, poisson, polach,
                                None, None, "multiplier", liftoff, xs[k],
                                x_constraint="velocity", static_load=float(loads[k]))
        wheelsets.append(c)
        grounds.append(g)
        z_ref.append(float(g0["z_m"]))
    return CurvedWheelRailContact(mbs, wheelsets, grounds[0], speed, design, z_ref,
                                  (min(xs), max(xs) + float(distance)), fictitious=fictitious,
                                  frame_offsets=offsets)


# -------------------------------------------------------------------------------------------
# the frame's fictitious loads on the other rigid bodies of a vehicle
# -------------------------------------------------------------------------------------------
@njit(cache=True)
def _bodies_loads(props, x_abs, s_f, v, q, q_t, cx0, cdx, ck, cphi, res):
    """F's fictitious loads on every body of ``props`` (rows m, I_x, I_y, I_z, a0), 6
    coordinates per body in ``q`` (x absolute), F's origin at station ``s_f`` moving at ``v``."""
    kf, _p, dkf, _dp = _track_at(cx0, cdx, ck, cphi, s_f)
    for k in range(props.shape[0]):
        o = 6 * k
        for i in range(6):
            res[o + i] = 0.0
        body_fictitious_loads(props[k, 0], props[k, 1], props[k, 2], props[k, 3], props[k, 4],
                              x_abs[k] - s_f, q_t[o] - v, v, q[o:o + 6], q_t[o:o + 6], kf, dkf,
                              res[o:o + 6])


@njit(cache=True)
def _bodies_jacobian(props, x_abs, s_f, v, q, q_t, cx0, cdx, ck, cphi, f_q, f_qt, jac, r0, r1):
    """``-(f_q dF/dq + f_qt dF/dq_t)`` of :func:`_bodies_loads`, block diagonal, by one-sided
    differences."""
    n = props.shape[0]
    for i in range(6 * n):
        for j in range(6 * n):
            jac[i, j] = 0.0
    _bodies_loads(props, x_abs, s_f, v, q, q_t, cx0, cdx, ck, cphi, r0)
    qk = q.copy()
    vk = q_t.copy()
    for j in range(6 * n):
        b = j // 6
        if f_q != 0.0 and j % 6 != 0:
            h = 1e-7
            qk[j] += h
            _bodies_loads(props, x_abs, s_f, v, qk, vk, cx0, cdx, ck, cphi, r1)
            qk[j] -= h
            for i in range(6 * b, 6 * b + 6):
                jac[i, j] -= f_q * (r1[i] - r0[i]) / h
        if f_qt != 0.0:
            h = 1e-6 * max(1.0, abs(vk[j]))
            vk[j] += h
            _bodies_loads(props, x_abs, s_f, v, qk, vk, cx0, cdx, ck, cphi, r1)
            vk[j] -= h
            for i in range(6 * b, 6 * b + 6):
                jac[i, j] -= f_qt * (r1[i] - r0[i]) / h


class FrameLoads:
    """The frame F's fictitious loads on rigid bodies (a vehicle's car body and bogie frames).

    One ``ObjectGenericODE2`` over their nodes with one force and one Jacobian user function,
    each one compiled call (:func:`body_fictitious_loads` per body; MODEL.md §17).

    F's origin is on the centre line at station ``s0 + V t`` (the car body's), heading the
    local tangent, level; each node's x is its absolute station-like coordinate (``x - s_F`` its
    position in F), y, z and its angles are relative to F.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    nodes : list of int
        the bodies' ``NodeRigidBodyRxyz`` (x, y, z, three angles)
    props : array_like
        per body ``(mass [kg], I_x, I_y, I_z [kg m^2] about its local axes, a0 [rad])``, a0 the
        node's reference roll (0 for a car body or bogie frame)
    speed : float
        F's speed V [m/s]
    s0 : float
        F's station at t = 0 [m]
    design : TrackDesign
        the layout
    s_range : tuple of float
        the stations F covers [m]
    """

    def __init__(self, mbs, nodes, props, speed, s0, design, s_range):
        import exudyn as exu
        from exudyn.itemInterface import ObjectGenericODE2
        self.nodes = list(nodes)
        self.props = np.ascontiguousarray(np.array(props, dtype=float).reshape(len(nodes), 5))
        self.speed, self.s0 = float(speed), float(s0)
        self._track = design.arrays(float(s_range[0]) - 5.0, float(s_range[1]) + 5.0, 0.05)
        self.x_ref = np.array([float(mbs.GetNodeParameter(n, "referenceCoordinates")[0])
                               for n in self.nodes])
        n = len(self.nodes)
        self._res = np.zeros(6 * n)
        self._jac = np.zeros((6 * n, 6 * n))
        self._r0, self._r1 = np.zeros(6 * n), np.zeros(6 * n)
        self._xa = np.zeros(n)
        self.calls = 0
        self.object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=exu.MatrixContainer(),
            forceUserFunction=self.force, jacobianUserFunction=self.jacobian))

    def _station(self, t, q):
        s_f = self.s0 + self.speed * float(t)
        lo = self._track[0]
        hi = lo + self._track[1] * (self._track[2].size - 1)
        if not lo <= s_f <= hi:
            from ..errors import SimulationError
            raise SimulationError(f"curved track: the vehicle's frame at station {s_f:.3f} m at "
                                  f"t = {t:.4f} s lies outside the layout's grid [{lo:g}, {hi:g}]"
                                  " m; the layout is not extrapolated")
        self._xa[:] = self.x_ref + q[0::6]
        return s_f

    @exudyn_user_function("force", coordinates="the bodies' coordinates (displacements) [m, rad]")
    def force(self, mbs, t, itemNumber, q, q_t):
        """Exudyn force user function: F's fictitious loads on every body.

        F is at the station ``s0 + V t`` at the time ``t``.

        Returns
        -------
        ndarray
            generalised forces [N, N m], 6 per body
        """
        self.calls += 1
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        s_f = self._station(t, q)
        _bodies_loads(self.props, self._xa, s_f, self.speed, q, q_t, *self._track, self._res)
        return self._res

    @exudyn_user_function("jacobian",
                          coordinates="the bodies' coordinates (displacements) [m, rad]")
    def jacobian(self, mbs, t, itemNumber, q, q_t, f_q, f_qt):
        """Exudyn Jacobian user function of :meth:`force`.

        Returns
        -------
        ndarray
            ``-(f_q dF/dq + f_qt dF/dq_t)``, (6 N) x (6 N)
        """
        q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
        s_f = self._station(t, q)
        _bodies_jacobian(self.props, self._xa, s_f, self.speed, q, q_t, *self._track,
                         float(f_q), float(f_qt), self._jac, self._r0, self._r1)
        return self._jac


# -------------------------------------------------------------------------------------------
# the reference method (z and roll free) in the same frame hook
# -------------------------------------------------------------------------------------------
# The reference model on curved track (issue 12, MODEL.md §13, §17):
# The reference contact model on curved track (issue 12, MODEL.md §13, §17).
# 
# The reference (online elastic search, z and roll free, :mod:`exurail.methods.reference`) runs
# in the same track-following frame as the constraint methods (:mod:`exurail.mbs.curve`): the
# wheelsets' node coordinates are relative to a level frame F moving along the centre line (each
# wheelset's own, or one per vehicle at the car body's station), each wheelset's contact is
# evaluated in its canted local rail frame at the foot of its centre on the centre line, and F's
# fictitious loads are added in the same compiled call. Nothing of the frame is implemented
# twice: the element uses the frame hook of :mod:`exurail.mbs.curve` (:class:`RailFrames`,
# :func:`_frame_to_rail` into the rail frames, :func:`forces_to_frame` /
# :func:`jacobian_to_frame` back into F) around the tangent-track reference kernels of
# :mod:`exurail.mbs.reference_kernels` (``_ref_generalized``, ``_ref_jacobian``), unchanged. So the
# creepage terms are those of the constraint methods (the absolute yaw rate ``psi_dot + Omega
# cos(phi)`` in the longitudinal creepages and the spin, the centre's absolute velocity resolved
# along and across the local tangent, ``Omega x_i`` and ``V (1 - kappa y)`` included, the roll
# rate relative to the rolling rail frame, the gyroscopic moment ``I_spin omega Omega`` in F's
# fictitious loads; :mod:`exurail.mbs.curve`'s docstring). What differs from the constraint
# methods is what differs on tangent track: z and roll are free, so F's fictitious loads in z
# and roll act on the wheelset directly (a constraint method's multipliers carry them), and the
# normal forces follow from the penetrations.
# 
# One ``ObjectGenericODE2`` over all wheelset nodes, one force and one Jacobian user function,
# each one compiled call for all wheelsets (the architecture's rule 3; on tangent track the
# reference keeps one element per wheelset). The per-wheelset checks and outputs are those of
# :class:`~exurail.mbs.wheelset.ReferenceContact` (lift-off as a flight, derailment), evaluated
# in the rail frames in the element's pre-step.

#: kernel statuses a Newton iterate may have (judged at the converged state in the pre-step):
#: 5 non-Hertzian contact, 9 penetration beyond the limit (as the tangent-track element). Every
#: other status of an iterate (7 non-finite, 8 a wheel off the rail, 10 beyond the irregularity
#: data, 11 a forward speed <= 0: a diverging Newton iterate's, not a state of the system) is
#: not raised in the force and Jacobian calls either: that wheelset's contact forces (and
#: Jacobian block) are zero at the iterate, so Exudyn's Newton goes on or rejects the step and
#: halves it; only the converged state is judged, in :meth:`CurvedReferenceContact.pre_step`
_SOFT = (0, 5, 9)


@njit(cache=True)
def _ref_curve_forces(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                      icl, x_ref, z_ref, q, q_t, out, extra, res, res_c, qa, status, cx0, cdx,
                      ck, cphi, inertia, qc, vc, rot, fict, shared, s_c, v_f, plan):
    """The reference's generalised contact forces of all wheelsets in F (compiled).

    The coordinates into the canted rail frames (:func:`exurail.mbs.curve._frame_to_rail`),
    per wheelset the tangent-track reference kernel there (``_ref_generalized``), the forces
    back into F with F's fictitious loads (:func:`exurail.mbs.curve.forces_to_frame`).
    ``status[k]`` each wheelset's kernel status; returns the first status outside
    :data:`_SOFT` (0: none)."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    first = 0
    for k in range(x_ref.size):
        o = 6 * k
        for i in range(6):
            qa[i] = qc[o + i]
        qa[0] += x_ref[k]
        st = _ref_generalized(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial,
                              iga, ivl, icl, z_ref[k], qa, vc[o:o + 6], out[k], extra[k],
                              res_c[o:o + 6])
        status[k] = st
        if st != 0 and st != 5 and st != 9:
            if first == 0:
                first = st
            # an iterate the kernel cannot evaluate (_SOFT): no contact forces there
            for i in range(6):
                res_c[o + i] = 0.0
    forces_to_frame(res_c, res, rot, q, q_t, inertia, fict)
    return first


@njit(cache=True)
def _ref_curve_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga, ivl,
                        icl, x_ref, z_ref, q, q_t, out, extra, f_q, f_qt, jac, jac_c, block, qa,
                        status, cx0, cdx, ck, cphi, inertia, qc, vc, rot, shared, s_c, v_f,
                        plan):
    """Jacobian ``-(f_q dQ/dq + f_qt dQ/dq_t)`` of :func:`_ref_curve_forces` (compiled): per
    wheelset the tangent-track reference Jacobian (``_ref_jacobian``, differences in the rail
    frame's coordinates) as a 6 x 6 block, then ``M^T J_c M`` and the fictitious loads'
    Jacobian (:func:`exurail.mbs.curve.jacobian_to_frame`, an iteration matrix)."""
    _frame_to_rail(q, q_t, x_ref, z_ref, False, cx0, cdx, ck, cphi, shared, s_c, v_f,
                   plan[0][0], plan[0][1], plan[1], plan[2], plan[3], plan[4], qc, vc, rot)
    n = x_ref.size
    for i in range(6 * n):
        for j in range(6 * n):
            jac_c[i, j] = 0.0
    first = 0
    for k in range(n):
        o = 6 * k
        for i in range(6):
            qa[i] = qc[o + i]
        qa[0] += x_ref[k]
        st = _ref_jacobian(wheel, nwheel, rail, nrail, sp, alpha, material, ix0, idx, ial, iga,
                           ivl, icl, z_ref[k], qa, vc[o:o + 6], out[k], extra[k], f_q, f_qt,
                           block)
        status[k] = st
        if st != 0 and st != 5 and st != 9:
            if first == 0:
                first = st
            # an iterate the kernel cannot evaluate (_SOFT): no contact stiffness there
            for i in range(6):
                for j in range(6):
                    block[i, j] = 0.0
        for i in range(6):
            for j in range(6):
                jac_c[o + i, o + j] = block[i, j]
    jacobian_to_frame(jac_c, jac, rot, q, q_t, inertia, f_q, f_qt)
    return first


class CurvedReferenceContact(RailFrames):
    """The reference model's contact element over N wheelsets on a curved, canted track.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system
    wheelsets : list of ReferenceContact
        the wheelsets (nodes and bodies added, no element of their own:
        :func:`create_curved_reference`)
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout (:mod:`exurail.track.design`)
    s_range : tuple of float
        the stations the run covers [m] (the kernels' grid extends 5 m beyond them)
    fictitious : bool
        add F's fictitious loads (False only for tests of the contact alone)
    frame_offsets : sequence of float or None
        None: each wheelset in its own frame F at its station (the single wheelset); else one
        frame F for all (a vehicle's), the wheelsets' stations relative to F's origin [m]
        (front positive), as :class:`exurail.mbs.curve.CurvedWheelRailContact`
    """

    #: the element's coordinates and rates (6 per wheelset), as the constraint methods' element
    coordinates = WheelRailContact.coordinates
    status_code = WheelRailContact.status_code

    def __init__(self, mbs, wheelsets, speed, design, s_range, fictitious=True,
                 frame_offsets=None):
        self.wheelsets = list(wheelsets)
        self.n = n = len(self.wheelsets)
        c0 = self.wheelsets[0]
        self.method = c0.method
        self.speed = float(speed)
        self._kargs = c0._kargs
        self._irr = c0._irr
        self._vert = c0._vert
        self.material = c0.material
        self.x_ref = np.array([c.x_ref for c in self.wheelsets])
        # the nodes' reference heights: the axle height above rail-top level of the centred
        # rigid contact, the reference kernel's z_ref
        self._init_frames(self.wheelsets, speed, design, [c.z_ref for c in self.wheelsets],
                          s_range, fictitious, frame_offsets)
        self.out = np.zeros((n, N_OUT))
        self.extra = np.zeros((n, len(EXTRA_KEYS)))
        for k, c in enumerate(self.wheelsets):
            c._out = self.out[k]
            c.extra = self.extra[k]
        self.status = np.zeros(n, dtype=np.int64)
        self._res = np.zeros(6 * n)
        self._jac = np.zeros((6 * n, 6 * n))
        self._block = np.zeros((6, 6))
        self._qa = np.zeros(6)
        self._res_w = np.zeros(6)
        self.calls = 0
        self.jacobian_calls = 0
        #: force and Jacobian calls at Newton iterates the kernel could not evaluate (_SOFT)
        self.failed_iterates = 0
        import exudyn as exu
        from exudyn.itemInterface import ObjectGenericODE2
        self.nodes = [c.node for c in self.wheelsets]
        self.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=self.nodes, massMatrix=exu.MatrixContainer(),
            forceUserFunction=self.force, jacobianUserFunction=self.jacobian))
        #: no z/roll constraint: the reference's z and roll are free
        self.constraint_object = -1
        for c in self.wheelsets:
            c.contact_object = self.contact_object
        d = pre_step_hooks(mbs)
        d.contacts.append(self)
        self.hooks = d.hooks
        self._ode2 = None

    def _args(self):
        return (*self._kargs, self.material, *self._irr, *self._vert, self.x_ref, self.z_ref)

    def _frame_forces(self, q, q_t):
        return _ref_curve_forces(*self._args(), q, q_t, self.out, self.extra, self._res,
                                 self._res_c, self._qa, self.status, *self._track,
                                 self._inertia, self._qc, self._vc, self._rot, self.fictitious,
                                 *self._frame)

    def _frame_jacobian(self, q, q_t, f_q, f_qt):
        return _ref_curve_jacobian(*self._args(), q, q_t, self.out, self.extra, float(f_q),
                                   float(f_qt), self._jac, self._jac_c, self._block, self._qa,
                                   self.status, *self._track, self._inertia, self._qc, self._vc,
                                   self._rot, *self._frame)

    def _judge_frame_iterate(self, st, t):
        """A Newton iterate the kernel cannot evaluate (_SOFT): counted, not raised (that
        wheelset's forces and Jacobian block are zero there); the converged state is judged in
        the pre-step."""
        if st != 0:
            self.failed_iterates += 1

    @exudyn_user_function("pre_step")
    def pre_step(self, mbs, t):
        """Every wheelset at the converged state of the last step, in its rail frame.

        The outputs stored and the checks of :class:`~exurail.mbs.wheelset.ReferenceContact`
        (its pre-step's, in the same order).

        Returns
        -------
        bool
            True to go on (a stop raises :class:`~exurail.errors.SimulationError`)
        """
        q, v = self.coordinates(mbs)
        qc, vc = self.rail_state(q, v)
        t_state = self.wheelsets[0].judged_time(mbs, t)
        for k, c in enumerate(self.wheelsets):
            o = 6 * k
            qa = qc[o:o + 6].copy()
            qa[0] += c.x_ref
            va = vc[o:o + 6].copy()
            st = _ref_generalized(*self._kargs, self.material, *self._irr, *self._vert,
                                  float(self.z_ref[k]), qa, va, c._out, c.extra, self._res_w)
            c._judge_converged(st, t, qa, va, lambda: t_state)
        return True


def create_curved_reference(mbs, ref, irregularities, speed, design, params, x0, distance,
                            fictitious=True, **kw) -> CurvedReferenceContact:
    """Add N reference wheelsets on the curved track ``design`` with one contact element.

    As :func:`exurail.mbs.curve.create_curved_contact` (which hands the reference here): the
    wheelsets start on the tangent before the curve, at rest in F, each with the consistent
    elastic initial state of :func:`exurail.mbs.wheelset.add_reference_wheelset` (on tangent
    track F is the track frame).

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    ref : ReferenceModel
        the reference model
    irregularities : Irregularities
        alignment, gauge, level and cross level over the station [m]
    speed : float
        forward speed V [m/s]
    design : TrackDesign
        the layout
    params : WheelsetParameters
        mass and inertias
    x0 : sequence of float
        the wheelsets' start stations [m] (on the tangent before the curve)
    distance : float
        the run's distance [m]
    fictitious : bool
        add the frame's fictitious loads (False: tests of the contact alone)
    **kw : dict
        ``y0``, ``yaw0``, ``spin_rate0``, ``friction``, ``young``, ``poisson``, ``polach``,
        ``liftoff_window``, ``static_load`` (per wheelset or one for all), ``frame_offsets``
        (one frame for all wheelsets), ``normal_forces`` (``"multiplier"`` only: the
        reference's normal forces are elastic, the key does not apply)

    Returns
    -------
    CurvedReferenceContact
        the element; ``.wheelsets[k]`` per wheelset

    Raises
    ------
    InputError
        for ``normal_forces`` other than ``"multiplier"``, a wheelset starting inside the
        curve, per-wheelset lists of the wrong length or unknown arguments
    """
    xs, ys, yaws, spins, loads, liftoff, offsets, friction, young, poisson, polach = \
        _curve_arguments("create_curved_reference", x0, design, kw,
                         _reference_normal_forces_refused)
    n = len(xs)
    wheelsets = [add_reference_wheelset(mbs, ref, irregularities, speed, params, y0=float(ys[k]),
                                        yaw0=float(yaws[k]), spin_rate0=spins[k],
                                        friction=friction, young=young, poisson=poisson,
                                        polach=polach, x0=xs[k], liftoff_window=liftoff,
                                        static_load=float(loads[k]), x_constraint="velocity",
                                        element=False)
                 for k in range(n)]
    return CurvedReferenceContact(mbs, wheelsets, speed, design,
                                  (min(xs), max(xs) + float(distance)), fictitious=fictitious,
                                  frame_offsets=offsets)
