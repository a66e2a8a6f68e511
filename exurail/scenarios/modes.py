"""Modes of a model's quasi-linearised system (``exurail modes``; issue 11, deliverable 7).

A vehicle model: :func:`exurail.vehicle.modes.linear_vehicle` with, per wheelset, the contact
method's quasi-linear wheelset (:func:`exurail.methods.stability.linear_model_of_method`) at the
amplitude A and the static wheel load; a single or restrained wheelset model: the 2-DOF
:class:`~exurail.methods.stability.LinearWheelset` of ``exurail critical-speed``, whose modes
are all "wheelset kinematic". The vehicle's linear critical speed
(:func:`vehicle_linear_critical_speed`): the lowest speed at which any of its modes crosses
zero damping (:meth:`~exurail.vehicle.modes.LinearVehicle.least_damped_eigenvalue`; changed after
the 2026-12-16 review, which found a car-body mode growing first); the crossing of the
wheelset-kinematic, bogie-yaw and bogie-lateral modes alone is kept as the hunting crossing
(:func:`vehicle_hunting_critical_speed`).
"""

from __future__ import annotations

import math

import numpy as np

from ..methods.stability import DEFAULT_AMPLITUDE, critical_speed, linear_model_of_method
from ..modelfile import Model
from ..vehicle.modes import (VOCABULARY, is_oscillatory, linear_vehicle,
                             primary_bending_and_shear)


def vehicle_contact_model(model: Model, method, amplitude: float = DEFAULT_AMPLITUDE):
    """The quasi-linear wheelset contact of a vehicle model's wheelsets.

    Parameters
    ----------
    model : Model
        a vehicle model (``model.vehicle`` set)
    method : object
        a constrained contact method (lut, expfit, conicity)
    amplitude : float
        amplitude of the quasi-linearisation [m]

    Returns
    -------
    exurail.methods.stability.LinearWheelset
        no springs of its own; creep coefficients at the static wheel load (the axle carries
        its weight and two axleboxes' static load)
    """
    v = model.vehicle
    ws = v.wheelset
    weight = 2.0 * v.static_wheel_load_N()
    return linear_model_of_method(
        method, ws.mass, ws.inertia_yaw, weight, inertia_roll=ws.inertia_roll,
        inertia_spin=ws.inertia_spin, amplitude=amplitude, young=model["young_Pa"],
        poisson=model["poisson"])


def _wheelset_modes(lm, speed):
    M, D, K = lm.matrices(speed)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    out = []
    for lj in sorted(lam, key=lambda z: -z.real):
        osc = is_oscillatory(lj)
        if osc and lj.imag < 0:
            continue
        a = abs(lj)
        out.append({"frequency_Hz": float(a / (2 * math.pi)),
                    "damping_ratio": float(-lj.real / a) if a > 0 else 0.0,
                    "description": "wheelset kinematic", "real_1ps": float(lj.real),
                    "imag_1ps": float(abs(lj.imag)), "oscillatory": osc})
    return out


def modes_of_model(model: Model, method, speed: float,
                   amplitude: float = DEFAULT_AMPLITUDE) -> dict:
    """The ``exurail modes`` document.

    Parameters
    ----------
    model : Model
        a vehicle, single-wheelset or restrained-wheelset model
    method : object
        a constrained contact method (its geometry gives the equivalent conicity at
        ``amplitude``, the gravitational stiffness and the ellipse of f11, f22, f23)
    speed : float
        running speed [m/s]
    amplitude : float
        amplitude of the quasi-linearisation [m] (default 3 mm)

    Returns
    -------
    dict
        ``modes``: the oscillatory modes, slowest decay (largest Re lambda) first, each with
        ``frequency_Hz``
        (undamped ``|lambda| / 2 pi``), ``damping_ratio`` (``-Re lambda / |lambda|``),
        ``description`` (:data:`exurail.vehicle.modes.VOCABULARY`, prefixed "front"/"rear"
        where it applies), ``real_1ps``, ``imag_1ps`` [1/s]; ``overdamped``: the real
        eigenvalues in the same form; ``linear_model``: the contact linearisation; for a
        vehicle ``primary``: the primary suspension's bending and shear stiffness
        (:func:`exurail.vehicle.modes.primary_bending_and_shear`)
    """
    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "exurail modes (the contact linearised with the "
                                    "equivalent conicity)")
    from ..modelfile import refuse_linear_implicit
    refuse_linear_implicit(model, "exurail modes (an eigenvalue analysis: it takes no time "
                                  "steps)")
    if model.vehicle is not None:
        lm = vehicle_contact_model(model, method, amplitude)
        lv = linear_vehicle(model.vehicle, lm)
        modes = lv.modes(speed)
        kind = "vehicle"
    else:
        from .stability import linear_of_model
        lm = linear_of_model(model, method, amplitude)
        modes = _wheelset_modes(lm, speed)
        kind = "wheelset"
    osc = [m for m in modes if m["oscillatory"]]
    over = [m for m in modes if not m["oscillatory"]]
    for m in modes:
        m.pop("oscillatory")
    doc = {"modes": osc, "overdamped": over, "speed_mps": float(speed),
           "conicity_amplitude_m": float(amplitude), "model": model.source or model.name,
           "model_kind": kind, "method": method.name, "vocabulary": list(VOCABULARY),
           "linear_model": dict(lm.info)}
    if model.vehicle is not None:
        doc["primary"] = primary_bending_and_shear(model.vehicle)
    return doc


def vehicle_linear_critical_speed(model: Model, method, amplitude: float = DEFAULT_AMPLITUDE,
                                  v_min: float = 0.5, v_max: float = 150.0, n_scan: int = 150):
    """The vehicle's linear critical speed.

    Parameters
    ----------
    model : Model
        a vehicle model
    method : object
        a constrained contact method
    amplitude : float
        amplitude of the quasi-linearisation [m]
    v_min, v_max : float
        the speed range scanned [m/s]
    n_scan : int
        speeds in the bracketing scan

    Returns
    -------
    tuple
        ``(result, linear_vehicle)``: the :class:`~exurail.methods.stability.CriticalSpeed`
        where the least damped eigenvalue of all modes
        (:meth:`~exurail.vehicle.modes.LinearVehicle.least_damped_eigenvalue`) crosses zero
        from below (``brentq``), its frequency [Hz]; and the linear vehicle
    """
    lm = vehicle_contact_model(model, method, amplitude)
    lv = linear_vehicle(model.vehicle, lm)
    return vehicle_critical_speed_of(lv, v_min, v_max, n_scan), lv


def vehicle_critical_speed_of(lv, v_min: float = 0.5, v_max: float = 150.0, n_scan: int = 150):
    """The linear critical speed of a linear vehicle: the first zero crossing of any mode.

    Parameters
    ----------
    lv : exurail.vehicle.modes.LinearVehicle
        the linear vehicle
    v_min, v_max : float
        the speed range scanned [m/s]
    n_scan : int
        speeds in the bracketing scan

    Returns
    -------
    exurail.methods.stability.CriticalSpeed
        speed [m/s] and frequency [Hz]
    """
    return critical_speed(lv, v_min, v_max, n_scan, eigenvalue=lv.least_damped_eigenvalue)


def vehicle_hunting_critical_speed(lv, v_min: float = 0.5, v_max: float = 150.0,
                                   n_scan: int = 150):
    """The crossing of the hunting candidates only (wheelset kinematic, bogie yaw / lateral).

    The vehicle's linear critical speed before the 2026-12-16 review
    (:meth:`~exurail.vehicle.modes.LinearVehicle.kinematic_eigenvalue`), kept as a second
    number (``linear_hunting_mps``).

    Parameters
    ----------
    lv : exurail.vehicle.modes.LinearVehicle
        the linear vehicle
    v_min, v_max : float
        the speed range scanned [m/s]
    n_scan : int
        speeds in the bracketing scan

    Returns
    -------
    exurail.methods.stability.CriticalSpeed
        speed [m/s] and frequency [Hz]
    """
    return critical_speed(lv, v_min, v_max, n_scan)


def linear_mode_keys(lv, cs, hunting, prefix: str = "linear") -> dict:
    """The JSON keys of a vehicle's linear result besides ``linear_mps`` / ``frequency_Hz``.

    Parameters
    ----------
    lv : exurail.vehicle.modes.LinearVehicle
        the linear vehicle
    cs : exurail.methods.stability.CriticalSpeed
        the all-mode crossing (:func:`vehicle_critical_speed_of`)
    hunting : exurail.methods.stability.CriticalSpeed
        the hunting candidates' crossing (:func:`vehicle_hunting_critical_speed`)
    prefix : str
        the keys' prefix (``linear`` or ``linear_polach2005``)

    Returns
    -------
    dict
        ``<prefix>_mode`` (the description of the mode crossing at ``cs``, None without a
        crossing), ``<prefix>_mode_energy_share``, ``<prefix>_hunting_mps``,
        ``<prefix>_hunting_frequency_Hz``, ``<prefix>_hunting_mode``, and
        ``<prefix>_zero_eigenvalues_excluded`` (at the scan's lowest speed)
    """
    out = {}
    for key, c, pick in ((prefix, cs, lv.least_damped_mode),
                         (f"{prefix}_hunting", hunting, None)):
        mode = None
        if c.speed:
            if pick is not None:
                mode = pick(c.speed)
            else:
                lam = lv.kinematic_eigenvalue(c.speed)
                mode = min(lv.modes(c.speed), key=lambda m: abs(
                    complex(m["real_1ps"], m["imag_1ps"]) - lam))
        out[f"{key}_mode"] = mode["description"] if mode else None
        if key == prefix:
            out[f"{key}_mode_energy_share"] = (
                {b: round(x, 4) for b, x in mode["energy_share"].items()} if mode else None)
        else:
            out[f"{key}_mps"] = c.speed
            out[f"{key}_frequency_Hz"] = c.frequency
    out[f"{prefix}_zero_eigenvalues_excluded"] = lv.zero_eigenvalue_count(
        cs.scan_mps[0] if cs.scan_mps else 0.5)
    return out


def vehicle_critical_speed_document(model: Model, method,
                                    amplitude: float = DEFAULT_AMPLITUDE) -> dict:
    """The ``exurail critical-speed`` document of a vehicle model (linear part only).

    Parameters
    ----------
    model : Model
        a vehicle model
    method : object
        a constrained contact method
    amplitude : float
        amplitude of the quasi-linearisation [m]

    Returns
    -------
    dict
        ``linear_mps`` [m/s], ``frequency_Hz`` [Hz] (the first zero crossing of any mode),
        ``linear_mode`` and the other keys of :func:`linear_mode_keys` (``linear_hunting_mps``,
        ``linear_hunting_frequency_Hz``: the hunting candidates alone), ``nonlinear_mps`` (None:
        not searched for a vehicle), ``nonlinear_note``, ``linear_note``, the modes at 0.5 ... 1.5 times the
        critical speed (``modes_over_speed``) and the contact linearisation
    """
    cs, lv = vehicle_linear_critical_speed(model, method, amplitude)
    hunting = vehicle_hunting_critical_speed(lv)
    keys = linear_mode_keys(lv, cs, hunting)
    lam = lv.contact.info
    if cs.speed:
        note = (f"the least damped of all modes of the 23-DOF linear vehicle crosses zero "
                f"damping at {cs.speed:.3f} m/s ({cs.frequency:.3f} Hz, "
                f"'{keys['linear_mode']}'); the wheelset-kinematic / bogie-yaw / bogie-lateral "
                f"modes alone at {hunting.speed if hunting.speed is None else round(hunting.speed, 3)}"
                f" m/s (linear_hunting_mps); lambda_e({amplitude * 1e3:g} mm) = "
                f"{lam['conicity']:.4f}, f11 = {lam['f11_N']:.4g} N, f22 = {lam['f22_N']:.4g} N "
                "at the static wheel load")
    else:
        note = cs.note
    ref = cs.speed if cs.speed else 30.0
    over = []
    for f in (0.5, 0.75, 0.95, 1.0, 1.05, 1.25, 1.5):
        ms = lv.modes(f * ref)
        for m in ms:
            m.pop("energy_share", None)
        over.append({"speed_mps": f * ref, "modes": [m for m in ms if m["oscillatory"]]})
    return {"linear_mps": cs.speed, "frequency_Hz": cs.frequency, **keys, "nonlinear_mps": None,
            "nonlinear_note": "not searched for a vehicle model: exurail critical-speed computes "
                              "the vehicle's linear critical speed only (exurail modes gives its "
                              "modes)", "linear_note": note, "modes_over_speed": over,
            "linear_model": dict(lam), "model": model.source or model.name,
            "method": method.name}
