"""The registry of the contact methods (issue 10, deliverable 2): every registered method builds,
its model keys are model-file keys, its constrained flag is as specified, the reference goes
through :func:`exurail.mbs.wheelset.add_wheelset`, and no module outside the registry compares
anything to a method's name."""

import ast
import inspect
from pathlib import Path

import numpy as np
import pytest

from exurail.errors import InputError
from exurail.geometry.placement import WheelsetTrack
from exurail.methods import make_method, method_names, method_spec
from exurail.methods.registry import build_method_from_model, spec_of
from exurail.modelfile import SCHEMA, load_model

PKG = Path(__file__).resolve().parents[1] / "exurail"
REGISTRY = PKG / "methods" / "registry.py"
#: the method names as the scan looks for them (written out here, not taken from the registry,
#: so that a name dropped from the registry is still scanned for)
NAMES = ("lut", "expfit", "conicity", "reference")
#: z and roll constrained to the contact geometry (MODEL.md §13) or free (the elastic reference)
CONSTRAINED = {"lut": True, "expfit": True, "conicity": True, "reference": False}


@pytest.fixture(scope="module")
def default_track():
    return WheelsetTrack()


def test_the_registered_names():
    assert method_names() == NAMES
    with pytest.raises(InputError, match="unknown contact method 'lux'.*lut, expfit"):
        method_spec("lux")
    with pytest.raises(InputError, match="unknown contact method"):
        make_method("lux", WheelsetTrack())


@pytest.mark.parametrize("name", NAMES)
def test_every_method_builds_on_the_default_track(default_track, name):
    spec = method_spec(name)
    m = make_method(name, default_track)
    assert type(m) is spec.cls and m.name == name and spec_of(m) is spec
    g = m.geometry(np.array([-0.003, 0.0, 0.003]), 0.0)
    assert np.all(np.isfinite(g["z_m"])) and np.all(np.isfinite(g["r_left_m"]))
    assert spec.range_text(m)                    # the built method's range, or the static one
    if spec.y_range_m is not None:               # the static y' range lies inside the method's
        lo, hi = spec.y_range_m
        assert lo < 0 < hi
        m.geometry(np.array([lo, hi]) * 0.99, 0.0)
    assert spec.provenance.startswith("MODEL.md §")
    # from the default model: the options its keys give (conicity: auto -> computed)
    mm = build_method_from_model(name, default_track, load_model())
    assert type(mm) is spec.cls


@pytest.mark.parametrize("name", NAMES)
def test_model_keys_are_model_file_keys_and_constructor_options(name):
    spec = method_spec(name)
    params = inspect.signature(spec.cls.__init__).parameters
    for opt in spec.model_options:
        assert opt.key in SCHEMA, f"{name}: model key {opt.key!r} is not in the model schema"
        assert opt.option in params, f"{name}: {spec.cls.__name__} has no option {opt.option!r}"
        if opt.auto:
            assert SCHEMA[opt.key][2] == "auto"


def test_model_options_as_run_py_used_them(default_track):
    """The keys that the runner had hard-coded: reference_damping_spm -> alpha; conicity,
    contact_angle_rad, conicity_contact_angles -> the conicity method's options; and the
    reference's reference_track -> rails (opt-in moving-mass track, validation/reference_track)."""
    assert method_spec("reference").model_keys == ("reference_damping_spm", "reference_track",
                                                   "reference_max_flight_s")
    assert method_spec("conicity").model_keys == ("conicity", "contact_angle_rad",
                                                  "conicity_contact_angles", "conicity_flange",
                                                  "conicity_flange_stiffness_Npm")
    assert method_spec("lut").model_keys == () == method_spec("expfit").model_keys
    model = load_model().set(["reference_damping_spm=0.25", "conicity=0.2",
                              "contact_angle_rad=0.05", "conicity_contact_angles=constant"])
    assert build_method_from_model("reference", default_track, model).alpha == 0.25
    assert build_method_from_model("reference", default_track, model).rails == "rigid"
    c = build_method_from_model("conicity", default_track, model)
    assert (c.conicity, c.contact_angle, c.contact_angles) == (0.2, 0.05, "constant")
    assert (c.flange, c.flange_stiffness) == ("spring", 14.6e6)
    c = build_method_from_model("conicity", default_track, model.set(
        ["conicity_flange=none", "conicity_flange_stiffness_Npm=2e7"]))
    assert (c.flange, c.flange_clearance, c.flange_stiffness) == ("none", None, 2e7)


@pytest.mark.parametrize("name", NAMES)
def test_constrained_flags(name):
    assert method_spec(name).constrained is CONSTRAINED[name]


def test_add_wheelset_takes_the_reference(default_track):
    """The reference through add_wheelset: 0.05 s, the same state as add_reference_wheelset
    called directly; the options that do not apply are refused; the N-wheelset element refuses
    the reference with its clear error."""
    import exudyn as exu

    from exurail.mbs.contact import create_wheel_rail_contact
    from exurail.mbs.wheelset import (ReferenceContact, add_reference_wheelset, add_wheelset,
                                      install_pre_step, simulation_settings)
    from exurail.track.irregularities import from_spec

    ref = make_method("reference", default_track)
    irr = from_spec("default", 10.0, seed=1)
    speed, end = 5.0, 0.05

    def run(add):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        c = add(mbs, ref, irr, speed, y0=0.001, friction=0.4)
        install_pre_step(mbs, [c])
        mbs.Assemble()
        exu.config.printToConsole = False
        try:
            mbs.SolveDynamic(simulation_settings(end, 5e-4, spectral_radius=0.8,
                                                 initial_accelerations=False))
        finally:
            exu.config.printToConsole = True
        return c, np.array(mbs.GetNodeOutput(c.node, exu.OutputVariableType.Coordinates))

    c, q = run(add_wheelset)
    assert isinstance(c, ReferenceContact) and c.status == 0
    assert q[0] == pytest.approx(speed * end, abs=1e-9)           # x = V t
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(c.last))
    _c2, q2 = run(add_reference_wheelset)
    assert np.array_equal(q, q2)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    with pytest.raises(InputError, match="normal_forces"):
        add_wheelset(mbs, ref, irr, speed, normal_forces="balance")
    with pytest.raises(InputError, match="external_force_z"):
        add_wheelset(mbs, ref, irr, speed, normal_forces="balance",
                     external_force_z=lambda t: 0.0)
    with pytest.raises(InputError, match="add_reference_wheelset"):
        create_wheel_rail_contact(mbs, ref, irr, speed)


# -------------------------------------------------------------------------------------------
# nothing outside the registry branches on a method's name
def _name_constant(node) -> str | None:
    if isinstance(node, ast.Constant) and node.value in NAMES:
        return node.value
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        for e in node.elts:
            if _name_constant(e):
                return _name_constant(e)
    return None


def name_comparisons(source: str) -> list:
    """(line, name) of every comparison (``==``, ``!=``, ``is``, ``in`` ...) with a method-name
    string literal as an operand (or inside a literal tuple, list or set operand), and of every
    ``match`` case on such a literal."""
    hits = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            for operand in [node.left, *node.comparators]:
                n = _name_constant(operand)
                if n:
                    hits.append((node.lineno, n))
        elif isinstance(node, ast.MatchValue):
            n = _name_constant(node.value)
            if n:
                hits.append((node.lineno, n))
    return hits


def test_the_scan_sees_comparisons():
    src = ('if m.name == "reference": pass\nx = k != "lut"\ny = n in ("expfit", "a")\n'
           'z = "conicity" is q\nmatch v:\n    case "lut": pass\n'
           'ok = d["reference"] == 1\nok2 = name in NAMES\n')
    assert [n for _l, n in name_comparisons(src)] == ["reference", "lut", "expfit", "conicity",
                                                      "lut"]


def test_no_module_outside_the_registry_compares_to_a_method_name():
    files = [f for f in sorted(PKG.rglob("*.py")) if f.resolve() != REGISTRY.resolve()]
    assert len(files) > 20
    bad = [f"{f.relative_to(PKG.parent)}:{line}: compares to {name!r}"
           for f in files for line, name in name_comparisons(f.read_text())]
    assert not bad, ("ask the registry (exurail.methods.registry: method_spec(name), "
                     "spec_of(method)) instead of comparing names:\n" + "\n".join(bad))
