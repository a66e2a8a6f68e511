"""The restrained wheelset in Exudyn (issue 13, ``models/restrained_wheelset``): one wheelset
(:func:`exurail.mbs.contact.create_wheel_rail_contact`, the same contact element as
``exurail run``) on a lateral and a yaw spring-damper to the fixed ground, on ideal tangent track
at a constant speed.

The springs are Exudyn's own ``CoordinateSpringDamper`` connectors between a ground coordinate
and the wheelset node's ``y`` and yaw coordinates (no Python callback, so they cost nothing and
the contact element stays untouched; the yaw coordinate is the node's second Tait-Bryan angle,
which is the yaw about Z to first order in the small roll). The contact element's multiplier
normal forces carry every force on the wheelset, the springs' included. A stiffness and damping
of 0 adds no connector: ``models/single_wheelset`` is the free wheelset.

:func:`run_constant_speed` integrates from a stated disturbance and returns the lateral
position and yaw over time; :func:`growth_rate` measures the oscillation's exponential rate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .user_functions import stop_message
from ..modelfile import Model
from ..vehicle.wheelset import WheelsetParameters


@dataclass
class StabilityRun:
    """One constant-speed run of the restrained wheelset (:func:`run_constant_speed`).

    The time series hold one sample at every solver step (the state at the start of the step; the
    final state is appended when the run completes).

    Parameters
    ----------
    speed : float
        the constant forward speed of the run [m/s]
    t : ndarray
        time of each sample [s]
    y : ndarray
        lateral position of the wheelset centre [m] (absolute; no irregularities, so also
        relative to the track centre line), positive to the left
    yaw : ndarray
        yaw angle [rad] (the node's second Tait-Bryan angle), positive nose to the left
    status : str
        ``"complete"`` or ``"incomplete"`` (the run stopped early)
    message : str
        why an incomplete run stopped (e.g. the lateral position left the method's range); empty
        for a complete run
    wall_s : float
        wall-clock time of the integration [s]
    """

    speed: float
    t: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    status: str
    message: str
    wall_s: float

    def amplitude(self, window_s: float) -> float:
        """The amplitude of the lateral motion: ``max |y|`` over the last ``window_s`` seconds.

        Parameters
        ----------
        window_s : float
            length of the window at the end of the run [s]

        Returns
        -------
        float
            ``max |y|`` over the samples with ``t >= t[-1] - window_s`` [m]; NaN for a run without
            samples
        """
        if self.t.size == 0:
            return float("nan")
        sel = self.t >= self.t[-1] - window_s
        return float(np.max(np.abs(self.y[sel])))


def wheelset_parameters(model: Model) -> WheelsetParameters:
    """The wheelset's mass, inertias, gravity and axle load from a model's keys.

    Parameters
    ----------
    model : Model
        the model (its ``mass_kg``, ``inertia_roll_kgm2``, ``inertia_yaw_kgm2``,
        ``inertia_spin_kgm2``, ``gravity_mps2`` and ``axle_load_N``)

    Returns
    -------
    WheelsetParameters
        the parameters of :func:`exurail.mbs.contact.create_wheel_rail_contact`
    """
    return WheelsetParameters(mass=model["mass_kg"], inertia_roll=model["inertia_roll_kgm2"],
                              inertia_yaw=model["inertia_yaw_kgm2"],
                              inertia_spin=model["inertia_spin_kgm2"],
                              gravity=model["gravity_mps2"], axle_load=model["axle_load_N"])


def add_restraint(mbs, node, ky=0.0, kpsi=0.0, cy=0.0, cpsi=0.0) -> list:
    """Lateral and yaw spring-dampers from a wheelset node to a new ground node.

    Each is an Exudyn ``CoordinateSpringDamper`` between a ground coordinate and the node's
    coordinate 1 (``y``) or 4 (yaw, the second Tait-Bryan angle); a direction whose stiffness and
    damping are both zero gets no connector. The ground node is added in any case.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        the system to add to
    node : int
        the wheelset's node number (a ``NodeRigidBodyRxyz``)
    ky : float
        lateral stiffness [N/m]
    kpsi : float
        yaw stiffness [N m/rad]
    cy : float
        lateral damping [N s/m]
    cpsi : float
        yaw damping [N m s/rad]

    Returns
    -------
    list of int
        the object numbers of the connectors added (lateral first; empty when all four are zero)
    """
    from exudyn.itemInterface import CoordinateSpringDamper, MarkerNodeCoordinate, NodePointGround

    ground = mbs.AddNode(NodePointGround())
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    items = []
    for coordinate, k, c in ((1, ky, cy), (4, kpsi, cpsi)):
        if k == 0.0 and c == 0.0:
            continue
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        items.append(mbs.AddObject(CoordinateSpringDamper(markerNumbers=[m_ground, m],
                                                          stiffness=float(k), damping=float(c))))
    return items


def run_constant_speed(model: Model, method, speed: float, duration: float, y0: float,
                       yaw0: float = 0.0, step: float = 1e-3, spectral_radius: float = 0.9,
                       progress=None) -> StabilityRun:
    """Integrate the restrained wheelset of a model at a constant speed from a disturbance.

    The wheelset of ``model`` (its ``ky_Npm``, ``kpsi_Nmprad``, ``cy_Nspm``, ``cpsi_Nmsprad``,
    masses, axle load, friction, Polach preset and material) with ``method`` on ideal tangent track
    (no irregularities), multiplier normal forces, starting from ``y0``, ``yaw0`` at rest laterally
    with the spin rate ``V / r0``. Generalized-alpha with the fixed ``step`` and
    ``spectral_radius`` (0.9 by default: little numerical damping of the 5 Hz mode;
    ``validation/critical_speed`` has the step study). Never raises for a run that stops early: it
    returns status ``incomplete`` with the cause (an :class:`~exurail.errors.ExurailError` raised
    inside the step, a solver failure, or a non-finite state, whose samples are cut off).

    Parameters
    ----------
    model : Model
        the model (e.g. ``models/restrained_wheelset``)
    method : object
        the contact method (:func:`exurail.methods.registry.make_method`)
    speed : float
        the constant forward speed [m/s], > 0
    duration : float
        simulated time [s], > 0
    y0 : float
        initial lateral offset [m], positive to the left
    yaw0 : float
        initial yaw angle [rad]
    step : float
        fixed time step [s], > 0
    spectral_radius : float
        spectral radius at infinity of the generalized-alpha integrator [-]
    progress : callable or None
        called as ``progress(fraction)`` with the fraction of ``duration`` done; None: no calls

    Returns
    -------
    StabilityRun
        time, lateral position and yaw at every step, the status and the wall-clock time

    Raises
    ------
    InputError
        if ``speed``, ``duration`` or ``step`` is not a positive number
    """
    import exudyn as exu

    from ..track.irregularities import none as no_irregularities
    from .contact import create_wheel_rail_contact, pre_step_hooks
    from .wheelset import simulation_settings, state_time
    from ..mechanics.polach import creep_law_options

    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "the critical-speed search's constant-speed runs "
                                    "(exurail.mbs.restrained.run_constant_speed)")
    from ..modelfile import refuse_linear_implicit
    refuse_linear_implicit(model, "the critical-speed search's constant-speed runs "
                                  "(exurail.mbs.restrained.run_constant_speed; validated with "
                                  "newton steps only)")
    for name, v in (("speed", speed), ("duration", duration), ("step", step)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"run_constant_speed: {name} = {v!r} must be positive")
    params = wheelset_parameters(model)
    polach, friction = creep_law_options(model["polach"], model["creep_law"], model["friction"])
    irr = no_irregularities(speed * duration + 10.0, x_start=0.0)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    element = create_wheel_rail_contact(mbs, method, irr, speed, params, x0=[0.0], y0=y0,
                                        yaw0=yaw0, friction=friction, young=model["young_Pa"],
                                        poisson=model["poisson"], polach=polach,
                                        normal_forces="multiplier",
                                        liftoff_window=model["liftoff_window_s"])
    c = element.wheelsets[0]
    add_restraint(mbs, c.node, model["ky_Npm"], model["kpsi_Nmprad"], model["cy_Nspm"],
                  model["cpsi_Nmsprad"])
    rows = []
    coords = exu.OutputVariableType.Coordinates

    def record(mbs_, t_call):
        t = state_time(mbs_)               # the state's time: the start of the coming step
        if rows and t <= rows[-1][0]:      # a step repeated from the same state
            return True
        q = mbs_.GetNodeOutput(c.node, coords)
        rows.append((t, q[1], q[4]))
        if progress is not None:
            progress(t / duration)
        return True

    pre_step_hooks(mbs).hooks.append(record)
    mbs.Assemble()
    ss = simulation_settings(duration, step, spectral_radius=spectral_radius)
    status, message = "complete", ""
    t0 = time.perf_counter()
    exu.config.printToConsole = False
    try:
        mbs.SolveDynamic(ss)
    except Exception as exc:                 # Exudyn wraps user-function errors in ModelError
        status = "incomplete"
        message = stop_message(exc, rows[-1][0] if rows else 0.0)
    finally:
        exu.config.printToConsole = True
    if status == "complete":
        q = mbs.GetNodeOutput(c.node, coords)
        rows.append((duration, q[1], q[4]))
    arr = np.array(rows) if rows else np.zeros((0, 3))
    if arr.size and not np.all(np.isfinite(arr)):
        ok = np.all(np.isfinite(arr), axis=1)
        arr = arr[:int(np.argmin(ok))] if not ok.all() else arr
        status, message = "incomplete", "the state is not finite (NaN)"
    if progress is not None:
        progress(1.0)
    return StabilityRun(float(speed), arr[:, 0], arr[:, 1], arr[:, 2], status, message,
                        time.perf_counter() - t0)


def growth_rate(t, y, t_start: float = 0.0) -> tuple[float, int]:
    """The exponential rate of an oscillation ``y(t)``, from its successive peaks.

    The peaks are the local maxima of ``|y|`` after ``t_start`` (those of both signs), each
    refined by a parabola through the three samples around it (the time refinement assumes evenly
    spaced samples); the rate is the least-squares slope of ``ln`` of the peak values over their
    times.

    Parameters
    ----------
    t : array_like
        sample times [s]
    y : array_like
        the oscillating signal (any unit; e.g. the lateral position [m])
    t_start : float
        ignore the samples before this time [s]

    Returns
    -------
    rate : float
        the exponential rate [1/s]: positive grows, negative decays; NaN with fewer than 3 peaks
        (or fewer than 5 samples)
    n : int
        the number of peaks used
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    sel = t >= t_start
    t, y = t[sel], y[sel]
    if t.size < 5:
        return float("nan"), 0
    a = np.abs(y)
    i = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    tp, lp = [], []
    for k in i:
        y0, y1, y2 = a[k - 1], a[k], a[k + 1]
        den = y0 - 2 * y1 + y2
        s = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        s = min(max(s, -0.5), 0.5)
        peak = y1 - 0.25 * (y0 - y2) * s
        if peak <= 0:
            continue
        tp.append(t[k] + s * (t[k + 1] - t[k]))
        lp.append(math.log(peak))
    if len(tp) < 3:
        return float("nan"), len(tp)
    slope = np.polyfit(tp, lp, 1)[0]
    return float(slope), len(tp)
