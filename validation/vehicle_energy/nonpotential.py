"""Where the reference's energy drift on new wheels comes from: the work of the non-potential
part of its elastic contact force along the simulated trajectory (README, "The reference on new
wheels is not conservative").

The contact energy the bookkeeping holds (``energy.VehicleEnergy.contact_energy``) is, per
wheelset, ``V(y, z, roll) = sum over sides, contacts j and shares t of w_t 2/5 K_t d_t^(5/2)``
with ``d_t = cos(delta) (pen - level_t)``. The elastic generalised force the kernel applies,
``F`` (y, z, roll), is that of the frozen parameters: along the normal at the deepest point,
``sum_t w_t K_t d_t^(3/2)``. Its non-potential part is ``F_np = F + grad V`` (``grad V`` by central
differences of the same search) and, by the equations of motion, ``dE/dt = F_np . q_dot`` plus
the yaw and spin moments' power (``W_moments``) plus the integrator's error. Splitting ``grad V``
by freezing the search's outputs at the current state, one group after the other, gives each
group's share of ``F_np``:

* ``K``: the Hertz constants ``K_t`` (the hypothesis: ``-2/5 w_t d_t^(5/2) grad K_t``);
* ``cos``: ``cos(delta)`` of the contact angle at the moving point;
* ``w``: the shares' weights ``w_t = a/(a+b)``;
* ``level``: the levels (the barriers' penetration) the shares count from;
* ``rest``: the force against the gradient of ``pen`` alone with all of the above frozen (the
  sampled search's normal against the gap's gradient).

``python nonpotential.py [duration] [profile]`` prints the balance (README, "The reference on new
wheels": 1 s 1.90 J against a residual of 0.073 J, 10 s 3.22 J against 0.144 J).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from numba import njit

import exudyn as exu

sys.path.insert(0, str(Path(__file__).resolve().parent))
import energy as E  # noqa: E402

from exurail.mbs.wheelset import _ref_generalized  # noqa: E402
from exurail.methods.reference import MAX_CONTACTS, N_COL, N_TERMS, reference_search  # noqa: E402
from exurail.mechanics.hertz import stiffness_kernel  # noqa: E402

OV = exu.OutputVariableType
#: groups frozen one after the other (index of the first frozen group: 0 none ... 4 all)
GROUPS = ("K", "cos", "w", "level", "rest")
SPLIT = GROUPS + ("unsplit",)
H = 1e-7


@njit(cache=True)
def _energy(wheel, nwheel, rail, nrail, sp, young, nu, y, z, roll, frozen, nfrozen, fix):
    """Contact energy of one wheelset at (y, z, roll) [J]; with ``nfrozen`` > 0 the first
    ``nfrozen`` groups (K, cos, w, level) are taken from ``fix`` (filled when nfrozen == 0).
    Returns (V, matched): matched False when the contact/share structure differs from fix."""
    found = np.zeros((2, MAX_CONTACTS, N_COL))
    ncont = np.zeros(2, dtype=np.int64)
    reference_search(wheel, nwheel, rail, nrail, sp, y, 0.0, z, roll, found, ncont)
    v = 0.0
    matched = True
    for side in range(2):
        if nfrozen > 0 and ncont[side] != frozen[side]:
            matched = False
        if nfrozen == 0:
            frozen[side] = ncont[side]
        for j in range(ncont[side]):
            r = found[side, j]
            cd = 1.0 / math.sqrt(1.0 + r[4] * r[4])
            cx = cd / r[7]
            local = r[5] + r[6]
            for t in range(N_TERMS):
                w = r[11 + 3 * t]
                pen_t = r[12 + 3 * t]          # vertical penetration above the share's level
                lev = r[1] - pen_t
                if w <= 0.0:
                    if nfrozen > 0 and fix[side, j, t, 0] > 0.0:
                        matched = False
                    continue
                ky = max(local, r[13 + 3 * t])
                kh, _mx, _my, ok = stiffness_kernel(cx, ky, young, nu)
                if nfrozen == 0:
                    fix[side, j, t, 0] = kh
                    fix[side, j, t, 1] = cd
                    fix[side, j, t, 2] = w
                    fix[side, j, t, 3] = lev
                elif fix[side, j, t, 0] <= 0.0:
                    matched = False
                else:
                    if nfrozen >= 1:
                        kh = fix[side, j, t, 0]
                    if nfrozen >= 2:
                        cd = fix[side, j, t, 1]
                    if nfrozen >= 3:
                        w = fix[side, j, t, 2]
                    if nfrozen >= 4:
                        lev = fix[side, j, t, 3]
                d = (r[1] - lev) * cd
                if d > 0.0:
                    v += 0.4 * w * kh * d ** 2.5
            if nfrozen == 0:
                for t in range(N_TERMS):
                    if r[11 + 3 * t] <= 0.0:
                        fix[side, j, t, 0] = 0.0
    return v, matched


class NonPotential:
    """Power of the non-potential part of every reference wheelset's elastic force, by group."""

    def __init__(self, mbs, veh):
        self.mbs, self.veh = mbs, veh
        self.fix = np.zeros((2, MAX_CONTACTS, N_TERMS, 4))
        self.frozen = np.zeros(2, dtype=np.int64)
        self.mismatch = 0
        self.evaluations = 0

    def grad(self, c, y, z, roll, nfrozen):
        """Central-difference gradient of the energy with the first ``nfrozen`` groups frozen;
        ``None`` when the contact/share structure at a perturbed state is not that of the
        current one (then the evaluation is not split into groups)."""
        wheel, nwheel, rail, nrail, sp, _alpha = c._kargs
        young, nu = float(c.material[0]), float(c.material[1])
        g = np.zeros(3)
        x0 = np.array([y, z, roll])
        for i in range(3):
            vals = []
            for s in (1.0, -1.0):
                x = x0.copy()
                x[i] += s * H
                v, ok = _energy(wheel, nwheel, rail, nrail, sp, young, nu, x[0], x[1], x[2],
                                self.frozen, nfrozen, self.fix)
                if not ok:
                    return None
                vals.append(v)
            g[i] = (vals[0] - vals[1]) / (2 * H)
        return g

    def __call__(self):
        """Powers [W]: ``total`` (F + grad V) . q_dot and each group's part."""
        out = {k: 0.0 for k in ("total",) + GROUPS + ("unsplit",)}
        for c in self.veh.wheelsets:
            q = np.array(self.mbs.GetNodeOutput(c.node, OV.Coordinates), dtype=float)
            qt = np.array(self.mbs.GetNodeOutput(c.node, OV.Coordinates_t), dtype=float)
            qa = q.copy()
            qa[0] += c.x_ref
            res = np.zeros(6)
            out_k = np.zeros_like(c._out)
            extra = np.zeros_like(c.extra)
            _ref_generalized(*c._kargs, c.material, *c._irr, *c._vert, c.z_ref, qa, qt, out_k,
                             extra, res)
            y, z, roll = qa[1], c.z_ref + qa[2], qa[3]
            wheel, nwheel, rail, nrail, sp, _alpha = c._kargs
            young, nu = float(c.material[0]), float(c.material[1])
            grads = [self.grad(c, y, z, roll, 0)]
            # the frozen values at the current state (the unfrozen gradient overwrote them)
            _energy(wheel, nwheel, rail, nrail, sp, young, nu, y, z, roll, self.frozen, 0,
                    self.fix)
            grads += [self.grad(c, y, z, roll, k) for k in range(1, 5)]
            self.evaluations += 1
            v3 = qt[1:4]
            f = res[1:4]
            out["total"] += float((f + grads[0]) @ v3)
            if any(g is None for g in grads):
                # a structure change within +-H: not split (its power kept whole)
                self.mismatch += 1
                out["unsplit"] += float((f + grads[0]) @ v3)
                continue
            for k, name in enumerate(GROUPS[:-1]):
                out[name] += float((grads[k] - grads[k + 1]) @ v3)
            out["rest"] += float((f + grads[4]) @ v3)
        return out


def balance(r):
    """The energy error and what the non-potential work explains of it [J]."""
    e = r["E"]["total"] - r["E"]["total"][0]
    w = r["W"]
    resid = e - w["total"] - r["W_moments"]
    return {"max|dE|": float(np.max(np.abs(e))), "dE_end": float(e[-1]),
            "max|W_np|": float(np.max(np.abs(w["total"]))), "W_np_end": float(w["total"][-1]),
            "max|W_moments|": float(np.max(np.abs(r["W_moments"]))),
            "max|dE - W_np - W_mom|": float(np.max(np.abs(resid))),
            **{f"W_{k}_end": float(w[k][-1]) for k in SPLIT},
            **{f"max|W_{k}|": float(np.max(np.abs(w[k]))) for k in SPLIT}}


if __name__ == "__main__":
    dur = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    prof = sys.argv[2] if len(sys.argv) > 2 else "new"
    r = E.energy_run("reference", prof, duration=dur, powers=NonPotential)
    d_e, e_move = E.drift(r)
    print(f"{prof}/reference {dur} s: {r['status']}, wall {r['wall_s']:.0f} s, E_move "
          f"{e_move:.2f} J, max |E - E0| {d_e:.4f} J = {100 * d_e / e_move:.2f} %")
    for k, v in balance(r).items():
        print(f"  {k:24s} {v:+.4f} J")
    print("  evaluations not split (structure change within +-H):", r["powers_obj"].mismatch,
          "of", r["powers_obj"].evaluations)
