"""The ensemble's figures: one realisation's runs over the reference's
(:func:`plot_against_reference`), the median error over distance with its quartiles
(:func:`plot_ensemble_errors`), the PSDs (:func:`plot_ensemble_psd`) and the amplitude
distributions (:func:`plot_ensemble_distributions`) of every method against the reference's.

matplotlib is imported only when a figure is drawn (:mod:`exurail.outputs.plots`).
"""

from __future__ import annotations

import numpy as np

from ..outputs import stats
from ..methods.registry import method_spec
from .ensemble import METHODS, QUANTITIES, SIMPLIFIED


def plot_against_reference(reference, results, path, title):
    """A grid: rows = quantities, columns = simplified methods, each over the reference.

    Parameters
    ----------
    reference : RunResult
        the reference model's run
    results : list of RunResult
        the simplified methods' runs
    path : str or path-like
        the PNG file to write
    title : str
        the figure title

    Returns
    -------
    pathlib.Path
        the file written
    """
    from ..outputs.plots import plt, save
    fig, ax = plt.subplots(4, len(results), figsize=(5.2 * len(results), 11), sharex=True,
                           squeeze=False)
    labels = {"y_m": "lateral displacement $y$ [mm]", "yaw_rad": "yaw angle [mrad]",
              "Fy_left_N": "left lateral friction force [kN]", "N_left_N": "left normal force [kN]"}
    colours = {"lut": "C0", "expfit": "C1", "conicity": "C2"}
    for j, r in enumerate(results):
        for i, (k, (s, _u, _b)) in enumerate(QUANTITIES.items()):
            a = ax[i, j]
            a.plot(reference.data["x_m"], reference.data[k] * s, color="k", lw=0.9,
                   label="reference (online, elastic)")
            a.plot(r.data["x_m"], r.data[k] * s, color=colours.get(r.method, "C3"), lw=1.0,
                   ls="--", label=r.method)
            a.grid(True, alpha=0.3)
            if j == 0:
                a.set_ylabel(labels[k])
            if i == 0:
                a.set_title(f"{r.method} against the reference")
                a.legend(fontsize=8)
        ax[-1, j].set_xlabel("distance travelled $x$ [m]")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


COLOURS = {"lut": "C0", "expfit": "C1", "conicity": "C2", "reference": "k"}


def plot_ensemble_errors(cases, p, path, title):
    """Per quantity: median |error| of each method over distance with its quartile band.

    And the median band (where the divergence distance is counted).

    Parameters
    ----------
    cases : list of dict
        :func:`ensemble_case` results of one profile
    p : dict
        the profile's ensemble summary
    path : str or path-like
        the PNG file to write
    title : str
        the figure title

    Returns
    -------
    pathlib.Path
        the file written
    """
    from ..outputs.plots import plt, save
    import warnings
    ok = [c for c in cases if c["runs"]["reference"]["status"] == "complete"]
    x = max((c["runs"]["reference"]["series"]["x_m"] for c in ok), key=len)
    fig, ax = plt.subplots(4, 1, figsize=(10, 12), sharex=True)
    for i, (q, (s, unit, label)) in enumerate(stats.QUANTITIES.items()):
        a = ax[i]
        for m in SIMPLIFIED:
            rows = []
            for c in ok:
                r = c["runs"]["reference"]["series"]
                v = stats.on_grid(r["x_m"], c["runs"][m]["series"])[q]
                e = np.abs(v - r[q])
                rows.append(np.interp(x, r["x_m"], e, right=np.nan))
            rows = np.vstack(rows)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                q1, med, q3 = np.nanpercentile(rows, [25, 50, 75], axis=0)
            a.fill_between(x, q1 * s, q3 * s, color=COLOURS[m], alpha=0.18, lw=0)
            a.plot(x, med * s, color=COLOURS[m], lw=1.1,
                   label=f"{m}: median |error| (band: quartiles)")
        band = p["methods"]["lut"]["band"][q]["median"]
        a.axhline(band * s, color="0.4", ls="--", lw=0.9,
                  label=f"band (median over seeds) {band * s:.3g} {unit}")
        a.set_ylabel(f"|error| of {label} [{unit}]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper left")
    ax[-1].set_xlabel("distance travelled $x$ [m]")
    ax[0].set_title(title)
    fig.tight_layout()
    return save(fig, path)


def plot_ensemble_psd(p, path, title):
    """Power spectral densities of y and the left lateral friction force over wavelength.

    Median of each method over the seeds against the reference's.

    Parameters
    ----------
    p : dict
        the profile's ensemble summary
    path : str or path-like
        the PNG file to write
    title : str
        the figure title

    Returns
    -------
    pathlib.Path
        the file written
    """
    from ..outputs.plots import plt, save
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.8))
    units = {"y_m": (1e6, "mm$^2$ m", "lateral displacement $y$"),
             "Fy_left_N": (1e-6, "kN$^2$ m", "left lateral friction force $F_{y,L}$")}
    for a, q in zip(ax, stats.PSD_QUANTITIES):
        sc, unit, label = units[q]
        for m in METHODS:
            d = p["methods"][m]
            ps = d["psd"][q]
            if not ps.get("median"):
                continue
            wl = np.array(ps["wavelength_m"])
            a.fill_between(wl, np.array(ps["q1"]) * sc, np.array(ps["q3"]) * sc,
                           color=COLOURS[m], alpha=0.15, lw=0)
            a.loglog(wl, np.array(ps["median"]) * sc, color=COLOURS[m],
                     lw=1.1 if method_spec(m).constrained else 1.4,
                     label=f"{m} (median of {ps['n']} completed runs)")
        a.set_xlabel("wavelength [m]")
        a.set_ylabel(f"PSD of {label} [{unit}]")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


def plot_ensemble_distributions(p, path, title):
    """Histograms of y and the left lateral friction force, each method against the reference.

    Parameters
    ----------
    p : dict
        the profile's ensemble summary
    path : str or path-like
        the PNG file to write
    title : str
        the figure title

    Returns
    -------
    pathlib.Path
        the file written
    """
    from ..outputs.plots import plt, save
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
    units = {"y_m": (1e3, "mm", "lateral displacement $y$"),
             "Fy_left_N": (1e-3, "kN", "left lateral friction force $F_{y,L}$")}
    for a, q in zip(ax, stats.HIST_BINS):
        sc, unit, label = units[q]
        for m in METHODS:
            d = p["methods"][m]
            h = d["histogram"][q]
            if not h["runs"]:
                continue
            e = np.array(h["edges"]) * sc
            a.stairs(np.array(h["density"]) / sc, e, color=COLOURS[m],
                     lw=1.1 if method_spec(m).constrained else 1.5, label=f"{m} ({h['runs']} runs)")
        a.set_xlabel(f"{label} [{unit}]")
        a.set_ylabel(f"probability density [1/{unit}]")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)
