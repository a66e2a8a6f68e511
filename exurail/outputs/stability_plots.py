"""Figures of the critical-speed analysis (issue 13): the root locus of the kinematic mode
(damping ratio over speed for several equivalent conicities) and the bifurcation diagram of the
non-linear search (amplitude over speed)."""

from __future__ import annotations

import numpy as np

from ..methods.stability import critical_speed, root_locus, with_conicity

#: the conicities of the root locus besides the model's own
LOCUS_CONICITIES = (0.05, 0.1, 0.2, 0.3, 0.4)
#: the figures' note on the other conicities (:func:`exurail.methods.stability.with_conicity`)
WITH_CONICITY_NOTE = ("other lambda_e: only lambda changed; roll slope, gravitational stiffness "
                      "and spin slope kept at the model's")


def plot_root_locus(model, path, linear_mps=None, conicities=LOCUS_CONICITIES, v_max=None):
    """Root-locus figure: damping ratio of the kinematic mode over speed for several conicities.

    One curve per conicity (rounded to 4 decimals): the model's own lambda_e in bold black and
    each of ``conicities`` (:func:`exurail.methods.stability.with_conicity`), over 400 speeds from
    0.5 m/s to ``v_max``; where a curve has a critical speed
    (:func:`exurail.methods.stability.critical_speed`) its zero crossing is marked and the legend
    gives it. The other conicities keep the model's roll slope, gravitational stiffness and
    spin slope (:func:`~exurail.methods.stability.with_conicity`): a sensitivity to lambda
    alone, as the figure's note says.

    Parameters
    ----------
    model : LinearWheelset
        the quasi-linear model
    path : str or path-like
        the PNG file to write
    linear_mps : float or None
        the model's linear critical speed [m/s]; only sets the default ``v_max``
    conicities : sequence of float
        the conicities drawn besides the model's own [-]
    v_max : float or None
        highest speed of the figure [m/s]; None: ``min(150, 2 linear_mps)``, or 100 without
        ``linear_mps``

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import plt, save
    lam0 = model.conicity
    lams = sorted({round(float(x), 4) for x in conicities} | {round(lam0, 4)})
    if v_max is None:
        v_max = min(150.0, 2.0 * linear_mps) if linear_mps else 100.0
    v = np.linspace(0.5, v_max, 400)
    fig, ax = plt.subplots(1, 1, figsize=(8, 5))
    for i, lam in enumerate(lams):
        m = with_conicity(model, lam) if abs(lam - lam0) > 1e-9 else model
        rl = root_locus(m, v)
        own = abs(lam - lam0) <= 1e-4
        cs = critical_speed(m, v_max=max(v_max, 1.0))
        lab = rf"$\lambda_e$ = {lam:.3f}" + (" (model)" if own else "")
        if cs.speed:
            lab += f": $V_c$ = {cs.speed:.1f} m/s"
        line, = ax.plot(rl["speed_mps"], rl["damping_ratio"], lw=2.4 if own else 1.2,
                        color="k" if own else f"C{i}", label=lab)
        if cs.speed:
            ax.plot([cs.speed], [0.0], "o", color=line.get_color(), ms=5)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel(r"damping ratio of the kinematic mode $-\mathrm{Re}\,s/|s|$ [-]")
    ax.set_title(r"Root locus of the quasi-linear wheelset ($k_y$ = %.3g N/m, $k_\psi$ = %.3g Nm/rad)"
                 % (model.ky, model.kpsi), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.text(0.01, 0.01, WITH_CONICITY_NOTE, transform=ax.transAxes, fontsize=7, va="bottom",
            color="0.3")
    return save(fig, path)


def plot_bifurcation(runs, path, linear_mps=None, nonlinear_mps=None, boundary_mps=None,
                     disturbance_m=None, amplitude_label=None, title=None):
    """Bifurcation figure: the last-window amplitude of every constant-speed run over its speed.

    Each run is marked by its outcome (decays / persists / left the valid range, the last with
    ``max |y|`` before the stop), in mm; the linear critical speed, the non-linear one (or, without
    it, the boundary speed at which the disturbance no longer decays) as vertical lines and the
    disturbance as a horizontal one. Where the runs carry an EN 14363 evaluation (``en14363``
    with ``sumY_rms_max_N`` and ``limit_N``, the vehicle's runs), a lower panel shows the largest
    sliding r.m.s. of the band-passed ΣY over speed against the limit.

    Parameters
    ----------
    runs : list of dict
        the runs of the non-linear search, each with ``speed_mps`` [m/s], ``amplitude_m`` [m] and
        ``outcome`` (``"decays"``, ``"persists"`` or ``"left range"``)
        (:class:`exurail.scenarios.stability.NonlinearResult`'s ``runs``)
    path : str or path-like
        the PNG file to write
    linear_mps : float or None
        the linear critical speed [m/s]; None: no line
    nonlinear_mps : float or None
        the non-linear critical speed [m/s]; None: no line
    boundary_mps : float or None
        the boundary speed of the bisection [m/s], drawn only without ``nonlinear_mps``
    disturbance_m : float or None
        the initial lateral offset of the runs [m]; None: no line
    amplitude_label : str or None
        the amplitude axis label (default: the wheelset's ``max |y|`` over the last window)
    title : str or None
        the title (default: the wheelset's)

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import MM, plt, save
    en = [r for r in runs if "sumY_rms_max_N" in r.get("en14363", {})]
    if en:
        fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 7.5), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 2]})
    else:
        fig, ax = plt.subplots(1, 1, figsize=(8, 5))
    styles = {"decays": ("v", "C0", "decays"), "persists": ("o", "C3", "persists"),
              "left range": ("^", "C1", "grew: the run stopped (range left, lift-off; max |y| before the stop)")}
    for kind, (mk, col, lab) in styles.items():
        sel = [r for r in runs if r["outcome"] == kind and r["amplitude_m"] is not None]
        if sel:
            ax.plot([r["speed_mps"] for r in sel], [r["amplitude_m"] * MM for r in sel], mk,
                    color=col, label=lab, ms=7)
    if linear_mps:
        ax.axvline(linear_mps, color="k", ls="--", lw=1, label=f"linear $V_c$ = {linear_mps:.2f} m/s")
    if nonlinear_mps:
        ax.axvline(nonlinear_mps, color="C3", ls=":", lw=1.5,
                   label=f"non-linear $V_c$ = {nonlinear_mps:.2f} m/s")
    elif boundary_mps:
        ax.axvline(boundary_mps, color="C1", ls=":", lw=1.5,
                   label=f"disturbance no longer decays: {boundary_mps:.2f} m/s (no limit cycle)")
    if disturbance_m:
        ax.axhline(disturbance_m * MM, color="0.5", ls=":", lw=1,
                   label=f"disturbance {disturbance_m * MM:g} mm")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel(amplitude_label or "lateral amplitude max |y| over the last window [mm]")
    ax.set_title(title or "Bifurcation diagram: constant-speed runs from the stated disturbance",
                 fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    if en:
        en = sorted(en, key=lambda r: r["speed_mps"])
        ax2.plot([r["speed_mps"] for r in en], [r["en14363"]["sumY_rms_max_N"] * 1e-3
                                                 for r in en], "s", color="C2",
                 label=r"largest sliding r.m.s. (100 m) of $\Sigma Y$ band-passed $f_0 \pm$ 2 Hz")
        ax2.axhline(en[0]["en14363"]["limit_N"] * 1e-3, color="C3", ls="--", lw=1,
                    label=f"EN 14363 limit (half Prud'homme) {en[0]['en14363']['limit_N'] * 1e-3:.1f} kN")
        ax2.set_xlabel("speed V [m/s]")
        ax2.set_ylabel(r"$\Sigma Y$ r.m.s. [kN]")
        ax2.grid(True, alpha=0.3)
        ax2.legend(fontsize=8, loc="upper left")
    return save(fig, path)


def plot_vehicle_root_locus(vehicle_model, path, linear_mps=None, conicities=LOCUS_CONICITIES,
                            v_max=None, n_speeds=150):
    """Root-locus figure of a linear vehicle: damping ratio of its least damped mode over speed.

    The least damped of all modes (:meth:`exurail.vehicle.modes.LinearVehicle.least_damped_eigenvalue`,
    the eigenvalue of ``linear_mps``; review of 2026-12-16, before which the figure followed the
    hunting candidates) for the model's own lambda_e (bold black) and each of ``conicities``
    (every wheelset's contact with that conicity, :func:`exurail.methods.stability.with_conicity`:
    roll slope, gravitational stiffness and spin slope kept, the figure's note), over
    ``n_speeds`` speeds from 1 m/s to ``v_max``; a curve's critical speed (the first zero
    crossing of any mode) is marked with a dot and given in the legend; where the hunting
    candidates alone (wheelset kinematic, bogie yaw, bogie lateral:
    :meth:`~exurail.vehicle.modes.LinearVehicle.kinematic_eigenvalue`) cross elsewhere, that
    crossing is marked with a cross and given too.

    Parameters
    ----------
    vehicle_model : LinearVehicle
        the linear vehicle (its ``contact`` a LinearWheelset)
    path : str or path-like
        the PNG file to write
    linear_mps : float or None
        the model's linear critical speed [m/s]; only sets the default ``v_max``
    conicities : sequence of float
        the conicities drawn besides the model's own [-]
    v_max : float or None
        highest speed [m/s]; None: ``min(150, 1.6 linear_mps)``, or 150 without it
    n_speeds : int
        speeds per curve

    Returns
    -------
    pathlib.Path
        the file written
    """
    from dataclasses import replace

    from .plots import plt, save
    lam0 = vehicle_model.contact.conicity
    lams = sorted({round(float(x), 4) for x in conicities} | {round(lam0, 4)})
    if v_max is None:
        v_max = min(150.0, 1.6 * linear_mps) if linear_mps else 150.0
    v = np.linspace(1.0, v_max, n_speeds)
    fig, ax = plt.subplots(1, 1, figsize=(8, 5))
    for i, lam in enumerate(lams):
        own = abs(lam - lam0) <= 1e-4
        m = vehicle_model if own else replace(
            vehicle_model, contact=with_conicity(vehicle_model.contact, lam))
        rl = root_locus(m, v, eigenvalue=m.least_damped_eigenvalue)
        cs = critical_speed(m, v_max=150.0, eigenvalue=m.least_damped_eigenvalue)
        hunt = critical_speed(m, v_max=150.0)
        lab = rf"$\lambda_e$ = {lam:.3f}" + (" (model)" if own else "")
        if cs.speed:
            lab += f": $V_c$ = {cs.speed:.1f} m/s, {cs.frequency:.2f} Hz"
        other = bool(hunt.speed and (not cs.speed or abs(hunt.speed - cs.speed) > 1e-3))
        if other:
            lab += f" (hunting modes alone: {hunt.speed:.1f} m/s, x)"
        line, = ax.plot(rl["speed_mps"], rl["damping_ratio"], lw=2.4 if own else 1.2,
                        color="k" if own else f"C{i}", label=lab)
        if cs.speed and cs.speed <= v_max:
            ax.plot([cs.speed], [0.0], "o", color=line.get_color(), ms=5)
        if other and hunt.speed <= v_max:
            ax.plot([hunt.speed], [0.0], "x", color=line.get_color(), ms=7)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("damping ratio $-\\mathrm{Re}\\,s/|s|$ of the least damped\n"
                  "of all modes (the eigenvalue of linear_mps) [-]")
    ax.text(0.01, 0.01, WITH_CONICITY_NOTE, transform=ax.transAxes, fontsize=7, va="bottom",
            color="0.3")
    ax.set_title("Root locus of the linear vehicle (every wheelset at the same $\\lambda_e$)",
                 fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return save(fig, path)


def plot_critical_speed_map(doc, path):
    """Critical-speed map figure: damping ratio of the kinematic mode over parameter x speed.

    A colour map of the damping ratio (red: negative, unstable), its zero contour, and each
    value's linear critical speed as a point; the model's own value as a dashed line.

    Parameters
    ----------
    doc : dict
        the map (:func:`exurail.scenarios.stability_map.critical_speed_map`)
    path : str or path-like
        the PNG file to write

    Returns
    -------
    pathlib.Path
        the file written
    """
    from .plots import plt, save
    x = np.asarray(doc["values"], dtype=float)
    v = np.asarray(doc["speeds_mps"], dtype=float)
    z = np.asarray(doc["damping_ratio"], dtype=float).T          # speeds x values
    fig, ax = plt.subplots(1, 1, figsize=(8, 5))
    lim = max(float(np.nanmax(np.abs(z))), 1e-6)
    if x.size > 1 and v.size > 1:
        pc = ax.pcolormesh(x, v, z, cmap="RdBu", vmin=-lim, vmax=lim, shading="nearest")
        fig.colorbar(pc, ax=ax, label="damping ratio [-] (vehicle: least damped of all modes, "
                     "as linear_mps; wheelset: kinematic mode)")
        ax.contour(x, v, z, levels=[0.0], colors="k", linewidths=1.0)
    vc = [(a, b) for a, b in zip(x, doc["linear_mps"]) if b]
    if vc:
        ax.plot([a for a, _ in vc], [b for _, b in vc], "ko-", ms=4,
                label="linear critical speed $V_c$")
    ax.axvline(doc["model_value"], color="0.3", ls="--", lw=1,
               label=f"the model's value {doc['model_value']:.4g}")
    ax.set_xlabel(doc["parameter_label"])
    if doc["parameter"].endswith("_Nmprad") and x.size > 1 and x.min() > 0:   # a stiffness
        ax.set_xscale("log")
    ax.set_ylabel("speed V [m/s]")
    ax.set_ylim(v.min(), v.max())
    ax.set_title(f"Critical-speed map ({doc['model_kind']} model, {doc['method']}; "
                 f"lambda_e at {doc['conicity_amplitude_m'] * 1e3:g} mm)", fontsize=9)
    if doc["parameter_label"].startswith("equivalent conicity"):
        ax.text(0.01, 0.01, WITH_CONICITY_NOTE, transform=ax.transAxes, fontsize=7,
                va="bottom", color="0.3")
    ax.legend(fontsize=8, loc="upper right")
    return save(fig, path)
