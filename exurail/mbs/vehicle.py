"""A railway vehicle in Exudyn from its description (:mod:`exurail.vehicle.description`), built
in Exudyn's style: ``create_*(mbs, description, ...)`` adds items and returns their indices.

* :func:`create_car_body`, :func:`create_bogie_frame`: a rigid body on a Tait-Bryan node
  (x, y, z, roll, pitch, yaw; small angles), gravity, and ``dx/dt = V`` as a velocity-level
  coordinate constraint (no traction or braking: x is prescribed, the net longitudinal force
  goes into that constraint; no Python);
* the wheelsets and their contact: :func:`exurail.mbs.contact.create_wheel_rail_contact` (one
  element over all wheelsets; z and roll constrained to the contact geometry, normal forces
  from the constraint multipliers, which carry every force on the wheelset, the primary
  suspension's included; or with ``normal_forces="balance"`` from eq. 9, whose right-hand side
  gets the axlebox connectors' own force outputs of the previous step,
  :meth:`~exurail.mbs.contact.WheelRailContact.add_connector_load`) or, for a method with z and
  roll free (the reference),
  :func:`exurail.mbs.wheelset.add_reference_wheelset` per wheelset;
* the suspension: :mod:`exurail.mbs.suspension` (Exudyn's own connectors);
* :func:`create_vehicle`: all of it for a car body on two two-axle bogies.

Static equilibrium from the first sample: every vertical spring carries its static load at the
design position (the load path: car body weight over the 4 secondary sides, car body and frames
over the 8 axleboxes), and the wheelsets' t = 0 contact loads are their weight plus two
axlebox loads (``static_load``), so nothing moves on ideal track.

The module is split by concern; every public name keeps its import path here (re-exported,
listed in ``__all__``): :mod:`~exurail.mbs.vehicle_assembly` (the ``create_*`` builders and
their indices), :mod:`~exurail.mbs.vehicle_records` (the run's CSV columns and what it
records), :mod:`~exurail.mbs.vehicle_layout` (the start station, tangent track or a curve).
This module keeps one simulation of a vehicle model (:func:`simulate_vehicle`) and its solver
settings; it looks :func:`create_vehicle` and :data:`JACOBIAN_EVERY_STEP` up here, so that a
replacement set on this module (as the benchmarks and validation scripts do) takes effect.
"""

from __future__ import annotations

from ..methods.registry import spec_of
from .contact import pre_step_hooks
# the vehicle's parts (re-exported: every import path of exurail.mbs.vehicle keeps working)
from .vehicle_assembly import (BodyIndices, VehicleIndices, create_bogie_frame, create_car_body,
                               create_vehicle)
from .vehicle_records import CURVE_COLUMNS, RAW_SIDE, recorded_columns, vehicle_columns
from .vehicle_layout import on_curve, vehicle_design, vehicle_start

__all__ = [
    # vehicle_assembly
    "BodyIndices", "VehicleIndices", "create_bogie_frame", "create_car_body", "create_vehicle",
    # vehicle_records
    "CURVE_COLUMNS", "RAW_SIDE", "recorded_columns", "vehicle_columns",
    # vehicle_layout
    "on_curve", "vehicle_design", "vehicle_start",
    # this module
    "JACOBIAN_EVERY_STEP", "NEWTON_CONTRACTIVITY", "REFERENCE_RHO", "simulate_vehicle",
]


# -------------------------------------------------------------------------------------------
# one simulation of a vehicle model
# -------------------------------------------------------------------------------------------
#: generalized-alpha spectral radius of the reference model (as the single wheelset's)
REFERENCE_RHO = 0.8
#: the constraint methods' Newton policy: the Jacobian renewed at the start of every step,
#: modified Newton allowed to go on contracting by 0.95 per iteration (as the single
#: wheelset's). Kept across steps and renewed below a contraction of 0.1 (False, 0.1) it costs
#: about 20-28 % less CPU but moved the 60 m comparison beyond its stated tolerance (so did a
#: tighter Newton tolerance with these settings), and against a converged run (tolerance 1e-10)
#: it is less accurate than this policy in every case tried (criterion N2, 2026-12-17): not
#: adopted; docs/benchmarks.md
JACOBIAN_EVERY_STEP = True
NEWTON_CONTRACTIVITY = 0.95



def simulate_vehicle(model, track, method, irr, profile: str = "", progress: bool = True):
    """One simulation of a vehicle model.

    Builds the vehicle of ``model.vehicle`` (:func:`create_vehicle`) with ``method`` on ``irr``,
    starting at :func:`vehicle_start`, at the model's ``speed_mps`` over its ``distance_m``, and
    records a row every ``output_step_s`` (the constraint methods with ``step_s``; the reference
    with ``reference_step_s`` and the spectral radius :data:`REFERENCE_RHO`). Never raises for a
    run that stops early: the result is ``incomplete`` with the cause.

    Parameters
    ----------
    model : Model
        a vehicle model (``model.vehicle`` set)
    track : WheelsetTrack
        the wheelset-track geometry of the run (the method is built on it)
    method : ContactMethod
        the contact method
    irr : Irregularities
        the track irregularities
    profile : str
        the wheel profile's name, for labels and the result
    progress : bool
        show a progress display on stderr

    Returns
    -------
    RunResult
        the columns of :func:`recorded_columns`
        (:func:`exurail.scenarios.vehicle_run.vehicle_assessment` derives the CSV's others);
        its ``vehicle`` attribute holds the :class:`VehicleIndices`
    """
    import math
    import time

    import numpy as np

    import exudyn as exu

    from ..errors import SimulationError
    from ..mechanics.polach import creep_law_options
    from ..methods.contact_forces import OUT_KEYS
    from ..outputs.progress import Progress
    from ..outputs.results import RunResult
    from .simulate import (_warm_up, flight_line, stop_message, warn_initial_status,
                           warn_liftoff_window)
    from .wheelset import simulation_settings, state_time, system_unknowns

    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "vehicles (exurail run of a vehicle model)")
    K = {k: i for i, k in enumerate(OUT_KEYS)}
    t_setup = time.perf_counter()
    polach, friction = creep_law_options(model["polach"], model["creep_law"], model["friction"])
    speed = model["speed_mps"]
    end_time = model["distance_m"] / speed
    x0 = vehicle_start(model, irr)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    constrained = spec_of(method).constrained
    design = vehicle_design(model, x0)
    if design is not None:
        from ..modelfile import refuse_linear_implicit
        refuse_linear_implicit(model, f"a vehicle on curved track (curve_radius_m = "
                                      f"{float(model['curve_radius_m']):g} m)")
    veh = create_vehicle(mbs, model.vehicle, method, irr, speed, x0, y0_m=model["y0_m"],
                         yaw0_rad=model["yaw0_rad"], friction=friction,
                         young=model["young_Pa"], poisson=model["poisson"], polach=polach,
                         normal_forces=model["normal_forces"] if constrained else "multiplier",
                         liftoff_window=model["liftoff_window_s"], design=design,
                         distance_m=model["distance_m"], integration=model["integration"])
    ws = veh.wheelsets
    label = f"run {profile}/{method.name}"
    initial_status = [int(getattr(c, "initial_status", 0)) for c in ws]
    warn_initial_status(label, initial_status)
    if not constrained:
        warn_liftoff_window(label, model)
    i_q = (K["force_Z_left"], K["force_Z_right"])
    i_y = (K["force_Y_left"], K["force_Y_right"])
    coords = exu.OutputVariableType.Coordinates
    acc = exu.OutputVariableType.Acceleration
    node_b = veh.car_body.node
    x_b = veh.car_body.x_m
    rows = []
    state = {"next": 0.0}
    prog = Progress(f"run {profile}/{method.name}", enabled=progress)

    # per wheelset, the indices in its outputs of the recorded per-wheel quantities (RAW_SIDE,
    # left then right), after Q left and right and Y left and right (Y left's sign changed
    # below: positive outward on both rails)
    i_raw = [K[f"{k}_{side}"] for side in ("left", "right") for k, _f in RAW_SIDE]

    def row(mbs_, t):
        qb = mbs_.GetNodeOutput(node_b, coords).tolist()
        r = [t, x_b + qb[0]]
        if design is not None:
            # in the canted local rail frames: y in the track plane relative to the local centre
            # line, the yaw relative to the local tangent (the angle of attack)
            qc = veh.contact.rail_state(*veh.contact.coordinates(mbs_))[0]
        for k, c in enumerate(ws):
            if design is not None:
                q = [0.0, float(qc[6 * k + 1]), 0.0, 0.0, float(qc[6 * k + 4])]
            else:
                q = mbs_.GetNodeOutput(c.node, coords).tolist()
            o = c.last.tolist()          # Python floats: the values of float(c.last[i])
            # y relative to the design centre line (tangent track: y = 0); aoa the yaw
            r += [q[1], q[4], o[i_q[0]], o[i_q[1]], -o[i_y[0]], o[i_y[1]]]
            r += [o[i] for i in i_raw]
        a = mbs_.GetNodeOutput(node_b, acc).tolist()
        r += [a[1], a[2], qb[1], qb[2]]
        if not all(map(math.isfinite, r)):
            raise SimulationError(f"the run stopped at t = {t:.4f} s: the state is not finite "
                                  "(NaN)")
        return r

    def record(mbs_, t_call):
        # the pre-step gets the time at the end of the coming step, the state at its start
        # (whose time is the step's start: a repeated step calls again with an earlier end)
        t = state_time(mbs_)
        if t + 1e-12 < state["next"]:
            return True
        state["next"] += model["output_step_s"]
        rows.append(row(mbs_, t))
        prog(t / end_time)
        return True

    pre_step_hooks(mbs).hooks.append(record)
    mbs.Assemble()
    n = system_unknowns(mbs)
    if constrained:
        ss = simulation_settings(end_time, model["step_s"],
                                 jacobian_every_step=JACOBIAN_EVERY_STEP,
                                 contractivity=NEWTON_CONTRACTIVITY, unknowns=n)
        _warm_up(mbs, veh.contact, constrained=True)
    else:
        ss = simulation_settings(end_time, model["reference_step_s"],
                                 spectral_radius=REFERENCE_RHO, initial_accelerations=False,
                                 unknowns=n)
        for c in ws:
            _warm_up(mbs, c, constrained=False)
    setup_s = time.perf_counter() - t_setup
    status, message = "complete", ""
    t0 = time.perf_counter()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
        # the last state's outputs and checks, judged like every step's (a bad final state
        # ends the run incomplete with the rows recorded, as a stop during the solve)
        for c in (ws if veh.contact is None else [veh.contact]):
            c.pre_step(mbs, end_time)
        rows.append(row(mbs, end_time))
    except Exception as exc:  # Exudyn wraps user-function errors in ModelError
        status = "incomplete"
        message = stop_message(exc, rows[-1][0] if rows else 0.0)
    finally:
        exu.config.printToConsole = True
    wall = time.perf_counter() - t0
    elements = {id(e): e for e in [*ws, veh.contact] if e is not None}.values()
    jams = [x for e in elements for x in getattr(e, "jam_x", ())]     # friction-clip steps
    clips = f" ({len(jams)} friction-clip steps)" if jams else ""
    if status == "complete":
        prog(1.0, clips.strip())
    elif progress:
        prog.stream.write(f"\n{prog.label}: stopped: {message}{clips}\n")
    cols = recorded_columns(len(ws))
    arr = np.array(rows) if rows else np.zeros((0, len(cols)))
    data = {c: arr[:, j] for j, c in enumerate(cols)}
    if design is not None:
        # the curve's columns at the car body's station (the single wheelset's names)
        xb, grav = data["x_m"], model.vehicle.wheelset.gravity
        data["uncompensated_acc_mps2"] = design.uncompensated_acceleration(xb, speed, grav)
        data["curvature_1pm"] = design.curvature(xb)
        data["cant_angle_rad"] = design.cant_angle(xb)
    simulated = float(data["t_s"][-1]) if arr.size else 0.0
    res = RunResult(profile, method.name, data, status, message, wall, simulated, setup_s,
                    failed_iterates=sum(int(getattr(e, "failed_iterates", 0)) for e in elements),
                    initial_status=initial_status, jam_x_m=jams)
    # the reference: per wheelset (a constraint method's vehicle stops on a lift-off: None)
    if all(hasattr(c, "flight_report") and c.flight_report() is not None for c in ws):
        res.flights = [c.flight_report() for c in ws]
        if progress:
            for k, f in enumerate(res.flights):
                prog.stream.write(f"{prog.label}: wheelset {k}: {flight_line(f)}\n")
    res.vehicle = veh
    res.friction = float(friction)          # the friction of the Nadal limits
    res.speed_mps = float(speed)
    return res
