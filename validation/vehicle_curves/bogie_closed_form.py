"""The linear steady-curving solution of a two-axle bogie (MODEL.md §19's model, built here as
the hand model of check_bogie_curving.py and check_vehicle_twist.py): creep forces linear
(Kalker) or by Polach at small creepage, and the closed form of the elastic bogie without the
car body's yaw restraint. Not a test file."""

from __future__ import annotations


import numpy as np


def bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb, full=False):
    """The linear steady-curving solution of one two-axle bogie (built here, MODEL.md §19's
    model with the car body's secondary yaw restraint ``ks``): wheelsets at ``+-a`` (leading
    +a) on the primary ``ky`` (lateral) and ``kpsi`` (yaw) per wheelset to a free frame, which
    ``ks`` restrains in yaw to the car body (straight, heading ``-xb / R`` relative to the bogie
    centre's tangent, ``xb`` the bogie's station from the car body's centre). Linear creep
    (``2 f22 psi`` laterally, ``-2 f11 b0 (b0 / R + lambda y / r0)`` in yaw; no spin, no
    gravitational stiffness), balanced cant (no net lateral load), the secondary's lateral
    springs unloaded (both bogies alike). Unknowns: each wheelset's lateral position y and
    angle of attack psi relative to the local centre line and tangent, the frame's lateral
    position and yaw relative to the bogie centre's. Returns ``(y_lead, psi_lead, y_trail,
    psi_trail)`` (with ``full`` the whole solution, the frame's ``Y_f, Psi_f`` appended). ``f11``,
    ``f22`` either one value or a pair (leading, trailing wheelset)."""
    A = np.zeros((6, 6))
    rhs = np.zeros(6)
    yf, pf = 4, 5
    f11s, f22s = np.broadcast_to(f11, 2), np.broadcast_to(f22, 2)
    for w, x in enumerate((a, -a)):
        f11, f22 = float(f11s[w]), float(f22s[w])
        iy, ip = 2 * w, 2 * w + 1
        # lateral: 2 f22 psi - ky (y + x^2/2R - Yf - x Psi_f) = 0
        A[iy, ip] += 2 * f22
        A[iy, iy] += -ky
        A[iy, yf] += ky
        A[iy, pf] += ky * x
        rhs[iy] += ky * x * x / (2 * R)
        # yaw: -2 f11 b0 (b0/R + lam y / r0) - kpsi (psi + x/R - Psi_f) = 0
        A[ip, iy] += -2 * f11 * b0 * lam / r0
        A[ip, ip] += -kpsi
        A[ip, pf] += kpsi
        rhs[ip] += 2 * f11 * b0 * b0 / R + kpsi * x / R
        # frame lateral: sum ky (y + x^2/2R - Yf - x Psi_f) = 0
        A[4, iy] += ky
        A[4, yf] += -ky
        A[4, pf] += -ky * x
        rhs[4] += -ky * x * x / (2 * R)
        # frame yaw: sum [kpsi (psi + x/R - Psi_f) + x ky (y + x^2/2R - Yf - x Psi_f)]
        A[5, ip] += kpsi
        A[5, pf] += -kpsi - ky * x * x
        A[5, iy] += x * ky
        A[5, yf] += -x * ky
        rhs[5] += -kpsi * x / R - x * ky * x * x / (2 * R)
    # ... - ks (Psi_f + xb / R) = 0
    A[5, pf] += -ks
    rhs[5] += ks * xb / R
    u = np.linalg.solve(A, rhs)
    if full:
        return u
    return u[0], u[1], u[2], u[3]


def polach_bogie_steady_curving(a, R, b0, r0, lam, f11, f22, ky, kpsi, ks, xb):
    """:func:`bogie_steady_curving` with the small-creepage limit of Polach's model
    (``exurail.mechanics.polach``) instead of Kalker's linear theory: for combined creepage
    Polach's force is ``G a b c_jj`` times the creepage in **both** directions, with
    ``c_jj = sqrt((c11 s_x / s)^2 + (c22 s_y / s)^2)``, so each wheelset's longitudinal and
    lateral coefficient is ``sqrt((f11 s_x)^2 + (f22 s_y)^2) / s`` for its own creepages
    (``s_x = b0 / R + lambda y / r0``, ``s_y = psi``; the same on both wheels). Solved by
    fixed-point passes on the two wheelsets' coefficients (to 1e-12). Returns
    ``((y_lead, psi_lead, y_trail, psi_trail), (f_lead, f_trail))``."""
    f = np.array([f11, f11], dtype=float), np.array([f22, f22], dtype=float)
    for _ in range(500):
        u = bogie_steady_curving(a, R, b0, r0, lam, f[0], f[1], ky, kpsi, ks, xb)
        sx = np.array([b0 / R + lam * u[0] / r0, b0 / R + lam * u[2] / r0])
        sy = np.array([u[1], u[3]])
        c = np.hypot(f11 * sx, f22 * sy) / np.hypot(sx, sy)
        done = np.allclose(c, f[0], rtol=1e-12, atol=0.0) and np.allclose(c, f[1], rtol=1e-12,
                                                                           atol=0.0)
        f = c, c.copy()
        if done:
            return u, tuple(c)
    raise AssertionError("the fixed-point passes on Polach's coefficients did not converge")


def elastic_bogie_closed_form(a, R, b0, r0, lam, f11, f22, ky, kpsi):
    """MODEL.md §19: the angles of attack and lateral positions of a bogie with an elastic
    primary and a free frame, ``(y_lead, alpha_lead, y_trail, alpha_trail)``."""
    alpha = -(a / R) / (1 + (4 * b0 * lam * f11 * f22 / r0) * (a * a * ky + kpsi)
                        / (kpsi ** 2 * ky))
    den = R * b0 * f11 * lam * (4 * a * a * b0 * f11 * f22 * ky * lam
                                + 4 * b0 * f11 * f22 * kpsi * lam + kpsi ** 2 * ky * r0)

    def y(s):
        return -r0 * (s * 2 * a ** 3 * b0 * f11 * f22 * kpsi * ky * lam
                      + 4 * a * a * b0 ** 3 * f11 ** 2 * f22 * ky * lam
                      + a * a * f22 * kpsi ** 2 * ky * r0 + s * 2 * a * b0 * f11 * f22 * kpsi ** 2 * lam
                      + 4 * b0 ** 3 * f11 ** 2 * f22 * kpsi * lam + b0 ** 2 * f11 * kpsi ** 2 * ky * r0
                      ) / den
    return y(1.0), alpha, y(-1.0), -alpha
