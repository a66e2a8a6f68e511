"""Independent yardsticks for the reference model at the flange (used by check_flange.py).

Everything here is built from exurail's rigid contact search (``contact_search``: geometry
only) and Newton's laws written out in this file; nothing calls the reference kernel's force
law, so a wrong force law, Jacobian, damping or integration in the reference shows up as a
difference.

* :func:`rigid_release` - a rigid, frictionless wheelset released from rest at ``y'``: with
  ``z = z(y')``, ``roll = roll(y')`` (the rigid search), ``z'' = z'(y') y''`` and
  ``roll'' = roll'(y') y''`` at rest; unknowns ``y'', N_L, N_R`` from
  ``m y'' = sum N n_y``, ``m z'' = sum N n_z - W``, ``I_x roll'' = sum (u x N n)_x``.
* :func:`rigid_lateral_equilibrium` - frictionless static equilibrium under a lateral force
  ``F_y`` at the centre: unknowns ``N_L, N_R, y'`` from the vertical, lateral and roll
  balance (3 equations).
* :func:`hertz_johnson` - Hertz's elliptical contact as written in Johnson (1985) eqs.
  4.39-4.41 (a, b, p0 from the curvature sums; the approach ``delta = p0 b K(e) / E*``),
  solved here by root finding, independently of :mod:`exurail.mechanics.hertz`'s coefficient tables.
* :func:`simulate_every_step` - a reference run driven here, recording every solver step in
  the pre-step (not only the output samples).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from exurail.geometry.contact_search import contact_search

M, IX, GRAV = 1813.0, 1120.0, 9.81
W = M * GRAV


def _geometry(track, y):
    c = contact_search(track, np.array([float(y)]), 0.0)
    return {k: float(v[0]) for k, v in c.items()}


def _normals(c):
    dl, dr = c["delta_left_rad"], c["delta_right_rad"]
    nl = np.array([-math.sin(dl), math.cos(dl)])            # (Y, Z), rail into wheel
    nr = np.array([math.sin(dr), math.cos(dr)])
    ul = np.array([c["cy_left_m"], c["cz_left_m"]])
    ur = np.array([c["cy_right_m"], c["cz_right_m"]])
    ml = ul[0] * nl[1] - ul[1] * nl[0]                      # (u x n)_x
    mr = ur[0] * nr[1] - ur[1] * nr[0]
    return nl, nr, ml, mr


def rigid_slopes(track, y, direction, h=1e-6):
    """dz/dy', droll/dy' of the rigid search, one-sided (direction -1: towards smaller y')."""
    a, b = (y - h, y) if direction < 0 else (y, y + h)
    ca, cb = _geometry(track, a), _geometry(track, b)
    return (cb["z_m"] - ca["z_m"]) / h, (cb["roll_rad"] - ca["roll_rad"]) / h


def rigid_release(track, y, mass=M, inertia_roll=IX, gravity=GRAV):
    """(y'', N_L, N_R, z, roll) of the rigid frictionless wheelset released from rest at y'.
    The slopes are taken on the side the wheelset accelerates to (found by trying both)."""
    c = _geometry(track, y)
    nl, nr, ml, mr = _normals(c)
    weight = mass * gravity
    for direction in (-1, 1):
        zp, rp = rigid_slopes(track, y, direction)
        a = np.array([[mass, -nl[0], -nr[0]],
                      [mass * zp, -nl[1], -nr[1]],
                      [inertia_roll * rp, -ml, -mr]])
        ydd, fl, fr = np.linalg.solve(a, [0.0, -weight, 0.0])
        if np.sign(ydd) == direction or abs(ydd) < 1e-9:
            return ydd, fl, fr, c["z_m"], c["roll_rad"]
    raise RuntimeError(f"no consistent rigid release at y' = {y}")


def rigid_lateral_equilibrium(track, fy, y_lo, y_hi, mass=M, gravity=GRAV):
    """Frictionless rigid static equilibrium with a lateral force ``fy`` at the centre:
    returns (y', N_L, N_R, z, roll); y' is bracketed in [y_lo, y_hi]."""
    weight = mass * gravity

    def forces(y):
        c = _geometry(track, y)
        nl, nr, ml, mr = _normals(c)
        fl, fr = np.linalg.solve(np.array([[nl[1], nr[1]], [ml, mr]]), [weight, 0.0])
        return fl * nl[0] + fr * nr[0] + fy, fl, fr, c

    y = brentq(lambda v: forces(v)[0], y_lo, y_hi, xtol=1e-10)
    _r, fl, fr, c = forces(y)
    return y, fl, fr, c["z_m"], c["roll_rad"]


def hertz_johnson(normal_force, curv_x, curv_y, young=2.1e11, poisson=0.3):
    """Approach delta [m] of two elastic bodies (same material) pressed by ``normal_force``,
    with relative principal curvature sums ``curv_x, curv_y`` (gap ``A x^2 + B y^2``,
    ``A = curv_x/2``, ``B = curv_y/2``). Johnson (1985) eqs. 4.39-4.41, for semi-axes
    ``a >= b`` along the smaller and larger curvature, ``e^2 = 1 - b^2/a^2``:

        A_small = p0 b / (E* e^2 a^2) (K - E),   B_large = p0 b / (E* e^2 a^2) ((a/b)^2 E - K),
        delta = p0 b K / E*,   P = (2/3) pi a b p0,   1/E* = 2 (1 - nu^2) / E.
    """
    e_star = young / (2.0 * (1.0 - poisson ** 2))
    small, large = sorted((0.5 * curv_x, 0.5 * curv_y))
    if large - small < 1e-12 * large:                     # sphere: Johnson eq. 4.23
        r = 1.0 / (2.0 * small)
        return (9.0 * normal_force ** 2 / (16.0 * e_star ** 2 * r)) ** (1.0 / 3.0)
    ratio = large / small

    def f(e2):
        k, e = ellipk(e2), ellipe(e2)
        return (e / (1.0 - e2) - k) / (k - e) - ratio
    e2 = brentq(f, 1e-12, 1.0 - 1e-15, xtol=1e-16, rtol=1e-15)
    k, e = ellipk(e2), ellipe(e2)
    # p0 b / (E* a^2) = A e^2 / (K - E); with b = a sqrt(1 - e2) and P = 2/3 pi a b p0:
    # p0 = P / (2/3 pi a^2 sqrt(1-e2)) -> A e^2/(K-E) = P / (2/3 pi E* a^3)
    a = (normal_force * (k - e) / (2.0 / 3.0 * math.pi * e_star * small * e2)) ** (1.0 / 3.0)
    b = a * math.sqrt(1.0 - e2)
    p0 = normal_force / (2.0 / 3.0 * math.pi * a * b)
    return p0 * b * k / e_star


def hertz_constant_johnson(curv_x, curv_y, young=2.1e11, poisson=0.3):
    """K_H of N = K_H d^1.5 from :func:`hertz_johnson` (the approach goes as N^(2/3))."""
    d = hertz_johnson(1.0e4, curv_x, curv_y, young, poisson)
    return 1.0e4 / d ** 1.5


#: reference methods of simulate_every_step by (profile, reference_damping_spm)
_METHODS: dict = {}


def simulate_every_step(profile="new", y0=0.0075, distance=30.0, step=5e-4, alpha=0.5,
                        friction=0.4, speed=5.0, lateral_force=0.0):
    """A reference run (no irregularities) recording every solver step in the pre-step:
    returns a dict of arrays (t, q[6], v[6], out = contact outputs, extra) and the contact
    object (``.initial``: the consistent initial state)."""
    import exudyn as exu
    from exudyn.itemInterface import Force, MarkerNodePosition

    from exurail.modelfile import load_model
    from exurail.scenarios.run import build_method, build_track, irregularities_for
    from exurail.vehicle.wheelset import WheelsetParameters
    from exurail.mbs.wheelset import add_reference_wheelset

    model = load_model().set(["irregularities=none", f"distance_m={max(distance, 1.0)}",
                              f"reference_damping_spm={alpha}"])
    # the track and the reference method once per (profile, damping): the method's flange sweep
    # (exurail.mbs.wheelset.steepest_flange, about 3 s, cached on the method object) would
    # otherwise be repeated by every run; the product reuses a method across runs the same way
    # (exurail.scenarios.run.build_method's cache); distance_m enters only the irregularities
    key = (profile, float(alpha))
    if key not in _METHODS:
        same = [m for (p, _a), m in _METHODS.items() if p == profile]
        track = same[0].track if same else build_track(model, profile)
        _METHODS[key] = build_method("reference", track, model)
        # the sweep depends on the profiles alone (the rigid search: reference.geometry), not
        # on the damping: a method of another damping on the same track hands it on
        done = [vars(m)["_steepest_flange"] for m in same if "_steepest_flange" in vars(m)]
        if done:
            vars(_METHODS[key]).setdefault("_steepest_flange", done[0])
    ref = _METHODS[key]
    track = ref.track
    irr = irregularities_for(model)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    # these runs study the elastic model's own flights off the flange and its impacts (the
    # reference has not stopped on a flight since 2026-12-17 unless reference_max_flight_s
    # asks it to; liftoff_window, the constraint methods' stop, was its 30 ms flight stop)
    c = add_reference_wheelset(mbs, ref, irr, speed, WheelsetParameters(), y0=y0,
                               friction=friction, liftoff_window=math.inf)
    if lateral_force:
        mk = mbs.AddMarker(MarkerNodePosition(nodeNumber=c.node))
        mbs.AddLoad(Force(markerNumber=mk, loadVector=[0.0, float(lateral_force), 0.0]))
    a, message = solve_recording_every_step(mbs, c, distance, speed, step)
    from exurail.methods.contact_forces import N_OUT
    return {"t": a[:, 0], "q": a[:, 1:7], "v": a[:, 7:13], "out": a[:, 13:13 + N_OUT],
            "extra": a[:, 13 + N_OUT:], "message": message, "track": track, "ref": ref, "contact": c}


def solve_recording_every_step(mbs, c, distance, speed, step, state=None):
    """Solve a built reference wheelset's system, recording every solver step in the pre-step.

    A row per step: the time, ``state(mbs)`` (default: the wheelset node's coordinates and
    rates), the contact outputs ``c.last`` and ``c.last_extra``; and one at the end. Used by
    :func:`simulate_every_step` and validation/reference_track/track_runs.py. Returns (rows as
    an array, the message of a stopped run or "")."""
    import exudyn as exu

    from exurail.mbs.wheelset import install_pre_step, simulation_settings

    rows = []
    coords, rates = exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t
    if state is None:
        def state(mbs_):
            return [mbs_.GetNodeOutput(c.node, coords), mbs_.GetNodeOutput(c.node, rates)]

    def record(mbs_, t, state_time=None):
        # Exudyn calls the pre-step with the time the step goes to; the state (and the
        # contact outputs c.pre_step just computed from it) is that of the step's start (a step
        # repeated with a smaller size calls again from the same state: recorded once)
        ts = (float(mbs_.systemData.GetTime(exu.ConfigurationType.StartOfStep))
              if state_time is None else state_time)
        if rows and ts <= rows[-1][0]:
            return True
        rows.append(np.concatenate([[ts], *state(mbs_), c.last, c.last_extra]))
        return True

    install_pre_step(mbs, [c], record)
    mbs.Assemble()
    ss = simulation_settings(distance / speed, step, spectral_radius=0.8,
                             initial_accelerations=False)
    exu.config.printToConsole = False
    message = ""
    try:
        mbs.SolveDynamic(ss)
        c.pre_step(mbs, distance / speed)
        record(mbs, distance / speed, distance / speed)
    except Exception as exc:        # the run stopped: keep what was recorded
        message = str(exc.__cause__ or exc)
    finally:
        exu.config.printToConsole = True
    return np.array(rows), message


def wheelset_kinetic_energy(q, v, mass=M, inertia_roll=IX, inertia_spin=112.0):
    """Kinetic energy of recorded wheelset states (rows of x, y, z, roll, yaw, spin and their
    rates): translation and the exact rotation of the axisymmetric body, ``omega = X roll' +
    Rx(a) Y yaw' + Rx(a) Ry(b) Z spin'``, ``a = pi/2 + roll``, ``b = yaw`` (roll and yaw
    inertia equal). Returns an array [J]."""
    kin = np.zeros(q.shape[0])
    for i in range(q.shape[0]):
        a = math.pi / 2 + q[i, 3]
        b = q[i, 4]
        c1 = np.array([1.0, 0.0, 0.0])
        c2 = np.array([0.0, math.cos(a), math.sin(a)])
        c3 = np.array([math.sin(b), -math.sin(a) * math.cos(b), math.cos(a) * math.cos(b)])
        w = c1 * v[i, 3] + c2 * v[i, 4] + c3 * v[i, 5]
        ws = float(w @ c3)
        kin[i] = 0.5 * mass * (v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2) \
            + 0.5 * inertia_spin * ws ** 2 + 0.5 * inertia_roll * (float(w @ w) - ws ** 2)
    return kin


def energy(run, mass=M, inertia_roll=IX, inertia_yaw=IX, inertia_spin=112.0, gravity=GRAV,
           young=2.1e11, poisson=0.3):
    """Total mechanical energy of a recorded run, from its state alone: kinetic (translation and
    the exact rotation of the axisymmetric body, ``omega = X roll' + Rx(a) Y yaw' +
    Rx(a) Ry(b) Z spin'``, ``a = pi/2 + roll``, ``b = yaw``), gravitational ``W z`` and the Hertz
    elastic energy ``sum (2/5) K d^(5/2)`` of every contact, with the penetrations ``d`` found
    by the reference's geometric search at the recorded (y, z, roll) and ``K`` from
    :func:`hertz_constant_johnson` (not from the reference's force law).
    Returns (kinetic, potential, elastic) arrays."""
    from exurail.methods.reference import MAX_CONTACTS, N_COL, N_TERMS, side_contacts
    ref, c = run["ref"], run["contact"]
    wheel, nwheel, rail, nrail, sp, _alpha = ref.kernel_args()
    q, v = run["q"], run["v"]
    if abs(inertia_roll - inertia_yaw) > 1e-9:
        raise ValueError("energy(): the rotation formula assumes I_roll = I_yaw")
    n = q.shape[0]
    kin = wheelset_kinetic_energy(q, v, mass, inertia_roll, inertia_spin)
    pot, el = np.zeros(n), np.zeros(n)
    res = np.zeros((MAX_CONTACTS, N_COL))
    cache = {}
    for i in range(n):
        z = c.z_ref + q[i, 2]
        pot[i] = mass * gravity * z
        for side in range(2):
            sgn = 1.0 if side == 0 else -1.0
            nc = side_contacts(wheel, nwheel, rail, nrail, sp, side, sgn * q[i, 1], z,
                               sgn * q[i, 3], res)
            for j in range(max(nc, 0)):
                delta = math.atan(res[j, 4])
                for t in range(N_TERMS):          # the shares of the contact's region
                    wt = res[j, 11 + 3 * t]
                    if wt <= 0.0:
                        continue
                    d = res[j, 12 + 3 * t] * math.cos(delta)
                    cx = math.cos(delta) / res[j, 7]
                    ky = max(res[j, 5] + res[j, 6], res[j, 13 + 3 * t])
                    key = (round(cx, 5), round(ky, 3))
                    if key not in cache:
                        cache[key] = hertz_constant_johnson(cx, ky, young, poisson)
                    el[i] += wt * 0.4 * cache[key] * d ** 2.5
    return kin, pot, el


def elastic_lateral_equilibrium(ref, fy, y, z, roll, weight=W, young=2.1e11, poisson=0.3):
    """Static equilibrium of the reference's elastic contacts (frictionless, at rest) under a
    lateral force ``fy`` at the centre: Newton on (y', z, roll) for the lateral, vertical and roll
    balance, started at the rigid solution. Returns (y', z, roll, out, extra)."""
    from exurail.methods.contact_forces import N_OUT, material_vector
    from exurail.methods.reference import EXTRA_KEYS, reference_kernel
    mat = material_vector(young, poisson, friction=1e-9)
    x = np.array([y, z - 1e-5, roll])

    def resid(v):
        out, extra = np.zeros(N_OUT), np.zeros(len(EXTRA_KEYS))
        st = reference_kernel(*ref.kernel_args(), mat, v[0], 0.0, v[1], v[2], 0.0, 0.0, 0.0,
                              0.0, 0.0, 0.0, 5.0, out, extra)
        if st != 0:
            raise RuntimeError(f"reference kernel status {st}")
        return np.array([out[1] + fy, out[2] - weight, out[3]]), out, extra

    for _ in range(80):
        r, out, extra = resid(x)
        if np.max(np.abs(r)) < 1e-7 * weight:
            return x[0], x[1], x[2], out, extra
        h = np.array([1e-9, 1e-9, 1e-9])
        jac = np.column_stack([(resid(x + np.eye(3)[k] * h[k])[0] - r) / h[k] for k in range(3)])
        dx = np.linalg.solve(jac, -r)
        dx *= min(1.0, 5e-6 / np.max(np.abs(dx[:2])))
        x = x + dx
    raise RuntimeError("elastic lateral equilibrium did not converge")


def rigid_slide(track, y0, y_end, mass=M, inertia_roll=IX, gravity=GRAV, dy=2e-6, dt=1e-5,
                t_max=0.3, history=None):
    """The rigid frictionless wheelset released from rest at ``y0``, sliding towards ``y_end``
    on the rigid geometry (``z(y')``, ``roll(y')`` of the search on a ``dy`` grid):
    ``m y'' = sum N n_y``, ``m (z' y'' + z'' y'^2) = sum N n_z - W``,
    ``I_x (roll' y'' + roll'' y'^2) = sum (u x N n)_x``, integrated with the semi-implicit Euler
    rule until a normal force becomes negative (the wheel leaves its rail) or ``y_end``.
    Returns (t, y, N_L, N_R) at the stop and the reason ("left", "right", "end"); ``history``
    (a list), if given, receives (t, y, y', y'', N_L, N_R) of every step."""
    lo, hi = sorted((y0, y_end))
    ys = np.arange(lo, hi + 0.5 * dy, dy)
    c = contact_search(track, ys, 0.0)
    zp, pp = np.gradient(c["z_m"], ys), np.gradient(c["roll_rad"], ys)
    zpp, ppp = np.gradient(zp, ys), np.gradient(pp, ys)
    weight = mass * gravity
    y, v, t = y0, 0.0, 0.0
    while t < t_max:
        i = int(np.clip(round((y - lo) / dy), 0, ys.size - 1))
        ci = {k: float(c[k][i]) for k in ("delta_left_rad", "delta_right_rad", "cy_left_m",
                                          "cz_left_m", "cy_right_m", "cz_right_m")}
        nl, nr, ml, mr = _normals(ci)
        a = np.array([[mass, -nl[0], -nr[0]], [mass * zp[i], -nl[1], -nr[1]],
                      [inertia_roll * pp[i], -ml, -mr]])
        acc, fl, fr = np.linalg.solve(a, [0.0, -weight - mass * zpp[i] * v * v,
                                          -inertia_roll * ppp[i] * v * v])
        if history is not None:
            history.append((t, y, v, acc, fl, fr))
        if fl < 0 or fr < 0:
            return t, y, fl, fr, ("left" if fl < 0 else "right")
        if (y - y_end) * (y0 - y_end) <= 0:
            return t, y, fl, fr, "end"
        v += acc * dt
        y += v * dt
        t += dt
    return t, y, fl, fr, "end"


def flange_episode(run, static_left):
    """Peak of N_L + N2_L and the impulse of (N_L + N2_L - N_L,static) from the start until
    0.1 s after the left wheel first leaves its flange (no left contact with a contact angle
    above 0.5 rad), and the absolute impulse of the same; returns a dict."""
    t, o, e = run["t"], run["out"], run["extra"]
    n_left = o[:, 10]                                   # summed over the side's contacts
    on_flange = (e[:, 6] >= 1) & ((o[:, 18] > 0.5) | ((e[:, 0] > 0) & (e[:, 1] > 0.5)))
    off = np.nonzero(~on_flange)[0]
    t_leave = float(t[off[0]]) if off.size else float(t[-1])
    w = t <= t_leave + 0.1
    f = n_left[w] - static_left
    return {"t_leave_s": t_leave, "peak_N": float(n_left[w].max()),
            "impulse_Ns": float(np.trapezoid(f, t[w])),
            "abs_impulse_Ns": float(np.trapezoid(np.abs(f), t[w])), "window_s": float(t[w][-1])}


def rigid_balance_along(run, mass=M, inertia_roll=IX, gravity=GRAV, dy=2e-6, geometry=None):
    """The rigid wheelset's normal forces along a recorded run's own trajectory.

    At every recorded state (y', its rate y'_t) the rigid wheelset on the rigid search's
    ``z(y')``, ``roll(y')`` (a ``dy`` grid over the run's y' range, derivatives by differences)
    under gravity and the run's friction forces (``friction_Y/Z/Mx`` of both sides, applied as
    given forces) has three unknowns ``y'', N_L, N_R`` from

        m y'' = sum N n_y + F_y,   m (z' y'' + z'' y'_t^2) = sum N n_z - W + F_z,
        I_x (roll' y'' + roll'' y'_t^2) = sum (u x N n)_x + M_x.

    Nothing here calls the reference's normal-force law; the friction is the run's (so this
    judges its normal forces and its loss of contact given its creep forces, not the creep
    forces themselves). The gyroscopic moment (about 70 N m here) is left out.
    Returns a dict of arrays ``N_left, N_right, N_left_static`` (the last without the curvature
    terms ``z'' y'_t^2``, ``roll'' y'_t^2``) [N].

    ``geometry`` (optional): a callable ``ys -> dict`` with the keys of ``contact_search``
    (``z_m``, ``roll_rad``, ``delta_*_rad``, ``cy_*_m``, ``cz_*_m``) used instead of the rigid
    search, e.g. a constraint method's table (``method.geometry``); where it gives the slopes
    ``dz_dy``, ``droll_dy`` they are used (the curvatures are their differences)."""
    from exurail.methods.contact_forces import OUT_KEYS
    k = {name: i for i, name in enumerate(OUT_KEYS)}
    o, y, vy = run["out"], run["q"][:, 1], run["v"][:, 1]
    lo, hi = float(y.min()) - 20 * dy, float(y.max()) + 20 * dy
    ys = np.arange(lo, hi + 0.5 * dy, dy)
    c = contact_search(run["track"], ys, 0.0) if geometry is None else geometry(ys)
    if "dz_dy" in c:
        zp, pp = c["dz_dy"], c["droll_dy"]
    else:
        zp, pp = np.gradient(c["z_m"], ys), np.gradient(c["roll_rad"], ys)
    zpp, ppp = np.gradient(zp, ys), np.gradient(pp, ys)
    weight = mass * gravity
    n = y.size
    res = {"N_left": np.zeros(n), "N_right": np.zeros(n), "N_left_static": np.zeros(n)}
    for j in range(n):
        i = int(np.clip(round((y[j] - lo) / dy), 0, ys.size - 1))
        ci = {key: float(c[key][i]) for key in ("delta_left_rad", "delta_right_rad", "cy_left_m",
                                                "cz_left_m", "cy_right_m", "cz_right_m")}
        nl, nr, ml, mr = _normals(ci)
        fy = o[j, k["friction_Y_left"]] + o[j, k["friction_Y_right"]]
        fz = o[j, k["friction_Z_left"]] + o[j, k["friction_Z_right"]]
        mx = o[j, k["friction_Mx_left"]] + o[j, k["friction_Mx_right"]]
        a = np.array([[mass, -nl[0], -nr[0]], [mass * zp[i], -nl[1], -nr[1]],
                      [inertia_roll * pp[i], -ml, -mr]])
        _acc, fl, fr = np.linalg.solve(a, [fy, -weight - mass * zpp[i] * vy[j] ** 2 + fz,
                                           -inertia_roll * ppp[i] * vy[j] ** 2 + mx])
        res["N_left"][j], res["N_right"][j] = fl, fr
        res["N_left_static"][j] = np.linalg.solve(a, [fy, -weight + fz, mx])[1]
    return res
