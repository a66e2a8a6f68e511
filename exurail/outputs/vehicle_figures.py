"""Report figures of a vehicle run (issue 11): the methods side by side (one column each, shared
axes), for one profile and speed — the wheelsets' lateral displacements and angles of attack, the
leading wheelset's Q, Y and Y/Q with its Nadal limit, the car body's lateral and vertical
accelerations. matplotlib is imported only when a figure is drawn (:mod:`exurail.outputs.plots`).

Each function takes the runs (:class:`~exurail.outputs.results.RunResult` with the columns of
:func:`exurail.mbs.vehicle.vehicle_columns` in ``data``), the PNG path and a title; with a
``layout`` (:func:`exurail.outputs.layout_figures.layout_of`, a curve run) the figures are drawn
over the station x [m] (each wheelset at its own station, the car body at its centre's) with
the curvature and cant in a panel above, and the Y/Q figure carries the note of the planar
contact geometry (:data:`exurail.outputs.layout_figures.YAW_LEAD_NOTE`)."""

from __future__ import annotations

import numpy as np

#: flange angle of the reference Nadal line in the Y/Q panel [deg] (EN 14363's usual 70°; the
#: instantaneous limit for the actual contact angle is drawn beside it where it is positive)
FLANGE_ANGLE_DEG = 70.0


def _grid(results, n_rows, title, height=2.4, layout=None, xlabel="time t [s]"):
    """The panels, one column per run; with ``layout`` one more row on top with the curve's
    curvature and cant (returned are the data rows only)."""
    from .plots import plt
    n = len(results)
    extra = 0 if layout is None else 1
    fig, ax = plt.subplots(n_rows + extra, n,
                           figsize=(3.6 * n + 1.0, height * (n_rows + extra) + 0.8),
                           sharex="col", sharey="row", squeeze=False)
    fig.suptitle(title if layout is None else f"{title}\nlayout: {layout['describe']}",
                 fontsize=9)
    for j, r in enumerate(results):
        head = r.method if r.status == "complete" else f"{r.method} (stopped early)"
        ax[0, j].set_title(head, fontsize=9)
        ax[-1, j].set_xlabel(xlabel if layout is None else "station x [m]")
        if layout is not None:
            from .layout_figures import draw_layout
            draw_layout(ax[0, j], layout, legend=(j == n - 1))
    return fig, ax[extra:]


def _x(d, layout, i=None):
    """The abscissa: time, or with a layout the station (of wheelset ``i``, 1 the front)."""
    if layout is None:
        return d["t_s"]
    off = layout["offsets_m"]
    return d["x_m"] + (off[i - 1] if i is not None and len(off) >= i else 0.0)


def plot_wheelsets(results, path, title="", layout=None):
    """The four wheelsets' lateral displacements [mm] and angles of attack [mrad] over time.

    One column per method, the four wheelsets in each panel.

    Parameters
    ----------
    results : list of RunResult
        the runs of one profile and speed (methods side by side)
    path : str or path-like
        the PNG file to write
    title : str
        the figure's title
    layout : dict or None
        a curve run's layout (:func:`exurail.outputs.layout_figures.layout_of`): over the
        stations, each wheelset at its own, with the layout panel on top

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import MM, save
    fig, ax = _grid(results, 2, title, layout=layout)
    for j, r in enumerate(results):
        d = r.data
        for i in range(1, 5):
            x = _x(d, layout, i)
            ax[0, j].plot(x, d[f"y_{i}_m"] * MM, lw=0.8, label=f"wheelset {i}")
            ax[1, j].plot(x, d[f"aoa_{i}_rad"] * 1e3, lw=0.8, label=f"wheelset {i}")
    ax[0, 0].set_ylabel("lateral displacement y [mm]")
    ax[1, 0].set_ylabel("angle of attack [mrad]")
    ax[0, -1].legend(fontsize=7, loc="upper right")
    return save(fig, path)


def plot_leading_wheelset(results, path, title="", layout=None):
    """The leading wheelset's Q, Y [kN] and Y/Q [-] over time, with the Nadal limit.

    Forces on the rails; the Nadal limit of each wheel (drawn where it is positive: at
    tread contact angles below atan μ it is negative, the criterion being the flange's), one
    column per method; a dotted line marks the limit at a 70° flange angle.

    Parameters
    ----------
    results : list of RunResult
        the runs of one profile and speed
    path : str or path-like
        the PNG file to write
    title : str
        the figure's title
    layout : dict or None
        a curve run's layout: over the leading wheelset's station with the layout panel on top
        and the note of the planar contact geometry under the figure

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import save
    fig, ax = _grid(results, 3, title, layout=layout)
    for j, r in enumerate(results):
        d = r.data
        t = _x(d, layout, 1)
        for s, name, c in (("L", "left", "C0"), ("R", "right", "C3")):
            ax[0, j].plot(t, d[f"Q_1{s}_N"] * 1e-3, lw=0.8, color=c, label=f"{name} wheel")
            ax[1, j].plot(t, d[f"Y_1{s}_N"] * 1e-3, lw=0.8, color=c, label=f"{name} wheel")
            ax[2, j].plot(t, d[f"YQ_1{s}"], lw=0.8, color=c, label=f"Y/Q {name}")
            # Nadal's limit is a flange-climb criterion: below atan(mu) (tread contact) it is
            # negative and not drawn
            lim = np.where(d[f"nadal_1{s}"] > 0, d[f"nadal_1{s}"], np.nan)
            ax[2, j].plot(t, lim, lw=1.0, ls="--", color=c,
                          label=f"Nadal limit {name} (where > 0)")
        ax[2, j].axhline(0.0, color="0.6", lw=0.5)
        mu = getattr(r, "friction", None)
        if mu is not None:
            from .assessment import nadal_limit
            ref = nadal_limit(np.radians(FLANGE_ANGLE_DEG), mu)
            ax[2, j].axhline(ref, color="k", lw=1.0, ls=":",
                             label=f"Nadal limit at {FLANGE_ANGLE_DEG:g}°, μ = {mu:g}: "
                                   f"{ref:.2f}")
    ax[0, 0].set_ylabel("Q wheelset 1 [kN]")
    ax[1, 0].set_ylabel("Y wheelset 1 [kN]\n(outward on the rail > 0)")
    ax[2, 0].set_ylabel("Y/Q wheelset 1 [-]")
    ax[0, -1].legend(fontsize=7, loc="upper right")
    ax[2, -1].legend(fontsize=7, loc="center right", ncol=2)
    if layout is not None:
        from .layout_figures import add_note
        add_note(fig)
    return save(fig, path)


def plot_car_body(results, path, title="", layout=None):
    """The car body's lateral and vertical acceleration [m/s²] over time.

    At its centre of mass; one column per method, their RMS in the legends.

    Parameters
    ----------
    results : list of RunResult
        the runs of one profile and speed
    path : str or path-like
        the PNG file to write
    title : str
        the figure's title
    layout : dict or None
        a curve run's layout: over the car body's station with the layout panel on top

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import save
    fig, ax = _grid(results, 2, title, layout=layout)
    for j, r in enumerate(results):
        d = r.data
        for k, (col, c) in enumerate((("acc_y_cb_mps2", "C2"), ("acc_z_cb_mps2", "C4"))):
            v = d[col]
            ax[k, j].plot(_x(d, layout), v, lw=0.8, color=c,
                          label=f"RMS {np.sqrt(np.mean(v ** 2)):.3f} m/s²")
            ax[k, j].legend(fontsize=7, loc="upper right")
    ax[0, 0].set_ylabel("car body lateral\nacceleration [m/s²]")
    ax[1, 0].set_ylabel("car body vertical\nacceleration [m/s²]")
    return save(fig, path)
