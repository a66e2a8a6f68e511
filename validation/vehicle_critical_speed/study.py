"""The expensive study of validation/vehicle_critical_speed (not run in CI): the Manchester
vehicle's linear and non-linear critical speed for new and worn S1002, LUT and reference, the
sensitivity to the friction coefficient and to the Polach 2005 dry / wet sets, a run length
check (runs twice as long) and a disturbance check (8 mm). Writes ``study.json`` and one folder
of figures per case into ``figures/`` (or the folder given).

    .venv/bin/python validation/vehicle_critical_speed/study.py [OUT] [CASE ...]
    .venv/bin/python validation/vehicle_critical_speed/study.py --linear [OUT]   (linear only)
    .venv/bin/python validation/vehicle_critical_speed/study.py --confirm OUT [CASE ...]

``--confirm`` runs the limit-cycle test (review of 2026-12-16,
:func:`exurail.scenarios.vehicle_stability.confirm_vehicle_limit_cycle`) on rows computed before
it: for each case of ``OUT/study.json`` (or the named ones) with a non-null ``nonlinear_mps``, a
run at that speed from half the case's disturbance, as long as the longest run there, must end
within 10 % of that run's amplitude; the record goes into the case's ``nonlinear_confirmation``
(``nonlinear_mps`` is left as it was: where ``agrees`` is False the procedure's answer is null,
``not_confirmed``).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from exurail.modelfile import load_model
from exurail.scenarios.run import build_method, build_track
from exurail.scenarios.vehicle_stability import vehicle_critical_speed

HERE = Path(__file__).resolve().parent
MODEL = HERE.parents[1] / "models" / "manchester_vehicle"

#: case -> (method, profile, --set overrides, keyword arguments of the search)
EN = {"en14363_tolerance": 1.0}
#: the EN 14363 bisection of the two main LUT cases on runs of their own length (chosen before
#: any result, 2026-12-16): 10 s, 9 s after the 1 s transient, >= 600 m (6 independent 100 m
#: windows) from 66.7 m/s, 720 m at 80 m/s; the critical-speed bisection keeps its 3 s runs
EN_LONG_S = 10.0
EN_LONG = {"en14363_tolerance": 1.0, "en14363_duration": EN_LONG_S}
#: every LUT case's runs are doubled (6, 12, 24, 48, 96 s) while needed up to 96 s
#: (``max_run_s``; decided by the lead before the regeneration of 2026-12-16, issue 13: worn
#: S1002 was shown to need up to 96 s to settle, and LUT runs are cheap, ~3x real time); the
#: reference rows use 48 s (set where they are rerun); the 2 % bands are not changed
LUT_MAX_RUN_S = 96.0
CASES = {
    "new_lut": ("lut", "new", [], EN_LONG),
    "worn_lut": ("lut", "worn", [], EN_LONG),
    "new_lut_mu0.2": ("lut", "new", ["friction=0.2"], EN),
    "new_lut_mu0.3": ("lut", "new", ["friction=0.3"], EN),
    "new_lut_dry": ("lut", "new", ["polach=dry"], EN),
    "new_lut_wet": ("lut", "new", ["polach=wet"], EN),
    "new_lut_6s": ("lut", "new", [], {"duration": 6.0}),
    "new_lut_8mm": ("lut", "new", [], {"y_d": 0.008}),
    "new_reference": ("reference", "new", [], {"tolerance": 1.0, "v_range": (40.0, 60.0),
                                               "max_run_s": 48.0}),
    "worn_reference": ("reference", "worn", [], {"tolerance": 1.0, "v_range": (58.0, 92.0),
                                                 "max_run_s": 48.0}),
    "worn_lut_dry": ("lut", "worn", ["polach=dry"], EN),
    "worn_lut_wet": ("lut", "worn", ["polach=wet"], EN),
    "new_lut_mu0.5": ("lut", "new", ["friction=0.5"], EN),
}
CASES = {name: (meth, prof, sets, {**kw, "max_run_s": LUT_MAX_RUN_S} if meth == "lut" else kw)
         for name, (meth, prof, sets, kw) in CASES.items()}


def run_case(name, out):
    meth, prof, sets, kw = CASES[name]
    model = load_model(MODEL).set(sets)
    track = build_track(model, prof)
    method = build_method(meth, track, model)
    lin = build_method("lut", track, model) if meth == "reference" else None
    t0 = time.perf_counter()
    doc = vehicle_critical_speed(model, track, method, 0.003, linear_method=lin,
                                 out_dir=out / name, **kw)
    doc["case_wall_s"] = time.perf_counter() - t0
    doc["profile"], doc["sets"] = prof, sets
    doc.pop("modes_over_speed", None)
    doc.pop("eigenvalues_over_speed", None)          # the same list (alias), review 2026-12-16
    return doc


def combined_bifurcation(res, path):
    """One bifurcation figure of the four main cases (new / worn x LUT / reference)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 1, figsize=(8.5, 5.5))
    marks = {"decays": "v", "persists": "o", "left range": "^"}
    for k, name in enumerate(("new_lut", "new_reference", "worn_lut", "worn_reference")):
        if name not in res:
            continue
        doc = res[name]
        col = f"C{k}"
        for kind, mk in marks.items():
            rr = sorted((r for r in doc["nonlinear_runs"] if r["outcome"] == kind),
                        key=lambda r: r["speed_mps"])
            if rr:
                ax.plot([r["speed_mps"] for r in rr], [r["amplitude_m"] * 1e3 for r in rr], mk,
                        color=col, mfc="none" if kind == "decays" else col, ms=6)
        nl = doc["nonlinear_mps"]
        ax.axvline(doc["linear_mps"], color=col, ls="--", lw=0.8)
        b = doc.get("nonlinear_boundary_mps")
        ax.plot([], [], "o", color=col, label=f"{name.replace('_', ' / ')}: non-linear "
                + (f"{nl:.2f} m/s" if nl else "null" + (f" (boundary {b:.2f} m/s)" if b else ""))
                + f", linear {doc['linear_mps']:.2f} m/s (dashed)")
    ax.plot([], [], "kv", mfc="none", label="decays")
    ax.plot([], [], "ko", label="persists (limit cycle where bounded)")
    ax.plot([], [], "k^", label="the run stopped early (max |y| before the stop; the reference "
                                "at 46.25 m/s: a solver failure)")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("largest wheelset half peak-to-peak lateral displacement\n"
                  "over the last 1 s window [mm]")
    ax.set_title("Manchester vehicle, constant-speed runs from a 5 mm offset of every wheelset "
                 "(ideal track)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def en14363_long_runs(doc, path):
    """The EN 14363 bisection's long runs of one case: the r.m.s. of ΣY (worst wheelset, f0 ± 2
    Hz) over consecutive independent 100 m windows after t = 1 s (is it stationary), and the
    largest sliding r.m.s. over speed of the short and the long runs, against the limit."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    dur = doc["en14363_duration_s"]
    runs = [r for r in doc["nonlinear_runs"] if "sumY_rms_max_N" in r["en14363"]]
    long_ = sorted((r for r in runs if abs(r["duration_s"] - dur) < 1e-9),
                   key=lambda r: r["speed_mps"])
    short = [r for r in runs if abs(r["duration_s"] - dur) >= 1e-9]
    lim = runs[0]["en14363"]["limit_N"] * 1e-3
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    cmap = plt.get_cmap("viridis")
    for k, r in enumerate(long_):
        w = np.asarray(r["en14363"]["sumY_rms_windows_N"]) * 1e-3
        ax.plot(np.arange(1, w.size + 1), w, "o-", ms=4, color=cmap(k / max(len(long_) - 1, 1)),
                label=f"{r['speed_mps']:.2f} m/s" + (" (unstable)" if r["en14363"]["unstable"]
                                                     else ""))
    ax.axhline(lim, color="C3", ls="--", lw=1, label=f"limit {lim:.1f} kN")
    ax.set_xlabel("independent 100 m window after t = 1 s")
    ax.set_ylabel(r"$\Sigma Y$ r.m.s. (worst wheelset) [kN]")
    ax.set_title(f"{dur:g} s runs of the EN 14363 bisection", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    for rr, mk, lab in ((short, "s", "3 s runs (largest sliding r.m.s.)"),
                        (long_, "o", f"{dur:g} s runs")):
        rr = sorted(rr, key=lambda r: r["speed_mps"])
        ax2.plot([r["speed_mps"] for r in rr], [r["en14363"]["sumY_rms_max_N"] * 1e-3
                                                 for r in rr], mk, mfc="none", label=lab)
    ax2.axhline(lim, color="C3", ls="--", lw=1)
    u = doc["en14363_unstable_from_mps"]
    if u:
        ax2.axvline(u, color="C3", ls=":", lw=1, label=f"EN 14363 unstable from {u:.2f} m/s "
                    f"({dur:g} s runs)")
    ax2.set_xlabel("speed V [m/s]")
    ax2.set_ylabel(r"largest sliding r.m.s. of $\Sigma Y$ [kN]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def linear_all(out):
    """The linear part of every case (``linear_only``, cheap): the first zero crossing of any
    mode (``linear_mps``, ``linear_mode``; Polach 2005: ``linear_polach2005_*``) and the hunting
    candidates' one (``*_hunting_*``), after the review of 2026-12-16; into
    ``OUT/linear_all_modes.json``."""
    res = {}
    for name, (meth, prof, sets, _kw) in CASES.items():
        model = load_model(MODEL).set(sets)
        track = build_track(model, prof)
        lin = build_method("lut", track, model)      # the reference rows: the LUT's linear part
        doc = vehicle_critical_speed(model, track, lin, 0.003, linear_only=True, progress=False)
        res[name] = {k: v for k, v in doc.items() if k.startswith(("linear", "frequency"))
                     and k != "linear_model"}
        sys.stderr.write(f"{name}: linear {doc['linear_mps']:.3f} m/s ({doc['linear_mode']}), "
                         f"Polach 2005 {doc.get('linear_polach2005_mps')} "
                         f"({doc.get('linear_polach2005_mode')})\n")
    out.mkdir(parents=True, exist_ok=True)
    (out / "linear_all_modes.json").write_text(json.dumps(res, indent=1, default=float))


def confirm_cases(out, names=None):
    """``--confirm``: the limit-cycle test of every case with a V_c (module docstring)."""
    from exurail.scenarios.limit_cycle import half_length_run
    from exurail.scenarios.vehicle_stability import confirm_vehicle_limit_cycle
    path = out / "study.json"
    res = json.loads(path.read_text())
    names = names or [n for n in res if res[n].get("nonlinear_mps") is not None]
    for k, name in enumerate(names, 1):
        doc = res[name]
        v = doc.get("nonlinear_mps")
        if v is None:
            sys.stderr.write(f"=== {name}: no V_c, nothing to confirm\n")
            continue
        at = [r for r in doc["nonlinear_runs"] if r["speed_mps"] == v
              and r.get("amplitude_m") is not None]
        if not at:
            sys.stderr.write(f"=== {name}: no run at V_c = {v} m/s with an amplitude, skipped\n")
            continue
        ref = max(at, key=lambda r: r["duration_s"])
        meth, prof, sets, kw = CASES[name]
        model = load_model(MODEL).set(sets)
        track = build_track(model, prof)
        method = build_method(meth, track, model)
        sys.stderr.write(f"=== [{k}/{len(names)}] confirm {name}: {v:.3f} m/s, "
                         f"{ref['duration_s']:g} s, A = {ref['amplitude_m'] * 1e3:.3f} mm\n")
        t0 = time.perf_counter()
        half = half_length_run(at, ref)
        c = confirm_vehicle_limit_cycle(model, track, method, v, ref["duration_s"],
                                        ref["amplitude_m"], y_d=kw.get("y_d", 0.005),
                                        half_amplitude=None if half is None
                                        else half["amplitude_m"])
        c["wall_s"] = time.perf_counter() - t0
        c["confirmed_afterwards"] = True
        doc["nonlinear_confirmation"] = c
        apply_confirmation(doc)
        a = c["amplitude_m"]
        sys.stderr.write(f"=== {name}: from {c['y_d_m'] * 1e3:g} mm "
                         + (f"{a * 1e3:.3f} mm" if a is not None else c["outcome"])
                         + f", agrees {c['agrees']}, {c['wall_s']:.0f} s\n")
        path.write_text(json.dumps(res, indent=1, default=float))


def apply_confirmation(doc):
    """A row whose limit-cycle test disagrees is null, ``not_confirmed`` (as the live search)."""
    c = doc["nonlinear_confirmation"]
    if not c["agrees"] and doc.get("nonlinear_mps") is not None:
        v = doc["nonlinear_mps"]
        doc["nonlinear_boundary_mps"] = v
        doc["nonlinear_mps"] = None
        doc["nonlinear_null_reason"] = "not_confirmed"
        doc["nonlinear_note"] = (
            f"no confirmed limit cycle: the oscillation persists from {v:.3f} m/s, but the "
            f"limit-cycle test fails (from {c['y_d_m'] * 1e3:g} mm: "
            + ("none" if c["amplitude_m"] is None else f"{c['amplitude_m'] * 1e3:.3f} mm")
            + f" against {c['reference_amplitude_m'] * 1e3:.3f} mm after {c['duration_s']:g} s"
            + ("" if c.get("levels_off", True) else
               f"; the envelope does not level off: {c['reference_amplitude_m'] * 1e3:.3f} mm "
               f"against {c['half_amplitude_m'] * 1e3:.3f} mm at half the length")
            + "; study.py --confirm / --rejudge)")


def rejudge_cases(out):
    """``--rejudge``: re-apply the limit-cycle test's verdict to existing confirmations with
    the level-off condition (``CONFIRM_LEVEL_OFF``, added after the review of 2026-12-16), from
    the runs already in ``OUT/study.json`` (no new run)."""
    from exurail.scenarios.limit_cycle import confirmation_of, half_length_run
    path = out / "study.json"
    res = json.loads(path.read_text())
    for name, doc in res.items():
        c = doc.get("nonlinear_confirmation")
        if not c:
            continue
        at = [r for r in doc["nonlinear_runs"] if r["speed_mps"] == c["speed_mps"]
              and r.get("amplitude_m") is not None]
        ref = [r for r in at if abs(r["duration_s"] - c["duration_s"]) < 1e-9][-1]
        # the stored confirming run judged again by the search's own verdict
        c.update(confirmation_of({"amplitude_m": c["reference_amplitude_m"]}, c, c["y_d_m"],
                                 half_length_run(at, ref)))
        a_ref = c["reference_amplitude_m"]
        apply_confirmation(doc)
        sys.stderr.write(f"{name}: agrees {c['agrees']}, levels off {c['levels_off']} "
                         f"({a_ref} against half {c['half_amplitude_m']}), V_c "
                         f"{doc['nonlinear_mps']}\n")
    path.write_text(json.dumps(res, indent=1, default=float))


def main(argv):
    if argv and argv[0] == "--rejudge":
        return rejudge_cases(Path(argv[1]) if len(argv) > 1 else HERE / "figures")
    if argv and argv[0] == "--confirm":
        if len(argv) < 2:
            sys.exit("usage: study.py --confirm OUT [CASE ...]")
        return confirm_cases(Path(argv[1]), argv[2:] or None)
    if argv and argv[0] == "--linear":
        return linear_all(Path(argv[1]) if len(argv) > 1 else HERE / "figures")
    if argv and argv[0] == "--figures":
        out = Path(argv[1]) if len(argv) > 1 else HERE / "figures"
        res = json.loads((out / "study.json").read_text())
        combined_bifurcation(res, out / "bifurcation_all.png")
        from exurail.outputs.stability_plots import plot_bifurcation
        from exurail.scenarios.vehicle_stability import BIFURCATION_LABEL, bifurcation_title
        for name, doc in res.items():
            if not (out / name).is_dir():          # a case whose figures are not kept
                sys.stderr.write(f"no folder {out / name}: its figures skipped\n")
                continue
            y_d = CASES[name][3].get("y_d", 0.005)
            plot_bifurcation(doc["nonlinear_runs"], out / name / "bifurcation.png",
                             doc["linear_mps"], doc["nonlinear_mps"],
                             doc.get("nonlinear_boundary_mps"), y_d,
                             amplitude_label=BIFURCATION_LABEL,
                             title=bifurcation_title(doc["method"], y_d))
            if doc.get("en14363_duration_s"):
                en14363_long_runs(doc, out / name / "en14363_long_runs.png")
        return
    out = Path(argv[0]) if argv else HERE / "figures"
    names = argv[1:] or list(CASES)
    path = out / "study.json"
    res = json.loads(path.read_text()) if path.exists() else {}
    for k, name in enumerate(names, 1):
        sys.stderr.write(f"=== [{k}/{len(names)}] case {name}\n")
        doc = run_case(name, out)
        res[name] = doc
        sys.stderr.write(f"=== {name}: linear {doc['linear_mps']:.3f} m/s, non-linear "
                         f"{doc['nonlinear_mps']}, {len(doc.get('nonlinear_runs', []))} runs, "
                         f"{doc['case_wall_s']:.0f} s\n")
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(res, indent=1, default=float))


if __name__ == "__main__":
    main(sys.argv[1:])
