"""The scenario runner: the source study's simulation for each profile and contact method, with
its CSV outputs, figures and summary, and the ``exurail run`` command.

For every (profile, method) pair it builds the set-up, the contact method and an Exudyn system
with one wheelset (:func:`exurail.wheelset.add_wheelset`), integrates with generalized-alpha,
records the contact outputs at the model's output interval and writes
``<profile>_<method>.csv``. A run that stops early (derailment, lift-off, table range left, NaN,
solver failure) keeps what it recorded in ``<profile>_<method>.incomplete.csv`` and is reported
with the time, position and cause; the command then exits non-zero.
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .contact_forces import OUT_KEYS
from .reference import EXTRA_KEYS
from .errors import ExurailError, InputError, SetupError, SimulationError
from .irregularities import Irregularities, from_spec
from .methods import METHOD_NAMES, make_method
from .model import AUTO, Model, load_model
from .polach import POLACH_PRESETS
from .profile_io import atomic_write_text, load_profile
from .progress import Progress
from .setup import WheelsetTrack

PROFILES = ("new", "worn")
#: generalized-alpha spectral radius of the reference model (elastic contact, h = 0.5 ms)
REFERENCE_RHO = 0.8
_K = {k: i for i, k in enumerate(OUT_KEYS)}
_E = {k: i for i, k in enumerate(EXTRA_KEYS)}
#: what the constraint methods report in the reference model's extra columns
_CONSTRAINT_EXTRA = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0])

#: Output columns: name -> (source, meaning). Source "q:i" is node coordinate i, "v:i" its rate,
#: "o:key" a contact output, "irr:al|ga" the irregularity at x.
COLUMNS = {
    "t_s": ("t", "time"),
    "x_m": ("q:0", "position along the track (absolute x: x0_m + V t)"),
    "y_m": ("q:1", "lateral displacement of the wheelset centre (absolute, positive left)"),
    "yaw_rad": ("q:4", "yaw angle"),
    "N_left_N": ("o:N_left", "normal force of the left wheel's primary (larger) contact point "
                 "(constraint methods: negative for the instants where the rigid constraint pulled "
                 "the wheel onto its rail, the integrator's rendering of an impact)"),
    "N_right_N": ("o:N_right", "normal force of the right wheel's primary contact point"),
    "Fy_left_N": ("o:friction_Y_left", "lateral friction force in the track frame (Y), on the "
                  "left wheel"),
    "Fy_right_N": ("o:friction_Y_right", "lateral friction force in the track frame, on the right "
                   "wheel"),
    "y_rel_m": ("yrel", "lateral position relative to the track centre line, y - al"),
    "al_m": ("irr:al", "alignment irregularity at x"),
    "ga_m": ("irr:ga", "gauge irregularity at x"),
    "z_m": ("o:z", "axle height (from the contact geometry)"),
    "roll_rad": ("o:roll", "roll angle (from the contact geometry)"),
    "spin_rate_radps": ("spin", "spin rate, positive rolling forward"),
    "vy_mps": ("v:1", "lateral velocity"),
    "vz_mps": ("o:z_rate", "vertical velocity of the axle (constraint methods: from the contact "
               "geometry)"),
    "yaw_rate_radps": ("v:4", "yaw rate"),
    "delta_left_rad": ("o:delta_left", "contact angle, left"),
    "delta_right_rad": ("o:delta_right", "contact angle, right"),
    "r_left_m": ("o:r_left", "rolling radius, left"),
    "r_right_m": ("o:r_right", "rolling radius, right"),
    "creep_x_left": ("o:creep_x_left", "longitudinal creepage, left"),
    "creep_y_left": ("o:creep_y_left", "lateral creepage, left"),
    "spin_left_1pm": ("o:spin_left", "spin creepage, left [1/m]"),
    "creep_x_right": ("o:creep_x_right", "longitudinal creepage, right"),
    "creep_y_right": ("o:creep_y_right", "lateral creepage, right"),
    "spin_right_1pm": ("o:spin_right", "spin creepage, right [1/m]"),
    "fx_left_N": ("o:fx_left", "longitudinal creep force in the contact plane, left wheel"),
    "fy_left_N": ("o:fy_left", "lateral creep force in the contact plane, left wheel"),
    "fx_right_N": ("o:fx_right", "longitudinal creep force in the contact plane, right wheel"),
    "fy_right_N": ("o:fy_right", "lateral creep force in the contact plane, right wheel"),
    "a_left_m": ("o:a_left", "contact ellipse semi-axis along x, left"),
    "b_left_m": ("o:b_left", "contact ellipse semi-axis across, left"),
    "a_right_m": ("o:a_right", "contact ellipse semi-axis along x, right"),
    "b_right_m": ("o:b_right", "contact ellipse semi-axis across, right"),
    "n_contacts_left": ("n:left", "number of loaded contact points, left (0: the wheel is "
                        "unloaded)"),
    "n_contacts_right": ("n:right", "number of loaded contact points, right (0: unloaded)"),
    "N2_left_N": ("o:N2_left", "normal force at the second (flange/tread) contact, left"),
    "N2_right_N": ("o:N2_right", "normal force at the second contact, right"),
    "penetration_left_m": ("e:d_left", "normal penetration of the main contact, left (reference)"),
    "penetration_right_m": ("e:d_right", "normal penetration of the main contact, right"),
    "Q_left_N": ("Q:left", "vertical force of all the left wheel's contact forces (normal and "
                 "tangential) on the rail, positive downward"),
    "Q_right_N": ("Q:right", "vertical force of the right wheel's contact forces on the rail, "
                  "positive downward"),
    "Y_left_N": ("Y:left", "lateral force of the left wheel's contact forces on the rail, "
                 "positive pushing the rail outward (away from the track centre, +Y)"),
    "Y_right_N": ("Y:right", "lateral force of the right wheel's contact forces on the rail, "
                  "positive pushing the rail outward (-Y)"),
    "N_left_max_N": ("nmax:0", "largest normal load of the left wheel, N_left + N2_left, over "
                     "every solver step since the previous output row (this row's state "
                     "included): the peaks between output instants"),
    "N_right_max_N": ("nmax:1", "largest normal load of the right wheel, N_right + N2_right, "
                      "over every solver step since the previous output row"),
}
SUMMARY_QUANTITIES = ("y_m", "yaw_rad", "Fy_left_N", "N_left_N")


@dataclass
class RunResult:
    profile: str
    method: str
    data: dict                       # column -> array
    status: str = "complete"         # or "incomplete"
    message: str = ""
    wall_s: float = 0.0              # wall time of the solve
    simulated_s: float = 0.0
    setup_s: float = 0.0
    files: list = field(default_factory=list)

    @property
    def rtf(self) -> float:
        return self.simulated_s / self.wall_s if self.wall_s > 0 else float("nan")

    def stats(self) -> dict:
        out = {}
        for k in SUMMARY_QUANTITIES:
            v = self.data[k]
            if k == "N_left_N" and "N2_left_N" in self.data:
                v = v + self.data["N2_left_N"]      # the wheel's normal load, all its points
            if v.size == 0:
                continue
            out[k] = {"rms": float(np.sqrt(np.mean(v ** 2))), "std": float(np.std(v)),
                      "peak": float(np.max(np.abs(v))), "mean": float(np.mean(v)),
                      "min": float(np.min(v)), "max": float(np.max(v)),
                      "range": float(np.max(v) - np.min(v))}
        return out


def build_track(model: Model, profile: str) -> WheelsetTrack:
    if profile not in PROFILES:
        raise InputError(f"profile must be one of {', '.join(PROFILES)} (or all), got {profile!r}")
    wheel = load_profile(model[profile], "wheel")
    rail = load_profile(model["rail"], "rail")
    try:
        return WheelsetTrack(wheel_left=wheel, rail_left=rail, r0_left=model["r0_m"],
                             flange_back=model["flange_back_m"], gauge=model["gauge_m"],
                             gauge_depth=model["gauge_depth_m"], inclination=model["inclination"])
    except SetupError as exc:         # name the model file whose values make the set-up
        raise SetupError(f"{model.source or model.name}: {exc}") from None


def build_method(name: str, track: WheelsetTrack, model: Model, cache: dict | None = None):
    key = (id(track), name)
    if cache is not None and key in cache:
        return cache[key]
    if name == "reference":
        m = make_method(name, track, alpha=model["reference_damping_spm"])
    elif name == "conicity":
        m = make_method(name, track, conicity=model.optional_float("conicity"),
                        contact_angle=model.optional_float("contact_angle_rad"),
                        contact_angles=model["conicity_contact_angles"])
    else:
        m = make_method(name, track)
    if cache is not None:
        cache[key] = m
    return m


def start_position(model: Model, irr: Irregularities) -> float:
    """The wheelset's start x: ``x0_m``, or (auto) the first x of the irregularity data."""
    return irr.x0 if model["x0_m"] == AUTO else float(model["x0_m"])


def irregularities_for(model: Model) -> Irregularities:
    """The model's irregularities: ``none`` and ``default`` generated from ``x0_m`` (0 for
    auto) over ``distance_m``; a CSV as it is. Checks that the run, from its start x over
    ``distance_m``, stays within the data."""
    x_start = 0.0 if model["x0_m"] == AUTO else float(model["x0_m"])
    irr = from_spec(model["irregularities"], model["distance_m"] + 1.0,
                    seed=model["irregularity_seed"], x_start=x_start)
    k = model["irregularity_scale"]
    if k != 1.0:
        irr = Irregularities(irr.x0, irr.dx, irr.al * k, irr.ga * k,
                             source=f"{irr.source}, scaled by {k:g}")
    end = irr.x0 + irr.length
    x0 = start_position(model, irr)
    if not (irr.x0 - 1e-9 <= x0 <= end + 1e-9):
        raise InputError(f"x0_m = {x0:g} m lies outside the irregularity data ({irr.source}: "
                         f"{irr.x0:g} ... {end:.3f} m)")
    if x0 + model["distance_m"] > end + 1e-9:
        raise InputError(f"distance_m = {model['distance_m']} m from x0_m = {x0:g} m goes beyond "
                         f"the irregularity data ({irr.source}: {irr.x0:g} ... {end:.3f} m)")
    return irr


def simulate(model: Model, track: WheelsetTrack, method, irr: Irregularities, profile: str = "",
             progress: bool = True) -> RunResult:
    """One simulation; never raises for a run that stops early (see :class:`RunResult`)."""
    import exudyn as exu

    from .wheelset import (WheelsetParameters, add_reference_wheelset, add_wheelset,
                           install_pre_step, simulation_settings)

    t_setup = time.perf_counter()
    params = WheelsetParameters(mass=model["mass_kg"], inertia_roll=model["inertia_roll_kgm2"],
                                inertia_yaw=model["inertia_yaw_kgm2"],
                                inertia_spin=model["inertia_spin_kgm2"],
                                gravity=model["gravity_mps2"], axle_load=model["axle_load_N"])
    polach = None
    friction = model["friction"]
    if model["polach"] != "1999":
        p = POLACH_PRESETS[model["polach"]]
        polach = dict(ka=p.ka, ks=p.ks, friction_ratio=p.A, friction_decay=p.B)
        friction = p.mu0
    speed = model["speed_mps"]
    end_time = model["distance_m"] / speed
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    is_ref = method.name == "reference"
    kw = {} if is_ref else dict(normal_forces=model["normal_forces"])
    add = add_reference_wheelset if is_ref else add_wheelset
    c = add(mbs, method, irr, speed, params, y0=model["y0_m"], yaw0=model["yaw0_rad"],
            friction=friction, young=model["young_Pa"], poisson=model["poisson"], polach=polach,
            x0=start_position(model, irr), **kw)
    rows = []
    dt_out = model["output_step_s"]
    state = {"next": 0.0, "nmax": [-np.inf, -np.inf]}
    i_load = ((_K["N_left"], _K["N2_left"]), (_K["N_right"], _K["N2_right"]))
    prog = Progress(f"run {profile}/{method.name}", enabled=progress)
    import exudyn as _exu
    coords, rates = _exu.OutputVariableType.Coordinates, _exu.OutputVariableType.Coordinates_t
    x_irr, al_irr, ga_irr = irr.x, irr.al, irr.ga

    def load_peaks():
        """Fold this solver step's wheel loads (N + N2 of each wheel) into the maxima of the
        current output interval."""
        m = state["nmax"]
        for k, (a, b) in enumerate(i_load):
            m[k] = max(m[k], float(c.last[a] + c.last[b]))
        return m

    def take_peaks():
        """The current interval's maxima (this state included); starts the next interval."""
        m = tuple(load_peaks())
        state["nmax"] = [-np.inf, -np.inf]
        return m

    def record(mbs_, t_call):
        # Exudyn hands the pre-step the time at the end of the coming step but the state at its
        # start: the state belongs to the time of the previous call (0 at the first)
        t = state.get("t_state", 0.0)
        state["t_state"] = t_call
        if t + 1e-12 < state["next"]:
            load_peaks()
            return True
        state["next"] += dt_out
        q = mbs_.GetNodeOutput(c.node, coords)
        v = mbs_.GetNodeOutput(c.node, rates)
        rows.append((t, *q, *v, *c.last, *extra_of(c), *take_peaks()))
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            c.status = 7
            raise SimulationError(f"the run stopped at t = {t:.4f} s, x = {q[0]:.3f} m: the state "
                                  "is not finite (NaN)")
        prog(t / end_time)
        return True

    def extra_of(cc):
        return cc.last_extra if is_ref else _CONSTRAINT_EXTRA

    install_pre_step(mbs, [c], record)
    mbs.Assemble()
    # the constraint methods integrate with spectral radius 0 (impulsive multipliers at contact
    # jumps, validation/flange_contact); the reference with elastic contacts keeps 0.8
    ss = (simulation_settings(end_time, model["reference_step_s"], spectral_radius=REFERENCE_RHO,
                               initial_accelerations=False)
          if is_ref else simulation_settings(end_time, model["step_s"]))
    _warm_up(mbs, c, constrained=not is_ref)   # compile / load the kernels outside the timed solve
    setup_s = time.perf_counter() - t_setup
    status, message = "complete", ""
    t0 = time.perf_counter()
    exu.config.printToConsole = False   # Exudyn's own chatter; errors are reported below
    try:
        mbs.SolveDynamic(ss)
    except Exception as exc:  # Exudyn wraps user-function errors in ModelError
        cause = exc.__cause__ if isinstance(exc.__cause__, ExurailError) else exc
        status = "incomplete"
        message = str(cause) if isinstance(cause, ExurailError) else (
            f"solver failure near t = {rows[-1][0] if rows else 0.0:.4f} s: "
            f"{type(exc).__name__}: {str(exc).strip().splitlines()[-1] if str(exc).strip() else ''}")
    finally:
        exu.config.printToConsole = True
    wall = time.perf_counter() - t0
    if status == "complete":
        # the last state (the pre-step of the final step is not called after it)
        c.pre_step(mbs, end_time)
        q = mbs.GetNodeOutput(c.node, coords)
        v = mbs.GetNodeOutput(c.node, rates)
        rows.append((end_time, *q, *v, *c.last, *extra_of(c), *take_peaks()))
        prog(1.0)
    elif progress:
        prog.stream.write(f"\n{prog.label}: stopped: {message}\n")
    arr = np.array(rows) if rows else np.zeros((0, 15 + len(OUT_KEYS) + len(EXTRA_KEYS)))
    data = _columns(arr, x_irr, al_irr, ga_irr, c.x_ref)
    simulated = float(data["t_s"][-1]) if arr.size else 0.0
    return RunResult(profile, method.name, data, status, message, wall, simulated, setup_s)


def _warm_up(mbs, c, constrained: bool) -> None:
    """Call every user function of the contact element once at the initial state, so that the
    compiled kernels are compiled (or loaded from numba's cache) before the solve is timed: the
    run's ``real_time_factor`` then measures the solver, not the compiler. The element's state
    (lagged friction, outputs, call counters) is restored afterwards, so the run is unchanged;
    a failure here is left for the solve to report in its usual way."""
    saved = {k: np.copy(getattr(c, k)) for k in ("prev", "last", "last_extra") if hasattr(c, k)}
    counters = (c.calls, c.jacobian_calls, c.status)
    try:
        import exudyn as exu
        q = np.asarray(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates))
        v = np.asarray(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates_t))
        c.force(mbs, 0.0, c.contact_object, q, v)
        c.jacobian(mbs, 0.0, c.contact_object, q, v, 1.0, 0.0)
        if constrained:
            c.constraint(mbs, 0.0, c.zroll_constraint, q, v, False)
            c.constraint_jacobian(mbs, 0.0, c.zroll_constraint, q, v, False)
    except ExurailError:
        pass
    finally:
        for k, val in saved.items():
            getattr(c, k)[...] = val
        c.calls, c.jacobian_calls, c.status = counters


def _columns(arr, x_irr, al_irr, ga_irr, x_ref=0.0) -> dict:
    """Output columns from the recorded rows (node coordinates are displacements: the absolute
    x adds the node's reference x, ``x_ref``)."""
    out = {}
    n_q = 6
    for name, (src, _m) in COLUMNS.items():
        if arr.size == 0:
            out[name] = np.zeros(0)
            continue
        if src == "t":
            out[name] = arr[:, 0]
        elif src.startswith("q:"):
            out[name] = arr[:, 1 + int(src[2:])]
        elif src.startswith("v:"):
            out[name] = arr[:, 1 + n_q + int(src[2:])]
        elif src.startswith("o:"):
            out[name] = arr[:, 1 + 2 * n_q + _K[src[2:]]]
        elif src == "spin":
            out[name] = -arr[:, 1 + n_q + 5]
        elif src.startswith("e:"):
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + _E[src[2:]]]
        elif src.startswith("nmax:"):
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + len(EXTRA_KEYS) + int(src[5:])]
        elif src[:2] in ("Q:", "Y:", "n:"):
            side = src[2:]
            o = lambda k: arr[:, 1 + 2 * n_q + _K[f"{k}_{side}"]]  # noqa: E731
            if src[0] == "Q":          # force on the rail = - force on the wheel; down positive
                out[name] = o("force_Z") + 0.0
            elif src[0] == "Y":        # outward on the rail: +Y left, -Y right
                out[name] = -o("force_Y") if side == "left" else o("force_Y") + 0.0
            else:
                out[name] = (o("N") > 0).astype(float) + (o("N2") > 0).astype(float)
    if arr.size:
        x = out["x_m"] + x_ref
        out["al_m"] = np.interp(x, x_irr, al_irr)
        out["ga_m"] = np.interp(x, x_irr, ga_irr)
        out["y_rel_m"] = out["y_m"] - out["al_m"]
        out["x_m"] = x
    return out


def write_csv(result: RunResult, out_dir: Path) -> Path:
    name = f"{result.profile}_{result.method}"
    path = out_dir / (f"{name}.csv" if result.status == "complete" else f"{name}.incomplete.csv")
    cols = list(COLUMNS)
    buf = io.StringIO()
    buf.write(",".join(cols) + "\n")
    if result.data["t_s"].size:
        np.savetxt(buf, np.column_stack([result.data[c] for c in cols]), delimiter=",",
                   fmt="%.9g")
    atomic_write_text(path, buf.getvalue())
    stale = out_dir / (f"{name}.incomplete.csv" if result.status == "complete" else f"{name}.csv")
    if stale.exists():
        stale.unlink()
    return path


def plot_comparison(results, path, title):
    """Lateral displacement, yaw, left lateral friction force and left normal force over
    distance, the methods side by side."""
    from .plots import plt, save
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    spec = [("y_m", 1e3, "lateral displacement $y$ [mm]"), ("yaw_rad", 1e3, "yaw angle [mrad]"),
            ("Fy_left_N", 1e-3, "left lateral friction force $F_{y,L}$ [kN]"),
            ("N_left_N", 1e-3, "left wheel $N_L + N_{2,L}$ [kN]")]
    styles = {"lut": ("C0", "-"), "expfit": ("C1", "--"), "conicity": ("C2", ":"),
              "reference": ("k", "-")}
    for r in results:
        col, ls = styles.get(r.method, ("C3", "-"))
        lab = r.method + ("" if r.status == "complete" else " (stopped early)")
        for a, (k, s, _) in zip(ax, spec):
            v = r.data[k] + (r.data["N2_left_N"] if k == "N_left_N" else 0.0)
            a.plot(r.data["x_m"], v * s, color=col, ls=ls, lw=1.1, label=lab)
    for a, (_, _, lab) in zip(ax, spec):
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
    if results and results[0].data["x_m"].size:
        ax[0].plot(results[0].data["x_m"], results[0].data["al_m"] * 1e3, color="0.6", lw=0.8,
                   label="alignment $al$")
    ax[0].legend(fontsize=8, ncol=5)
    ax[-1].set_xlabel("distance travelled $x$ [m]")
    ax[0].set_title(title)
    return save(fig, path)


def summary_markdown(results, model: Model) -> str:
    lines = [f"# exurail run: {model.name}", "",
             f"V = {model['speed_mps']} m/s, distance {model['distance_m']} m, friction "
             f"{model['friction']}, Polach {model['polach']}, irregularities "
             f"'{model['irregularities']}', generalized-alpha h = {model['step_s']} s.", "",
             "| profile | method | status | y RMS / peak [mm] | yaw RMS / peak [mrad] | "
             "Fy_L mean, std / range [kN] | N_L mean, std / peak [kN] | solve [s] | "
             "real-time factor |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        s = r.stats()
        if not s:
            lines.append(f"| {r.profile} | {r.method} | {r.status} | | | | | | |")
            continue
        lines.append(
            f"| {r.profile} | {r.method} | {r.status} | {s['y_m']['rms'] * 1e3:.3f} / "
            f"{s['y_m']['peak'] * 1e3:.3f} | {s['yaw_rad']['rms'] * 1e3:.3f} / "
            f"{s['yaw_rad']['peak'] * 1e3:.3f} | {s['Fy_left_N']['mean'] * 1e-3:.3f}, "
            f"{s['Fy_left_N']['std'] * 1e-3:.3f} / {s['Fy_left_N']['range'] * 1e-3:.3f} | "
            f"{s['N_left_N']['mean'] * 1e-3:.2f}, "
            f"{s['N_left_N']['std'] * 1e-3:.3f} / {s['N_left_N']['peak'] * 1e-3:.2f} | "
            f"{r.wall_s:.2f} | {r.rtf:.1f} |")
    bad = [r for r in results if r.status != "complete"]
    if bad:
        lines += ["", "## Runs that stopped early", ""]
        lines += [f"* {r.profile}/{r.method}: {r.message}" for r in bad]
    return "\n".join(lines) + "\n"


def run(model: Model, methods, profiles, out_dir, progress: bool = True) -> list:
    """All (profile, method) runs with their files; returns the results."""
    from .irregularities import plot as plot_irregularities

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    irr = irregularities_for(model)
    plot_irregularities(irr, out / "irregularities.png",
                        x_max=start_position(model, irr) + model["distance_m"])
    results = []
    fits = {}
    for prof in profiles:
        track = build_track(model, prof)
        cache: dict = {}
        prof_results = []
        for name in methods:
            meth = build_method(name, track, model, cache)
            if name == "expfit":
                fits[f"S1002 {prof}" if "s1002" in model[prof] else prof] = meth.fit
            r = simulate(model, track, meth, irr, prof, progress)
            r.files.append(write_csv(r, out))
            prof_results.append(r)
        if set(methods) == set(METHOD_NAMES):
            from .rig import plot_methods_geometry
            plot_methods_geometry(track, out / f"{prof}_methods_geometry.png",
                                  methods={n: build_method(n, track, model, cache)
                                           for n in METHOD_NAMES})
        plot_comparison(prof_results, out / f"{prof}_comparison.png",
                        f"{track.wheel_left.name} on {track.rail_left.name}: "
                        f"V = {model['speed_mps']} m/s, {model['distance_m']:g} m")
        results += prof_results
    if fits:
        from .expfit import plot_fit
        plot_fit(fits, out / "expfit.png")
    summary = {"model": model.source, "values": model.values,
               "irregularities": irr.source,
               "exponential_fits": {k: f.report() for k, f in fits.items()},
               "runs": [{"profile": r.profile, "method": r.method, "status": r.status,
                         "message": r.message, "solve_wall_s": r.wall_s,
                         "setup_wall_s": r.setup_s, "simulated_s": r.simulated_s,
                         "real_time_factor": r.rtf, "stats": r.stats(),
                         "csv": str(r.files[0].name)} for r in results]}
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1, default=float))
    atomic_write_text(out / "summary.md", summary_markdown(results, model))
    return results


# -------------------------------------------------------------------------------------------
def add_run_command(sub):
    p = sub.add_parser("run", help="the source study's wheelset simulation (the main job)")
    p.add_argument("model", nargs="?", default=None,
                   help="model file (TOML); default: models/single_wheelset/model.toml")
    p.add_argument("--method", choices=METHOD_NAMES + ("reference", "all"), default="all",
                   help="contact method; all = lut, expfit, conicity (the reference model is "
                        "run by name or by 'exurail compare')")
    p.add_argument("--profile", choices=PROFILES + ("all",), default="all")
    p.add_argument("--out", default="results", help="output folder (results)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a model value, e.g. speed_mps=10 (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress display")
    from .cli import add_json_option
    add_json_option(p, "the summary.json written to the output folder")
    p.set_defaults(func=cmd_run)


def cmd_run(args) -> int:
    model = load_model(args.model).set(args.set)
    methods = METHOD_NAMES if args.method == "all" else (args.method,)
    profiles = PROFILES if args.profile == "all" else (args.profile,)
    t0 = time.perf_counter()
    results = run(model, methods, profiles, args.out, progress=not args.quiet)
    if getattr(args, "json", False):
        from .cli import emit_json
        emit_json(args, json.loads((Path(args.out) / "summary.json").read_text()))
    print(summary_markdown(results, model))
    print(f"wrote {len(results)} runs to {args.out}/ in {time.perf_counter() - t0:.1f} s")
    bad = [r for r in results if r.status != "complete"]
    if bad:
        raise SimulationError("; ".join(f"{r.profile}/{r.method}: {r.message}" for r in bad)
                              + " (output so far kept in the .incomplete.csv files)")
    return 0
