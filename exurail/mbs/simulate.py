"""One simulation of the source study's scenario in Exudyn: a system with one wheelset
(:func:`exurail.mbs.wheelset.add_wheelset` or :func:`~exurail.mbs.wheelset.add_reference_wheelset`),
integrated with generalized-alpha, the contact outputs recorded at the model's output interval.
A run that stops early (derailment, lift-off, table range left, NaN, solver failure) keeps what
it recorded and reports the time, position and cause in its :class:`~exurail.outputs.results.RunResult`."""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from ..methods.contact_forces import OUT_KEYS
from ..methods.reference import EXTRA_KEYS
from ..methods.registry import spec_of
from ..errors import ExurailError, SimulationError
from ..track.irregularity_data import Irregularities
from ..modelfile import Model
from ..modelfile import refuse_flange_compliance, refuse_linear_implicit, start_position
from ..mechanics.polach import creep_law_options
from ..outputs.progress import Progress
from ..outputs.results import _K, RunResult, _columns
from ..geometry.placement import WheelsetTrack
from .user_functions import stop_message   # re-exported: exurail.mbs.simulate.stop_message


#: generalized-alpha spectral radius of the reference model (elastic contact, h = 0.5 ms)
REFERENCE_RHO = 0.8


#: what the constraint methods report in the reference model's extra columns
_CONSTRAINT_EXTRA = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0])


def simulate(model: Model, track: WheelsetTrack, method, irr: Irregularities, profile: str = "",
             progress: bool = True) -> RunResult:
    """One simulation; never raises for a run that stops early (see :class:`RunResult`).

    Parameters
    ----------
    model : Model
        the model file's values (speed, distance, friction, steps, ...; SI units)
    track : WheelsetTrack
        profiles and their placement
    method : ContactMethod or ReferenceModel
        the contact method
    irr : Irregularities
        alignment and gauge over x [m]
    profile : str
        the profile's label in the result (``new``, ``worn``)
    progress : bool
        show progress on stderr

    Returns
    -------
    RunResult
        the recorded outputs, status, message and timings (solve time excludes compilation)
    """
    import exudyn as exu

    from ..vehicle.wheelset import WheelsetParameters
    from .contact import create_wheel_rail_contact, pre_step_hooks
    from .wheelset import add_wheelset, install_pre_step, simulation_settings, system_unknowns

    t_setup = time.perf_counter()
    params = WheelsetParameters(mass=model["mass_kg"], inertia_roll=model["inertia_roll_kgm2"],
                                inertia_yaw=model["inertia_yaw_kgm2"],
                                inertia_spin=model["inertia_spin_kgm2"],
                                gravity=model["gravity_mps2"], axle_load=model["axle_load_N"])
    polach, friction = creep_law_options(model["polach"], model["creep_law"], model["friction"])
    speed = model["speed_mps"]
    end_time = model["distance_m"] / speed
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    constrained = spec_of(method).constrained     # z and roll constrained, or free (elastic)
    kw = dict(y0=model["y0_m"], yaw0=model["yaw0_rad"], friction=friction,
              young=model["young_Pa"], poisson=model["poisson"], polach=polach,
              liftoff_window=model["liftoff_window_s"])
    design = curve_design(model, irr)
    # flange_compliance = hertz: only the contact element of lut and expfit on tangent track
    if design is not None:
        refuse_flange_compliance(model, f"curved track (curve_radius_m = "
                                        f"{float(model['curve_radius_m']):g} m)")
        refuse_linear_implicit(model, f"curved track (curve_radius_m = "
                                      f"{float(model['curve_radius_m']):g} m)")
    elif not spec_of(method).compliant_normal:
        refuse_flange_compliance(model, f"the {method.name} method (" + (
            "its flange is a spring already" if constrained else
            "the reference model: an elastic contact of its own") + ")")
    if design is not None:
        # curved track: the track-following frame and the canted rail frame (issue 12)
        from .curve import create_curved_contact
        if constrained:         # the constraint methods' key (the reference's are elastic)
            kw["normal_forces"] = model["normal_forces"]
        element = create_curved_contact(mbs, method, irr, speed, design, params,
                                        x0=[start_position(model, irr)],
                                        distance=model["distance_m"], **kw)
        c = element.wheelsets[0]
    elif constrained:
        # the contact element over N wheelsets with N = 1 (the same numerics as add_wheelset)
        # a lift-off: a flight (the wheel's contact constraint released) or a stop (model
        # key liftoff; a flight needs the multipliers: eq. 9's balance stops)
        liftoff = model["liftoff"] if model["normal_forces"] == "multiplier" else "stop"
        # flange_compliance: lut and expfit (the conicity method's is refused above)
        compliance = model["flange_compliance"]
        element = create_wheel_rail_contact(mbs, method, irr, speed, params,
                                            x0=[start_position(model, irr)],
                                            normal_forces=model["normal_forces"],
                                            liftoff=liftoff,
                                            flange_compliance=compliance,
                                            integration=model["integration"], **kw)
        c = element.wheelsets[0]
    else:
        # z and roll free: add_wheelset hands it to add_reference_wheelset (its own pre-step)
        c = element = add_wheelset(mbs, method, irr, speed, params,
                                   x0=start_position(model, irr), **kw)
    label = f"run {profile}/{method.name}"
    initial_status = int(getattr(c, "initial_status", 0))
    warn_initial_status(label, [initial_status])
    if not constrained:
        warn_liftoff_window(label, model)
    if any(model[k] for k in ("ky_Npm", "kpsi_Nmprad", "cy_Nspm", "cpsi_Nmsprad")):
        # lateral and yaw spring-dampers to a fixed frame (models/restrained_wheelset)
        from .restrained import add_restraint
        add_restraint(mbs, c.node, model["ky_Npm"], model["kpsi_Nmprad"], model["cy_Nspm"],
                      model["cpsi_Nmsprad"])
    rows = []
    dt_out = model["output_step_s"]
    # generalized-alpha (Exudyn's CSolverImplicitSecondOrder.cpp, Arnold & Bruels): per accepted
    # step v_{n+1} = v_n + h [(1 - gamma) a_n + gamma a_{n+1}] with the algorithmic acceleration
    # (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) q_tt_{n+1} + alpha_f q_tt_n, a_0 = q_tt_0
    # (the initial-acceleration solve). The impulse the integrator applied over a step is that
    # combination of the forces, not h times the step's end value (the two differ by 22 N s over
    # the new profile's landing window). A rejected attempt (Newton failed, the step is repeated
    # smaller) does NOT restore a: Exudyn 1.13.6 restores the state, but the attempt has already
    # replaced a_n by its first update, -alpha_m / (1 - alpha_m) a_n + alpha_f / (1 - alpha_m)
    # q_tt_n (a_n / 2 at rho = 0), and the repeated attempt starts from that (CSolverBase::
    # SolveSteps copies a only at a new step; a restart inside Newton restores it). Measured: the
    # first accepted step after a rejection weights the memory a_n by 1/2, which took 25.8 N s
    # out of the impulse balance at the 7.40 mm landing (memory_scale).
    w_nc = float(model["mass_kg"] * model["gravity_mps2"] + model["axle_load_N"])
    # the memory Exudyn scales is the acceleration's: for the vertical force the scaling acts on
    # Q - W (m z_tt of the node), the wheel loads have no coordinate of their own (scaled as they are)
    offsets = (w_nc, 0.0, 0.0)
    rho = 0.0 if constrained else REFERENCE_RHO
    alpha_m, alpha_f = (2.0 * rho - 1.0) / (rho + 1.0), rho / (rho + 1.0)
    gamma = 0.5 + alpha_f - alpha_m
    # the recursion's coefficients (the same floats as the expressions in impulse's docstring)
    neg_am, one_af, den_am, one_g = -alpha_m, 1.0 - alpha_f, 1.0 - alpha_m, 1.0 - gamma
    e_mem = alpha_f / (1.0 - alpha_m) / (1.0 + alpha_m / (1.0 - alpha_m))
    iz_l, iz_r = _K["force_Z_left"], _K["force_Z_right"]
    in_l, in2_l, in_r, in2_r = _K["N_left"], _K["N2_left"], _K["N_right"], _K["N2_right"]
    prog = Progress(f"run {profile}/{method.name}", enabled=progress)
    import exudyn as _exu
    coords, rates = _exu.OutputVariableType.Coordinates, _exu.OutputVariableType.Coordinates_t
    start_of_step = _exu.ConfigurationType.StartOfStep
    x_irr, al_irr, ga_irr = irr.x, irr.al, irr.ga
    node = c.node
    extra_fixed = _CONSTRAINT_EXTRA if constrained else None     # never written to
    isfinite = math.isfinite
    # the recorder's state: plain floats (a numpy operation on a 3-vector costs a microsecond;
    # the recorder runs at every solver step)
    next_out, t_prev, calls = 0.0, 0.0, 0
    imp, nimp_l, nimp_r = 0.0, 0.0, 0.0          # impulses: vertical, left and right wheel load
    peak_l = peak_r = -math.inf                   # the current output interval's load maxima
    alg = prev = None     # generalized-alpha's memory a_n and the forces q_tt_n, (vertical, l, r)
    exu_start = None      # Exudyn's memory at the start of a repeated step (memory_scale)
    # bound once (the lookups cost more than the floats' arithmetic): the system the time
    # getter is bound to and the getter; c.last and a memoryview of it (its items: floats)
    timed_mbs = get_time = last_arr = last_mv = None

    def outputs():
        """``c.last`` (the contact outputs of this state) as a memoryview: its items are floats."""
        nonlocal last_arr, last_mv
        if c.last is not last_arr:
            last_arr = c.last
            last_mv = memoryview(last_arr)
        return last_mv

    def loads_of(out):
        """The vertical contact force on both rails and each wheel's load N + N2 of this state
        (``out``: :func:`outputs`)."""
        return out[iz_l] + out[iz_r], out[in_l] + out[in2_l], out[in_r] + out[in2_r]

    def impulse(dt, scale, fz, nl, nr):
        """Add this accepted step's impulses as the integrator applied them: the step's forces
        through generalized-alpha's algorithmic-acceleration recursion and velocity update
        (above; the constraint methods: the reported forces are m q_tt of every accepted step),
        the recursion's memory scaled by ``scale`` (:func:`memory_scale`: 1 unless the step was
        repeated after a rejected attempt). The reference (no initial-acceleration solve,
        elastic forces): the step's end value times the step, as before.

        Per component, with the memory a, the previous forces p, the step's forces f and the
        offset o (``offsets``), in this order of operations:
        a <- o + s (a - o) + ((1 - s) e) (p - o) where s != 1,
        a' = (-alpha_m a + alpha_f p + (1 - alpha_f) f) / (1 - alpha_m),
        impulse += dt ((1 - gamma) a + gamma a')."""
        nonlocal alg, prev, imp, nimp_l, nimp_r
        if not constrained:
            imp += fz * dt
            nimp_l += nl * dt
            nimp_r += nr * dt
            return
        a0, a1, a2 = alg
        p0, p1, p2 = prev
        if scale != 1.0:
            # the memory the accepted attempt started from: s a_n + (1 - s) e q_tt_n
            s2 = (1.0 - scale) * e_mem
            o0, o1, o2 = offsets
            a0 = o0 + scale * (a0 - o0) + s2 * (p0 - o0)
            a1 = o1 + scale * (a1 - o1) + s2 * (p1 - o1)
            a2 = o2 + scale * (a2 - o2) + s2 * (p2 - o2)
        n0 = (neg_am * a0 + alpha_f * p0 + one_af * fz) / den_am
        n1 = (neg_am * a1 + alpha_f * p1 + one_af * nl) / den_am
        n2 = (neg_am * a2 + alpha_f * p2 + one_af * nr) / den_am
        imp += dt * (one_g * a0 + gamma * n0)
        nimp_l += dt * (one_g * a1 + gamma * n1)
        nimp_r += dt * (one_g * a2 + gamma * n2)
        alg, prev = (n0, n1, n2), (fz, nl, nr)

    def step_scale(mbs_):
        """The memory scale of the step that ended in this state: 1 unless it was repeated
        (then ``exu_start`` holds Exudyn's memory at its start), from Exudyn's algorithmic
        accelerations (:func:`memory_scale`)."""
        nonlocal exu_start
        start, exu_start = exu_start, None
        if not constrained or start is None:
            return 1.0
        now = integrator_memory(mbs_)
        return 1.0 if now is None else memory_scale(*start, *now, alpha_m, alpha_f)

    def row(t, mbs_):
        """The output row of this state (the current interval's load maxima, this state
        included, then a new interval), kept as its parts (:func:`_row_array` joins them);
        returns the node's coordinates and velocities."""
        nonlocal peak_l, peak_r
        q = mbs_.GetNodeOutput(node, coords)      # new arrays (Exudyn copies the state)
        v = mbs_.GetNodeOutput(node, rates)
        rows.append((t, q, v, c.last.copy(), extra_fixed if constrained else c.last_extra.copy(),
                     (peak_l, peak_r, imp, nimp_l, nimp_r)))
        peak_l = peak_r = -math.inf
        return q, v

    def record(mbs_, t_call):
        nonlocal next_out, t_prev, calls, exu_start, peak_l, peak_r, alg, prev, timed_mbs, \
            get_time
        # Exudyn hands the pre-step the time at the end of the coming step but the state at its
        # start; the state's own time is the start of the step (state_time, its getter bound
        # once). (Not the previous call's time: a step the solver repeats with a smaller size
        # calls the pre-step again from the same state with a new, earlier end time.)
        if mbs_ is not timed_mbs:
            timed_mbs, get_time = mbs_, mbs_.systemData.GetTime
        t = get_time(start_of_step)
        fz, nl, nr = loads_of(outputs())
        if alg is None:                 # the initial state: a_0 = q_tt_0
            alg = prev = (fz, nl, nr)
        # impulse of the vertical contact forces over every accepted solver step (impulse);
        # a repeated step starts from the same state and adds nothing, but keeps the memory the
        # step started from (the rejected attempt has changed Exudyn's: memory_scale)
        if t > t_prev:
            impulse(t - t_prev, 1.0 if exu_start is None else step_scale(mbs_), fz, nl, nr)
            t_prev = t
        elif constrained and calls > 0 and exu_start is None:
            exu_start = integrator_memory(mbs_, start_of_step=True)
        calls += 1
        # this solver step's wheel loads (N + N2 of each wheel) into the interval's maxima
        if nl > peak_l:
            peak_l = nl
        if nr > peak_r:
            peak_r = nr
        if t + 1e-12 < next_out:
            return True
        next_out += dt_out
        q, v = row(t, mbs_)
        q = q.tolist()
        for x in q + v.tolist():
            if not isfinite(x):
                c.status = 7
                raise SimulationError(f"the run stopped at t = {t:.4f} s, x = {q[0]:.3f} m: the "
                                      "state is not finite (NaN)")
        prog(t / end_time)
        return True

    if constrained or design is not None:
        pre_step_hooks(mbs).hooks.append(record)     # after the element's own pre-step
    else:
        install_pre_step(mbs, [c], record)
    mbs.Assemble()
    # the constraint methods integrate with spectral radius 0 (impulsive multipliers at contact
    # jumps, validation/flange_contact); the reference with elastic contacts keeps 0.8
    n = system_unknowns(mbs)
    ss = (simulation_settings(end_time, model["step_s"], unknowns=n) if constrained else
          simulation_settings(end_time, model["reference_step_s"], spectral_radius=REFERENCE_RHO,
                              initial_accelerations=False, unknowns=n))
    _warm_up(mbs, element, constrained=constrained)   # compile / load the kernels outside the timed solve
    setup_s = time.perf_counter() - t_setup
    status, message = "complete", ""
    t0 = time.perf_counter()
    exu.config.printToConsole = False   # Exudyn's own chatter; errors are reported below
    try:
        mbs.SolveDynamic(ss, storeSolver=True)     # the solver: its algorithmic accelerations
        # the last state (the pre-step of the final step is not called after it), judged like
        # every step's: a bad final state ends the run incomplete with the rows recorded
        # (flange_compliance = hertz: the element's, whose contact is the compliant one)
        (element if design is not None or getattr(element, "compliant", False)
         else c).pre_step(mbs, end_time)
        out = outputs()
        fz, nl, nr = loads_of(out)
        if end_time > t_prev:
            impulse(end_time - t_prev, step_scale(mbs), fz, nl, nr)
        peak_l, peak_r = max(peak_l, nl), max(peak_r, nr)
        row(end_time, mbs)
    except Exception as exc:  # Exudyn wraps user-function errors in ModelError
        status = "incomplete"
        message = stop_message(exc, rows[-1][0] if rows else 0.0)
    finally:
        exu.config.printToConsole = True
    wall = time.perf_counter() - t0
    n_clip = sum(int(getattr(e, "jam_steps", 0)) for e in {id(e): e for e in (element, c)}.values())
    clips = f" ({n_clip} friction-clip steps)" if n_clip else ""
    if status == "complete":
        prog(1.0, clips.strip())
    elif progress:
        prog.stream.write(f"\n{prog.label}: stopped: {message}{clips}\n")
    arr = _row_array(rows)
    data = _columns(arr, x_irr, al_irr, ga_irr, c.x_ref, friction=model["friction"],
                    vl_irr=irr.vl, cl_irr=irr.cl)
    if design is not None and arr.size:
        _curve_columns(data, arr, design, element.z_ref[0], speed, model["gravity_mps2"])
    simulated = float(data["t_s"][-1]) if arr.size else 0.0
    elements = {id(e): e for e in (element, c)}.values()      # the curve: one element
    failed = sum(int(getattr(e, "failed_iterates", 0)) for e in elements)
    flights = c.flight_report() if hasattr(c, "flight_report") else None
    if flights is not None and progress:
        prog.stream.write(f"{prog.label}: {flight_line(flights)}\n")
    jams = [x for e in elements for x in getattr(e, "jam_x", ())]
    return RunResult(profile, method.name, data, status, message, wall, simulated, setup_s,
                     failed_iterates=failed, flights=flights, jam_x_m=jams,
                     initial_status=initial_status)


def _row_array(rows) -> np.ndarray:
    """The recorder's rows as one array, a row per output state: t, the node's coordinates and
    velocities, the contact outputs (``OUT_KEYS``), the reference's extra outputs
    (``EXTRA_KEYS``), the interval's wheel-load maxima (left, right) and the impulses
    (vertical, left, right wheel load)."""
    n_cols = 18 + len(OUT_KEYS) + len(EXTRA_KEYS)
    if not rows:
        return np.zeros((0, n_cols))
    parts = [np.array([r[k] for r in rows], dtype=float) for k in range(6)]
    arr = np.hstack([parts[0][:, None]] + parts[1:])
    if arr.shape[1] != n_cols:
        raise SimulationError(f"the recorded rows have {arr.shape[1]} columns, not {n_cols}")
    return arr


def integrator_memory(mbs, start_of_step: bool = False):
    """Exudyn's generalized-alpha memory at the current state, or None where there is none.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system, solved by ``SolveDynamic(..., storeSolver=True)`` (``mbs.sys['dynamicSolver']``)
    start_of_step : bool
        the algorithmic accelerations Exudyn saved at the start of the current step (in a
        pre-step repeated after a rejected attempt: those the step should start from) instead
        of its working copy

    Returns
    -------
    tuple of ndarray or None
        (algorithmic accelerations a, accelerations q_tt) of the ODE2 coordinates [SI units]
    """
    solver = mbs.sys.get("dynamicSolver") if hasattr(mbs, "sys") else None
    if solver is None or not hasattr(solver, "GetAAlgorithmic"):
        return None
    a = np.asarray(solver.GetStartOfStepStateAAlgorithmic() if start_of_step
                   else solver.GetAAlgorithmic(), dtype=float)
    qtt = np.asarray(mbs.systemData.GetODE2Coordinates_tt(), dtype=float)
    if a.size == 0 or a.shape != qtt.shape:
        return None
    return a, qtt


def memory_scale(a_n, qtt_n, a_next, qtt_next, alpha_m: float, alpha_f: float) -> float:
    """The factor by which Exudyn's accepted step scaled the algorithmic acceleration it started from.

    Generalized-alpha's first update of a step replaces the memory a by
    ``T(a) = c a + d q_tt_n`` (``c = -alpha_m / (1 - alpha_m)``, ``d = alpha_f / (1 - alpha_m)``)
    and ends with ``a_n+1 = T(a_s) + (1 - c - d) q_tt_n+1``. Exudyn 1.13.6 does not undo that
    update when it rejects an attempt (Newton failed) and repeats the step smaller, so the
    accepted attempt starts from ``a_s = T^k(a_n) = s a_n + (1 - s) e q_tt_n`` with ``s = c^k``
    and ``e = d / (1 - c)`` (k the rejected attempts since a restart inside Newton, which
    restores a_n). ``s`` is recovered from the end state by least squares over the coordinates
    (they share it).

    Parameters
    ----------
    a_n, qtt_n : ndarray
        algorithmic accelerations and accelerations at the start of the step
    a_next, qtt_next : ndarray
        the same at its end
    alpha_m, alpha_f : float
        generalized-alpha's parameters (``alpha_m < 0``: c != 0)

    Returns
    -------
    float
        s (1: the step started from a_n, as generalized-alpha prescribes)
    """
    den_m = 1.0 - alpha_m
    c, d = -alpha_m / den_m, alpha_f / den_m
    if c == 0.0:
        return 1.0
    a_s = (np.asarray(a_next) - d * np.asarray(qtt_n) - (1.0 - alpha_f) / den_m * np.asarray(qtt_next)) / c
    e = d / (1.0 - c)
    u = np.asarray(a_n) - e * np.asarray(qtt_n)
    den = float(u @ u)
    if not np.isfinite(den) or den <= 1e-24 * (1.0 + float(np.asarray(qtt_next) @ np.asarray(qtt_next))):
        return 1.0
    return float((a_s - e * np.asarray(qtt_n)) @ u / den)


def warn_initial_status(label: str, statuses, stream=None) -> None:
    """Warn on stderr where a wheelset's t = 0 load solve did not succeed.

    :func:`~exurail.mbs.wheelset._initial_loads`: status -1 (the secant steps did not converge)
    starts the run from the frictionless release's loads; another non-zero status is the
    kernel's at the solution.

    Parameters
    ----------
    label : str
        the run's label
    statuses : list of int
        per wheelset (front first) its ``initial_status``
    stream : file or None
        where to write (None: ``sys.stderr``)
    """
    bad = [(k, s) for k, s in enumerate(statuses) if s != 0]
    if not bad:
        return
    what = ", ".join(f"wheelset {k}: status {s}" + (" (not converged: the run starts from the "
                                                     "frictionless release's loads)"
                                                     if s == -1 else "")
                     for k, s in bad)
    (stream or sys.stderr).write(f"warning: {label}: the t = 0 load solve with friction "
                                 f"did not succeed ({what})\n")


def warn_liftoff_window(label: str, model: Model, stream=None) -> None:
    """Warn on stderr where a reference run's model sets keys it does not use.

    ``liftoff_window_s`` (set: given with ``--set`` or a value other than the key's default)
    and ``integration`` other than ``newton``.

    Parameters
    ----------
    label : str
        the run's label
    model : Model
        the run's model
    stream : file or None
        where to write (None: ``sys.stderr``)
    """
    from ..modelfile import SCHEMA
    key = "liftoff_window_s"
    if key in model.set_keys or float(model[key]) != float(SCHEMA[key][2]):
        (stream or sys.stderr).write(f"warning: {label}: {key} = {model[key]:g} s is not used "
                                     "by the reference model (it flies and lands; its opt-in "
                                     "stop on a flight is reference_max_flight_s)\n")
    if model["integration"] != "newton":
        (stream or sys.stderr).write(f"warning: {label}: integration = "
                                     f"{model['integration']} is not used by the reference "
                                     "model (its own elastic element, integrated with newton "
                                     "steps at reference_step_s)\n")


def flight_line(flights) -> str:
    """One log line of the flights (:meth:`~exurail.mbs.wheelset.ReferenceContact.flight_report`).

    The constraint methods' with ``liftoff = "flight"`` too, with their landings.

    Parameters
    ----------
    flights : dict
        per side ``flights``, ``longest_s``, ``airborne_s``, ``max_lift_m`` (the largest vertical
        gap between wheel and rail profile in a flight)

    Returns
    -------
    str
        e.g. ``flights: left 3 (longest 52.0 ms, 80.5 ms without contact, vertical gap up to 0.45 mm),
        right none``
    """
    parts = []
    for side in ("left", "right"):
        f = flights[side]
        if not f["flights"]:
            parts.append(f"{side} none")
            continue
        land = (f", {f['landings']} landed, at up to {f['max_landing_speed_mps']:.3f} m/s"
                if "max_landing_speed_mps" in f else "")      # the constraint methods' flights
        parts.append(f"{side} {f['flights']} (longest {f['longest_s'] * 1e3:.1f} ms, "
                     f"{f['airborne_s'] * 1e3:.1f} ms without contact, vertical gap up to "
                     f"{f['max_lift_m'] * 1e3:.2f} mm{land})")
    return "flights: " + ", ".join(parts)


def curve_design(model: Model, irr: Irregularities):
    """The model's track layout, or None for tangent track (``curve_radius_m = inf``).

    :func:`exurail.track.design.design_from_model`, checked against the run's start and distance.

    Parameters
    ----------
    model : Model
        the model (its ``[curve]`` keys, ``distance_m``)
    irr : Irregularities
        the run's irregularities (the start position)

    Returns
    -------
    TrackDesign or None
        the layout
    """
    import math
    from ..track.design import design_from_model
    if not math.isfinite(float(model["curve_radius_m"])):
        return None
    return design_from_model(model, distance=model["distance_m"],
                             start=start_position(model, irr))


def _curve_columns(data, arr, design, z_ref, speed, gravity):
    """The curve's columns: y_rel_m in the canted track plane (relative to the local centre
    line), the angle of attack, the uncompensated lateral acceleration, curvature and cant."""
    x = data["x_m"]
    phi = design.cant_angle(x)
    y, z = arr[:, 2], z_ref + arr[:, 3]
    data["y_rel_m"] = np.cos(phi) * y + np.sin(phi) * z - data["al_m"]
    data["aoa_rad"] = arr[:, 5].copy()
    data["uncompensated_acc_mps2"] = design.uncompensated_acceleration(x, speed, gravity)
    data["curvature_1pm"] = design.curvature(x)
    data["cant_angle_rad"] = phi


def _warm_up(mbs, c, constrained: bool) -> None:
    """Call every user function of the contact element once at the initial state, so that the
    compiled kernels are compiled (or loaded from numba's cache) before the solve is timed: the
    run's ``real_time_factor`` then measures the solver, not the compiler. The element's state
    (lagged friction, outputs, call counters) is restored afterwards, so the run is unchanged;
    a failure here is left for the solve to report in its usual way."""
    keys = ("prev", "last", "last_extra", "out", "loads", "lam", "_last_q")
    parts = [c] + list(getattr(c, "wheelsets", []))
    saved = [(p, k, np.copy(getattr(p, k))) for p in parts for k in keys if hasattr(p, k)]
    counters = [(p, p.calls, p.jacobian_calls, getattr(p, "status", 0)) for p in parts]
    try:
        import exudyn as exu
        if hasattr(c, "coordinates"):               # the contact element over N wheelsets
            q, v = c.coordinates(mbs)
            qr = np.concatenate([mbs.GetNodeOutput(n, exu.OutputVariableType.Coordinates,
                                                   exu.ConfigurationType.Reference)
                                 for n in c.nodes]) + q
            obj, cobj = c.contact_object, c.constraint_object
        else:
            q = np.asarray(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates))
            v = np.asarray(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates_t))
            qr, obj, cobj = q, c.contact_object, c.zroll_constraint
        c.force(mbs, 0.0, obj, q, v)
        c.jacobian(mbs, 0.0, obj, q, v, 1.0, 0.0)
        if constrained:
            c.constraint(mbs, 0.0, cobj, qr, v, False)
            c.constraint_jacobian(mbs, 0.0, cobj, qr, v, False)
    except ExurailError:
        pass
    finally:
        for p, k, val in saved:
            getattr(p, k)[...] = val
        for p, calls, jcalls, status in counters:
            p.calls, p.jacobian_calls = calls, jcalls
            if hasattr(p, "status") and not isinstance(p.status, np.ndarray):
                p.status = status
