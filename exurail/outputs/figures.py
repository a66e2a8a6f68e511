"""Figures of the geometry, track and run results that physics and scenario modules hand over:
track irregularities, exponential fits, creep curves, the three methods' contact geometry and
the run comparison. matplotlib is imported only when a figure is drawn (:mod:`exurail.outputs.plots`)."""

from __future__ import annotations

import math

import numpy as np

from ..track.irregularity_data import Irregularities


def plot_irregularities(irr: Irregularities, path, x_max=None):
    """Alignment and gauge irregularity over distance (two panels, in mm).

    Parameters
    ----------
    irr : Irregularities
        alignment and gauge over x [m]
    path : str or path-like
        the PNG file to write
    x_max : float or None
        the last x to plot [m] (default: all)

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import MM, plt, save
    fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    x = irr.x
    m = x <= (x_max if x_max is not None else x[-1]) + 1e-9
    ax[0].plot(x[m], irr.al[m] * MM, color="C0",
               label=f"RMS {np.sqrt(np.mean(irr.al[m] ** 2)) * MM:.2f} mm")
    ax[0].legend(fontsize=8, loc="upper right")
    ax[0].set_ylabel("alignment $al$ [mm]")
    ax[1].plot(x[m], irr.ga[m] * MM, color="C1",
               label=f"RMS {np.sqrt(np.mean(irr.ga[m] ** 2)) * MM:.2f} mm")
    ax[1].legend(fontsize=8, loc="best")
    ax[1].set_ylabel("gauge irregularity $ga$ [mm]")
    ax[1].set_xlabel("distance along the track $x$ [m]")
    ax[0].set_title(f"Track irregularities ({irr.source})", fontsize=9)
    for a in ax:
        a.grid(True, alpha=0.3)
    return save(fig, path)


def plot_fit(fits: dict, path, u_range=(-0.015, 0.015)):
    """Data against fit for several profiles: r and delta over the method's whole range.

    Solid faint: contact search; dashed: the fit as the method uses it (the rising exponentials
    up to flange contact, the flank to the steepest angle, the flange branch beyond, held beyond
    the fitted domain; dotted: the domain's ends and, denser, the joints at flange contact and
    at the steepest point); thin dash-dot: the rising exponentials extrapolated, to show what
    the flange branch replaces.

    Parameters
    ----------
    fits : dict
        label -> :class:`~exurail.geometry.expfit.ExpFit`
    path : str or path-like
        the PNG file to write
    u_range : tuple of float
        the range of u plotted [m]

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import MM, plt, save
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 8.0), sharex=True)
    uu = np.linspace(u_range[0], u_range[1], 1501)
    for k, (label, fit) in enumerate(fits.items()):
        f = fit.left
        c = f"C{k}"
        ua = f.u_all if f.u_all is not None else f.u
        ra = f.r_all if f.r_all is not None else f.r_data
        da = f.delta_all if f.delta_all is not None else f.delta_data
        ax[0].plot(ua * MM, ra * MM, color=c, lw=2.5, alpha=0.35,
                   label=f"{label}: contact search")
        ax[0].plot(uu * MM, f.r(uu) * MM, color=c, ls="--", label=f"{label}: fit as used")
        ax[0].plot(uu * MM, f.r_unbounded(uu) * MM, color=c, ls="-.", lw=0.7,
                   label=f"{label}: rising exponential extrapolated")
        ax[1].plot(ua * MM, da, color=c, lw=2.5, alpha=0.35, label=f"{label}: contact search")
        ax[1].plot(uu * MM, f.delta(uu), color=c, ls="--", label=f"{label}: fit as used")
        ax[1].plot(uu * MM, f.delta_unbounded(uu), color=c, ls="-.", lw=0.7,
                   label=f"{label}: rising exponentials extrapolated")
        joints = [f.joint] + ([f.flange[0]] if f.flange is not None else [])
        for a in ax:
            for x in f.domain:
                a.axvline(x * MM, color=c, ls=":", lw=1)
            for x in joints:
                a.axvline(x * MM, color=c, ls=(0, (1, 1)), lw=0.6)
    ax[0].set_ylim(455, 495)
    ax[1].set_ylim(-0.1, 1.6)
    ax[1].axhline(math.pi / 2, color="k", lw=0.6)
    ax[0].set_ylabel("rolling radius $r_L$ [mm]")
    ax[1].set_ylabel(r"contact angle $\delta_L$ [rad] (line: $\pi/2$)")
    ax[1].set_xlabel("$u = y' - ga/2$ [mm] (dotted: ends of the fitted domain; fine: flange "
                     "contact, steepest point)")
    ax[0].set_title("Exponential fits of the left wheel's contact geometry")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper left")
    return save(fig, path)


def plot_creep_curves(contact: dict, speed, path, shear_modulus=None, poisson=0.3):
    """Adhesion coefficient F/N over creepage for Polach 1999 and the 2005 dry and wet sets.

    For the rig's contact ellipse and normal force.

    Parameters
    ----------
    contact : dict
        a side of :func:`exurail.rigs.contact.rig_forces` (semi-axes [m], normal force [N])
    speed : float
        forward speed V [m/s] (for the falling friction)
    path : str or path-like
        the PNG file to write
    shear_modulus : float or None
        G [Pa] (``None``: from steel's E and nu)
    poisson : float
        Poisson's ratio [-]

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import plt, save
    from ..mechanics.polach import POLACH_PRESETS, polach
    nf, a, b = contact["normal_force_N"], contact["a_m"], contact["b_m"]
    g = shear_modulus or 2.1e11 / (2 * (1 + poisson))
    s = np.geomspace(1e-5, 0.2, 300)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    curves = [("Polach 1999, mu = 0.4", dict(friction=0.4))]
    for name in ("dry", "wet"):
        p = POLACH_PRESETS[name]
        curves.append((f"Polach 2005 {name} (kA={p.ka}, kS={p.ks}, mu0={p.mu0})",
                       dict(friction=p.mu0, ka=p.ka, ks=p.ks, friction_ratio=p.A,
                            friction_decay=p.B, speed=speed)))
    for label, kw in curves:
        fx, _ = polach(s, 0.0, 0.0, nf, a, b, shear_modulus=g, poisson=poisson, **kw)
        ax[0].plot(s * 100, -fx / nf, label=label)
        _, fy = polach(0.0, s, 0.0, nf, a, b, shear_modulus=g, poisson=poisson, **kw)
        ax[1].plot(s * 100, -fy / nf, label=label)
    ax[0].set_xlabel("longitudinal creepage $\\xi_x$ [%]")
    ax[0].set_ylabel("adhesion coefficient $-F_x / N$ [-]")
    ax[1].set_xlabel("lateral creepage $\\xi_y$ [%]")
    ax[1].set_ylabel("$-F_y / N$ [-]")
    for x in ax:
        x.set_xscale("log")
        x.grid(True, which="both", alpha=0.3)
        x.legend(fontsize=7)
    fig.suptitle(f"Creep force over creepage: N = {nf / 1e3:.1f} kN, a = {a * 1e3:.2f} mm, "
                 f"b = {b * 1e3:.2f} mm, V = {speed} m/s")
    return save(fig, path)


def plot_methods_geometry(track, path, y_max=0.009, methods=None):
    """The three methods' rolling radius difference, contact angle and roll side by side.

    Parameters
    ----------
    track : WheelsetTrack
        profiles and their placement
    path : str or path-like
        the PNG file to write
    y_max : float
        half-width of the plotted y' range [m]
    methods : dict or None
        name -> built method, to reuse them (default: built here)

    Returns
    -------
    pathlib.Path
        the file written
    """
    from ..methods.registry import make_method
    from .plots import MM, plt, save
    y = np.linspace(-y_max, y_max, 721)
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for k, name in enumerate(("lut", "expfit", "conicity")):
        m = (methods or {}).get(name) or make_method(name, track)
        g = m.geometry(y, 0.0)
        ls = ("-", "--", ":")[k]
        ax[0].plot(y * MM, g["dr_m"] * MM, ls=ls, label=name)
        ax[1].plot(y * MM, g["delta_left_rad"], ls=ls, label=name)
        ax[2].plot(y * MM, g["roll_rad"] * 1e3, ls=ls, label=name)
    ax[0].set_ylabel(r"$\Delta r = r_L - r_R$ [mm]")
    ax[1].set_ylabel(r"left contact angle $\delta_L$ [rad]")
    ax[2].set_ylabel("wheelset roll [mrad]")
    for x in ax:
        x.set_xlabel("$y'$ [mm]")
        x.grid(True, alpha=0.3)
        x.legend(fontsize=8)
    fig.suptitle(f"Contact geometry of the three methods: {track.wheel_left.name} on "
                 f"{track.rail_left.name}")
    fig.tight_layout()
    return save(fig, path)


def plot_comparison(results, path, title, layout=None):
    """Lateral displacement, yaw, left lateral friction force and left normal force over distance.

    The methods side by side; with ``layout`` (a curve run,
    :func:`exurail.outputs.layout_figures.layout_of`) a panel of the curvature and cant over the
    same stations on top and the note of the planar contact geometry under the figure.

    Parameters
    ----------
    results : list of RunResult
        the runs to compare
    path : str or path-like
        the PNG file to write
    title : str
        the figure title
    layout : dict or None
        the curve's layout, or None (tangent track)

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import plt, save
    extra = 0 if layout is None else 1
    fig, axs = plt.subplots(4 + extra, 1, figsize=(10, 11 + 2.2 * extra), sharex=True)
    ax = axs[extra:]
    spec = [("y_m", 1e3, "lateral displacement $y$ [mm]"), ("yaw_rad", 1e3, "yaw angle [mrad]"),
            ("Fy_left_N", 1e-3, "left lateral friction force $F_{y,L}$ [kN]"),
            ("N_left_N", 1e-3, "left wheel $N_L + N_{2,L}$ [kN]")]
    styles = {"lut": ("C0", "-"), "expfit": ("C1", "--"), "conicity": ("C2", ":"),
              "reference": ("k", "-")}
    for r in results:
        col, ls = styles.get(r.method, ("C3", "-"))
        lab = r.method + ("" if r.status == "complete" else " (stopped early)")
        for a, (k, s, _) in zip(ax, spec):
            if k == "y_m" and layout is not None and "y_rel_m" in r.data:
                k = "y_rel_m"            # on a curve: relative to the local centre line
            v = r.data[k] + (r.data["N2_left_N"] if k == "N_left_N" else 0.0)
            a.plot(r.data["x_m"], v * s, color=col, ls=ls, lw=1.1, label=lab)
    if layout is not None:
        spec[0] = ("y_rel_m", 1e3, "lateral displacement $y$ [mm]\n(relative to the local "
                   "centre line)")
    for a, (_, _, lab) in zip(ax, spec):
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
    if results and results[0].data["x_m"].size:
        ax[0].plot(results[0].data["x_m"], results[0].data["al_m"] * 1e3, color="0.6", lw=0.8,
                   label="alignment $al$")
    ax[0].legend(fontsize=8, ncol=5)
    ax[-1].set_xlabel("distance travelled $x$ [m]" if layout is None else
                      "station $x$ along the centre line [m]")
    if layout is not None:
        from .layout_figures import add_note, draw_layout
        draw_layout(axs[0], layout)
        axs[0].set_title(f"{title}\nlayout: {layout['describe']}")
        add_note(fig)
    else:
        ax[0].set_title(title)
    return save(fig, path)
