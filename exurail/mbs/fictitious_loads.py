"""The fictitious loads of the rotating, accelerating frame F on curved track (MODEL.md §17).

``F_fict = -m [a_O + dOmega/dt x r + Omega x (Omega x r) + 2 Omega x v_rel]`` and the moments
(among them the gyroscopic roll moment ``I_spin omega Omega``) on a wheelset
(:func:`fictitious_loads`) or any rigid body (:func:`body_fictitious_loads`), and
:class:`FrameLoads`, the loads of F on a vehicle's car body and bogie frames in one compiled
call. Re-exported by :mod:`exurail.mbs.curve`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .user_functions import exudyn_user_function
from .curve_frame import HALF_PI, _track_at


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
