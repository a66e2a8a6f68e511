"""Where a vehicle run starts and on which layout: tangent track or a curve.

:func:`on_curve` (a finite ``curve_radius_m``), :func:`vehicle_start` (the car body's start
station) and :func:`vehicle_design` (the curved layout, checked against the wheelsets' start).
Re-exported by :mod:`exurail.mbs.vehicle`.
"""

from __future__ import annotations

from ..errors import InputError

def on_curve(model) -> bool:
    """Whether the model's layout is curved (``curve_radius_m`` finite; ``inf``: tangent).

    Parameters
    ----------
    model : Model
        the model (its ``curve_radius_m``)

    Returns
    -------
    bool
        True on a curved layout
    """
    import math
    return math.isfinite(float(model["curve_radius_m"]))


def vehicle_start(model, irr) -> float:
    """The car body's start station.

    Parameters
    ----------
    model : Model
        a vehicle model (its ``x0_m``, ``curve_radius_m`` and ``model.vehicle``)
    irr : Irregularities
        the track irregularities of the run

    Returns
    -------
    float
        ``x0_m`` [m]; with ``x0_m = "auto"`` on tangent track the station at which the rearmost
        wheelset (the largest ``|wheelset_x_m|`` behind the car body's centre) starts at the
        first x of the irregularity data, ``irr.x0 + max |wheelset_x_m|``; on a curved layout
        (issue 12) station 0, the layout's start: the car body's ``x_m`` is the station along
        the centre line from there, the rear wheelsets start on the tangent's extension behind
        it (negative stations) and the leading one ``max(wheelset_x_m)`` (10.78 m for the
        Manchester vehicle) into the tangent before the curve
    """
    from ..modelfile import AUTO
    if model["x0_m"] != AUTO:
        return float(model["x0_m"])
    if on_curve(model):
        return 0.0
    span = max(abs(x) for x in model.vehicle.wheelset_x_m)
    return irr.x0 + span


def vehicle_design(model, x0: float):
    """The vehicle model's curved layout, or None for tangent track (``curve_radius_m = inf``).

    :func:`exurail.track.design.design_from_model`, checked with the car body's start and the
    run's distance, then with the leading wheelset's start: every wheelset must start on
    tangent track, so the leading one's station ``x0 + max(wheelset_x_m)`` must not lie beyond
    ``tangent_m`` (the others start behind it, on the tangent, which extends behind station 0).

    Parameters
    ----------
    model : Model
        the vehicle model (its ``[curve]`` keys, ``distance_m``)
    x0 : float
        the car body's start station [m]

    Returns
    -------
    TrackDesign or None
        the layout

    Raises
    ------
    InputError
        naming ``x0_m`` and ``tangent_m`` when the leading wheelset starts beyond the tangent;
        the refusals of :func:`exurail.track.design.design_from_model`
    """
    from ..modelfile import AUTO
    from ..track.design import design_from_model
    if not on_curve(model):
        return None
    d = design_from_model(model, distance=model["distance_m"], start=x0)
    lead = max(model.vehicle.wheelset_x_m)
    tangent = float(model["tangent_m"])
    if x0 + lead > tangent + 1e-9:
        raise InputError(f"{d.source}: the leading wheelset starts at station {x0 + lead:g} m "
                         f"(x0_m = {x0:g} m{' (auto)' if model['x0_m'] == AUTO else ''}, "
                         f"the car body's station, + {lead:g} m), beyond "
                         f"tangent_m = {tangent:g} m: every wheelset must start on tangent track "
                         "(curvature and cant start from tangent track); lower x0_m (the rear "
                         "wheelsets may start at negative stations: the tangent extends behind "
                         "the start) or lengthen tangent_m")
    return d
