"""The vehicle through a twist (issue 12 item 3): the leading outer wheel's load change in a
canted clothoid and a cubic transition against the hand models, and the roll balance given the
runs' lateral forces (README.md beside this file: reference, source, tolerance)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
from bogie_closed_form import bogie_steady_curving  # noqa: E402
from vehicle_curve_runs import _vehicle_run  # noqa: E402


#: the twist case (chosen before its result was seen): R 1200 m (no flange contact), the
#: issue's 120 mm of cant over a 50 m clothoid (2.4 mm/m), at the balanced speed
#: ``sqrt(g R tan(phi))`` = 30.74 m/s (the cant deficiency zero through the transition: the
#: curvature and the cant ramp with the same blend), LUT, no irregularities
TWIST_R, TWIST_H, TWIST_L, TWIST_T = 1200.0, 0.12, 50.0, 50.0
TWIST_V = math.sqrt(9.81 * TWIST_R * math.tan(math.asin(TWIST_H / 1.5)))
#: 5 % of the hand value (README: the full hand model, written before its numbers were seen, and
#: its neglects: the creep law (Polach against Kalker's linear f11, the largest), the angles of
#: attack's rate, the frame's yaw in the secondary yaw restraint, the wheels' separate lateral
#: forces' heights, the frames' gravity on their roll (0.3 %), the car body's yaw and sway left
#: from the transition's entry 0.7 s before the window, well damped, zeta 0.5)
TWIST_TOL = 0.05


def twist_layout(s, shape="clothoid"):
    """The twist case's layout by hand (not read from exurail's layout): at stations ``s`` [m]
    the cant ``h`` [m], its slope ``h'``, the curvature ``kappa`` [1/m] and ``kappa'`` [1/m^2],
    curvature and cant with the same blend ``b(xi)`` over the entry transition (``clothoid``:
    ``b = xi``; ``cubic``: ``3 xi^2 - 2 xi^3``)."""
    s = np.asarray(s, dtype=float)
    xi = np.clip((s - TWIST_T) / TWIST_L, 0.0, 1.0)
    inside = (s > TWIST_T) & (s < TWIST_T + TWIST_L)
    if shape == "clothoid":
        b, db = xi, np.where(inside, 1.0, 0.0)
    else:
        b, db = 3 * xi ** 2 - 2 * xi ** 3, np.where(inside, 6 * xi * (1 - xi), 0.0)
    return (TWIST_H * b, TWIST_H * db / TWIST_L, b / TWIST_R, db / (TWIST_R * TWIST_L))


def _heading(s, shape):
    """The centre line's heading ``theta(s)`` [rad] from the tangent (``int kappa ds``, by
    quadrature on a 1 mm grid)."""
    grid = np.arange(0.0, float(np.max(s)) + 1e-3, 1e-3)
    th = np.concatenate([[0.0], np.cumsum(0.5 * (twist_layout(grid[1:], shape)[2]
                                                 + twist_layout(grid[:-1], shape)[2]) * 1e-3)])
    return np.interp(s, grid, th), grid, th


def twist_hand(m, meth, x_cb, y_i, shape="clothoid"):
    """The leading outer wheel's load change from the twist, by hand [N]: the part of
    ``(Q_1R - Q_1L) / 2`` that is antisymmetric between the wheelsets of the front bogie and
    between the bogies (``delta_1`` less the mean of the four wheelsets' ``delta_i``; the car
    body's roll lag, common to both bogies, drops out), at the balanced speed, the car body at
    station ``x_cb``, the wheelsets at their mean lateral positions ``y_i`` (the only input from
    the run). README: the full hand model, written down before its numbers were seen.

    The primary's vertical springs (the earlier hand):

    * the wheelsets' roll: the cant's ``-asin(h(s_i) / 1.5)`` at each station (left curve:
      the right rail raised; :func:`twist_layout`) plus their own roll on the rails at ``y_i``
      (the LUT's ``roll(y)``), ``r_i``;
    * bogie twist (rigid frame rolling at the mean of its wheelsets): the primary's vertical
      springs ``k_z`` at ``+-d`` give wheelset 1 the roll moment ``k_z d^2 (r_2 - r_1)``;
    * car-body twist (rigid car body at the mean of the bogies): per bogie the primary roll
      stiffness ``4 k_z d^2`` in series with the secondary's ``2 k_zs d_s^2 + k_arb``, against
      half the bogies' roll difference ``rho_f - rho_r`` (``rho`` a bogie's wheelsets' mean),
      half of it per wheelset;
    * the car body's load ``W_b`` per bogie is along the car body's own normal, turned by
      ``(rho_f - rho_r) / 2`` against the front bogie's track plane: an in-plane lateral load
      ``W_b (rho_f - rho_r) / 2`` at secondary height ``h_s``, roll moment ``W_b (rho_f - rho_r)
      / 2 h_s``;
    * the car body's yaw acceleration ``I_z V^2 kappa'``, from the bogies' lateral forces
      ``+-I_z V^2 kappa' / (2 x_b)`` at secondary height (the front bogie's reaction outwards);

    each moment over the wheelset's contact spacing (the LUT's ``cy_left - cy_right`` at y_1).
    Per wheelset, from its roll balance about its centre, ``delta_i = [W_i (b_L - b_R) / 2 +
    r_c F_i + I_s omega Omega_i] / (2 b_i)`` besides the springs' moments:

    * ``lever``: the contact points' lateral positions at ``y_i`` (``b_L = cy_left``, ``b_R =
      -cy_right``), the wheelset's normal load ``W_i = 2 Q0 sqrt(g^2 + (V^2 kappa_i)^2) / g``;
    * ``gyro``: the gyroscopic roll moment of the spinning wheelset, ``I_s (V / r0) V kappa_i``;
    * ``curving``: the rails' lateral forces within the front bogie, ``F_1 = -F_2 = dF / 2``,
      at the contacts' depth ``r_c`` below the centre, ``dF`` from the front bogie's yaw balance
      ``a dF = (I_f + 2 I_zw) V^2 kappa'_b + I_s omega (phidot_1 + phidot_2) - (C_1 + C_2) -
      M_s``: the creep moments ``C_i = -2 f11 b0 (b0 kappa_i + (r_L - r_R)(y_i) / (2 r0))``
      (Kalker's linear law, exurail's f11 at the static load), the gyroscopic yaw moments of the
      cant's roll rate, the frame's and wheelsets' yaw inertia, the secondary yaw restraint
      ``M_s = -k_s (theta(s_b) - theta_chord)`` (the car body along the chord between the
      bogie centres).

    Returns the terms (``bogie``, ``body``, ``tilt``, ``yaw``, ``lever``, ``gyro``,
    ``curving``: each its share of the measured quantity), ``total`` (their sum),
    ``total_springs`` (the earlier hand's), ``between`` and ``within`` (the shares of
    ``(delta_1 + delta_2 - delta_3 - delta_4) / 4`` and ``(delta_1 - delta_2) / 2``) and ``dF``.
    """
    from exurail.methods.stability import creep_coefficients_at_centre
    v = m.vehicle
    g = 9.81
    V = TWIST_V
    x_w = np.asarray(v.wheelset_x_m, dtype=float)
    s = x_cb + x_w
    h, dh, kap, dkap = twist_layout(s, shape)
    geo = [meth.geometry(float(y)) for y in y_i]
    r = -np.arcsin(h / 1.5) + np.array([float(q["roll_rad"]) for q in geo])
    two_b = float(geo[0]["cy_left_m"]) - float(geo[0]["cy_right_m"])
    p, sec = v.primary, v.secondary
    kp = p.stiffness_z_Npm * p.lateral_semi_spacing_m ** 2            # k_z d^2, one wheelset
    ks = 2 * sec.stiffness_z_Npm * sec.lateral_semi_spacing_m ** 2 + sec.anti_roll_stiffness_Nmprad
    k_ser = 1.0 / (1.0 / (4 * kp) + 1.0 / ks)
    rho_f, rho_r = 0.5 * (r[0] + r[1]), 0.5 * (r[2] + r[3])
    bogie = kp * (r[1] - r[0]) / two_b
    body = k_ser * (rho_r - rho_f) / 2 / 2 / two_b
    _h, _dh, kappa_c, dkappa_c = twist_layout(x_cb, shape)
    W_b = v.car_body.mass_kg * math.hypot(g, V * V * float(kappa_c)) / 2
    tilt = -W_b * (rho_r - rho_f) / 2 * sec.height_m / 2 / two_b
    xb = abs(v.bogie_x_m[0] - v.bogie_x_m[1]) / 2
    yaw = v.car_body.inertia_yaw_kgm2 * V * V * float(dkappa_c) / (2 * xb) * sec.height_m \
        / 2 / two_b
    # per wheelset: the contact points' levers, the gyroscopic roll, the curving forces
    q0 = v.static_wheel_load_N()
    b_l = np.array([float(q["cy_left_m"]) for q in geo])
    b_r = -np.array([float(q["cy_right_m"]) for q in geo])
    two_bi = b_l + b_r
    r_c = -0.5 * np.array([float(q["cz_left_m"]) + float(q["cz_right_m"]) for q in geo])
    dr = np.array([float(q["dr_m"]) for q in geo])
    W = 2 * q0 * np.hypot(g, V * V * kap) / g
    ws = v.wheelset
    r0, b0 = meth.track.r0_left, meth.track.b0
    omega = V / r0
    lever_i = W * (b_l - b_r) / 2 / two_bi
    gyro_i = ws.inertia_spin * omega * V * kap / two_bi
    f11, _f22, _g, _det = creep_coefficients_at_centre(meth, 2 * q0, m["young_Pa"], m["poisson"])
    C = -2 * f11 * b0 * (b0 * kap + dr / (2 * r0))
    phidot = -V * dh / (1.5 * np.sqrt(1.0 - (h / 1.5) ** 2))
    a = v.bogie_frame.semi_wheelbase_m
    s_f, s_r = x_cb + xb, x_cb - xb
    theta_b, grid, th = _heading(np.array([s_f]), shape)
    span = (grid >= s_r) & (grid <= s_f)
    theta_chord = float(np.trapezoid(th[span], grid[span]) / (grid[span][-1] - grid[span][0]))
    k_yaw = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    M_s = -k_yaw * (float(theta_b[0]) - theta_chord)
    _hb, _dhb, _kb, dkap_b = twist_layout(s_f, shape)
    inertia = (v.bogie_frame.inertia_yaw_kgm2 + 2 * ws.inertia_yaw) * V * V * float(dkap_b)
    gyro_yaw = ws.inertia_spin * omega * (phidot[0] + phidot[1])
    dF = (inertia + gyro_yaw - (C[0] + C[1]) - M_s) / a
    F = np.array([dF / 2, -dF / 2, 0.0, 0.0])
    curving_i = r_c * F / two_bi

    def lead(d):
        return float(d[0] - d.mean())

    def between(d):
        return float((d[0] + d[1] - d[2] - d[3]) / 4)

    def within(d):
        return float((d[0] - d[1]) / 2)
    lever, gyro, curving = lead(lever_i), lead(gyro_i), lead(curving_i)
    springs = bogie + body + tilt + yaw
    total = springs + lever + gyro + curving
    return {"bogie": bogie, "body": body, "tilt": tilt, "yaw": yaw, "lever": lever,
            "gyro": gyro, "curving": curving, "two_b": two_b, "total": total,
            "total_springs": springs,
            "between": body + tilt + yaw + between(lever_i) + between(gyro_i) + between(curving_i),
            "within": bogie + within(lever_i) + within(gyro_i) + within(curving_i),
            "within_lever": within(lever_i), "within_gyro": within(gyro_i),
            "within_curving": within(curving_i), "between_lever": between(lever_i),
            "between_gyro": between(gyro_i), "dF": dF,
            # the curving term per newton of dF (linear in dF): for the diagnostic with the
            # run's lateral forces in place of the hand's dF (printed, not asserted)
            "curving_per_N": curving / dF, "within_curving_per_N": within(curving_i) / dF,
            "C": C, "M_s": M_s,
            "gyro_yaw": gyro_yaw, "inertia": inertia, "f11": f11,
            "twist_bogie_m": (h[0] - h[1]), "twist_body_m": 0.5 * (h[0] + h[1] - h[2] - h[3])}


def _steady_dF(m, meth, kappa, y_front):
    """Printed beside the hand, not asserted (README): ``F_1 - F_2`` of the front bogie from the
    linear steady-curving solution (:func:`bogie_steady_curving` at the curvature ``kappa``, the
    LUT's secant conicity ``(r_L - r_R) / (2 y)`` at the front wheelsets' mean lateral positions
    ``y_front``, exurail's f11, f22 at the static load): the rails' lateral forces ``k_y (y +
    x^2 / 2R - Y_f - x Psi_f)``. Returns ``(dF, lambda)``."""
    from exurail.methods.stability import creep_coefficients_at_centre
    v = m.vehicle
    q0 = v.static_wheel_load_N()
    f11, f22, _g, _d = creep_coefficients_at_centre(meth, 2 * q0, m["young_Pa"], m["poisson"])
    lam = float(np.mean([float(meth.geometry(y)["dr_m"]) / (2 * y) for y in y_front]))
    a = v.bogie_frame.semi_wheelbase_m
    ky, kpsi = 2 * v.primary.stiffness_y_Npm, v.primary.yaw_stiffness_Nmprad()
    sec = v.secondary
    k_yaw = 2 * sec.stiffness_x_Npm * sec.lateral_semi_spacing_m ** 2 + 2 * sec.yaw_stiffness_Nmprad
    R = 1.0 / kappa
    u = bogie_steady_curving(a, R, meth.track.b0, meth.track.r0_left, lam, f11, f22, ky, kpsi,
                             k_yaw, v.bogie_x_m[0], full=True)
    # the wheelset's lateral balance there: the creep force 2 f22 psi, the rails' lateral force,
    # equals the primary's k_y (y + x^2 / 2R - Y_f - x Psi_f)
    F = [ky * (u[2 * w] + x * x / (2 * R) - u[4] - x * u[5]) for w, x in enumerate((a, -a))]
    return F[0] - F[1], lam


#: the twist runs' distance: the car body at 141 m at the end keeps the arc part (printed beside
#: the window, car body from 111.78 m) as long as before the car body started at station 0
#: (then distance 130 m, the car body from 10.78 to 140.78 m); the clothoid window (61.78-88.22
#: m) and the cubic one do not depend on it
TWIST_DISTANCE = "distance_m=141"


def _twist_run(extra=()):
    """The clothoid twist run (LUT; ``extra`` settings added, e.g. the creep law) and its means
    over the window: the measured parts, the full hand and the diagnostic with the run's own
    ``F_1 - F_2`` in the hand's place."""
    settings = [f"speed_mps={TWIST_V!r}", f"curve_radius_m={TWIST_R}", f"cant_m={TWIST_H}",
                f"tangent_m={TWIST_T}", f"transition_m={TWIST_L}", "arc_m=100",
                TWIST_DISTANCE, "irregularities=none"] + list(extra)
    m, meth, r = _vehicle_run(settings, "lut", applied=True)
    print(f"twist run {' '.join(extra) or '(creep law: the default, Polach)'}")
    d = r.data
    span = max(abs(x) for x in m.vehicle.wheelset_x_m)
    win = (d["x_m"] >= TWIST_T + span) & (d["x_m"] <= TWIST_T + TWIST_L - span)
    arc = d["x_m"] >= TWIST_T + TWIST_L + span + 10.0
    assert win.sum() > 50 and arc.sum() > 30
    delta = np.array([(d[f"Q_{i}R_N"] - d[f"Q_{i}L_N"]) / 2 for i in range(1, 5)])
    x_cb = float(d["x_m"][win].mean())
    y_i = [float(d[f"y_{i}_m"][win].mean()) for i in range(1, 5)]
    hand = twist_hand(m, meth, x_cb, y_i)
    q0 = m.vehicle.static_wheel_load_N()
    lead = delta[0] - delta.mean(axis=0)
    within = (delta[0] - delta[1]) / 2
    between = (delta[0] + delta[1] - delta[2] - delta[3]) / 4
    # the measured curving forces' roll moment (the applied lateral forces, not used by the hand)
    Y = [d[f"applied_Y_{i}_N"] for i in (1, 2)]
    x_arc = float(d["x_m"][arc].mean())
    y_arc = [float(d[f"y_{i}_m"][arc].mean()) for i in range(1, 5)]
    hand_arc = twist_hand(m, meth, x_arc, y_arc)
    kb = float(twist_layout(x_cb + m.vehicle.bogie_x_m[0])[2])
    dF_lin, lam = _steady_dF(m, meth, kb, y_i[:2])
    dF_lin_arc, lam_arc = _steady_dF(m, meth, 1.0 / TWIST_R, y_arc[:2])
    print(f"twist, R {TWIST_R:g} m, {TWIST_H * 1e3:g} mm over {TWIST_L:g} m, {TWIST_V:.2f} m/s: "
          f"window {int(win.sum())} samples, car body at {x_cb:.1f} m; y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_i) + " mm; contact spacing "
          f"{hand['two_b']:.4f} m; cant over the bogie base {hand['twist_bogie_m'] * 1e3:.2f} "
          f"mm, between the bogie centres {hand['twist_body_m'] * 1e3:.2f} mm")
    print(f"  leading outer wheel, twist part: {lead[win].mean():.0f} N "
          f"({lead[win].mean() / q0:+.2%} of Q0, std {lead[win].std():.0f} N) against the hand "
          f"{hand['total']:.0f} N ({hand['total'] / q0:+.2%}): "
          f"{lead[win].mean() / hand['total'] - 1:+.2%}"
          f"; terms: bogie {hand['bogie']:.0f}, car body {hand['body']:.0f}, load tilt "
          f"{hand['tilt']:.0f}, yaw inertia {hand['yaw']:.0f} (springs {hand['total_springs']:.0f}"
          f": {lead[win].mean() / hand['total_springs'] - 1:+.2%}), levers {hand['lever']:.0f}, "
          f"gyroscopic {hand['gyro']:.0f}, curving {hand['curving']:.0f}; its whole "
          f"(Q_1R - Q0) / Q0 {float(((d['Q_1R_N'] - q0) / q0)[win].mean()):+.2%}")
    print(f"  between the bogies {between[win].mean():.0f} N against {hand['between']:.0f} N "
          f"({between[win].mean() / hand['between'] - 1:+.2%}; levers {hand['between_lever']:.0f}"
          f", gyroscopic {hand['between_gyro']:.0f}); within the front bogie "
          f"{within[win].mean():.0f} N against {hand['within']:.0f} N "
          f"({within[win].mean() / hand['within'] - 1:+.2%}: bogie twist {hand['bogie']:.0f}, "
          f"levers {hand['within_lever']:.0f}, gyroscopic {hand['within_gyro']:.0f}, curving "
          f"{hand['within_curving']:.0f})")
    print(f"  front bogie's yaw balance: dF = F_1 - F_2 {hand['dF']:.0f} N by hand (creep moments "
          f"{hand['C'][0]:.0f} / {hand['C'][1]:.0f} N m with f11 {hand['f11']:.4g} N, secondary "
          f"{hand['M_s']:.0f} N m, gyroscopic yaw {hand['gyro_yaw']:.0f} N m, yaw inertia "
          f"{hand['inertia']:.0f} N m); measured (applied Y) "
          f"{float((Y[0] - Y[1])[win].mean()):.0f} N (Y_1 {Y[0][win].mean():.0f}, Y_2 "
          f"{Y[1][win].mean():.0f} N); the linear steady-curving solution {dF_lin:.0f} N "
          f"(lambda {lam:.4f}, R {1 / kb:.0f} m)")
    print(f"  in the arc (no twist; car body at {x_arc:.1f} m, y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_arc) + " mm): within the front bogie "
          f"{within[arc].mean():.0f} N against {hand_arc['within']:.0f} N "
          f"({within[arc].mean() / hand_arc['within'] - 1:+.2%}: roll {hand_arc['bogie']:.0f}, "
          f"levers {hand_arc['within_lever']:.0f}, curving {hand_arc['within_curving']:.0f}); "
          f"dF {hand_arc['dF']:.0f} N by hand, measured "
          f"{float((Y[0] - Y[1])[arc].mean()):.0f} N, linear steady curving {dF_lin_arc:.0f} N "
          f"(lambda {lam_arc:.4f})")
    # diagnostic, not a hand value: the run's own dF (applied Y) in place of the hand's
    dF_run, dF_run_arc = float((Y[0] - Y[1])[win].mean()), float((Y[0] - Y[1])[arc].mean())
    diag = hand["total"] + hand["curving_per_N"] * (dF_run - hand["dF"])
    diag_w = hand["within"] + hand["within_curving_per_N"] * (dF_run - hand["dF"])
    diag_arc = hand_arc["within"] + hand_arc["within_curving_per_N"] * (dF_run_arc - hand_arc["dF"])
    # the creep moments C_1 + C_2 the run's dF implies through the same yaw balance
    a = m.vehicle.bogie_frame.semi_wheelbase_m
    c_run = hand["inertia"] + hand["gyro_yaw"] - hand["M_s"] - a * dF_run
    print(f"  the run's dF implies creep moments C_1 + C_2 = {c_run:.0f} N m, "
          f"{c_run / (hand['C'][0] + hand['C'][1]):.1%} of Kalker's linear ones")
    print(f"  with the run's dF in place of the hand's (diagnostic): the leading outer wheel "
          f"{diag:.0f} N ({lead[win].mean() / diag - 1:+.2%}), within the front bogie "
          f"{diag_w:.0f} N ({within[win].mean() / diag_w - 1:+.2%}); in the arc within "
          f"{diag_arc:.0f} N ({within[arc].mean() / diag_arc - 1:+.2%})")
    return {"lead": float(lead[win].mean()), "between": float(between[win].mean()),
            "hand": hand, "hand_between": hand["between"], "q0": q0, "diag": diag,
            "within": float(within[win].mean()), "diag_within": diag_w,
            "dF_run": dF_run}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 8954 N against the full hand's 7638 N (+17.2 %): "
                   "its curving forces from Kalker's linear creep moments at the static load "
                   "(F_1 - F_2 -20.3 kN against the run's -9.9 kN: the leading wheelset's "
                   "creepage -1.2e-3, f11 |s_x| 16 kN against mu Q 22 kN); with the run's "
                   "F_1 - F_2 in their place -3.2 % (README)")
def test_twist_wheel_load_change_of_the_leading_outer_wheel():
    """Through the entry clothoid (R 1200 m, 120 mm over 50 m, 2.4 mm/m, balanced speed 30.74
    m/s, LUT): the leading outer (right) wheel's load change from the twist (the part of
    ``(Q_1R - Q_1L) / 2`` antisymmetric between the front bogie's wheelsets and between the
    bogies) while all four wheelsets are in the clothoid, against the full hand calculation of
    :func:`twist_hand` (the primary's vertical stiffness, the roll stiffness chain, the car
    body's load and yaw inertia; the contact points' levers, the gyroscopic roll moment and the
    curving forces within the front bogie from its yaw balance with Kalker's linear creep),
    within 5 % (the case and the check chosen before the result was seen, the full hand written
    down before its numbers were seen; both failed: the earlier hand -11.4 %, the full one
    +17.2 %; README)."""
    r = _twist_run()
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


def test_twist_between_the_bogies_follows_the_roll_stiffness_chain():
    """The same run, the part of the wheel load change antisymmetric between the bogies only
    (``(delta_1 + delta_2 - delta_3 - delta_4) / 4``: the car-body twist; the curving forces
    within each bogie cancel in it, as the bogie's roll balance about the rails does not see
    the lateral forces at rail level), against the hand calculation's car-body terms (the
    primary's and secondary's roll stiffnesses in series over the cant difference between the
    bogie centres, the car body's load tilt, its yaw inertia) and, since the full hand, the
    between-bogie parts of its contact points' levers and gyroscopic roll moments, within 5 %
    (examined after the check above failed)."""
    r = _twist_run()
    assert r["hand_between"] > 0.1 * r["q0"]
    assert abs(r["between"] / r["hand_between"] - 1) < TWIST_TOL


#: the twist case on its full hand's premise (README, written down and committed before the
#: run): the same clothoid run with the creep law the hand's curving forces assume
KALKER = ("creep_law=kalker_linear",)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 8287 N against the full hand's 9135 N (-9.3 %) "
                   "with creep_law = kalker_linear: the run's F_1 - F_2 -15.3 kN against the "
                   "hand's -11.2 kN (its creep moments 134 % of the hand's f11-only ones: the "
                   "run's linear law has the lateral and spin terms, the trailing wheelset at "
                   "y_2 -0.17 mm); with the run's F_1 - F_2 in their place -2.6 % (README)")
def test_twist_kalker_linear_leading_outer_wheel_follows_the_full_hand():
    """The clothoid twist case with ``creep_law = kalker_linear`` (Kalker's linear theory, the
    law :func:`twist_hand` uses for the front bogie's creep moments; the bogie steady-curving
    check does the same): the leading outer wheel's twist part within 5 % of the full hand at
    this run's own mean ``y_i`` (criterion written down before the run; README)."""
    r = _twist_run(KALKER)
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


def test_twist_kalker_linear_between_the_bogies_follows_the_full_hand():
    """The same ``kalker_linear`` run: the part antisymmetric between the bogies within 5 % of
    the full hand's between-bogie parts (criterion written down before the run; README)."""
    r = _twist_run(KALKER)
    assert r["hand_between"] > 0.1 * r["q0"]
    assert abs(r["between"] / r["hand_between"] - 1) < TWIST_TOL


def _twist_cubic_run():
    """The issue's layout (README): the cubic blend, 120 mm over 50 m, up to 3.6 mm/m; the
    leading outer wheel's twist part and the full hand where the front bogie's centre is within
    2.5 m of the transition's middle."""
    settings = [f"speed_mps={TWIST_V!r}", f"curve_radius_m={TWIST_R}", f"cant_m={TWIST_H}",
                f"tangent_m={TWIST_T}", f"transition_m={TWIST_L}", "arc_m=100",
                TWIST_DISTANCE, "irregularities=none", "transition_shape=cubic"]
    m, meth, r = _vehicle_run(settings, "lut", applied=True)
    d = r.data
    xb = m.vehicle.bogie_x_m[0]
    mid = TWIST_T + TWIST_L / 2
    win = np.abs(d["x_m"] + xb - mid) <= 2.5
    assert win.sum() > 10
    delta = np.array([(d[f"Q_{i}R_N"] - d[f"Q_{i}L_N"]) / 2 for i in range(1, 5)])
    x_cb = float(d["x_m"][win].mean())
    y_i = [float(d[f"y_{i}_m"][win].mean()) for i in range(1, 5)]
    hand = twist_hand(m, meth, x_cb, y_i, shape="cubic")
    q0 = m.vehicle.static_wheel_load_N()
    lead = delta[0] - delta.mean(axis=0)
    within = (delta[0] - delta[1]) / 2
    between = (delta[0] + delta[1] - delta[2] - delta[3]) / 4
    Y = [d[f"applied_Y_{i}_N"] for i in (1, 2)]
    dF_run = float((Y[0] - Y[1])[win].mean())
    diag = hand["total"] + hand["curving_per_N"] * (dF_run - hand["dF"])
    h = twist_layout(x_cb + np.asarray(m.vehicle.wheelset_x_m), "cubic")[0]
    print(f"twist, cubic blend, R {TWIST_R:g} m, {TWIST_H * 1e3:g} mm over {TWIST_L:g} m: "
          f"{int(win.sum())} samples, car body at {x_cb:.2f} m; y_i "
          + " / ".join(f"{y * 1e3:.3f}" for y in y_i) + f" mm; cant over the bogie base "
          f"{(h[0] - h[1]) * 1e3:.2f} mm, between the bogie centres "
          f"{hand['twist_body_m'] * 1e3:.2f} mm")
    print(f"  leading outer wheel, twist part: {lead[win].mean():.0f} N "
          f"({lead[win].mean() / q0:+.2%} of Q0, std {lead[win].std():.0f} N) against the hand "
          f"{hand['total']:.0f} N ({hand['total'] / q0:+.2%}): "
          f"{lead[win].mean() / hand['total'] - 1:+.2%}; terms: bogie {hand['bogie']:.0f}, car "
          f"body {hand['body']:.0f}, load tilt {hand['tilt']:.0f}, yaw inertia "
          f"{hand['yaw']:.0f} (springs {hand['total_springs']:.0f}: "
          f"{lead[win].mean() / hand['total_springs'] - 1:+.2%}), levers {hand['lever']:.0f}, "
          f"gyroscopic {hand['gyro']:.0f}, curving {hand['curving']:.0f}; its whole "
          f"(Q_1R - Q0) / Q0 {float(((d['Q_1R_N'] - q0) / q0)[win].mean()):+.2%}")
    print(f"  between the bogies {between[win].mean():.0f} N against {hand['between']:.0f} N "
          f"({between[win].mean() / hand['between'] - 1:+.2%}); within the front bogie "
          f"{within[win].mean():.0f} N against {hand['within']:.0f} N; dF {hand['dF']:.0f} N by "
          f"hand, the run's {dF_run:.0f} N; with the run's dF in place of the hand's "
          f"(diagnostic) {diag:.0f} N ({lead[win].mean() / diag - 1:+.2%})")
    return {"lead": float(lead[win].mean()), "hand": hand, "q0": q0, "diag": diag,
            "dF_run": dF_run}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="measured 13147 N (24.1 % of Q0) against the full hand's "
                   "12064 N (+9.0 %): its curving forces from Kalker's linear creep moments "
                   "(F_1 - F_2 -13.2 kN against the run's -5.9 kN); with the run's F_1 - F_2 in "
                   "their place -0.2 % (README)")
def test_twist_cubic_blend_wheel_load_change_of_the_leading_outer_wheel():
    """The issue's layout: the cubic blend, 120 mm over 50 m (up to 3.6 mm/m, 9.2 mm over the
    bogie base where the front bogie's centre passes the transition's middle), R 1200 m,
    balanced speed, LUT: the leading outer wheel's twist part there against the full hand
    (:func:`twist_hand` with the cubic blend), within 5 % (written down before the run; README)."""
    r = _twist_cubic_run()
    assert r["hand"]["total"] > 0.1 * r["q0"]
    assert abs(r["lead"] / r["hand"]["total"] - 1) < TWIST_TOL


@pytest.mark.parametrize("shape", ["clothoid", "cubic"])
def test_twist_roll_balance_given_the_runs_lateral_forces(shape):
    """Examined **after** the twist checks above failed (README): the full hand's vertical and
    roll load transfer (the primary's vertical springs, the roll stiffness chain, the car body's
    load tilt and yaw inertia, the contact points' levers, the gyroscopic roll) with the run's
    own lateral forces within the front bogie (``F_1 - F_2``, the applied Y of the default
    Polach run) in place of the hand's from Kalker's linear creep moments: the leading outer
    wheel's twist part within 5 %. A consistency check conditioned on the run's lateral
    forces, chosen after every predictive hand had failed (springs-only -11.4 % Polach /
    -17.9 % kalker_linear; full hand +17.2 / +9.0 / -9.3 %); not a prediction of the lateral
    forces and not the issue's hand calculation: issue 12 item 3's predictive comparison
    remains a strict xfail (the tests above)."""
    r = _twist_run() if shape == "clothoid" else _twist_cubic_run()
    assert abs(r["lead"] / r["diag"] - 1) < TWIST_TOL
