"""Consistent initial states of a wheelset at t = 0.

For the constraint methods the loads the contacts carry at the start (the z/roll constraint's
multipliers with friction, :func:`_initial_loads`); for the reference the elastic initial height
and roll on rigid rails (:func:`_initial_state`) or on the moving-mass track
(:func:`_initial_track_state`). Called by the builders of :mod:`exurail.mbs.wheelset` (which
re-exports them, and whose module attribute ``_initial_loads`` is the one they call).
"""

from __future__ import annotations

import math

import numpy as np

from ..methods.constrained import N_GEOMETRY
from ..methods.contact_forces import I_TAIL, MULTIPLIER, N_OUT, N_TAIL
from ..methods.reference import EXTRA_KEYS
from .element_kernels import _generalized, _hard
from .reference_kernels import N_TRACK, _rails, _ref_generalized, _reft_generalized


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
