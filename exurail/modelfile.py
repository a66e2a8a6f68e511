"""Model description files (TOML, SI units, unknown keys rejected) and ``--set`` overrides.

Every key carries its unit in its name and belongs to one section; ``--set KEY=VALUE`` names a
key without its section (keys are unique across sections). :data:`SCHEMA` lists them with their
meaning and admissible range; :func:`load_model` refuses a file with an unknown key, a wrong type
or an impossible value, naming the key, before anything runs.
"""

from __future__ import annotations

import math
import sys
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from .errors import ExurailError, ModelFileError
from .geometry.placement import parse_inclination
from .track.irregularities import VERTICAL_SOURCES, Irregularities

AUTO = "auto"

#: key -> (section, type, default, (min, max) or None, meaning)
SCHEMA = {
    # wheelset
    "mass_kg": ("wheelset", float, 1813.0, (1.0, 1e5), "wheelset mass"),
    "inertia_roll_kgm2": ("wheelset", float, 1120.0, (0.1, 1e5), "roll inertia (about X)"),
    "inertia_yaw_kgm2": ("wheelset", float, 1120.0, (0.1, 1e5), "yaw inertia (about Z)"),
    "inertia_spin_kgm2": ("wheelset", float, 112.0, (0.1, 1e5), "spin inertia (about the axle)"),
    "axle_load_N": ("wheelset", float, 0.0, (0.0, 1e7), "extra static vertical load on the axle"),
    "gravity_mps2": ("wheelset", float, 9.81, (0.1, 100.0), "gravitational acceleration"),
    # suspension: lateral and yaw springs and dampers from the wheelset to a fixed frame
    # (models/restrained_wheelset; 0 = free)
    "ky_Npm": ("suspension", float, 0.0, (0.0, 1e9), "lateral stiffness to the fixed frame"),
    "kpsi_Nmprad": ("suspension", float, 0.0, (0.0, 1e10), "yaw stiffness to the fixed frame"),
    "cy_Nspm": ("suspension", float, 0.0, (0.0, 1e8), "lateral damping to the fixed frame"),
    "cpsi_Nmsprad": ("suspension", float, 0.0, (0.0, 1e9), "yaw damping to the fixed frame"),
    # track and profiles
    "rail": ("track", str, "uic60", None, "rail profile: uic60 or a file"),
    "inclination": ("track", str, "1/40", None, "rail inclination (ratio), 0 if the file is inclined"),
    "gauge_m": ("track", float, 1.435, (1.0, 1.8), "track gauge"),
    "gauge_depth_m": ("track", float, 0.014, (0.0, 0.03), "gauge measuring depth"),
    "flange_back_m": ("track", float, 1.360, (0.9, 1.8), "flange-back spacing"),
    "r0_m": ("track", float, 0.46, (0.2, 0.8), "nominal rolling radius"),
    "new": ("profiles", str, "s1002", None, "the 'new' wheel profile"),
    "worn": ("profiles", str, "s1002-worn", None, "the 'worn' wheel profile"),
    # contact
    "friction": ("contact", float, 0.4, (0.0, 1.0),
                 "friction coefficient (Polach mu0); 0: frictionless contact, the creep forces "
                 "are skipped (no tangential forces; for energy checks)"),
    "young_Pa": ("contact", float, 2.1e11, (1e9, 1e12), "Young's modulus"),
    "poisson": ("contact", float, 0.3, (0.0, 0.5), "Poisson's ratio"),
    "polach": ("contact", str, "1999", None, "Polach model: 1999, dry or wet (2005 sets)"),
    "creep_law": ("contact", str, "polach", None,
                  "creep forces: polach (Polach's model, saturating at mu N; the default) or "
                  "kalker_linear (Kalker's linear theory, f11, f22, f23 from the Hertz ellipse, "
                  "unsaturated: valid only at small creepage)"),
    "conicity": ("contact", str, AUTO, None, "conicity method: lambda, or auto (EN 15302, 3 mm)"),
    "contact_angle_rad": ("contact", str, AUTO, None, "conicity method: delta0, or auto (at 3 mm)"),
    "conicity_contact_angles": ("contact", str, "rolled", None,
                                "conicity method: rolled (delta0 +- roll, z and roll consistent "
                                "with the normals) or constant (delta_L = delta_R = delta0, z and "
                                "roll constant; the source study)"),
    "conicity_flange": ("contact", str, "spring", None,
                        "conicity method: spring (a lateral flange spring k0 (u - delta_f) "
                        "beyond the dead band delta_f, where exurail's contact search jumps onto "
                        "the flange) or none (no flange: the source study's method 3)"),
    "conicity_flange_stiffness_Npm": ("contact", float, 14.6e6, (1e5, 1e9),
                                      "conicity method: the flange spring's stiffness k0 "
                                      "(True and co-workers' 14.6 MN/m)"),
    # scenario
    "speed_mps": ("scenario", float, 5.0, (0.1, 150.0), "forward speed V"),
    "distance_m": ("scenario", float, 150.0, (0.1, 1e5), "distance travelled"),
    "speeds_mps": ("scenario", str, "", None,
                   "a vehicle's main job: the speeds [m/s] run one after the other, comma-"
                   "separated (e.g. '30, 48'; files <profile>_<method>_<V>mps.csv); empty: "
                   "speed_mps alone; --set speed_mps=V runs V alone"),
    "y0_m": ("scenario", float, 0.0, (-0.01, 0.01), "initial lateral position"),
    "yaw0_rad": ("scenario", float, 0.0, (-0.05, 0.05), "initial yaw angle"),
    "irregularities": ("scenario", str, "default", None, "none, default, or a CSV (x_m,al_m,ga_m)"),
    "irregularity_scale": ("scenario", float, 1.0, (0.0, 10.0),
                           "factor on the irregularities (alignment, gauge, level, cross level)"),
    "vertical_irregularities": ("scenario", str, "none", None,
                                "level vl and cross level cl (left rail higher > 0, over "
                                "1.5 m): none (zero), spectrum (the ORE B176 level and "
                                "cross-level spectra, with irregularities = default, same seed) "
                                "or file (the CSV's vl_m, cl_m columns)"),
    "irregularity_seed": ("scenario", int, 1, (0, 2**31 - 1),
                          "seed of the default (generated) irregularities"),
    "x0_m": ("scenario", str, AUTO, None,
             "start position along the track (absolute x), or auto (the first x_m of the "
             "irregularity data)"),
    "step_s": ("scenario", float, 0.003, (1e-5, 0.01), "time step of generalized-alpha"),
    "reference_step_s": ("scenario", float, 5e-4, (1e-5, 0.005),
                         "time step for the reference model (elastic contact)"),
    "reference_damping_spm": ("contact", float, 0.5, (0.0, 10.0),
                              "Hunt-Crossley damping alpha of the reference model [s/m]"),
    "reference_track": ("contact", str, "rigid", None,
                        "reference model's track: rigid (rails fixed) or moving_mass (per side "
                        "a rail and sleeper mass moving with the wheelset on pad and ballast "
                        "spring-dampers; exurail.methods.reference.MovingMassTrack)"),
    "output_step_s": ("scenario", float, 0.01, (1e-4, 1.0), "output interval"),
    "liftoff_window_s": ("scenario", float, 0.03, (1e-3, 1e9),
                         "lift-off of the constraint methods: a wheel's normal force from the "
                         "full balance negative on a mean over this time stops the run, or with "
                         "liftoff = flight releases its contact (a value longer than the run "
                         "turns the judgement off); not used by the "
                         "reference, which flies and lands: reference_max_flight_s"),
    "liftoff": ("scenario", str, "stop", None,
                "constraint methods on a single wheelset (exurail run, compare, sweep): flight "
                "(experimental, known defects: docs/normal_forces.md, 'Lift-off as a flight'; a wheel whose normal force from the full balance is negative on the "
                "liftoff_window_s mean has its contact constraint released, no normal or creep "
                "force, until its gap closes; the landing is an impact carried by the "
                "constraint; flights reported as the reference's) or stop (the run stops "
                "there, the default); vehicles, curved track and normal_forces = balance always stop"),
    "flange_compliance": ("contact", str, "off", None,
                          "constraint methods lut and expfit on a single wheelset on tangent "
                          "track (exurail run --method lut|expfit; multiplier normal forces, "
                          "liftoff = stop; refused with an error by every other path: the "
                          "conicity method, the reference, curved track, vehicles, compare and "
                          "the sweep's cases (library), critical-speed, modes): hertz "
                          "(experimental: both wheels' normal forces from a Hertz law with "
                          "Hunt-Crossley damping on the gap coordinates instead of the rigid "
                          "contact, docs/normal_forces.md, 'A compliant normal contact') or off (the rigid "
                          "contact, the default)"),
    "integration": ("scenario", str, "newton", None,
                    "constraint methods (lut, expfit, conicity) on tangent track: newton (the "
                    "contact forces and the z/roll constraint evaluated at every Newton "
                    "iterate, the default) or linear_implicit (both linearised once per step "
                    "about the state predicted at the step's end and Exudyn solving a linear "
                    "step without Python calls: a fixed cost per step for real-time use, at "
                    "the price of force histories (expfit, LUT) and LUT displacements that "
                    "differ from newton's; multiplier normal forces, liftoff = "
                    "stop, flange_compliance = off; curved track, critical-speed and modes "
                    "refuse linear_implicit; the reference model does not use it; docs/run.md, "
                    "'Linear-implicit steps')"),
    "reference_max_flight_s": ("scenario", float, 0.0, (0.0, 1e9),
                               "the reference model's opt-in stop on a flight: a wheel without "
                               "any contact for this long stops the run; 0 (default): off, "
                               "flights are simulated and reported (summary.json 'flights'); "
                               "the reference stops only on derailment"),
    # the track layout (issue 12, exurail.track.design): tangent, transition, arc, transition
    # back, tangent to the end; track files under models/tracks/ hold these keys
    "curve_radius_m": ("curve", str, "inf", None,
                       "curve radius [m], positive to the left (+Y); inf: tangent track (a "
                       "number, kept as its text: float(model['curve_radius_m']))"),
    "cant_m": ("curve", float, 0.0, (-0.2, 0.2),
               "cant in the arc: height of the outer rail over the inner over 1.5 m (> 0 raises "
               "the outer rail); rotates the track about the centre line"),
    "tangent_m": ("curve", float, 50.0, (0.0, 1e5), "tangent before the curve"),
    "transition_m": ("curve", float, 50.0, (0.0, 1e5),
                     "length of each transition (entry and exit)"),
    "arc_m": ("curve", float, 200.0, (0.0, 1e5), "length of the circular arc"),
    "transition_shape": ("curve", str, "clothoid", None,
                         "clothoid (linear curvature and cant) or cubic (3 xi^2 - 2 xi^3)"),
    "normal_forces": ("contact", str, "multiplier", None,
                      "constraint methods' normal forces: multiplier (the z/roll constraint "
                      "reactions: inertia and every force included) or balance (eq. 9)"),
}


def default_model_path() -> Path:
    """The packaged source-study model (``models/single_wheelset/model.toml``).

    Returns
    -------
    pathlib.Path
        The path of the model file inside the installed package (``exurail/data/models``).
    """
    return Path(str(resources.files("exurail") / "data" / "models" / "single_wheelset" /
                    "model.toml"))


def packaged_model_names() -> list:
    """The names of the packaged models (the folders of ``exurail/data/models``).

    Returns
    -------
    list of str
        sorted names, e.g. ``manchester_vehicle``
    """
    root = resources.files("exurail") / "data" / "models"
    return sorted(d.name for d in root.iterdir() if d.is_dir() and (d / "model.toml").is_file())


def resolve_model_path(path) -> tuple:
    """The model file a command's MODEL argument names.

    A path that exists relative to the current folder always wins (a folder stands for its
    ``model.toml``). Otherwise an argument of the form ``models/<name>`` or ``<name>``
    (optionally followed by ``/model.toml``) names the packaged copy
    ``exurail/data/models/<name>/model.toml``, so that the paths the documentation writes work
    from any folder after a wheel install.

    Parameters
    ----------
    path : str or path-like
        the argument

    Returns
    -------
    (pathlib.Path, bool)
        the model file and whether it is the packaged copy

    Raises
    ------
    ModelFileError
        if neither exists; the message lists the packaged model names
    """
    p = Path(path)
    if p.is_dir():
        p = p / "model.toml"
    if p.is_file():
        return p, False
    parts = list(Path(path).parts)
    if parts and parts[-1] == "model.toml":
        parts = parts[:-1]
    if len(parts) == 2 and parts[0] == "models":
        parts = parts[1:]
    if len(parts) == 1 and parts[0] not in (".", "..", "/"):
        packaged = Path(str(resources.files("exurail") / "data" / "models" / parts[0] /
                            "model.toml"))
        if packaged.is_file():
            return packaged, True
    raise ModelFileError(f"{p}: no such model file (neither here nor a packaged model; "
                         f"packaged models, by name or as models/<name>: "
                         f"{', '.join(packaged_model_names())})")


@dataclass
class Model:
    """A validated model: ``values`` maps every key of :data:`SCHEMA` to its value.

    ``model[key]`` gives a value. Made by :func:`load_model` (which calls :meth:`check`) or
    :meth:`set`; a Model built directly is not checked until :meth:`check` is called.

    Parameters
    ----------
    values : dict
        Every key of :data:`SCHEMA` -> its value, SI units as the key's suffix says (floats,
        the seed as an int, the others as strings; ``"auto"`` where a key allows it).
    source : str
        The file it was read from (named in error messages; empty: none).
    name : str
        The model's name (``[model] name``, else the name of the file's folder).
    notes : list
        Free-form notes carried with the model (copied by :meth:`set`).
    vehicle : Vehicle or None
        The vehicle (:class:`exurail.vehicle.description.Vehicle`) of a vehicle model, read from
        the model's vehicle sections by :func:`load_model`; None for a wheelset model.
        :meth:`set` gives the copy the same vehicle with the wheelset of the new values.
    set_keys : frozenset of str
        The keys given with ``--set`` (:meth:`set`, accumulated over copies), so that a refusal
        can name that origin rather than the model file.
    set_assignments : tuple of str
        The ``--set`` assignments as given, ``KEY=VALUE`` with the key and value stripped, in
        order (accumulated over copies), so that a report can write the command that made it.
    """

    values: dict
    source: str = ""
    name: str = "model"
    notes: list = field(default_factory=list)
    #: the vehicle (:class:`exurail.vehicle.description.Vehicle`) of a vehicle model, else None
    vehicle: object = None
    set_keys: frozenset = frozenset()
    set_assignments: tuple = ()

    def __getitem__(self, key):
        return self.values[key]

    def optional_float(self, key):
        """The value of a number-or-``auto`` key as a float, or None for ``auto``.

        Parameters
        ----------
        key : str
            A key of :data:`SCHEMA` (e.g. ``conicity``, ``contact_angle_rad``, ``x0_m``).

        Returns
        -------
        float or None
            The number (SI unit of the key), or None when the value is ``"auto"``.
        """
        v = self.values[key]
        return None if v == AUTO else float(v)

    def set(self, assignments) -> "Model":
        """A copy with ``KEY=VALUE`` overrides (command line ``--set``).

        Each value is converted and range-checked as in a model file, then the whole copy is
        checked (:meth:`check`); this model is left unchanged.

        Parameters
        ----------
        assignments : list of str or None
            ``"KEY=VALUE"`` strings, the key without its section (None or empty: no change).

        Returns
        -------
        Model
            The checked copy.

        Raises
        ------
        ModelFileError
            An assignment without ``=``, an unknown key, or a value the key does not admit.
        """
        vals = dict(self.values)
        given = set()
        written = []
        for a in assignments or []:
            if "=" not in a:
                raise ModelFileError(f"--set '{a}': expected KEY=VALUE (keys: {', '.join(SCHEMA)})")
            k, v = (s.strip() for s in a.split("=", 1))
            if k not in SCHEMA:
                raise ModelFileError(f"--set: unknown key '{k}'; known keys: {', '.join(SCHEMA)}")
            vals[k] = _convert(k, v, "--set")
            given.add(k)
            written.append(f"{k}={v}")
        # a model whose level and cross level come from the spectrum of its default
        # irregularities (the vehicle's): '--set irregularities=none' or a CSV replaces both,
        # unless vertical_irregularities is set as well (then the combination is checked)
        if ("irregularities" in given and "vertical_irregularities" not in given
                and vals["vertical_irregularities"] == "spectrum"
                and str(vals["irregularities"]) != "default"):
            vals["vertical_irregularities"] = "none"
        m = Model(vals, self.source, self.name, list(self.notes))
        m.set_keys = frozenset(self.set_keys | given)
        m.set_assignments = tuple(self.set_assignments) + tuple(written)
        if self.vehicle is not None:
            import dataclasses
            m.vehicle = dataclasses.replace(self.vehicle, wheelset=_wheelset_of(vals))
        m.check()
        return m

    def origin(self, *keys) -> str:
        """Where the values of ``keys`` came from, for an error message.

        Parameters
        ----------
        *keys : str
            keys of :data:`SCHEMA`

        Returns
        -------
        str
            ``--set KEY=VALUE`` (as given, the last one for a key) for each key given with
            ``--set``, joined by ``and``; else the model file (:attr:`source`) or ``model``
        """
        given = [next(a for a in reversed(self.set_assignments) if a.split("=", 1)[0] == k)
                 if any(a.split("=", 1)[0] == k for a in self.set_assignments) else None
                 for k in keys]
        named = [f"--set {a}" for a in given if a is not None]
        return " and ".join(named) if named else (self.source or "model")

    def check(self):
        """Check what a single key's type and range cannot: the keys against each other.

        ``output_step_s >= step_s``, the admissible words of ``normal_forces``, ``liftoff``,
        ``vertical_irregularities`` (and that it fits ``irregularities``), ``polach``,
        ``creep_law``, ``conicity_contact_angles`` and ``reference_track``, the ranges of
        ``x0_m``, ``conicity`` and ``contact_angle_rad`` when they are numbers, profiles that
        exist and are of the right kind (rail / wheel), and a readable ``inclination``.

        Returns
        -------
        Model
            This model (so that a call can be chained).

        Raises
        ------
        ModelFileError
            The first problem found, naming where the value came from (the file,
            :attr:`source`, or the ``--set KEY=VALUE`` that gave it, :meth:`origin`), the key and
            its value.
        """
        v = self.values
        where = self.origin
        if v["output_step_s"] < v["step_s"]:
            raise ModelFileError(f"{where('output_step_s', 'step_s')}: output_step_s = "
                                 f"{v['output_step_s']} s is smaller than "
                                 f"step_s = {v['step_s']} s")
        if v["normal_forces"] not in ("multiplier", "balance"):
            raise ModelFileError(f"{where('normal_forces')}: normal_forces = "
                                 f"'{v['normal_forces']}': expected "
                                 "multiplier or balance")
        if v["liftoff"] not in ("flight", "stop"):
            raise ModelFileError(f"{where('liftoff')}: liftoff = '{v['liftoff']}': expected "
                                 "flight or stop")
        if v["flange_compliance"] not in ("off", "hertz"):
            raise ModelFileError(f"{where('flange_compliance')}: flange_compliance = "
                                 f"'{v['flange_compliance']}': "
                                 "expected off or hertz")
        if v["integration"] not in ("newton", "linear_implicit"):
            raise ModelFileError(f"{where('integration')}: integration = "
                                 f"'{v['integration']}': expected newton or linear_implicit")
        if v["integration"] == "linear_implicit":
            for key, ok in (("normal_forces", "multiplier"), ("liftoff", "stop"),
                            ("flange_compliance", "off")):
                if v[key] != ok:
                    raise ModelFileError(
                        f"{where('integration', key)}: integration = 'linear_implicit' needs "
                        f"{key} = '{ok}', not '{v[key]}'")
        vert, irr = v["vertical_irregularities"], str(v["irregularities"])
        if vert not in VERTICAL_SOURCES:
            raise ModelFileError(f"{where('vertical_irregularities')}: vertical_irregularities = "
                                 f"'{vert}': expected "
                                 f"{', '.join(VERTICAL_SOURCES)}")
        if (vert == "spectrum" and irr != "default") or \
                (vert == "file" and irr in ("none", "default")):
            need = "irregularities = default" if vert == "spectrum" else \
                "an irregularity CSV with vl_m, cl_m columns"
            raise ModelFileError(f"{where('vertical_irregularities', 'irregularities')}: "
                                 f"vertical_irregularities = '{vert}' needs {need} "
                                 f"(irregularities = '{irr}')")
        speeds_of(self)
        if v["polach"] not in ("1999", "dry", "wet"):
            raise ModelFileError(f"{where('polach')}: polach = '{v['polach']}': expected 1999, "
                                 "dry or wet")
        if v["creep_law"] not in ("polach", "kalker_linear"):
            raise ModelFileError(f"{where('creep_law')}: creep_law = '{v['creep_law']}': expected "
                                 "polach or "
                                 "kalker_linear")
        if v["x0_m"] != AUTO and not (-1e6 <= float(v["x0_m"]) <= 1e6):
            raise ModelFileError(f"{where('x0_m')}: x0_m = {v['x0_m']} is outside -1e6 ... 1e6 m")
        for k, (lo, hi) in _NUMBER_OR_AUTO_RANGES.items():
            if v[k] != AUTO:
                if not (lo < float(v[k]) <= hi):
                    raise ModelFileError(f"{where(k)}: {k} = {v[k]} is outside {lo} ... {hi}")
        from .geometry.readers import BUILTIN
        for k, kind in (("rail", "rail"), ("new", "wheel"), ("worn", "wheel")):
            spec = str(v[k]).strip()
            b = BUILTIN.get(spec.lower())
            if b is not None and b[0] != kind:
                raise ModelFileError(f"{where(k)}: {k} = '{spec}' is a {b[0]} profile; a {kind} "
                                     f"profile was expected")
            if b is None and not Path(spec).is_file():
                names = ", ".join(n for n, (bk, _f) in BUILTIN.items() if bk == kind)
                raise ModelFileError(f"{where(k)}: {k} = '{spec}': no such {kind} profile "
                                     "(built-in: "
                                     f"{names}; or the path of a profile file)")
        if v["conicity_flange"] not in ("spring", "none"):
            raise ModelFileError(f"{where('conicity_flange')}: conicity_flange = "
                                 f"'{v['conicity_flange']}': "
                                 "expected spring or none")
        if v["reference_track"] not in ("rigid", "moving_mass"):
            raise ModelFileError(f"{where('reference_track')}: reference_track = "
                                 f"'{v['reference_track']}': "
                                 "expected rigid or moving_mass")
        if v["conicity_contact_angles"] not in ("constant", "rolled"):
            raise ModelFileError(f"{where('conicity_contact_angles')}: conicity_contact_angles = "
                                 f"'{v['conicity_contact_angles']}': expected constant or rolled")
        from .track.design import design_from_model
        try:
            design_from_model(self)
        except ExurailError as exc:
            raise ModelFileError(str(exc)) from None
        try:
            parse_inclination(v["inclination"])
        except Exception as exc:
            raise ModelFileError(f"{where('inclination')}: inclination = '{v['inclination']}': "
                                 f"{exc}") from None
        return self


#: the keys whose value is a number or ``auto``, and the admissible ranges of the numbers that
#: :meth:`Model.check` checks (x0_m has its own check)
_NUMBER_OR_AUTO = frozenset(("conicity", "contact_angle_rad", "x0_m"))
_NUMBER_OR_AUTO_RANGES = {"conicity": (0.0, 1.0), "contact_angle_rad": (-0.5, 1.3)}


def speeds_of(model) -> list:
    """The speeds of ``model``'s key ``speeds_mps`` [m/s], or ``[]`` when it is empty.

    Checked as ``speed_mps`` values (positive, in its range).

    Parameters
    ----------
    model : Model
        the model

    Returns
    -------
    list of float
        the speeds [m/s]
    """
    raw = str(model.values.get("speeds_mps", "")).strip()
    if not raw:
        return []
    where = model.origin("speeds_mps") if hasattr(model, "origin") else (model.source or "model")
    return [_convert("speed_mps", part.strip(), f"{where}: speeds_mps")
            for part in raw.split(",")]


def _convert(key, raw, where):
    section, typ, _default, rng, meaning = SCHEMA[key]
    if typ is float:
        try:
            val = float(raw)
        except (TypeError, ValueError):
            raise ModelFileError(f"{where}: {key} = {raw!r} is not a number ({meaning}, SI units "
                                 "as the key's suffix says)") from None
        if isinstance(raw, bool) or not math.isfinite(val):
            raise ModelFileError(f"{where}: {key} = {raw!r} must be a finite number")
        lo, hi = rng
        if not (lo <= val <= hi):
            hint = ""
            if key.endswith("_m") and lo <= val / 1000 <= hi:
                hint = " (a value in millimetres? the key is in metres)"
            elif key == "speed_mps" and lo <= val / 3.6 <= hi:
                hint = " (km/h? the key is in m/s)"
            raise ModelFileError(f"{where}: {key} = {val:g} is outside the admissible range "
                                 f"{lo:g} ... {hi:g} ({meaning}){hint}")
        return val
    if typ is int:
        try:
            val = int(raw) if isinstance(raw, int) else int(str(raw).strip())
        except (TypeError, ValueError):
            raise ModelFileError(f"{where}: {key} = {raw!r} is not an integer "
                                 f"({meaning})") from None
        if isinstance(raw, bool) or not (rng[0] <= val <= rng[1]):
            raise ModelFileError(f"{where}: {key} = {raw!r} must be an integer in {rng[0]} ... "
                                 f"{rng[1]} ({meaning})")
        return val
    if key in _NUMBER_OR_AUTO:
        if isinstance(raw, bool) or not isinstance(raw, (str, int, float)):
            raise ModelFileError(f"{where}: {key} = {raw!r}: expected a number or 'auto'")
        if str(raw).strip().lower() == AUTO:
            return AUTO
        try:
            val = float(raw)
        except (TypeError, ValueError):
            raise ModelFileError(f"{where}: {key} = {raw!r}: expected a number or 'auto'") from None
        if isinstance(raw, bool) or not math.isfinite(val):
            raise ModelFileError(f"{where}: {key} = {raw!r}: expected a finite number or 'auto'")
        return val
    if key == "curve_radius_m":           # a number, inf allowed (tangent track)
        try:
            val = float(raw)
        except (TypeError, ValueError):
            val = math.nan
        if isinstance(raw, bool) or math.isnan(val):
            raise ModelFileError(f"{where}: {key} = {raw!r} is not a number ({meaning})")
        return str(val)
    if not isinstance(raw, str):
        raise ModelFileError(f"{where}: {key} = {raw!r} must be a string in quotes ({meaning})")
    return str(raw)


def load_model(path=None) -> Model:
    """Read and validate a model file (default: the source study's single wheelset).

    A folder stands for its ``model.toml``. A file with ``[model] include = [...]`` is read with
    its includes (:func:`exurail.vehicle.description.read_files`); the sections of a vehicle
    (:data:`exurail.vehicle.description.VEHICLE_SCHEMA`) then give ``Model.vehicle``. Keys not in
    the file keep their :data:`SCHEMA` defaults; a ``[model]`` section may give ``name`` and
    ``description``.

    Parameters
    ----------
    path : str or path-like or None
        The TOML model file or a model folder; None: :func:`default_model_path`. A path not
        found here of the form ``models/<name>`` or ``<name>`` is the packaged model of that
        name (:func:`resolve_model_path`; a note on stderr says so).

    Returns
    -------
    Model
        The checked model (:meth:`Model.check`).

    Raises
    ------
    ModelFileError
        A missing, unreadable or invalid TOML file, a missing include, an unknown section or key
        (or a key in the wrong section), or a value of the wrong type or outside its range,
        naming the file and the key.
    """
    from .vehicle.description import VEHICLE_SCHEMA, read_files, vehicle_from_sections
    if path is None:
        p = default_model_path()
    else:
        p, packaged = resolve_model_path(path)
        if packaged:
            print(f"exurail: model {path}: not found here, using the packaged model {p}",
                  file=sys.stderr)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"{p}: not a valid TOML file ({exc})") from None
    except UnicodeDecodeError as exc:
        raise ModelFileError(f"{p}: not a text file in UTF-8 (byte {exc.start}: "
                             f"{exc.object[exc.start:exc.start + 1]!r}); a TOML model file was "
                             "expected") from None
    except OSError as exc:
        raise ModelFileError(f"{p}: cannot be read ({exc.strerror})") from None
    vals = {k: spec[2] for k, spec in SCHEMA.items()}
    sections = {spec[0] for spec in SCHEMA.values()} | {"model"}
    name = p.parent.name
    vehicle_sections = {}
    files = read_files(p, data) if isinstance(data.get("model"), dict) and \
        "include" in data["model"] else [(p, data)]
    for f, fdata in files:
        for sec, content in fdata.items():
            if sec in VEHICLE_SCHEMA and isinstance(content, dict):
                vehicle_sections[sec] = (content, f)
                continue
            if sec not in sections:
                raise ModelFileError(f"{f}: unknown section [{sec}]; known: "
                                     f"{', '.join(sorted(sections | set(VEHICLE_SCHEMA)))}")
            if not isinstance(content, dict):
                raise ModelFileError(f"{f}: '{sec}' must be a section [{sec}]")
            if sec == "model":
                unknown = set(content) - {"name", "description", "include"}
                if unknown:
                    raise ModelFileError(f"{f}: unknown key(s) {sorted(unknown)} in [model]")
                if f == p:
                    name = str(content.get("name", name))
                continue
            for k, raw in content.items():
                if k not in SCHEMA or SCHEMA[k][0] != sec:
                    home = f" (it belongs in [{SCHEMA[k][0]}])" if k in SCHEMA else ""
                    raise ModelFileError(f"{f}: unknown key '{k}' in [{sec}]{home}; known keys "
                                         f"of [{sec}]: "
                                         f"{', '.join(x for x, s in SCHEMA.items() if s[0] == sec)}")
                vals[k] = _convert(k, raw, f"{f}")
    m = Model(vals, str(p), name)
    if vehicle_sections:
        m.vehicle = vehicle_from_sections(vehicle_sections, _wheelset_of(vals), name, str(p))
    return m.check()


def refuse_linear_implicit(model, path: str) -> None:
    """Refuse ``integration = linear_implicit`` on a path without a linearised step.

    The curved track's contact element, in its moving frame, has none.

    Parameters
    ----------
    model : Model
        the model
    path : str
        what refuses it, for the message

    Raises
    ------
    ModelFileError
        where the model sets ``integration`` to ``linear_implicit`` (naming the model file or
        the ``--set`` that gave it)
    """
    if model["integration"] == "newton":
        return
    raise ModelFileError(f"{model.origin('integration')}: integration = "
                         f"'{model['integration']}' is not available for {path}: it is the "
                         "contact element's on tangent track (exurail run of a wheelset or a "
                         "vehicle, exurail compare, the library's sweep_case with a model file); "
                         "set integration = newton")


#: what accepts ``flange_compliance = hertz`` (:func:`refuse_flange_compliance`)
FLANGE_COMPLIANCE_ACCEPTED = ("the lut and expfit methods on a single wheelset on tangent track "
                              "(exurail run --method lut|expfit; normal_forces = multiplier, "
                              "liftoff = stop)")


def refuse_flange_compliance(model, path: str) -> None:
    """Refuse ``flange_compliance = hertz`` on a path that has no compliant contact.

    The key is read only by the contact element of a single wheelset with the lut or expfit
    method on tangent track; every other path (the conicity method, the reference model, curved
    track, vehicles, the critical-speed and modes analyses, ``exurail compare``) would ignore it.

    Parameters
    ----------
    model : Model
        the model (its :attr:`~Model.source` names the file)
    path : str
        what is being run, for the message

    Raises
    ------
    ModelFileError
        where the model sets ``flange_compliance`` to anything but ``off`` (naming the model
        file, and ``--set`` where the value came from the command line)
    """
    value = model["flange_compliance"]
    if value == "off":
        return
    where = getattr(model, "source", "") or "model"
    if "flange_compliance" in getattr(model, "set_keys", ()):
        # given on the command line: name that origin, not only the model file
        where = f"--set flange_compliance={value} (model {where})"
    raise ModelFileError(f"{where}: flange_compliance = '{value}' is not available for {path} "
                         f"(it would be ignored there): it is accepted only by "
                         f"{FLANGE_COMPLIANCE_ACCEPTED}; set flange_compliance = off")


def _wheelset_of(vals):
    from .vehicle.wheelset import WheelsetParameters
    return WheelsetParameters(mass=vals["mass_kg"], inertia_roll=vals["inertia_roll_kgm2"],
                              inertia_yaw=vals["inertia_yaw_kgm2"],
                              inertia_spin=vals["inertia_spin_kgm2"],
                              gravity=vals["gravity_mps2"], axle_load=vals["axle_load_N"])


def start_position(model: Model, irr: Irregularities) -> float:
    """The wheelset's start x: ``x0_m``, or (auto) the first x of the irregularity data.

    Parameters
    ----------
    model : Model
        The model (its key ``x0_m``).
    irr : Irregularities
        The run's irregularities (their first grid point ``x0``).

    Returns
    -------
    float
        The absolute start position along the track [m].
    """
    return irr.x0 if model["x0_m"] == AUTO else float(model["x0_m"])
