"""The modules split along their responsibilities (issue 10) keep their public import paths: every
public name defined in one of their parts is re-exported by the old module, as the same object,
and listed in its ``__all__``. So ``exurail.geometry.profiles.s1002``,
``exurail.geometry.tables.lut_kernel``, ``exurail.track.irregularities.generate``,
``exurail.scenarios.compare.run_sweep`` and ``exurail.mbs.contact.pre_step_hooks`` keep working
for users, the README and the tests.
"""

import ast
import importlib
import inspect

import pytest

#: old module -> the modules its code moved to
SPLITS = {
    "exurail.scenarios.compare": ("exurail.scenarios.ensemble", "exurail.scenarios.ensemble_stats",
                                  "exurail.scenarios.findings", "exurail.scenarios.ensemble_report",
                                  "exurail.scenarios.ensemble_figures", "exurail.scenarios.sweep"),
    "exurail.geometry.profiles": ("exurail.geometry.profile_checks",
                                  "exurail.geometry.profile_spline",
                                  "exurail.geometry.wheel_profiles",
                                  "exurail.geometry.rail_profiles"),
    "exurail.geometry.tables": ("exurail.geometry.table_layout",
                                "exurail.geometry.lut_interpolation",
                                "exurail.geometry.two_point"),
    "exurail.track.irregularities": ("exurail.track.spectra", "exurail.track.generator",
                                     "exurail.track.irregularity_data"),
    "exurail.methods.stability": ("exurail.methods.eigen_analysis",
                                  "exurail.methods.linear_wheelset",
                                  "exurail.methods.quasi_linear", "exurail.methods.rigid_bogie"),
    "exurail.scenarios.vehicle_stability": ("exurail.scenarios.vehicle_linear",
                                            "exurail.scenarios.vehicle_en14363"),
    "exurail.outputs.assessment": ("exurail.outputs.running_safety", "exurail.outputs.butterworth",
                                   "exurail.outputs.en14363"),
    "exurail.mbs.wheelset": ("exurail.mbs.wheelset_element", "exurail.mbs.element_kernels",
                             "exurail.mbs.reference_element", "exurail.mbs.reference_kernels",
                             "exurail.mbs.criteria", "exurail.mbs.initial_state",
                             "exurail.mbs.pre_step"),
    "exurail.mbs.contact": ("exurail.mbs.contact_kernels", "exurail.mbs.connector_loads",
                            "exurail.mbs.contact_flight", "exurail.mbs.compliant_contact",
                            "exurail.mbs.pre_step"),
    "exurail.mbs.curve": ("exurail.mbs.curve_frame", "exurail.mbs.fictitious_loads",
                          "exurail.mbs.curve_kernels", "exurail.mbs.curved_reference"),
    "exurail.methods.contact_forces": ("exurail.methods.contact_outputs",
                                       "exurail.methods.creep_forces",
                                       "exurail.methods.normal_balance",
                                       "exurail.methods.two_point_contact",
                                       "exurail.methods.joint_normal_creep"),
    "exurail.methods.reference": ("exurail.methods.online_search",
                                  "exurail.methods.elastic_contact",
                                  "exurail.methods.reference_track"),
    "exurail.methods.constrained": ("exurail.methods.method_geometry",
                                    "exurail.methods.height_roll_table"),
    "exurail.mbs.vehicle": ("exurail.mbs.vehicle_assembly", "exurail.mbs.vehicle_records",
                            "exurail.mbs.vehicle_layout"),
}


def defined_names(module) -> list:
    """The public names a module defines itself at top level (functions, classes, constants)."""
    tree = ast.parse(inspect.getsource(module))
    out = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out.append(node.name)
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                out += [e.id for e in (t.elts if isinstance(t, ast.Tuple) else [t])
                        if isinstance(e, ast.Name)]
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.append(node.target.id)
    return [n for n in out if not n.startswith("_")]


def missing_reexports(old, parts) -> list:
    """What the old module fails to re-export from its parts."""
    problems = []
    exported = set(getattr(old, "__all__", ()))
    for part in parts:
        for name in defined_names(part):
            if not hasattr(old, name):
                problems.append(f"{old.__name__} does not re-export {part.__name__}.{name}")
            elif getattr(old, name) is not getattr(part, name):
                problems.append(f"{old.__name__}.{name} is not {part.__name__}.{name}")
            elif name not in exported:
                problems.append(f"{old.__name__}.__all__ does not list {name}")
    return problems


@pytest.mark.parametrize("old", sorted(SPLITS))
def test_the_old_module_reexports_every_public_name_of_its_parts(old):
    module = importlib.import_module(old)
    parts = [importlib.import_module(p) for p in SPLITS[old]]
    problems = missing_reexports(module, parts)
    assert not problems, "\n".join(problems)
    assert all(n in vars(module) for n in module.__all__), "__all__ names a missing name"


def test_the_checker_finds_a_missing_reexport():
    """The check itself can fail: a part's name absent from the old module is reported."""
    import types
    part = importlib.import_module("exurail.geometry.rail_profiles")
    old = types.ModuleType("exurail.geometry.fake_profiles")
    old.uic60 = part.uic60
    old.__all__ = ["uic60"]
    problems = missing_reexports(old, [part])
    assert "exurail.geometry.fake_profiles does not re-export " \
           "exurail.geometry.rail_profiles.circular_rail" in problems
    assert "exurail.geometry.fake_profiles does not re-export " \
           "exurail.geometry.rail_profiles.uic60" not in problems
