"""The Manchester vehicle's total mechanical energy, evaluated from its Exudyn state, and a
frictionless, undamped energy run (validation/vehicle_energy; criteria in README.md).

Energy of the state (every term from the system's own items, none from the contact outputs):

* kinetic: per rigid body ``1/2 m v.v + 1/2 w.J w`` (``v`` the centre of mass's velocity,
  ``w`` the body-frame angular velocity: the wheelsets' spin included);
* gravity: ``m g z`` of every body (the loads' own vectors);
* suspension: every Cartesian spring-damper ``1/2 sum k_j (u_j - offset_j)^2`` (Exudyn's
  ``Displacement`` output is ``u - offset``: the static preloads are in the offsets), the
  rotational connectors ``1/2 sum K_jj theta_j^2`` (relative angles, Exudyn's ``Rotation``
  output), the lateral bump stops the integral of their force table (integrated from the table
  itself, not from the ramps the connector evaluates);
* contact (the reference only): per contact point the Hertz energy ``2/5 K_H d^(5/2)`` of its
  normal approach ``d``, from the same online search and Hertz constant as the contact kernel.

The constraint methods' contact stores no energy: it is rigid (z and roll on the contact
geometry), and frictionless its constraint reactions do no work (README: why the constraints
are workless here). It is not force-free: every contact element (the constraint methods' and
the reference's) applies yaw and spin moments of its normal forces about the wheelset's axes
(a yawed wheelset's contact points move along x while the normals stay in the track's y-z
plane). They have no potential and are not in the energy above; ``energy_run`` integrates
their work (``W_moments``, at most 0.015-0.34 J over 10 s, up to half of the 1 % budget of
0.65 J: README, "Spin") and :func:`corrected` is the balance with it. The check holds
``E(t) - E(0)`` alone, that work left out of the balance.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

import exudyn as exu

from exurail.mbs.contact import pre_step_hooks
from exurail.mbs.simulate import _warm_up
from exurail.mbs.vehicle import create_vehicle, vehicle_start
from exurail.mbs.wheelset import simulation_settings, state_time
from exurail.methods.reference import MAX_CONTACTS, N_COL, contact_normal, reference_search
from exurail.methods.registry import spec_of
from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_run import vehicle_irregularities

MODEL = Path(__file__).resolve().parents[2] / "models" / "manchester_vehicle"

OV = exu.OutputVariableType

#: the disturbance (README): displacements of the initial state from the static equilibrium,
#: applied after the suspension is built at the design position, so that they stretch it.
#: Car body: lateral, vertical [m], roll [rad]; each bogie frame: lateral [m], yaw [rad]
#: (front frame +, rear frame -)
CAR_BODY_DISTURBANCE = {"y": 0.0, "z": -0.005, "roll": 0.001}
FRAME_DISTURBANCE = {"y": 0.0005, "yaw": 0.0005}


def bump_stop_energy(bump, u):
    """The bump stop's elastic energy at lateral displacement ``u``: the integral of its force
    table from 0 to ``|u|`` (exact: the table is piecewise linear; beyond its last point the
    last slope continues, as :meth:`BumpStop.force`) [J]."""
    a = abs(float(u))
    d = [0.0] + list(bump.displacement_m)
    f = [0.0] + list(bump.force_N)
    e = 0.0
    for i in range(1, len(d)):
        if a <= d[i - 1]:
            return e
        hi = min(a, d[i])
        fh = f[i - 1] + (f[i] - f[i - 1]) * (hi - d[i - 1]) / (d[i] - d[i - 1])
        e += 0.5 * (f[i - 1] + fh) * (hi - d[i - 1])
    if a > d[-1]:
        s = bump.end_stiffness_Npm
        e += f[-1] * (a - d[-1]) + 0.5 * s * (a - d[-1]) ** 2
    return e


class VehicleEnergy:
    """Energy bookkeeping of a vehicle built by :func:`create_vehicle` in ``mbs``."""

    def __init__(self, mbs, veh):
        self.mbs, self.veh = mbs, veh
        g = veh.vehicle.wheelset.gravity
        bodies = [veh.car_body] + list(veh.frames) + list(veh.wheelsets)
        self.bodies = []
        for b in bodies:
            o = mbs.GetObject(b.body)
            m = float(o["mass"])
            J = np.asarray(o["inertia"], dtype=float)    # xx, yy, zz, yz, xz, xy
            Jm = np.array([[J[0], J[5], J[4]], [J[5], J[1], J[3]], [J[4], J[3], J[2]]])
            self.bodies.append((b.node, m, Jm))
        # gravity: each body's load vector (the wheelsets' includes an axle load, if any)
        self.weights = []
        for b in bodies:
            w = 0.0
            for i in range(mbs.systemData.NumberOfLoads()):
                ld = mbs.GetLoad(i)
                if ld["loadType"] == "ForceVector":
                    mk = mbs.GetMarker(ld["markerNumber"])
                    if int(mk.get("nodeNumber", -1)) == int(b.node) and mk["markerType"] == "NodePosition":
                        w += -float(np.asarray(ld["loadVector"])[2])
            self.weights.append((b.node, w))
        self.g = g
        self.cartesian, self.rotational, self.bumps = [], [], []
        bump_objs = {s.bump_stop.object for s in veh.secondary if s.bump_stop is not None}
        for o in veh.connectors:
            d = mbs.GetObject(o)
            if o in bump_objs:
                self.bumps.append(o)
            elif d["objectType"] == "ConnectorCartesianSpringDamper":
                self.cartesian.append((o, np.asarray(d["stiffness"], dtype=float)))
            elif d["objectType"] == "ConnectorRigidBodySpringDamper":
                K = np.asarray(d["stiffness"], dtype=float)
                if np.any(K[:3, :] != 0.0) or np.any(K - np.diag(np.diag(K)) != 0.0):
                    raise ValueError("only diagonal rotational stiffness is accounted for")
                self.rotational.append((o, np.diag(K)[3:].copy()))
            else:
                raise ValueError(f"connector {o}: {d['objectType']} not accounted for")
        self.bump = veh.vehicle.secondary.bump_stop
        self.reference = veh.contact is None
        self._found = np.zeros((2, MAX_CONTACTS, N_COL))
        self._ncont = np.zeros(2, dtype=np.int64)

    def terms(self):
        """The energy's terms at the current state [J]: kinetic, gravity, suspension, bump
        stops, contact; and ``total``."""
        mbs = self.mbs
        kin = 0.0
        for n, m, J in self.bodies:
            v = np.asarray(mbs.GetNodeOutput(n, OV.Velocity))
            w = np.asarray(mbs.GetNodeOutput(n, OV.AngularVelocityLocal))
            kin += 0.5 * m * float(v @ v) + 0.5 * float(w @ J @ w)
        grav = sum(w * float(mbs.GetNodeOutput(n, OV.Position)[2]) for n, w in self.weights)
        spr = 0.0
        for o, k in self.cartesian:
            u = np.asarray(mbs.GetObjectOutput(o, OV.Displacement))     # u - offset
            spr += 0.5 * float(k @ (u * u))
        for o, k in self.rotational:
            th = np.asarray(mbs.GetObjectOutput(o, OV.Rotation))
            spr += 0.5 * float(k @ (th * th))
        bump = sum(bump_stop_energy(self.bump, mbs.GetObjectOutput(o, OV.Displacement)[1])
                   for o in self.bumps)
        con = self.contact_energy() if self.reference else 0.0
        return {"kinetic": kin, "gravity": grav, "suspension": spr, "bump_stops": bump,
                "contact": con, "total": kin + grav + spr + bump + con}

    def contact_energy(self):
        """The reference's elastic contact energy: per contact point 2/5 K_H d^(5/2) [J]."""
        e = 0.0
        for c in self.veh.wheelsets:
            q = np.array(self.mbs.GetNodeOutput(c.node, OV.Coordinates), dtype=float)
            q[0] += c.x_ref
            wheel, nwheel, rail, nrail, sp, _alpha = c._kargs
            al, ga = c.irregularities.at(q[0])
            if c.irregularities.has_vertical:
                raise ValueError("the contact energy is written for level track")
            reference_search(wheel, nwheel, rail, nrail, sp, q[1] - float(al), float(ga),
                             c.z_ref + q[2], q[3], self._found, self._ncont)
            young, nu = c.material[0], c.material[1]
            for side in range(2):
                for j in range(int(self._ncont[side])):
                    r = self._found[side, j]
                    cd = math.cos(math.atan(r[4]))
                    # the shares of the contact's penetrated region: sum w_t 2/5 K_H d_t^(5/2)
                    _n, en, _ky, _ok = contact_normal(r, cd / r[7], young, nu)
                    e += en
        return e

    def potential(self):
        """Gravity, suspension, bump stops and contact: the energy of the configuration [J]."""
        t = self.terms()
        return t["total"] - t["kinetic"]


def energy_model(speed=5.0, duration=10.0, output_step=0.01):
    """The model of the energy runs: frictionless (creep forces skipped), no irregularities,
    the reference without Hunt-Crossley damping, the suspension's dampers removed."""
    model = load_model(MODEL).set(["irregularities=none", "friction=0",
                                   "reference_damping_spm=0", f"speed_mps={speed!r}",
                                   f"distance_m={speed * duration!r}",
                                   f"output_step_s={output_step!r}"])
    v = model.vehicle
    model.vehicle = replace(v, primary=replace(v.primary, damping_x_Nspm=0.0,
                                               damping_y_Nspm=0.0, damping_z_Nspm=0.0),
                            secondary=replace(v.secondary, damping_x_Nspm=0.0,
                                              damping_y_Nspm=0.0, damping_z_Nspm=0.0))
    return model


def _disturb(mbs, veh, scale=1.0):
    """Move the car body and the frames from their design positions (the suspension was built
    there, so it is stretched now); wheelsets stay on the contact geometry."""
    def move(node, delta):
        q = np.array(mbs.GetNodeParameter(node, "initialCoordinates"), dtype=float)
        q += np.asarray(delta) * scale
        mbs.SetNodeParameter(node, "initialCoordinates", q.tolist())
    cb = CAR_BODY_DISTURBANCE
    move(veh.car_body.node, [0.0, cb["y"], cb["z"], cb["roll"], 0.0, 0.0])
    for k, f in enumerate(veh.frames):
        s = 1.0 if k == 0 else -1.0
        move(f.node, [0.0, s * FRAME_DISTURBANCE["y"], 0.0, 0.0, 0.0,
                      s * FRAME_DISTURBANCE["yaw"]])


def energy_run(method_name, profile, speed=5.0, duration=10.0, step=None, sample_every=0.01,
               extra_damping=None, disturb=True, newton_tol=1e-8, powers=None):
    """A frictionless, undamped vehicle run with generalized-alpha at spectral radius 1.

    Parameters
    ----------
    method_name, profile : str
        contact method and wheel profile
    speed, duration : float
        forward speed [m/s] and simulated time [s]
    step : float or None
        time step [s] (None: the model's ``step_s``, the reference's ``reference_step_s``)
    sample_every : float
        energy sampling interval [s]
    extra_damping : tuple or None
        ``(Nspm_y, Nspm_z)`` put back on the primary suspension (to see the check fail)
    disturb : bool
        apply the disturbance (False: the static equilibrium)
    newton_tol : float
        relative Newton tolerance
    powers : callable or None
        ``powers(mbs, veh)`` returns a callable giving a dict of powers [W] at the current
        state; each is integrated like the moments' work (``W``, dict of arrays [J];
        ``powers_obj`` the object); None: none

    Returns
    -------
    dict
        ``t`` [s], ``E`` (terms, arrays) [J], ``U_eq`` the equilibrium's potential [J],
        ``status``, ``wall_s``
    """
    import time
    model = energy_model(speed, duration)
    if extra_damping is not None:
        v = model.vehicle
        model.vehicle = replace(v, primary=replace(v.primary, damping_y_Nspm=extra_damping[0],
                                                   damping_z_Nspm=extra_damping[1]))
    track = build_track(model, profile)
    meth = build_method(method_name, track, model)
    irr = vehicle_irregularities(model)
    constrained = spec_of(meth).constrained

    def build():
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        veh = create_vehicle(mbs, model.vehicle, meth, irr, speed, vehicle_start(model, irr),
                             friction=0.0, young=model["young_Pa"], poisson=model["poisson"])
        return SC, mbs, veh

    # the static equilibrium's potential energy (the same vehicle, undisturbed)
    SC0, mbs0, veh0 = build()
    mbs0.Assemble()
    u_eq = VehicleEnergy(mbs0, veh0).potential()
    SC, mbs, veh = build()
    if disturb:
        _disturb(mbs, veh)
    en = VehicleEnergy(mbs, veh)
    rows, ys, work, state = [], [], [], {"next": 0.0, "t": 0.0}

    contacts = [veh.contact] if constrained else list(veh.wheelsets)
    pobj = powers(mbs, veh) if powers is not None else None
    wp, wrows = {}, []

    def moment_power():
        """Power of the contact element's yaw and spin moments [W] (the forces that have no
        potential: README, "Spin"), from the element's last evaluated forces."""
        p = 0.0
        for c in contacts:
            res = np.asarray(c._res).reshape(-1, 6)
            nodes = c.nodes if constrained else [c.node]
            for k, n in enumerate(nodes):
                v = mbs.GetNodeOutput(n, OV.Coordinates_t)
                p += float(res[k, 4] * v[4] + res[k, 5] * v[5])
        return p

    def record(mbs_, t_call, t=None):
        # the pre-step sees the state at the start of the coming step (t_call is the step's
        # end; a repeated step calls again from the same state with an earlier end time)
        if t is None:
            t = state_time(mbs_)
        state["t"] = t
        pw = moment_power()
        if "p" in state:
            state["w"] += 0.5 * (pw + state["p"]) * (t - state["tp"])
        state["p"], state["tp"] = pw, t
        state.setdefault("w", 0.0)
        if pobj is not None:
            px = pobj()
            if "px" in state:
                for k, v in px.items():
                    wp[k] = wp.get(k, 0.0) + 0.5 * (v + state["px"][k]) * (t - state["tpx"])
            else:
                wp.update({k: 0.0 for k in px})
            state["px"], state["tpx"] = px, t
        if t + 1e-12 >= state["next"]:
            state["next"] += sample_every
            rows.append((t, en.terms()))
            work.append(state["w"])
            wrows.append(dict(wp))
            ys.append([mbs_.GetNodeOutput(c.node, OV.Coordinates)[1] for c in veh.wheelsets])
        return True

    pre_step_hooks(mbs).hooks.append(record)
    mbs.Assemble()
    h = step if step is not None else (model["step_s"] if constrained
                                       else model["reference_step_s"])
    ss = simulation_settings(duration, h, newton_tol=newton_tol, spectral_radius=1.0,
                             initial_accelerations=True)
    if constrained:
        _warm_up(mbs, veh.contact, constrained=True)
    else:
        for c in veh.wheelsets:
            _warm_up(mbs, c, constrained=False)
    status = "complete"
    t0 = time.perf_counter()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
    except Exception as exc:  # noqa: BLE001 - reported in the result
        status = f"incomplete: {type(exc).__name__}: {exc.__cause__ or exc}"
    finally:
        exu.config.printToConsole = True
    wall = time.perf_counter() - t0
    if status == "complete":
        for c in contacts:
            c.pre_step(mbs, duration)
        record(mbs, duration, t=duration)
        t_end = state["t"]
        if t_end + 1e-12 < state["next"]:
            rows.append((t_end, en.terms()))
            work.append(state["w"])
            wrows.append(dict(wp))
    t = np.array([r[0] for r in rows])
    E = {k: np.array([r[1][k] for r in rows]) for k in rows[0][1]}
    return {"t": t, "E": E, "U_eq": u_eq, "status": status, "wall_s": wall,
            "y_max_m": float(np.max(np.abs(ys))) if ys else 0.0,
            "W_moments": np.array(work),
            "W": {k: np.array([w[k] for w in wrows]) for k in (wrows[0] if pobj else {})},
            "powers_obj": pobj,
            "method": method_name, "profile": profile}


def drift(res):
    """``(max |E(t) - E(0)|, E_move = E(0) - U_eq - (kinetic(0) - kinetic_rigid))``: the largest
    energy error over the run and the energy that can move (the disturbance's potential energy
    above the static equilibrium; the initial state is at rest in the moving frame) [J]."""
    E = res["E"]["total"]
    e_move = res["E"]["total"][0] - res["E"]["kinetic"][0] - res["U_eq"]
    return float(np.max(np.abs(E - E[0]))), float(e_move)


def corrected(res):
    """max |E(t) - E(0) - W(t)|, W the work of the contact element's yaw and spin moments [J]."""
    E = res["E"]["total"]
    return float(np.max(np.abs(E - E[0] - res["W_moments"])))


if __name__ == "__main__":           # measured values for README.md
    import sys
    STEP = float(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1][0].isdigit() else None
    for arg in [a for a in sys.argv[1:] if not a[0].isdigit()] or ["conicity:new"]:
        name, prof = arg.split(":")
        r = energy_run(name, prof, step=STEP)
        dE, em = drift(r)
        terms = {k: float(v[-1] - v[0]) for k, v in r["E"].items()}
        print(f"{prof}/{name}: {r['status']}, wall {r['wall_s']:.1f} s, E_move {em:.2f} J, "
              f"max |y_ws| {r['y_max_m'] * 1e3:.2f} mm, "
              f"max |E - E0| {dE:.4f} J = {100 * dE / em:.3f} % ; with the moments' work "
              f"{corrected(r):.4f} J (max |W_moments| {np.max(np.abs(r['W_moments'])):.4f} J); "
              "end changes "
              + ", ".join(f"{k} {v:+.2f}" for k, v in terms.items()), flush=True)
