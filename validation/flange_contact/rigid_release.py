"""The consistent rigid solution of a wheelset released on its flange, computed independently of
exurail's contact element: a frictionless rigid wheelset whose height z and roll phi follow the
rigid contact geometry, z = Z(y'), phi = P(y') (exurail's offline contact search at ga = 0,
sampled every 5 um and interpolated by cubic splines), has one degree of freedom y'. Lagrange's
equation with T = m (y_t^2 + z_t^2) / 2 + I_x phi_t^2 / 2 and V = m g z gives

    M(y) y_tt + (m Z' Z'' + I_x P' P'') y_t^2 + m g Z' = 0,   M = m (1 + Z'^2) + I_x P'^2,

and the normal forces follow from the vertical and roll balance with the inertia of the
prescribed motion, m z_tt + m g = sum N_s n_s,z and I_x phi_tt = sum N_s (u_s x n_s)_x
(MODEL.md §12). Released from rest, the first instant reproduces MODEL.md's figures (flange
0.78 / 3.92 / 5.26 / 6.25 kN, other wheel 8.94 / 8.01 / 7.66 / 7.41 kN at y' = 6.4 / 7.0 / 7.5
/ 8.0 mm); integrated on, it tells where the flange unloads (N_flange < 0: a rigid wheelset
leaves its flange while it slides down, because the roll demanded by the geometry, P'' y_t^2,
grows faster than the flange can drive it)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline

from exurail.geometry.contact_search import contact_search


def rigid_release(track, y0, t_end=0.1, mass=1813.0, inertia_roll=1120.0, gravity=9.81,
                  y_min=5.0e-3):
    """Trajectory ``t, y, N_left, N_right`` [s, m, N, N] of the frictionless rigid wheelset
    released at rest at ``y0`` [m] (left flange), until ``t_end`` or ``y' < y_min``."""
    y = np.arange(y_min - 0.3e-3, y0 + 0.5e-3, 5e-6)
    c = contact_search(track, y, 0.0)
    Z = make_interp_spline(y, c["z_m"], k=3)
    P = make_interp_spline(y, c["roll_rad"], k=3)
    dZ, dP = Z.derivative(), P.derivative()
    ddZ, ddP = dZ.derivative(), dP.derivative()
    m, inertia, weight = mass, inertia_roll, mass * gravity

    def accel(yy, v):
        zp, pp = dZ(yy), dP(yy)
        mm = m * (1 + zp * zp) + inertia * pp * pp
        return -((m * zp * ddZ(yy) + inertia * pp * ddP(yy)) * v * v + weight * zp) / mm

    def rhs(_t, s):
        return [s[1], accel(s[0], s[1])]

    stop = lambda _t, s: s[0] - y_min  # noqa: E731
    stop.terminal = True
    sol = solve_ivp(rhs, (0.0, t_end), [y0, 0.0], max_step=2e-4, rtol=1e-10, atol=1e-13,
                    events=stop)
    nl, nr = [], []
    for yy, v in sol.y.T:
        a = accel(yy, v)
        zdd = dZ(yy) * a + ddZ(yy) * v * v
        pdd = dP(yy) * a + ddP(yy) * v * v
        i = int(np.argmin(np.abs(y - yy)))
        dl, dr = c["delta_left_rad"][i], c["delta_right_rad"][i]
        uly, ulz = c["cy_left_m"][i], c["cz_left_m"][i]
        ury, urz = c["cy_right_m"][i], c["cz_right_m"][i]
        nly, nlz, nry, nrz = -np.sin(dl), np.cos(dl), np.sin(dr), np.cos(dr)
        a_mat = np.array([[nlz, nrz], [uly * nlz - ulz * nly, ury * nrz - urz * nry]])
        f = np.linalg.solve(a_mat, [m * zdd + weight, inertia * pdd])
        nl.append(f[0])
        nr.append(f[1])
    return sol.t, sol.y[0], np.array(nl), np.array(nr)
