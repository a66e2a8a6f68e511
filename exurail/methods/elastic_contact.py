"""The reference model's elastic contact forces on the contacts its search found (compiled).

Per contact the Hertzian normal force in the penetration along the normal, summed over the
contact's shares (:func:`contact_normal`), with Hunt-Crossley damping, then creepages, the Hertz
ellipse, Kalker's coefficients and the creep law as for the constraint methods
(:func:`~exurail.methods.creep_forces.creep_force`): :func:`reference_forces` (rigid rails),
:func:`reference_forces_rails` (moving rails). The outputs are written to the layout of
:data:`~exurail.methods.contact_outputs.OUT_KEYS` (guarded at import: :func:`check_layout`) and
:data:`EXTRA_KEYS`. Re-exported by :mod:`exurail.methods.reference`.
"""

from __future__ import annotations

import math

from numba import njit

from ..mechanics.hertz import stiffness_kernel
from .contact_outputs import I_TAIL, N_OUT, N_TAIL, OUT_KEYS, store_contact
from .creep_forces import angular_velocity, creep_force
from .online_search import _RAILS_AT_REST, MAX_PENETRATION, N_TERMS

#: Hunt-Crossley damping coefficient [s/m] (light damping: about 1 % of critical for the
#: vertical wheelset mode on Hertzian springs).
HUNT_CROSSLEY_ALPHA = 0.5
#: Extra per-side outputs of the reference model: second contact point.
EXTRA_KEYS = ("N2_left", "delta2_left", "N2_right", "delta2_right", "d_left", "d_right",
              "n_contacts_left", "n_contacts_right")


@njit(cache=True)
def contact_normal(r, cx, young, nu):
    """Elastic normal force and energy of one contact of the search (compiled).

    The sum over the contact's shares of ``w_t K_H(cx, ky_t) d_t^1.5`` (force) and ``w_t 2/5
    K_H d_t^2.5`` (energy), ``d_t`` along the normal and ``ky_t`` the larger of the local
    curvature sum and the share's curvature of the interpenetration (never clamped).

    Parameters
    ----------
    r : ndarray
        one row of ``res`` of :func:`~exurail.methods.online_search.side_contacts` [SI units]
    cx : float
        longitudinal curvature sum [1/m]
    young, nu : float
        Young's modulus [Pa] and Poisson's ratio [-]

    Returns
    -------
    tuple
        ``(N [N], energy [J], ky [1/m]: the force-weighted curvature sum, ok)``; ``ok`` False for
        a non-Hertzian share (a curvature sum <= 0 or an ellipse beyond the Hertz table)
    """
    cd = 1.0 / math.sqrt(1.0 + r[4] * r[4])
    local = r[5] + r[6]
    nf = 0.0
    en = 0.0
    kyw = 0.0
    ok = True
    for t in range(N_TERMS):
        w = r[11 + 3 * t]
        if w <= 0.0:
            continue
        d = r[12 + 3 * t] * cd
        ky = max(local, r[13 + 3 * t])
        if not (ky > 0.0 and cx > 0.0):
            ok = False
            continue
        kh, _mx, _my, hertz_ok = stiffness_kernel(cx, ky, young, nu)
        if not hertz_ok:
            ok = False
            continue
        f = w * kh * d ** 1.5
        nf += f
        en += 0.4 * w * kh * d ** 2.5
        kyw += f * ky
    return nf, en, (kyw / nf if nf > 0.0 else max(local, r[10])), ok


@njit(cache=True)
def reference_forces(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw, yaw_rate,
                     spin_rate, speed, out, extra):
    """Forces of the contacts found by the search at the given velocities (compiled).

    The part of :func:`~exurail.methods.reference.reference_kernel` after the search; the
    Jacobian's velocity columns reuse one search. Same outputs and statuses.

    Parameters
    ----------
    found : ndarray
        the contacts of :func:`~exurail.methods.online_search.reference_search` [SI units]
    ncont : ndarray of int
        number of contacts per side
    alpha : float
        Hunt-Crossley damping [s/m]
    material : ndarray
        material and friction vector [SI units]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    vy : float
        lateral velocity of the wheelset centre [m/s]
    vz : float
        vertical velocity of the wheelset centre [m/s]
    roll_rate : float
        roll rate [rad/s]
    yaw : float
        yaw angle [rad], positive about Z (nose to the left)
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s], positive rolling forward
    speed : float
        forward speed V [m/s]
    out : ndarray
        output [SI units, layout of :data:`exurail.methods.contact_forces.OUT_KEYS`]
    extra : ndarray
        extra outputs [SI units, :data:`EXTRA_KEYS`]

    Returns
    -------
    int
        a status of :data:`exurail.methods.contact_forces.STATUS` (0 ok)

    References
    ----------
    K.H. Hunt & F.R.E. Crossley, J. Appl. Mech. 42 (1975) 440-445.
    """
    return reference_forces_rails(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw,
                                  yaw_rate, spin_rate, speed, _RAILS_AT_REST, out, extra)


@njit(cache=True)
def reference_forces_rails(found, ncont, alpha, material, z, roll, vy, vz, roll_rate, yaw,
                           yaw_rate, spin_rate, speed, rails_t, out, extra):
    """:func:`reference_forces` with moving rails (compiled).

    Each side's approach rate and creepages use the wheel's velocity relative to its rail
    (``vy - du_s/dt``, ``vz - dw_s/dt``); the rails translate, so the relative angular velocity
    is the wheelset's. With all four zero this is :func:`reference_forces`, bit for bit.

    Parameters
    ----------
    found, ncont : ndarray
        the contacts of :func:`~exurail.methods.online_search.reference_search_rails` [SI
        units]
    alpha : float
        Hunt-Crossley damping [s/m]
    material : ndarray
        material and friction vector [SI units]
    z : float
        axle height [m]
    roll : float
        roll [rad]
    vy, vz : float
        lateral and vertical velocity of the wheelset centre [m/s]
    roll_rate : float
        roll rate [rad/s]
    yaw : float
        yaw angle [rad]
    yaw_rate : float
        yaw rate [rad/s]
    spin_rate : float
        spin rate about the axle [rad/s]
    speed : float
        forward speed V [m/s]
    rails_t : ndarray
        (du_L, dw_L, du_R, dw_R)/dt: the rails' lateral and vertical velocities, track frame
        [m/s]
    out, extra : ndarray
        outputs as :func:`reference_forces` [SI units]

    Returns
    -------
    int
        a status of :data:`exurail.methods.contact_forces.STATUS` (0 ok)
    """
    young, nu = material[0], material[1]
    for i in range(out.size):
        out[i] = 0.0
    for i in range(extra.size):
        extra[i] = 0.0
    out[6] = roll
    out[7] = z
    out[8] = roll_rate
    out[9] = vz
    cps, sps = math.cos(yaw), math.sin(yaw)
    wx, wy, wz = angular_velocity(yaw, roll, spin_rate, roll_rate, yaw_rate)
    status = 0
    nonhertz = False
    for side in range(2):
        sgn = 1.0 if side == 0 else -1.0
        res = found[side]
        n = ncont[side]
        base = 10 + side * 14
        extra[6 + side] = n
        ntot = 0.0
        n_main = 0.0
        fy_track = 0.0
        fz_track = 0.0
        tail = I_TAIL + side * N_TAIL
        vys = vy - rails_t[2 * side]          # relative to the side's rail
        vzs = vz - rails_t[2 * side + 1]
        for j in range(n):
            pen_v = res[j, 1]
            if pen_v > MAX_PENETRATION:
                status = 9
            slope = res[j, 4]
            delta = math.atan(slope)          # side frame: positive towards the centre
            cd, sd = math.cos(delta), math.sin(delta)
            d = pen_v * cd
            eta, zeta = res[j, 8], res[j, 9]
            c_s, s_s = math.cos(sgn * roll), math.sin(sgn * roll)
            lat = eta * c_s - zeta * s_s      # side frame, relative to the wheelset centre
            ver = eta * s_s + zeta * c_s
            # track frame: contact point (yaw applied) and normal (from rail into wheel)
            px, py, pz = -sgn * lat * sps, sgn * lat * cps, ver
            nx, ny, nz = 0.0, -sgn * sd, cd
            r = res[j, 7]
            cx = cd / r
            # the elastic force summed over the point's shares of its penetrated region, each
            # with the larger of the local curvature sum and that of its interpenetration
            # (conformal contact), never clamped; ky the force-weighted curvature sum
            n_el, _en, ky, hertz_ok = contact_normal(res[j], cx, young, nu)
            if not hertz_ok:
                nonhertz = True               # non-Hertzian: as the constraint kernel
            if not n_el > 0.0:
                continue
            # approach rate: the rate of the penetration of this (yaw-free) geometry, from the
            # lateral, vertical and roll motion only; the spin's components of a yawed wheel
            # (-spin sin(yaw) about X) roll the profile along itself and are no approach
            vpy = vys - roll_rate * pz
            vpz = vzs + roll_rate * py
            d_dot = -(vpy * ny + vpz * nz)
            nf = n_el * (1.0 + 1.5 * alpha * d_dot)
            if nf <= 0.0:
                continue
            (fx, fy, xi_x, xi_y, phi, a, b, fvx, fvy, fvz, fr_y,
             fr_z) = creep_force(nf, cx, ky, px, py, pz, nx, ny, nz, vys, vzs, wx, wy, wz, speed,
                                 material)
            out[0] += fvx
            out[1] += fvy
            out[2] += fvz
            out[3] += py * fvz - pz * fvy
            out[4] += pz * fvx - px * fvz
            out[5] += px * fvy - py * fvx
            ntot += nf
            fy_track += fr_y
            fz_track += fr_z
            out[tail] += fvy
            out[tail + 1] += fvz
            out[tail + 5] += py * fr_z - pz * fr_y
            if j == 0:
                n_main = nf
                store_contact(out, base, fx, fy, xi_x, xi_y, phi, a, b)
                out[base + 8] = delta
                out[base + 9] = r
                out[base + 12] = py
                out[base + 13] = pz
                extra[4 + side] = d
            else:
                extra[2 * side] = nf
                extra[2 * side + 1] = delta
                out[tail + 2] = nf
                out[tail + 3] = delta
        # the side's deepest contact is its primary point (N_s), the others its second (N2_s)
        out[base] = n_main
        out[tail + 2] = ntot - n_main
        out[tail + 4] = ntot
        out[base + 10] = fy_track
        out[base + 11] = fz_track
    for i in range(out.size):
        if not math.isfinite(out[i]):
            return 7
    for i in range(extra.size):
        if not math.isfinite(extra[i]):
            return 7
    return 5 if nonhertz else status


def check_layout():  # pragma: no cover - guards the hard-coded offsets above
    """Raise RuntimeError if the output layout of :mod:`exurail.methods.contact_outputs` changed.

    The kernels here write to hard-coded offsets of ``OUT_KEYS``; this guards them at import.
    """
    if not (OUT_KEYS[10] == "N_left" and OUT_KEYS[24] == "N_right" and N_OUT == 52
            and OUT_KEYS[I_TAIL] == "force_Y_left"):
        raise RuntimeError("exurail.methods.elastic_contact: output layout changed in "
                           "contact_outputs")


check_layout()
