"""Critical-speed maps (issue 13, item 5): the linear critical speed and the damping ratio of the
kinematic (hunting) mode over speed x a parameter, one case per parameter value, run through
:func:`exurail.scenarios.executors.make_executor` (local processes or Dask) or serially.

Parameters (:data:`MAP_PARAMETERS`):

* ``conicity``: the equivalent conicity lambda_e of the quasi-linear contact (a wheelset model's
  :class:`~exurail.methods.stability.LinearWheelset`, or every wheelset of a vehicle's linear
  model), the other coefficients as at the model's amplitude: the roll slope rho, the
  gravitational stiffness k_g and the spin slope are kept fixed
  (:func:`~exurail.methods.stability.with_conicity`), a sensitivity to lambda alone;
* ``primary_yaw_stiffness_Nmprad`` (vehicles): the primary yaw ("bending") stiffness per
  wheelset ``k_psi = 2 k_x d^2``, set through the axleboxes' longitudinal stiffness
  ``k_x = k_psi / (2 d^2)``.

The quasi-linear contact is built once here (it needs the contact method's tables); each case
gets it and its parameter value, builds its linear model and returns plain data: the critical
speed and frequency (:func:`exurail.methods.stability.critical_speed`) and the damping ratio at
every speed of the map (:func:`exurail.methods.stability.root_locus`) of the same eigenvalue: a
vehicle's least damped of all modes, as its ``linear_mps`` (a wheelset's kinematic mode); the
hunting candidates' crossing alone is ``hunting_mps`` (review of 2026-12-16: the damping map
followed the hunting candidates while ``linear_mps`` followed all modes).
"""

from __future__ import annotations

from concurrent.futures import as_completed
from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..methods.stability import DEFAULT_AMPLITUDE, critical_speed, root_locus, with_conicity
from ..modelfile import Model
from ..outputs.progress import Progress

#: the map parameter of the equivalent conicity (not a contact method's name)
MAP_CONICITY = "conicity"
#: parameter -> (label with unit, which models)
MAP_PARAMETERS = {
    MAP_CONICITY: ("equivalent conicity lambda_e [-]", ("wheelset", "vehicle")),
    "primary_yaw_stiffness_Nmprad": ("primary yaw stiffness per wheelset k_psi [N m/rad]",
                                     ("vehicle",)),
}


def map_case(params: dict) -> dict:
    """One case of a map: one parameter value (a module-level function: it runs in a worker).

    Parameters
    ----------
    params : dict
        ``parameter``, ``value``, ``speeds_mps`` (list), ``contact`` (the quasi-linear
        LinearWheelset) and, for a vehicle, ``vehicle`` (its description)

    Returns
    -------
    dict
        ``value``, ``linear_mps`` [m/s] (or None), ``frequency_Hz`` [Hz] (or None),
        ``hunting_mps`` (the hunting candidates' crossing; a wheelset's: ``linear_mps``),
        ``damping_ratio`` (list over ``speeds_mps``, of ``linear_mps``'s eigenvalue) [-]
    """
    from ..vehicle.modes import linear_vehicle
    contact, value, vehicle = params["contact"], float(params["value"]), params.get("vehicle")
    if params["parameter"] == MAP_CONICITY:
        contact = with_conicity(contact, value)
    elif params["parameter"] == "primary_yaw_stiffness_Nmprad":
        p = vehicle.primary
        vehicle = replace(vehicle, primary=replace(
            p, stiffness_x_Npm=value / (2.0 * p.lateral_semi_spacing_m ** 2)))
    else:
        raise InputError(f"map parameter '{params['parameter']}' is unknown; expected one of "
                         f"{', '.join(MAP_PARAMETERS)}")
    m = contact if vehicle is None else linear_vehicle(vehicle, contact)
    # a vehicle: the first zero crossing of any mode, as its linear_mps (review 2026-12-16),
    # and the damping ratio of that same eigenvalue; the hunting candidates' crossing apart
    eig = m.kinematic_eigenvalue if vehicle is None else m.least_damped_eigenvalue
    cs = critical_speed(m, eigenvalue=None if vehicle is None else eig)
    rl = root_locus(m, params["speeds_mps"], eigenvalue=eig)
    hunt = cs if vehicle is None else critical_speed(m)
    return {"value": value, "linear_mps": cs.speed, "frequency_Hz": cs.frequency,
            "hunting_mps": hunt.speed,
            "damping_ratio": [float(z) for z in rl["damping_ratio"]]}


def critical_speed_map(model: Model, method, parameter: str, values, speeds, executor=None,
                       amplitude: float = DEFAULT_AMPLITUDE, progress: bool = True) -> dict:
    """The critical-speed map of a model over ``parameter`` (module docstring).

    Parameters
    ----------
    model : Model
        a wheelset (restrained or single) or vehicle model
    method : ContactMethod
        a constrained contact method (its geometry gives the quasi-linear contact)
    parameter : str
        one of :data:`MAP_PARAMETERS` fitting the model
    values : sequence of float
        the parameter's values, each > 0 (conicity >= 0)
    speeds : sequence of float
        the speeds of the damping-ratio map [m/s], each > 0
    executor : concurrent.futures.Executor or None
        where the cases run (:func:`exurail.scenarios.executors.make_executor`); None: here,
        one after the other
    amplitude : float
        amplitude of the quasi-linearisation [m]
    progress : bool
        a progress display on stderr

    Returns
    -------
    dict
        ``parameter``, ``parameter_label``, ``values``, ``speeds_mps``, ``linear_mps``,
        ``frequency_Hz`` and ``hunting_mps`` (lists over the values), ``damping_ratio`` (values x
        speeds, of the eigenvalue ``linear_mps`` follows), ``model``,
        ``method``, ``model_value`` (the model's own value of the parameter)

    Raises
    ------
    InputError
        an unknown parameter, one that does not fit the model, or bad values or speeds
    """
    kind = "vehicle" if model.vehicle is not None else "wheelset"
    if parameter not in MAP_PARAMETERS:
        raise InputError(f"--map {parameter}: unknown; expected one of "
                         f"{', '.join(MAP_PARAMETERS)}")
    if kind not in MAP_PARAMETERS[parameter][1]:
        raise InputError(f"--map {parameter}: not a parameter of a {kind} model (expected "
                         f"{', '.join(p for p, v in MAP_PARAMETERS.items() if kind in v[1])})")
    values = [float(v) for v in values]
    speeds = [float(v) for v in speeds]
    if not values or not all(np.isfinite(v) and v >= 0 for v in values):
        raise InputError(f"--map-values {values!r}: expected one or more numbers >= 0")
    if parameter != MAP_CONICITY and not all(v > 0 for v in values):
        raise InputError(f"--map-values {values!r}: a stiffness must be positive")
    if not speeds or not all(np.isfinite(v) and v > 0 for v in speeds):
        raise InputError(f"map speeds {speeds!r}: expected one or more positive speeds [m/s]")
    if kind == "vehicle":
        from .modes import vehicle_contact_model
        contact = vehicle_contact_model(model, method, amplitude)
        own = (contact.conicity if parameter == MAP_CONICITY
               else model.vehicle.primary.yaw_stiffness_Nmprad())
        base = {"vehicle": model.vehicle}
    else:
        from .stability import linear_of_model
        contact = linear_of_model(model, method, amplitude)
        own = contact.conicity
        base = {}
    cases = [dict(base, parameter=parameter, value=v, speeds_mps=speeds, contact=contact)
             for v in values]
    prog = Progress(f"critical-speed map over {parameter}", enabled=progress)
    out = [None] * len(cases)
    if executor is None:
        for i, c in enumerate(cases):
            out[i] = map_case(c)
            prog((i + 1) / len(cases), f"{i + 1}/{len(cases)}: {parameter} = {c['value']:g}")
    else:
        futs = {executor.submit(map_case, c): i for i, c in enumerate(cases)}
        for k, f in enumerate(as_completed(futs), 1):
            i = futs[f]
            out[i] = f.result()
            prog(k / len(cases), f"{k}/{len(cases)}: {parameter} = {cases[i]['value']:g}")
    return {"parameter": parameter, "parameter_label": MAP_PARAMETERS[parameter][0],
            "values": values, "speeds_mps": speeds,
            "linear_mps": [o["linear_mps"] for o in out],
            "frequency_Hz": [o["frequency_Hz"] for o in out],
            "hunting_mps": [o["hunting_mps"] for o in out],
            "damping_ratio": [o["damping_ratio"] for o in out],
            "model": model.source or model.name, "method": method.name, "model_kind": kind,
            "model_value": float(own), "conicity_amplitude_m": float(amplitude)}
