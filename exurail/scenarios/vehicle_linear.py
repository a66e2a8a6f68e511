"""The linear part of a vehicle's critical-speed document (issue 13, vehicle part): Kalker's
linear critical speed, the same with the Polach 2005 law's small-creepage slope, and the curve
over the amplitude of the quasi-linearisation.

The linear vehicle and its modes are :mod:`exurail.vehicle.modes`'s, its critical speed
:mod:`exurail.scenarios.modes`'s; the non-linear search that follows is
:mod:`exurail.scenarios.vehicle_stability`'s.
"""

from __future__ import annotations

from ..errors import InputError
from ..mechanics.polach import POLACH_PRESETS
from ..modelfile import Model


def polach_creep_slope(model: Model) -> float:
    """The small-creepage slope of the model's Polach law relative to Kalker's linear one.

    Polach (2005) at small ``ε``: ``F -> (2 Q mu / pi) (k_A + k_S) ε``, the 1999 law (``k_A =
    k_S = 1``) gives Kalker's ``G a b C ξ``: the ratio is ``(k_A + k_S) / 2`` (dry 0.7, wet 0.2).

    Parameters
    ----------
    model : Model
        the model (its ``polach`` key)

    Returns
    -------
    float
        the factor on the creep coefficients f11, f22 [-] (1 for ``polach = 1999``); not on
        the spin coefficient f23: the kernel's small-spin force ``G (ab)^1.5 c23 phi`` has no
        k_A / k_S factor (corrected after the 2026-12-16 review, which found f23 scaled too)
    """
    if model["polach"] == "1999" or model["creep_law"] == "kalker_linear":
        return 1.0          # (kalker_linear: Kalker's coefficients themselves, no k_A / k_S)
    p = POLACH_PRESETS[model["polach"]]
    return 0.5 * (p.ka + p.ks)


def polach_creep_scales(model: Model) -> dict:
    """The factors of the linear creep coefficients for the model's Polach law.

    Parameters
    ----------
    model : Model
        the model: its ``polach`` and ``creep_law`` keys choose the factor

    Returns
    -------
    dict
        ``{"f11": k, "f22": k, "f23": 1.0}`` with ``k`` = :func:`polach_creep_slope` (the spin
        coefficient unscaled: the kernel's small-spin force has no k_A / k_S factor)
    """
    k = polach_creep_slope(model)
    return {"f11": k, "f22": k, "f23": 1.0}


def add_amplitude_curve(doc: dict, model: Model, method, amplitudes=None) -> dict:
    """Add the wheelset document's keys to a vehicle document (review of 2026-12-16).

    ``conicity_curve``: per amplitude A (default the wheelset's, 1 ... 5 mm) the equivalent
    conicity λe(A) and the linear vehicle's critical speed and frequency with it (or ``error``);
    ``eigenvalues_over_speed``: the entries of ``modes_over_speed`` (kept, the former name: an
    alias) each with ``eigenvalues_1ps``, the ``[real, imag]`` pairs [1/s] of its (oscillatory)
    modes, as the wheelset's.

    Parameters
    ----------
    doc : dict
        the document of :func:`exurail.scenarios.modes.vehicle_critical_speed_document`
    model : Model
        the vehicle model
    method : ContactMethod
        the constrained method of the linear part
    amplitudes : sequence of float or None
        the amplitudes [m]; None: :data:`exurail.methods.stability.CURVE_AMPLITUDES`

    Returns
    -------
    dict
        ``doc``, changed
    """
    from ..methods.stability import CURVE_AMPLITUDES, critical_speed
    from ..vehicle.modes import linear_vehicle
    from .modes import vehicle_contact_model
    curve = []
    for a in (CURVE_AMPLITUDES if amplitudes is None else amplitudes):
        try:
            lm = vehicle_contact_model(model, method, a)
            c = critical_speed(linear_vehicle(model.vehicle, lm))
            curve.append({"amplitude_m": float(a), "conicity": float(lm.conicity),
                          "linear_mps": c.speed, "frequency_Hz": c.frequency})
        except InputError as exc:            # e.g. no oscillation of that amplitude
            curve.append({"amplitude_m": float(a), "error": str(exc)})
    doc["conicity_curve"] = curve
    over = doc.get("modes_over_speed") or []
    doc["eigenvalues_over_speed"] = [
        dict(e, eigenvalues_1ps=[[float(m["real_1ps"]), float(m["imag_1ps"])]
                                 for m in e["modes"]]) for e in over]
    return doc


def vehicle_linear_document(model: Model, method, amplitude: float, linear_method=None):
    """The linear part of the ``exurail critical-speed`` document of a vehicle model.

    :func:`exurail.scenarios.modes.vehicle_critical_speed_document` (Kalker's linear creep
    coefficients), the method, friction and Polach law, the curve over the amplitude
    (:func:`add_amplitude_curve`) and, for ``polach = dry | wet``, ``linear_polach2005_mps``,
    ``linear_polach2005_frequency_Hz`` and the mode keys with the creep coefficients scaled by
    the 2005 law's small-creepage slope (:func:`polach_creep_scales`).

    Parameters
    ----------
    model : Model
        the vehicle model (its ``polach`` and ``friction``)
    method : ContactMethod
        the method named in the document (``method``); the linear part's too unless
        ``linear_method``
    amplitude : float
        the amplitude A of the quasi-linearisation [m]
    linear_method : ContactMethod or None
        the constrained method whose geometry is linearised instead (stated in
        ``linear_note``), or None

    Returns
    -------
    tuple
        the document (dict) and the wheelsets' quasi-linear contact model at ``amplitude``
        (:func:`exurail.scenarios.modes.vehicle_contact_model`)
    """
    from dataclasses import replace

    from ..vehicle.modes import linear_vehicle
    from .modes import (linear_mode_keys, vehicle_contact_model, vehicle_critical_speed_document,
                        vehicle_critical_speed_of, vehicle_hunting_critical_speed)

    lin = method if linear_method is None else linear_method
    doc = vehicle_critical_speed_document(model, lin, amplitude)
    if lin is not method:
        doc["linear_note"] += (f" (the linear part from the '{lin.name}' method's geometry on the "
                               f"same profiles; the non-linear runs use '{method.name}')")
        doc["linear_method"] = lin.name
    doc["method"] = method.name
    doc["friction"] = float(model["friction"])
    doc["polach"] = model["polach"]
    lm = vehicle_contact_model(model, lin, amplitude)
    add_amplitude_curve(doc, model, lin)
    k = polach_creep_slope(model)
    if k != 1.0:
        sc = polach_creep_scales(model)
        lm2 = replace(lm, **{c: getattr(lm, c) * f for c, f in sc.items()})
        lv2 = linear_vehicle(model.vehicle, lm2)
        cs = vehicle_critical_speed_of(lv2)
        hunt = vehicle_hunting_critical_speed(lv2)
        doc["linear_polach2005_mps"] = cs.speed
        doc["linear_polach2005_frequency_Hz"] = cs.frequency
        doc.update(linear_mode_keys(lv2, cs, hunt, "linear_polach2005"))
        doc["linear_note"] += (f"; with Polach 2005 '{model['polach']}' the small-creepage "
                               f"slope is (k_A + k_S)/2 = {k:g} of Kalker's "
                               f"(f11, f22; the spin's f23 unscaled): linear V_c "
                               f"{cs.speed if cs.speed is None else round(cs.speed, 3)} m/s "
                               f"('{doc['linear_polach2005_mode']}', linear_polach2005_mps; "
                               f"the hunting candidates alone: "
                               f"{hunt.speed if hunt.speed is None else round(hunt.speed, 3)} m/s)")
    return doc, lm
