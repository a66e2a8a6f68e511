"""Helpers of the kernel-status tests (test_joint_iteration_status, test_friction_inadmissible):
the states of the sweep's stops at 20 m/s (new S1002, multiplier normal forces) and an
evaluation of the joint normal/creep equations that does not go through the kernel's solver.

``tests/data/joint_normal_creep_states.json`` holds, per case, the arguments of
``contact_kernel_geo`` at the converged state where the run stopped before the continuation
(`exurail sweep --speeds 20 --scales 0.5 1 2 --distance 60`, commit a601d46; captured in the
pre-step): the geometry vector of (y', ga), the rates, the load the z/roll constraint carried
(minus its multipliers), the last step's creep forces per unit normal force, and the stop
message of then. For expfit only the first 32 entries of its parameter vector are kept: the
kernel reads entries 19 and 20 (the constant longitudinal curvatures) and no others.
"""

import json
import math
from pathlib import Path

import numpy as np

from exurail.methods import contact_forces as cf
from exurail.methods.constrained import longitudinal_curvature

DATA = Path(__file__).parent / "data" / "joint_normal_creep_states.json"


def load_states():
    return json.loads(DATA.read_text())


def kernel_args(s):
    """The arguments of ``contact_kernel_geo`` (without ``out``) of one stored state."""
    return (cf.MULTIPLIER, s["kind"], np.array(s["params"]), np.array(s["material"]),
            s["vy_rel"], s["vga"], s["vy"], s["yaw"], s["yaw_rate"], s["spin_rate"], s["speed"],
            s["load_z"], s["load_mx"], np.array(s["prev"]), np.array(s["geo"]))


class Balance:
    """The joint equations of one state, written out from the per-contact ``creep_force``:
    ``residual(N_L, N_R)`` = the contact forces' vertical force and roll moment (about the
    centre of mass) minus the load; no creep force at ``N <= 0``."""

    def __init__(self, s):
        g = np.array(s["geo"])
        kind, params, self.mat = s["kind"], np.array(s["params"]), np.array(s["material"])
        self.load = np.array([s["load_z"], s["load_mx"]])
        vy_rel, vga, yaw = s["vy_rel"], s["vga"], s["yaw"]
        roll = g[0]
        roll_rate = g[2] * vy_rel + g[4] * vga
        z_rate = g[3] * vy_rel + g[5] * vga
        cps, sps = math.cos(yaw), math.sin(yaw)
        wx, wy, wz = cf.angular_velocity(yaw, roll, s["spin_rate"], roll_rate, s["yaw_rate"])
        self.speed = s["speed"]
        self.sides = []
        for side, (ir, idl, iky, iuy, iuz, sgn) in enumerate(((6, 7, 10, 8, 9, 1.0),
                                                              (11, 12, 15, 13, 14, -1.0))):
            d = g[idl]
            u = (-g[iuy] * sps, g[iuy] * cps, g[iuz])
            n = (0.0, -sgn * math.sin(d), math.cos(d))
            cx = longitudinal_curvature(kind, params, d, g[ir], side)
            self.sides.append((cx, g[iky], u, n, s["vy"], z_rate, wx, wy, wz))
        self.delta = (g[7], g[12])

    def contact(self, side, nf):
        """(vertical force, roll moment) of one wheel's contact forces [N, N m] and its creep
        force's (fx, fy) [N]."""
        cx, ky, u, n, vy, vz, wx, wy, wz = self.sides[side]
        if nf <= 0.0:
            fz, fy_t = nf * n[2], nf * n[1]
            return fz, u[1] * fz - u[2] * fy_t, 0.0, 0.0
        r = cf.creep_force(nf, cx, ky, u[0], u[1], u[2], n[0], n[1], n[2], vy, vz, wx, wy, wz,
                           self.speed, self.mat)
        fy_t, fz = r[8], r[9]
        return fz, u[1] * fz - u[2] * fy_t, r[0], r[1]

    def residual(self, nl, nr):
        zl, ml, *_ = self.contact(0, nl)
        zr, mr, *_ = self.contact(1, nr)
        return np.array([zl + zr, ml + mr]) - self.load

    def min_admissible_residual(self, n_max_factor=4.0, grid=161):
        """The smallest residual norm over 0 <= N_L, N_R <= n_max_factor * load_z [N]
        (moment over 0.75 m): a grid, then a bounded local minimisation from its best points."""
        from scipy.optimize import minimize
        top = n_max_factor * abs(self.load[0])
        ns = np.linspace(0.0, top, grid)

        def f(x):
            r = self.residual(max(x[0], 0.0), max(x[1], 0.0))
            return math.hypot(r[0], r[1] / 0.75)
        vals = np.array([[f((a, b)) for b in ns] for a in ns])
        best = np.argsort(vals, axis=None)[:6]
        out = float(vals.min())
        for k in best:
            i, j = np.unravel_index(k, vals.shape)
            m = minimize(f, (ns[i], ns[j]), method="L-BFGS-B", bounds=[(0.0, top), (0.0, top)])
            out = min(out, float(m.fun))
        return out
