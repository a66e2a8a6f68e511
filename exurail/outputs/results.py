"""Results of a run: the output columns (name -> source, meaning), :class:`RunResult`, the
columns from the recorded rows, the CSV file and the Markdown summary table."""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..methods.contact_forces import OUT_KEYS
from ..methods.reference import EXTRA_KEYS
from ..modelfile import Model
from ..geometry.readers import atomic_write_text
from ..errors import InputError
from ..track.irregularity_data import CROSS_LEVEL_BASE_M
from .assessment import (en14363_sliding_mean, count_unloaded, nadal_limit, sum_y, t_gamma,
                         y_over_q)


_K = {k: i for i, k in enumerate(OUT_KEYS)}


_E = {k: i for i, k in enumerate(EXTRA_KEYS)}


#: Output columns: name -> (source, meaning). Source "q:i" is node coordinate i, "v:i" its rate,
#: "o:key" a contact output, "irr:al|ga|vl|cl" the irregularity at x, "e:key" an extra output of
#: the reference method, "Q:side" / "Y:side" the forces on the rail, "n:side" the number of
#: loaded contact points, "nmax:i" / "imp:" / "nimp:i" the peaks and the impulses over the
#: solver steps,
#: "as:name" an assessment column (:data:`ASSESSMENT_COLUMNS`); "t", "yrel", "spin" special.
COLUMNS = {
    "t_s": ("t", "time"),
    "x_m": ("q:0", "position along the track (absolute x: x0_m + V t)"),
    "y_m": ("q:1", "lateral displacement of the wheelset centre (absolute, positive left)"),
    "yaw_rad": ("q:4", "yaw angle"),
    "N_left_N": ("o:N_left", "normal force of the left wheel's primary (larger) contact point "
                 "(constraint methods: negative for the instants where the rigid constraint pulled "
                 "the wheel onto its rail, the integrator's rendering of an impact)"),
    "N_right_N": ("o:N_right", "normal force of the right wheel's primary contact point"),
    "Fy_left_N": ("o:friction_Y_left", "lateral friction force in the track frame (Y), on the "
                  "left wheel"),
    "Fy_right_N": ("o:friction_Y_right", "lateral friction force in the track frame, on the right "
                   "wheel"),
    "y_rel_m": ("yrel", "lateral position relative to the track centre line, y - al (on a "
                "curve: relative to the local centre line, in the canted track plane)"),
    "aoa_rad": ("q:4", "angle of attack: yaw relative to the local track tangent (on a curve "
                "the node's yaw is measured in the track-following frame)"),
    "uncompensated_acc_mps2": ("zero", "uncompensated lateral acceleration in the track plane, "
                               "V^2 kappa cos(phi_t) + g sin(phi_t) with the signed kappa "
                               "(positive to the left) and phi_t (roll about +X, negative in a "
                               "left curve with cant), positive to the left (0 on tangent "
                               "track)"),
    "curvature_1pm": ("zero", "track curvature at x, positive to the left [1/m]"),
    "cant_angle_rad": ("zero", "cant angle of the track at x, about +X (the track's roll)"),
    "al_m": ("irr:al", "alignment irregularity at x"),
    "ga_m": ("irr:ga", "gauge irregularity at x"),
    "z_m": ("o:z", "axle height (from the contact geometry, plus the level vl at x)"),
    "roll_rad": ("o:roll", "roll angle (from the contact geometry, plus the cross level's angle "
                 "cl / 1.5 m at x)"),
    "spin_rate_radps": ("spin", "spin rate, positive rolling forward"),
    "vy_mps": ("v:1", "lateral velocity"),
    "vz_mps": ("o:z_rate", "vertical velocity of the axle (constraint methods: from the contact "
               "geometry, plus the level's rate d vl/dx dx/dt)"),
    "yaw_rate_radps": ("v:4", "yaw rate"),
    "delta_left_rad": ("o:delta_left", "contact angle, left"),
    "delta_right_rad": ("o:delta_right", "contact angle, right"),
    "r_left_m": ("o:r_left", "rolling radius, left"),
    "r_right_m": ("o:r_right", "rolling radius, right"),
    "creep_x_left": ("o:creep_x_left", "longitudinal creepage, left"),
    "creep_y_left": ("o:creep_y_left", "lateral creepage, left"),
    "spin_left_1pm": ("o:spin_left", "spin creepage, left [1/m]"),
    "creep_x_right": ("o:creep_x_right", "longitudinal creepage, right"),
    "creep_y_right": ("o:creep_y_right", "lateral creepage, right"),
    "spin_right_1pm": ("o:spin_right", "spin creepage, right [1/m]"),
    "fx_left_N": ("o:fx_left", "longitudinal creep force in the contact plane, left wheel"),
    "fy_left_N": ("o:fy_left", "lateral creep force in the contact plane, left wheel"),
    "fx_right_N": ("o:fx_right", "longitudinal creep force in the contact plane, right wheel"),
    "fy_right_N": ("o:fy_right", "lateral creep force in the contact plane, right wheel"),
    "a_left_m": ("o:a_left", "contact ellipse semi-axis along x, left"),
    "b_left_m": ("o:b_left", "contact ellipse semi-axis across, left"),
    "a_right_m": ("o:a_right", "contact ellipse semi-axis along x, right"),
    "b_right_m": ("o:b_right", "contact ellipse semi-axis across, right"),
    "n_contacts_left": ("n:left", "number of loaded contact points, left (0: the wheel is "
                        "unloaded)"),
    "n_contacts_right": ("n:right", "number of loaded contact points, right (0: unloaded)"),
    "N2_left_N": ("o:N2_left", "normal force at the second (flange/tread) contact, left"),
    "N2_right_N": ("o:N2_right", "normal force at the second contact, right"),
    "penetration_left_m": ("e:d_left", "normal penetration of the main contact, left (reference)"),
    "penetration_right_m": ("e:d_right", "normal penetration of the main contact, right"),
    "Q_left_N": ("Q:left", "vertical force of all the left wheel's contact forces (normal and "
                 "tangential) on the rail, positive downward"),
    "Q_right_N": ("Q:right", "vertical force of the right wheel's contact forces on the rail, "
                  "positive downward"),
    "Y_left_N": ("Y:left", "lateral force of the left wheel's contact forces on the rail, "
                 "positive pushing the rail outward (away from the track centre, +Y)"),
    "Y_right_N": ("Y:right", "lateral force of the right wheel's contact forces on the rail, "
                  "positive pushing the rail outward (-Y)"),
    "N_left_max_N": ("nmax:0", "largest normal load of the left wheel, N_left + N2_left, over "
                     "every solver step since the previous output row (this row's state "
                     "included): the peaks between output instants"),
    "N_right_max_N": ("nmax:1", "largest normal load of the right wheel, N_right + N2_right, "
                      "over every solver step since the previous output row"),
    "Q_impulse_Ns": ("imp:", "time integral from the start of Q_left + Q_right (the vertical "
                     "contact forces on both rails, positive downward) over every solver step "
                     "[N s]: impulses between output instants included"),
    "N_left_impulse_Ns": ("nimp:0", "time integral from the start of the left wheel's normal "
                          "load N_left + N2_left over every solver step [N s]"),
    "N_right_impulse_Ns": ("nimp:1", "time integral from the start of the right wheel's normal "
                           "load N_right + N2_right over every solver step [N s]"),
    # assessment quantities (MODEL.md §18, exurail.outputs.assessment)
    "YQ_left": ("as:YQ_left", "instantaneous Y_left / Q_left; 'nan' where Q_left <= 0 (the wheel "
                "is unloaded and Y/Q is not defined; summary.json counts those samples)"),
    "YQ_right": ("as:YQ_right", "instantaneous Y_right / Q_right; 'nan' where Q_right <= 0"),
    "SumY_N": ("as:SumY_N", "track-shift force Y_left - Y_right: the wheelset's net lateral force "
               "on the track, positive to the left (+Y)"),
    "Tgamma_left_N": ("as:Tgamma_left_N", "wear number |fx creep_x| + |fy creep_y| of the left "
                      "wheel's main contact (creep forces and creepages in the contact plane; no "
                      "spin term, no second contact point)"),
    "Tgamma_right_N": ("as:Tgamma_right_N", "wear number of the right wheel's main contact"),
    "nadal_left": ("as:nadal_left", "Nadal's limit of Y/Q, (tan d - mu) / (1 + mu tan d), for the "
                   "left wheel's steepest loaded contact angle d (delta_left, or delta2 where "
                   "N2_left > 0) and the model's friction mu"),
    "nadal_right": ("as:nadal_right", "Nadal's limit of Y/Q for the right wheel's steepest loaded "
                    "contact angle"),
    "vl_m": ("irr:vl", "level (vertical alignment) irregularity at x: mean height of the rails, "
             "positive up"),
    "cl_m": ("irr:cl", "cross level at x: left rail height minus right rail height over 1.5 m, "
             "positive = left rail higher"),
    "flange_left_N": ("o:flange_left", "the conicity method's flange spring force of the left "
                      "wheel on the rail, positive pushing it outward (included in Y_left_N); 0 "
                      "for the other methods (their flange contacts are in N_*, N2_*)"),
    "flange_right_N": ("o:flange_right", "the conicity method's flange spring force of the right "
                       "wheel on the rail, positive pushing it outward (in Y_right_N)"),
}


SUMMARY_QUANTITIES = ("y_m", "yaw_rad", "Fy_left_N", "N_left_N")


@dataclass
class RunResult:
    """The result of one run (one profile, one method): its columns and how the solve went.

    Parameters
    ----------
    profile : str
        Name of the wheel profile of the run (e.g. ``"new"``, ``"worn"``).
    method : str
        Name of the contact method (the registry's name, e.g. ``"lut"``).
    data : dict
        Column name (:data:`COLUMNS`) -> 1-D array over the output rows, SI units as the names
        say.
    status : str
        ``"complete"`` or ``"incomplete"`` (the run stopped early; ``message`` says why).
    message : str
        Why the run stopped early (empty when complete).
    wall_s : float
        Wall time of the solve [s] (setup excluded).
    simulated_s : float
        Simulated time reached [s] (the last row's ``t_s``).
    setup_s : float
        Wall time of building the model and warming up the kernels [s].
    files : list
        Paths of the files written for the run (the CSV first).
    failed_iterates : int
        Force and Jacobian calls of the reference elements at Newton iterates their kernel
        could not evaluate (zero contact there, the converged state judged in the pre-step),
        summed over the run's elements; 0 for the other methods.
    flights : dict or None
        The reference model's flights (a wheel without any contact), per side: ``flights``
        (number), ``longest_s``, ``airborne_s`` (total time without contact) [s],
        ``max_lift_m`` (the largest vertical gap between wheel and rail profile in a flight, not
        a lift) [m]
        (:meth:`exurail.mbs.wheelset.ReferenceContact.flight_report`); a vehicle's: a list,
        one per wheelset; None for the constraint methods.
    jam_x_m : list of float
        The friction-clip steps: absolute x [m] of each pre-step call of a constraint method
        (a pre-step repeated at one state is counted again) at which the joint normal/creep
        equations had no admissible solution with the creep law's forces, and the creep forces
        were scaled down by a factor s so that the balance has one (a regularisation that keeps
        the wheelset on its rail, not sticking; statuses 16/17 of
        :data:`exurail.methods.contact_forces.STATUS`; the run stops where clip steps fill at
        least half of the lift-off window).
    initial_status : int or list of int
        The status of the t = 0 multiplier solve with friction
        (:func:`exurail.mbs.wheelset._initial_loads`): 0 solved; -1 not converged, the run
        started from the frictionless release's loads (a warning on stderr); otherwise the
        kernel's status there. A vehicle's: a list, one per wheelset; 0 for the reference.
    """

    profile: str
    method: str
    data: dict                       # column -> array
    status: str = "complete"         # or "incomplete"
    message: str = ""
    wall_s: float = 0.0              # wall time of the solve
    simulated_s: float = 0.0
    setup_s: float = 0.0
    files: list = field(default_factory=list)
    failed_iterates: int = 0         # reference: Newton iterates given zero contact
    flights: dict | list | None = None   # reference: per side its flights (no contact)
    jam_x_m: list = field(default_factory=list)   # statuses 16/17, per step
    initial_status: int | list = 0   # the t = 0 load solve's status (-1: not converged)

    def airborne_share(self):
        """The reference's airborne share of the run per side.

        ``airborne_s`` of :attr:`flights` over the simulated time.

        Returns
        -------
        dict or list or None
            ``{"left": share, "right": share}`` [-]; a vehicle's: a list, one per wheelset;
            None without flights (the constraint methods) or without simulated time
        """
        if self.flights is None or not self.simulated_s > 0.0:
            return None

        def share(f):
            return {side: float(f[side]["airborne_s"]) / self.simulated_s
                    for side in ("left", "right")}
        return ([share(f) for f in self.flights] if isinstance(self.flights, list)
                else share(self.flights))

    @property
    def rtf(self) -> float:
        """Solver real-time factor: simulated time over wall time of the solve (NaN at 0 s)."""
        return self.simulated_s / self.wall_s if self.wall_s > 0 else float("nan")

    def stats(self) -> dict:
        """Statistics of the summary quantities and the EN 14363 values of the run.

        For each of :data:`SUMMARY_QUANTITIES` (``N_left_N`` with ``N2_left_N`` added: the
        left wheel's whole normal load) its ``rms``, ``std``, ``peak`` (largest absolute
        value), ``mean``, ``min``, ``max`` and ``range`` in the column's unit; with at least
        two samples also ``"en14363"`` (:meth:`en14363`).

        Returns
        -------
        dict
            Quantity name -> its statistics (empty for a run without rows), and ``"en14363"``.
        """
        out = {}
        for k in SUMMARY_QUANTITIES:
            v = self.data[k]
            if k == "N_left_N" and "N2_left_N" in self.data:
                v = v + self.data["N2_left_N"]      # the wheel's normal load, all its points
            if v.size == 0:
                continue
            out[k] = {"rms": float(np.sqrt(np.mean(v ** 2))), "std": float(np.std(v)),
                      "peak": float(np.max(np.abs(v))), "mean": float(np.mean(v)),
                      "min": float(np.min(v)), "max": float(np.max(v)),
                      "range": float(np.max(v) - np.min(v))}
        if self.data["t_s"].size >= 2:
            out["en14363"] = self.en14363()
        return out

    def en14363(self) -> dict:
        """EN 14363 values of Y/Q (each wheel) and ΣY over the whole run (the section stated).

        20 Hz low-pass, 2 m sliding means every 0.5 m, their 0.15 / 50 / 99.85 % values, or the
        extremes when there are fewer than 700
        (:func:`~exurail.outputs.assessment.en14363_sliding_mean`). Y/Q of a wheel is not
        evaluated when that wheel was unloaded (Q <= 0) in any sample.

        Returns
        -------
        dict
            ``"YQ_left"``, ``"YQ_right"``, ``"SumY_N"`` -> the sliding-mean record's
            :meth:`~exurail.outputs.assessment.SlidingMean.summary`, or
            ``{"not_evaluated": reason}`` (too short a run, unloaded samples); the Y/Q entries
            also carry ``"unloaded_samples"``.
        """
        d = self.data
        out = {}
        for k in ("YQ_left", "YQ_right", "SumY_N"):
            q = {"YQ_left": "Q_left_N", "YQ_right": "Q_right_N"}.get(k)
            n_bad = count_unloaded(d[q]) if q else 0
            if n_bad:
                out[k] = {"not_evaluated": f"{n_bad} samples with {q} <= 0 (the wheel unloaded: "
                                           "Y/Q is not defined there)", "unloaded_samples": n_bad}
                continue
            try:
                out[k] = en14363_sliding_mean(d["x_m"], d[k], t_s=d["t_s"]).summary()
            except InputError as exc:              # e.g. a run shorter than one window
                out[k] = {"not_evaluated": str(exc)}
            if q:
                out[k]["unloaded_samples"] = 0     # samples with Q <= 0 (YQ written nan)
        return out


def linear_note(model) -> str:
    """The run report's words for ``integration = linear_implicit`` (empty for ``newton``).

    Parameters
    ----------
    model : Model
        the run's model

    Returns
    -------
    str
        ``", integration linear_implicit (...)"`` or ``""``
    """
    if model["integration"] == "newton":
        return ""
    return (", integration linear_implicit (the constraint methods' contact forces and z/roll "
            "constraint linearised once per step; docs/run.md)")

def _columns(arr, x_irr, al_irr, ga_irr, x_ref=0.0, friction=None, vl_irr=None,
             cl_irr=None) -> dict:
    """Output columns from the recorded rows (node coordinates are displacements: the absolute
    x adds the node's reference x, ``x_ref``). ``friction``: the friction coefficient of the
    Nadal columns (required); ``vl_irr``, ``cl_irr``: level and cross level on the grid
    ``x_irr`` (None: zero, no vertical irregularities); the contact outputs z, roll and z_rate
    are relative to the rails, the columns add the rails' own motion."""
    if friction is None:
        raise InputError("the run's output columns need the friction coefficient (Nadal's "
                         "limit): pass friction=")
    out = {}
    n_q = 6
    for name, (src, _m) in COLUMNS.items():
        if arr.size == 0:
            out[name] = np.zeros(0)
            continue
        if src == "t":
            out[name] = arr[:, 0]
        elif src == "zero":        # filled by the run on curved track (exurail.mbs.simulate)
            out[name] = np.zeros(arr.shape[0])
        elif src.startswith("q:"):
            out[name] = arr[:, 1 + int(src[2:])]
        elif src.startswith("v:"):
            out[name] = arr[:, 1 + n_q + int(src[2:])]
        elif src.startswith("o:"):
            out[name] = arr[:, 1 + 2 * n_q + _K[src[2:]]]
        elif src == "spin":
            out[name] = -arr[:, 1 + n_q + 5]
        elif src.startswith("e:"):
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + _E[src[2:]]]
        elif src == "imp:":
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + len(EXTRA_KEYS) + 2]
        elif src.startswith("nimp:"):
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + len(EXTRA_KEYS) + 3 + int(src[5:])]
        elif src.startswith("nmax:"):
            out[name] = arr[:, 1 + 2 * n_q + len(OUT_KEYS) + len(EXTRA_KEYS) + int(src[5:])]
        elif src[:2] in ("Q:", "Y:", "n:"):
            side = src[2:]
            o = lambda k: arr[:, 1 + 2 * n_q + _K[f"{k}_{side}"]]  # noqa: E731
            if src[0] == "Q":          # force on the rail = - force on the wheel; down positive
                out[name] = o("force_Z") + 0.0
            elif src[0] == "Y":        # outward on the rail: +Y left, -Y right
                out[name] = -o("force_Y") if side == "left" else o("force_Y") + 0.0
            else:
                out[name] = (o("N") > 0).astype(float) + (o("N2") > 0).astype(float)
    if arr.size:
        x = out["x_m"] + x_ref
        out["al_m"] = np.interp(x, x_irr, al_irr)
        out["ga_m"] = np.interp(x, x_irr, ga_irr)
        out["y_rel_m"] = out["y_m"] - out["al_m"]
        out["x_m"] = x
        zero = np.zeros_like(np.asarray(x_irr, dtype=float))
        vl_g = zero if vl_irr is None else np.asarray(vl_irr, dtype=float)
        cl_g = zero if cl_irr is None else np.asarray(cl_irr, dtype=float)
        out["vl_m"] = np.interp(x, x_irr, vl_g)
        out["cl_m"] = np.interp(x, x_irr, cl_g)
        if np.any(vl_g != 0) or np.any(cl_g != 0):      # (else the columns stay bit for bit)
            dvl = np.interp(x, x_irr, np.gradient(vl_g, x_irr))
            out["z_m"] = out["z_m"] + out["vl_m"]
            out["roll_rad"] = out["roll_rad"] + out["cl_m"] / CROSS_LEVEL_BASE_M
            out["vz_mps"] = out["vz_mps"] + dvl * arr[:, 1 + n_q]
        delta2 = {sd: arr[:, 1 + 2 * n_q + _K[f"delta2_{sd}"]] for sd in ("left", "right")}
        out.update(_assessment(out, delta2, friction))
    else:
        for k in ASSESSMENT_COLUMNS:
            out[k] = np.zeros(0)
    return out


ASSESSMENT_COLUMNS = ("YQ_left", "YQ_right", "SumY_N", "Tgamma_left_N", "Tgamma_right_N",
                      "nadal_left", "nadal_right")


def _assessment(d, delta2, friction) -> dict:
    """The assessment columns (:data:`ASSESSMENT_COLUMNS`) from the others (``delta2``: the
    second contact points' angles per side)."""
    out = {}
    for s in ("left", "right"):
        out[f"YQ_{s}"] = y_over_q(d[f"Y_{s}_N"], d[f"Q_{s}_N"], unloaded="nan")
        out[f"Tgamma_{s}_N"] = t_gamma(d[f"fx_{s}_N"], d[f"creep_x_{s}"], d[f"fy_{s}_N"],
                                       d[f"creep_y_{s}"])
        steep = np.where(d[f"N2_{s}_N"] > 0,
                         np.maximum(d[f"delta_{s}_rad"], delta2[s]),
                         d[f"delta_{s}_rad"])
        out[f"nadal_{s}"] = nadal_limit(steep, friction)
    out["SumY_N"] = sum_y(d["Y_left_N"], d["Y_right_N"])
    return out


def write_csv(result: RunResult, out_dir: Path) -> Path:
    """Write the run's columns as ``<profile>_<method>.csv`` (``.incomplete.csv`` if it stopped).

    Every column of :data:`COLUMNS` in that order, ``%.9g``, SI units as the names say; the
    file is written atomically, and the other of the two names (a stale file of an earlier
    run) is removed.

    Parameters
    ----------
    result : RunResult
        The run.
    out_dir : pathlib.Path
        The output folder (it must exist).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    return write_columns_csv(result, out_dir, f"{result.profile}_{result.method}", list(COLUMNS))


def write_columns_csv(result, out_dir: Path, name: str, cols) -> Path:
    """Write ``cols`` of a run's data as ``<name>.csv`` (``<name>.incomplete.csv`` if it stopped).

    ``%.9g``, SI units as the names say; written atomically, and the other of the two names (a
    stale file of an earlier run) removed. Shared by :func:`write_csv` and
    :func:`exurail.scenarios.vehicle_run.write_vehicle_csv`.

    Parameters
    ----------
    result : RunResult
        the run (its ``status`` and ``data``)
    out_dir : pathlib.Path
        the output folder (it must exist)
    name : str
        the file name without its ending
    cols : sequence of str
        the columns, in their order

    Returns
    -------
    pathlib.Path
        the file written
    """
    path = out_dir / (f"{name}.csv" if result.status == "complete" else f"{name}.incomplete.csv")
    buf = io.StringIO()
    buf.write(",".join(cols) + "\n")
    if result.data["t_s"].size:
        np.savetxt(buf, np.column_stack([result.data[c] for c in cols]), delimiter=",",
                   fmt="%.9g")
    atomic_write_text(path, buf.getvalue())
    stale = out_dir / (f"{name}.incomplete.csv" if result.status == "complete" else f"{name}.csv")
    if stale.exists():
        stale.unlink()
    return path


def summary_markdown(results, model: Model) -> str:
    """The Markdown summary of a job: the model's settings and one table row per run.

    Per run: status, RMS / peak of ``y`` [mm] and yaw [mrad], mean, std / range of the left
    wheel's lateral friction force [kN], mean, std / peak of its normal load [kN], the solve
    time [s] and the real-time factor; then the runs that stopped early, with their message.

    Parameters
    ----------
    results : list of RunResult
        The job's runs, in the order of the table.
    model : Model
        The model they ran (its name, speed, distance, friction, Polach flag, irregularities,
        time step).

    Returns
    -------
    str
        The Markdown text, ending with a newline.
    """
    lines = [f"# exurail run: {model.name}", "",
             f"V = {model['speed_mps']} m/s, distance {model['distance_m']} m, friction "
             f"{model['friction']}, Polach {model['polach']}, irregularities "
             f"'{model['irregularities']}', generalized-alpha h = {model['step_s']} s"
             f"{linear_note(model)}.", "",
             "| profile | method | status | y RMS / peak [mm] | yaw RMS / peak [mrad] | "
             "Fy_L mean, std / range [kN] | N_L mean, std / peak [kN] | solve [s] | "
             "real-time factor | friction-clip steps |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        s = r.stats()
        if not s:
            lines.append(f"| {r.profile} | {r.method} | {r.status} | | | | | | | "
                         f"{len(r.jam_x_m)} |")
            continue
        lines.append(
            f"| {r.profile} | {r.method} | {r.status} | {s['y_m']['rms'] * 1e3:.3f} / "
            f"{s['y_m']['peak'] * 1e3:.3f} | {s['yaw_rad']['rms'] * 1e3:.3f} / "
            f"{s['yaw_rad']['peak'] * 1e3:.3f} | {s['Fy_left_N']['mean'] * 1e-3:.3f}, "
            f"{s['Fy_left_N']['std'] * 1e-3:.3f} / {s['Fy_left_N']['range'] * 1e-3:.3f} | "
            f"{s['N_left_N']['mean'] * 1e-3:.2f}, "
            f"{s['N_left_N']['std'] * 1e-3:.3f} / {s['N_left_N']['peak'] * 1e-3:.2f} | "
            f"{r.wall_s:.2f} | {r.rtf:.1f} | {len(r.jam_x_m)} |")
    bad = [r for r in results if r.status != "complete"]
    if bad:
        lines += ["", "## Runs that stopped early", ""]
        lines += [f"* {r.profile}/{r.method}: {r.message}" for r in bad]
    return "\n".join(lines) + "\n"
