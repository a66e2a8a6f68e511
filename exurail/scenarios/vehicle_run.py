"""The vehicle scenario runner (issue 11): for each speed, profile and method, the vehicle
model's simulation (:func:`exurail.mbs.vehicle.simulate_vehicle`), its CSV (columns
:func:`exurail.mbs.vehicle.vehicle_columns`, the assessment columns from
:mod:`exurail.outputs.assessment`), the report figures (:mod:`exurail.outputs.vehicle_figures`),
``summary.json`` and ``summary.md``. ``exurail run MODEL`` dispatches here when the model is a
vehicle (``Model.vehicle``).

Speeds: one speed (``speed_mps``, or ``--set speed_mps=V``) writes ``<profile>_<method>.csv``;
the main job's several speeds (model key ``speeds_mps``, e.g. ``"30, 48"``) write
``<profile>_<method>_<V>mps.csv`` (V as ``%g``: ``new_lut_30mps.csv``, ``new_lut_48mps.csv``),
and every run in summary.json carries its ``speed_mps``.

EN 14363 values (:func:`exurail.outputs.assessment.en14363_sliding_mean`): per wheel Y/Q and per
wheelset ΣY, each over the section the wheelset runs on in the run (its start to its end,
``distance_m`` long; stated in summary.json as ``section_m``), 20 Hz low-pass, 2 m sliding means
every 0.5 m; the 0.15 / 50 / 99.85 % values, or the extremes when there are fewer than 700
sliding means (a section shorter than about 350 m).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import ExurailError, InputError
from ..geometry.readers import atomic_write_text
from ..mbs.vehicle import on_curve, simulate_vehicle, vehicle_columns, vehicle_start
from ..modelfile import AUTO, Model, speeds_of
from ..outputs.results import linear_note, write_columns_csv
from ..outputs.assessment import (count_unloaded, delta_q_over_q0, en14363_sliding_mean,
                                  nadal_limit, prudhomme_limit_N, sum_y, t_gamma, y_over_q)
from ..track.irregularities import Irregularities, from_spec
from .run import build_method, build_track


def vehicle_irregularities(model: Model) -> Irregularities:
    """The irregularities for the vehicle, checked to cover the stretch its wheelsets run on.

    ``none`` / ``default`` are generated over that stretch (from the rear wheelset's start to
    the front wheelset's end; level and cross level as ``vertical_irregularities`` says); a
    CSV as it is. On a curved layout ``x0_m = auto`` puts the car body at station 0
    (:func:`exurail.mbs.vehicle.vehicle_start`): the data then start at the rear wheelset's
    negative station, ``-max |wheelset_x_m|``; a CSV must cover it (refused otherwise: the data
    are never extrapolated).

    Parameters
    ----------
    model : Model
        the vehicle model

    Returns
    -------
    Irregularities
        alignment, gauge, level and cross level over x [m]
    """
    span = max(abs(x) for x in model.vehicle.wheelset_x_m)
    if model["x0_m"] != AUTO:
        x_start = float(model["x0_m"]) - span
    else:
        # tangent: the rear wheelset at 0; a curve: the car body at station 0 (vehicle_start)
        x_start = -span if on_curve(model) else 0.0
    irr = from_spec(model["irregularities"], model["distance_m"] + 2 * span + 1.0,
                    seed=model["irregularity_seed"], x_start=x_start,
                    vertical=model["vertical_irregularities"])
    k = model["irregularity_scale"]
    if k != 1.0:
        irr = irr.scaled(k)
    x0 = vehicle_start(model, irr)
    lo, hi = x0 - span, x0 + span + model["distance_m"]
    end = irr.x0 + irr.length
    if lo < irr.x0 - 1e-9 or hi > end + 1e-9:
        raise InputError(f"the vehicle runs from x = {lo:g} m (rear wheelset) to {hi:g} m (front "
                         f"wheelset), beyond the irregularity data ({irr.source}: {irr.x0:g} ... "
                         f"{end:.3f} m)" + (" (on a curve x0_m = auto puts the car body at "
                                             "station 0)" if on_curve(model) and
                                             model["x0_m"] == AUTO else ""))
    return irr


def vehicle_assessment(data: dict, friction: float, static_wheel_load_N: float,
                       n_wheelsets: int = 4) -> dict:
    """The assessment columns of the run CSV from the recorded ones.

    The recorded columns are :func:`exurail.mbs.vehicle.recorded_columns`; every quantity is
    computed by :mod:`exurail.outputs.assessment`.

    Parameters
    ----------
    data : dict
        recorded column name -> array (forces [N], creepages [-], angles [rad])
    friction : float
        friction coefficient of the Nadal limits [-]
    static_wheel_load_N : float
        the static wheel load Q0 of ΔQ/Q0 [N]
    n_wheelsets : int
        number of wheelsets

    Returns
    -------
    dict
        ``YQ_iL, YQ_iR`` (NaN where Q <= 0), ``SumY_i_N`` [N], ``Tgamma_iL_N, Tgamma_iR_N`` [N],
        ``nadal_iL, nadal_iR`` [-] (for the wheel's steepest loaded contact angle: the second
        point's where it carries load), ``dQQ0_iL, dQQ0_iR`` [-]
    """
    out = {}
    for i in range(1, n_wheelsets + 1):
        for s in "LR":
            w = f"{i}{s}"
            out[f"YQ_{w}"] = y_over_q(data[f"Y_{w}_N"], data[f"Q_{w}_N"], unloaded="nan")
            out[f"Tgamma_{w}_N"] = t_gamma(data[f"fx_{w}_N"], data[f"creep_x_{w}"],
                                           data[f"fy_{w}_N"], data[f"creep_y_{w}"])
            steep = np.where(data[f"N2_{w}_N"] > 0,
                             np.maximum(data[f"delta_{w}_rad"], data[f"delta2_{w}_rad"]),
                             data[f"delta_{w}_rad"])
            out[f"nadal_{w}"] = np.asarray(nadal_limit(steep, friction), dtype=float)
            out[f"dQQ0_{w}"] = delta_q_over_q0(data[f"Q_{w}_N"], static_wheel_load_N)
        out[f"SumY_{i}_N"] = sum_y(data[f"Y_{i}L_N"], data[f"Y_{i}R_N"])
    return {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in out.items()}


def write_vehicle_csv(result, out_dir: Path, suffix: str = "") -> Path:
    """Write the run's CSV ``<profile>_<method><suffix>.csv``.

    ``.incomplete.csv`` for a run that stopped early; the other one of the two is removed.

    Parameters
    ----------
    result : RunResult
        the run, its ``data`` holding every column of
        :func:`exurail.mbs.vehicle.vehicle_columns`
    out_dir : pathlib.Path
        the output folder
    suffix : str
        appended to the name (the speed in a several-speed job, e.g. ``_30mps``)

    Returns
    -------
    pathlib.Path
        the file written
    """
    return write_columns_csv(result, out_dir, f"{result.profile}_{result.method}{suffix}",
                             vehicle_columns(curve="curvature_1pm" in result.data))


def vehicle_stats(result) -> dict:
    """RMS, peak (largest magnitude), mean, min, max of every CSV column but t and x.

    NaN samples of Y/Q (unloaded wheel) are left out.

    Parameters
    ----------
    result : RunResult
        the run

    Returns
    -------
    dict
        column -> statistics (the column's units)
    """
    out = {}
    for k in vehicle_columns(curve="curvature_1pm" in result.data)[2:]:
        v = result.data.get(k)
        if v is None or v.size == 0 or not np.any(np.isfinite(v)):
            continue
        v = v[np.isfinite(v)]
        out[k] = {"rms": float(np.sqrt(np.mean(v ** 2))), "peak": float(np.max(np.abs(v))),
                  "mean": float(np.mean(v)), "min": float(np.min(v)), "max": float(np.max(v))}
    return out


def vehicle_en14363(result, vehicle) -> dict:
    """EN 14363 values of every wheel's Y/Q and every wheelset's ΣY, and the limits.

    Each over the section its wheelset ran on (:func:`exurail.outputs.assessment.en14363_sliding_mean`), ΣY against
    Prud'homme's limit for the static axle load, and the extremes of the Nadal limit, ΔQ/Q0 and
    Tγ.

    Parameters
    ----------
    result : RunResult
        the run (CSV columns in ``data``)
    vehicle : Vehicle
        the vehicle (wheelset stations, static wheel load)

    Returns
    -------
    dict
        ``{"wheelset_<i>": {...}}``; a quantity that cannot be evaluated (a wheel unloaded, a
        run shorter than one window) has ``not_evaluated`` with the reason
    """
    d = result.data
    if d["t_s"].size < 2:
        return {"not_evaluated": "fewer than two samples"}
    p0 = 2.0 * vehicle.static_wheel_load_N()
    lim = prudhomme_limit_N(p0)
    out = {}
    for i, xw in enumerate(vehicle.wheelset_x_m, start=1):
        x = d["x_m"] + xw
        rec = {"section_m": [float(x[0]), float(x[-1])]}
        for key, q in ((f"YQ_{i}L", f"Q_{i}L_N"), (f"YQ_{i}R", f"Q_{i}R_N"),
                       (f"SumY_{i}_N", None)):
            n_bad = count_unloaded(d[q]) if q else 0
            if n_bad:
                rec[key] = {"not_evaluated": f"{n_bad} samples with {q} <= 0 (the wheel "
                                             "unloaded: Y/Q is not defined there)"}
                continue
            try:
                rec[key] = en14363_sliding_mean(x, d[key], t_s=d["t_s"]).summary()
            except InputError as exc:
                rec[key] = {"not_evaluated": str(exc)}
        sy = rec[f"SumY_{i}_N"]
        if "p99_85" in sy:
            sy["abs_max_N"] = max(abs(sy["p0_15"]), abs(sy["p99_85"]))
            sy["prudhomme_limit_N"] = lim
            sy["ratio_to_limit"] = sy["abs_max_N"] / lim
        for s in "LR":
            w = f"{i}{s}"
            nad = d[f"nadal_{w}"]
            pos = nad[nad > 0]
            # the smallest positive limit (flange contact angles; at tread angles below atan mu
            # it is negative and not a criterion) and the limit at the largest Y/Q
            rec[f"nadal_{w}_min_positive"] = float(np.min(pos)) if pos.size else None
            yq = d[f"YQ_{w}"]
            if np.any(np.isfinite(yq)):
                j = int(np.nanargmax(yq))
                rec[f"YQ_{w}_max"] = float(yq[j])
                rec[f"nadal_{w}_at_YQ_max"] = float(nad[j])
            rec[f"dQQ0_{w}_max"] = float(np.max(d[f"dQQ0_{w}"]))
            rec[f"Tgamma_{w}_N_max"] = float(np.max(d[f"Tgamma_{w}_N"]))
        out[f"wheelset_{i}"] = rec
    return out


def job_speeds(model: Model, speed_given: bool = False) -> list:
    """The speeds of a run [m/s].

    The model's ``speeds_mps`` list (the main job), or ``speed_mps`` alone when that list is
    empty or the speed was given (``--set speed_mps=V``).

    Parameters
    ----------
    model : Model
        the model
    speed_given : bool
        whether ``speed_mps`` was set on the command line

    Returns
    -------
    list of float
        the speeds [m/s]
    """
    many = speeds_of(model)
    return [float(model["speed_mps"])] if speed_given or not many else many


def _suffix(speed, multi):
    return f"_{speed:g}mps" if multi else ""


def run_vehicle(model: Model, methods, profiles, out_dir, progress: bool = True,
                speeds=None) -> list:
    """The vehicle's runs: every speed, profile and method, with their files.

    CSVs, figures, summary.json and summary.md; a run that stops early is kept (``.incomplete.csv``) and reported with its
    message, the others go on.

    Parameters
    ----------
    model : Model
        the vehicle model
    methods, profiles : sequence of str
        method names; ``new`` and/or ``worn``
    out_dir : str or path-like
        the output folder
    progress : bool
        show progress on stderr
    speeds : sequence of float or None
        speeds [m/s] (None: ``speed_mps`` alone)

    Returns
    -------
    list of RunResult
        one per (speed, profile, method), each with ``speed_mps``
    """
    import sys
    from ..modelfile import refuse_flange_compliance
    refuse_flange_compliance(model, "vehicles (exurail run of a vehicle model)")
    speeds = [float(model["speed_mps"])] if speeds is None else [float(v) for v in speeds]
    multi = len(speeds) > 1
    # every input (irregularities, profile files) read and checked before anything is written
    irr = vehicle_irregularities(model)
    tracks = {prof: build_track(model, prof) for prof in profiles}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = []
    n_all, k = len(speeds) * len(profiles) * len(methods), 0
    for prof in profiles:
        track = tracks[prof]
        cache: dict = {}
        for v in speeds:
            mv = model if v == model["speed_mps"] else model.set([f"speed_mps={v!r}"])
            for name in methods:
                k += 1
                if progress:
                    sys.stderr.write(f"[{k}/{n_all}] {prof} / {name} at {v:g} m/s, "
                                     f"{model['distance_m']:g} m\n")
                try:
                    meth = build_method(name, track, mv, cache)
                    r = simulate_vehicle(mv, track, meth, irr, prof, progress)
                except ExurailError as exc:         # set-up failure: report, go on
                    from ..outputs.results import RunResult
                    from ..mbs.vehicle import recorded_columns
                    r = RunResult(prof, name, {c: np.zeros(0) for c in recorded_columns()},
                                  "incomplete", f"set-up failed: {exc}")
                    r.friction, r.speed_mps = float(model["friction"]), v
                r.speed_mps = v
                r.data.update(vehicle_assessment(r.data, r.friction,
                                                 model.vehicle.static_wheel_load_N())
                              if r.data["t_s"].size else
                              {c: np.zeros(0) for c in vehicle_columns()})
                r.files.append(write_vehicle_csv(r, out, _suffix(v, multi)))
                results.append(r)
    _figures(results, model, out, multi)
    summary = {"model": model.source, "values": model.values, "vehicle": model.vehicle.name,
               "irregularities": irr.source, "speeds_mps": speeds,
               "file_names": "<profile>_<method>_<V>mps.csv" if multi else
               "<profile>_<method>.csv",
               "section": f"each wheelset over the {model['distance_m']:g} m it runs (its "
                          "start to its end station; section_m per wheelset)",
               "scope": SCOPE,
               "runs": [{"profile": r.profile, "method": r.method, "speed_mps": r.speed_mps,
                         "distance_m": model["distance_m"], "status": r.status,
                         "message": r.message, "solve_wall_s": r.wall_s,
                         "setup_wall_s": r.setup_s, "simulated_s": r.simulated_s,
                         "real_time_factor": r.rtf, "failed_iterates": r.failed_iterates,
                         "initial_status": r.initial_status,
                         "jam_steps": len(r.jam_x_m),
                         "jam_x_m": [round(x, 3) for x in r.jam_x_m],
                         "stats": vehicle_stats(r),
                         "en14363": vehicle_en14363(r, model.vehicle),
                         **({"flights": r.flights} if r.flights is not None else {}),
                         "csv": str(r.files[0].name)} for r in results]}
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1, default=float))
    atomic_write_text(out / "summary.md", vehicle_summary_markdown(results, model))
    return results


#: what the vehicle model leaves out (issue 11 item 8; README "Scope and limits", the model's
#: README)
SCOPE = ("no traction or braking (x prescribed at constant speed; the net longitudinal creep "
         "force goes into that constraint); rigid track (Q, Y and flange-impact peaks above "
         "about 20 Hz not valid); rigid car body (no bending mode: ride accelerations above "
         "about 6 Hz not valid)")


def _figures(results, model, out, multi):
    from ..outputs.vehicle_figures import (plot_car_body, plot_leading_wheelset,
                                           plot_wheelsets)
    groups: dict = {}
    for r in results:
        groups.setdefault((r.profile, r.speed_mps), []).append(r)
    for (prof, v), rs in groups.items():
        rs = [r for r in rs if r.data["t_s"].size >= 2]
        if not rs:
            continue
        stem = f"{prof}{_suffix(v, multi)}"
        title = (f"{model.vehicle.name}, {prof} wheels ({model[prof]}), V = {v:g} m/s, "
                 f"{model['distance_m']:g} m, irregularities '{model['irregularities']}'"
                 f" + vertical '{model['vertical_irregularities']}'")
        from .run import _layout
        layout = _layout(model, rs, offsets=list(model.vehicle.wheelset_x_m))
        for fn, tag in ((plot_wheelsets, "wheelsets"), (plot_leading_wheelset, "leading"),
                        (plot_car_body, "car_body")):
            path = fn(rs, out / f"{stem}_{tag}.png", title, layout=layout)
            for r in rs:
                r.files.append(path)


def _fmt(d, key, scale=1.0, f=".2f"):
    return "" if key not in d else format(d[key] * scale, f)


def vehicle_summary_markdown(results, model: Model) -> str:
    """The summary table (summary.md, printed by ``exurail run``).

    Parameters
    ----------
    results : list of RunResult
        the runs (with ``speed_mps``)
    model : Model
        the model

    Returns
    -------
    str
        Markdown
    """
    lines = [f"# exurail run: {model.name} (vehicle)", "",
             f"Distance {model['distance_m']:g} m per run, friction {model['friction']}, "
             f"irregularities '{model['irregularities']}' (vertical "
             f"'{model['vertical_irregularities']}'), generalized-alpha h = {model['step_s']} s "
             f"(reference {model['reference_step_s']} s){linear_note(model)}.", "",
             "Y/Q and ΣY: EN 14363 2 m sliding means every 0.5 m after a 20 Hz low-pass over each "
             f"wheelset's {model['distance_m']:g} m section: the 99.85 % value (ΣY: the larger "
             "magnitude of the 0.15 / 99.85 % values), or the extreme when fewer than 700 "
             "sliding means exist. Leading wheelset (1). Car-body accelerations at its centre "
             "of mass.", "",
             f"Scope: {SCOPE}.", "",
             "| profile | V [m/s] | method | status | y_1 RMS / peak [mm] | aoa_1 peak [mrad] | "
             "Q_1 min / max [kN] | Y/Q_1L, _1R 99.85 % | ΣY_1 99.85 % [kN] (Prud'homme) | "
             "acc_y / acc_z car body RMS [m/s²] | solve [s] | real-time factor |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        s = vehicle_stats(r)
        v = getattr(r, "speed_mps", model["speed_mps"])
        if not s:
            lines.append(f"| {r.profile} | {v:g} | {r.method} | {r.status} | | | | | | | | |")
            continue
        e = vehicle_en14363(r, model.vehicle).get("wheelset_1", {})
        yq = " / ".join(_fmt(e.get(f"YQ_1{c}", {}), "p99_85", f=".3f") or "n/e" for c in "LR")
        sy = e.get("SumY_1_N", {})
        syt = (f"{sy['abs_max_N'] * 1e-3:.2f} ({sy['prudhomme_limit_N'] * 1e-3:.1f})"
               if "abs_max_N" in sy else "n/e")
        q = (min(s["Q_1L_N"]["min"], s["Q_1R_N"]["min"]) * 1e-3,
             max(s["Q_1L_N"]["max"], s["Q_1R_N"]["max"]) * 1e-3)
        lines.append(
            f"| {r.profile} | {v:g} | {r.method} | {r.status} | "
            f"{s['y_1_m']['rms'] * 1e3:.3f} / {s['y_1_m']['peak'] * 1e3:.3f} | "
            f"{s['aoa_1_rad']['peak'] * 1e3:.3f} | {q[0]:.2f} / {q[1]:.2f} | {yq} | {syt} | "
            f"{s['acc_y_cb_mps2']['rms']:.3f} / {s['acc_z_cb_mps2']['rms']:.3f} | "
            f"{r.wall_s:.2f} | {r.rtf:.2f} |")
    bad = [r for r in results if r.status != "complete"]
    if bad:
        lines += ["", "## Runs that stopped early", ""]
        lines += [f"* {r.profile}/{r.method} at {getattr(r, 'speed_mps', 0):g} m/s: "
                  f"{r.message}" for r in bad]
    return "\n".join(lines) + "\n"
