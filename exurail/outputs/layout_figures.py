"""The curve's layout drawn beside the report figures over distance (issue 12 item 3).

For a run on a curved layout (``curve_radius_m`` finite) the report figures are drawn over the
station x [m] along the centre line, with a panel of the layout's curvature [1/m] and cant [mm]
over the same stations, and every figure showing Y/Q (or lateral wheel forces) carries the note
:data:`YAW_LEAD_NOTE`. Tangent runs keep their figures as they were (:func:`layout_of` returns
None). matplotlib is imported only when a panel is drawn (:mod:`exurail.outputs.plots`).
"""

from __future__ import annotations

import math

import numpy as np

#: the note beside every Y/Q figure of a curve run (issue 12 item 3)
YAW_LEAD_NOTE = ("Y/Q: the planar contact geometry (LUT and reference alike) neglects the flange "
                 "contact point's lead under yaw, about r tan(δ) ψ (6-9 mm at 5-7 mrad)")


def layout_of(model, x_from: float, x_to: float, step: float = 0.25, offsets=None):
    """The model's curved layout on a grid of stations, or None for tangent track.

    Parameters
    ----------
    model : Model or mapping
        the ``[curve]`` keys (``curve_radius_m``, ``cant_m``, ``tangent_m``, ``transition_m``,
        ``arc_m``, ``transition_shape``)
    x_from, x_to : float
        the stations to cover [m]
    step : float
        grid step [m]
    offsets : sequence of float or None
        the wheelsets' stations relative to the run's ``x_m`` (a vehicle: the car body's
        station), for figures that draw each wheelset at its own station [m]

    Returns
    -------
    dict or None
        ``x_m`` [m], ``curvature_1pm`` [1/m] (positive to the left), ``cant_m`` [m] (the outer
        rail's raise, >= 0), ``offsets_m`` and ``describe`` (one line of the layout); None when the
        model's ``curve_radius_m`` is infinite
    """
    from ..track.design import design_from_model
    if not math.isfinite(float(model["curve_radius_m"])):
        return None
    design = design_from_model(model)
    lo, hi = float(min(x_from, x_to)), float(max(x_from, x_to))
    x = np.arange(lo, hi + step, step)
    return {"x_m": x, "curvature_1pm": np.asarray(design.curvature(x), dtype=float),
            # the design's cross-level is signed (left rail over right); drawn is the cant, the
            # outer rail's raise (the layout's one curve: it does not change sign)
            "cant_m": np.abs(np.asarray(design.cant(x), dtype=float)),
            "offsets_m": [float(o) for o in (offsets or [0.0])],
            "describe": design.describe()}


def draw_layout(ax, layout, legend: bool = True):
    """The layout panel: curvature [1/m] on ``ax`` (left axis), cant [mm] on its twin (right).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        the panel
    layout : dict
        :func:`layout_of`'s
    legend : bool
        draw the legend (both lines)

    Returns
    -------
    matplotlib.axes.Axes
        the twin axis of the cant
    """
    x = layout["x_m"]
    a = ax.plot(x, layout["curvature_1pm"], color="C0", lw=1.2, label="curvature κ [1/m]")
    ax.set_ylabel("curvature κ [1/m]", color="C0")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    tw = ax.twinx()
    b = tw.plot(x, layout["cant_m"] * 1e3, color="C1", lw=1.2, ls="--", label="cant (outer rail raised) [mm]")
    tw.set_ylabel("cant [mm]", color="C1")
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(a + b, [h.get_label() for h in a + b], fontsize=7, loc="lower right")
    return tw


def add_note(fig, text: str = YAW_LEAD_NOTE):
    """Write ``text`` under the figure (small, left-aligned).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        the figure
    text : str
        the note (default :data:`YAW_LEAD_NOTE`)
    """
    fig.text(0.01, -0.01, text, fontsize=7, ha="left", va="top", style="italic")
