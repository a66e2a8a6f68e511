"""Every public function, class and method of the package has a numpydoc docstring a newcomer can
use (issue 10, deliverable 5).

The rules, checked on the imported objects of every module of ``exurail`` (public means a name
without a leading underscore; methods are those a public class defines itself, dunders excluded):

1. every module has a module docstring;
2. every public function, class and method has a docstring whose first line is a one-line
   summary (followed by a blank line or nothing);
3. a callable with parameters (``self``/``cls`` excluded) has a ``Parameters`` section that
   documents every parameter of its signature as ``name : type`` and no parameter it does not
   have (a class documents its constructor's parameters, or a dataclass/NamedTuple its fields,
   under ``Parameters`` or ``Attributes``; fields with a leading underscore are private, and a
   dataclass derived from another documents only the fields it adds);
4. a function or method that returns a value (a ``return <value>`` in its own body) has a
   ``Returns`` section (``Yields`` for a generator); properties are exempt;
5. in the physics layers (``geometry``, ``mechanics``, ``methods``, ``track``; also
   ``vehicle`` and the ``assessment`` and ``stability`` packages to come) every entry of
   ``Parameters``, ``Returns`` and ``Attributes`` whose type is float-like (``float``, ``array``,
   ``ndarray``, ``array_like``) states its unit in square brackets: ``[m]``, ``[rad]``, ``[N]``,
   ``[1/m]``, ``[-]`` for a dimensionless number;
6. the functions that implement a published formula (``FORMULAS``) have a ``References`` section.

A failure names the function and what is missing, e.g.
``exurail.mechanics.polach.polach: parameter 'spin' (float) has no unit in [...]``.
"""

import ast
import dataclasses
import enum
import importlib
import inspect
import pathlib
import re
import textwrap

import pytest

PKG = pathlib.Path(__file__).resolve().parents[1] / "exurail"

#: Layers whose float-like parameters and results must state a unit (rule 5): the pure
#: physics layers, and the vehicle descriptions and assessment and stability packages to come.
PHYSICS = ("exurail.geometry", "exurail.mechanics", "exurail.methods", "exurail.track",
           "exurail.vehicle", "exurail.assessment", "exurail.stability")

#: Functions implementing a published formula: each needs a ``References`` section.
FORMULAS = (
    "exurail.mechanics.hertz.hertz_ellipse",
    "exurail.mechanics.hertz.hertz_coefficients",
    "exurail.mechanics.kalker.kalker_coefficients",
    "exurail.mechanics.polach.polach",
    "exurail.mechanics.polach.polach_2005",
    "exurail.mechanics.normal_force.normal_forces",
    "exurail.geometry.conicity.equivalent_conicity",
    "exurail.geometry.conicity.klingel",
    "exurail.geometry.conicity.harmonic",
    "exurail.geometry.conicity.regression",
    "exurail.geometry.wheel_profiles.s1002",
    "exurail.geometry.rail_profiles.uic60",
    "exurail.geometry.expfit.fit_exponential",
)

#: Modules other branches were rewriting when this test was written, so their docstrings were
#: left alone: their problems are expected. Strict xfail: once a module passes, the test fails
#: (XPASS) until its entry here is removed, so the list can only shrink.
_PENDING_REASON = ("docstrings not yet brought to the rules (the module was being rewritten on "
                   "another branch); once it passes, remove it from PENDING in "
                   "tests/test_docstrings.py")
PENDING = dict.fromkeys((),
                        _PENDING_REASON)

SECTION_NAMES = ("Parameters", "Returns", "Yields", "Raises", "Attributes", "Notes",
                 "References", "Examples", "See Also", "Other Parameters", "Warns")
FLOAT_LIKE = re.compile(r"\b(float|floats|array|arrays|ndarray|array_like|array-like)\b")
NOT_FLOAT = re.compile(r"\b(int|ints|bool|str|dict)\b")
UNIT = re.compile(r"\[[^\[\]]+\]")


def module_names() -> list:
    """Dotted names of every module of the package (``__init__`` as its package)."""
    out = []
    for f in sorted(PKG.rglob("*.py")):
        parts = list(f.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append(".".join(parts))
    return out


def sections(doc: str) -> dict:
    """numpydoc section name -> its lines (dedented); the summary part under ``""``."""
    lines = doc.splitlines()
    out, name, i = {"": []}, "", 0
    while i < len(lines):
        line = lines[i]
        nxt = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if line.strip() in SECTION_NAMES and re.fullmatch(r"-{3,}", nxt):
            name = line.strip()
            out[name] = []
            i += 2
            continue
        out[name].append(line)
        i += 1
    return {k: textwrap.dedent("\n".join(v)).splitlines() for k, v in out.items()}


def entries(lines: list) -> list:
    """``(names, type, description)`` of the entries of a Parameters-like section."""
    out = []
    for line in lines:
        if not line.strip():
            continue
        if not line[0].isspace():
            head, _, typ = line.partition(":")
            names = [n.strip().lstrip("*") for n in head.split(",") if n.strip()]
            out.append([names, typ.strip() if _ else None, ""])
        elif out:
            out[-1][2] += " " + line.strip()
    return out


def _returns_value(func) -> tuple:
    """``(returns a value, is a generator)`` from the source of the function's own body."""
    try:
        src = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return False, False
    tree = ast.parse(src)
    node = tree.body[0]
    ret = gen = False
    stack = list(node.body)
    while stack:
        n = stack.pop()
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(n, ast.Return) and n.value is not None and not (
                isinstance(n.value, ast.Constant) and n.value.value is None):
            ret = True
        if isinstance(n, (ast.Yield, ast.YieldFrom)):
            gen = True
        stack.extend(ast.iter_child_nodes(n))
    return ret, gen


def _parameters(obj, is_class: bool) -> list:
    """The parameter names a docstring must document (``self``/``cls`` excluded)."""
    if is_class:
        if issubclass(obj, enum.Enum):
            return []
        if dataclasses.is_dataclass(obj):
            # public fields; a dataclass derived from another documents only its own fields
            own = obj.__dict__.get("__annotations__", {})
            derived = any(dataclasses.is_dataclass(b) for b in obj.__mro__[1:])
            return [f.name for f in dataclasses.fields(obj) if f.init
                    and not f.name.startswith("_") and (f.name in own or not derived)]
        if hasattr(obj, "_fields"):                       # NamedTuple
            return list(obj._fields)
        init = obj.__dict__.get("__init__") or next(
            (c.__dict__["__init__"] for c in obj.__mro__[1:]
             if "__init__" in c.__dict__ and c.__module__.startswith("exurail")), None)
        if init is None:
            return []
        obj = init
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters if p not in ("self", "cls")]


def problems_of(obj, qualname: str, physics: bool, kind: str = "function") -> list:
    """What the docstring of ``obj`` (a function, class, method or property) lacks."""
    func = getattr(obj, "py_func", obj)                  # numba dispatchers
    doc = inspect.getdoc(func) if kind != "property" else inspect.getdoc(obj.fget)
    if not doc or not doc.strip():
        return [f"{qualname}: no docstring"]
    out = []
    lines = doc.splitlines()
    if not lines[0].strip():
        out.append(f"{qualname}: the docstring does not start with a one-line summary")
    elif len(lines) > 1 and lines[1].strip():
        out.append(f"{qualname}: the summary is longer than one line (leave a blank line after "
                   "its first line)")
    if kind == "property":
        return out
    secs = sections(doc)
    is_class = kind == "class"
    params = _parameters(func, is_class)
    documented = {}
    where = ("Parameters", "Attributes") if is_class else ("Parameters",)
    for sec in where:
        for names, typ, desc in entries(secs.get(sec, [])):
            for n in names:
                documented[n] = (typ, desc)
    if params:
        if not any(s in secs for s in where):
            out.append(f"{qualname}: no 'Parameters' section (parameters: {', '.join(params)})")
        else:
            for p in params:
                if p not in documented:
                    out.append(f"{qualname}: parameter '{p}' is not documented in "
                               f"'{where[0]}'")
                elif documented[p][0] is None:
                    out.append(f"{qualname}: parameter '{p}' has no type ('{p} : type')")
    if not is_class:
        for n in documented:
            if n not in params:
                out.append(f"{qualname}: documents a parameter '{n}' it does not have")
        ret, gen = _returns_value(func)
        if gen and "Yields" not in secs and "Returns" not in secs:
            out.append(f"{qualname}: a generator without a 'Yields' section")
        elif ret and "Returns" not in secs:
            out.append(f"{qualname}: returns a value but has no 'Returns' section")
    if physics:
        for sec in ("Parameters", "Returns", "Attributes", "Yields"):
            for names, typ, desc in entries(secs.get(sec, [])):
                # a Returns entry may be a bare type: "float" then its description
                typ_text = typ if typ is not None else (" ".join(names) if sec != "Parameters"
                                                        else "")
                if (FLOAT_LIKE.search(typ_text) and not (NOT_FLOAT.search(typ_text)
                                                         and "float" not in typ_text)
                        and not UNIT.search(typ_text + " " + desc)):
                    label = ", ".join(names) if typ is not None else typ_text
                    what = "parameter" if sec == "Parameters" else f"{sec} entry"
                    out.append(f"{qualname}: {what} '{label}' ({typ_text}) has no unit in [...] "
                               "(e.g. [m], [rad], [N], [-] for dimensionless)")
    return out


def members(module) -> list:
    """``(qualname, object, kind)`` of the public functions, classes and methods ``module``
    defines itself."""
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_"):
            continue
        func = getattr(obj, "py_func", obj)
        if inspect.isclass(obj) and obj.__module__ == module.__name__:
            out.append((f"{module.__name__}.{name}", obj, "class"))
            for mname, m in vars(obj).items():
                if mname.startswith("_"):
                    continue
                q = f"{module.__name__}.{name}.{mname}"
                if isinstance(m, property):
                    out.append((q, m, "property"))
                elif isinstance(m, (staticmethod, classmethod)):
                    out.append((q, m.__func__, "method"))
                elif inspect.isfunction(m):
                    out.append((q, m, "method"))
        elif inspect.isfunction(func) and func.__module__ == module.__name__:
            out.append((f"{module.__name__}.{name}", obj, "function"))
    return out


def module_problems(name: str) -> list:
    """Every docstring problem of module ``name``."""
    if name == "exurail.__main__":                   # importing it runs the command
        tree = ast.parse((PKG / "__main__.py").read_text())
        return [] if ast.get_docstring(tree) else [f"{name}: no module docstring"]
    module = importlib.import_module(name)
    out = []
    if not (module.__doc__ or "").strip():
        out.append(f"{name}: no module docstring")
    physics = any(name == p or name.startswith(p + ".") for p in PHYSICS)
    for q, obj, kind in members(module):
        out += problems_of(obj, q, physics, kind)
        if q in FORMULAS and "References" not in sections(inspect.getdoc(
                getattr(obj, "py_func", obj)) or ""):
            out.append(f"{q}: implements a published formula but has no 'References' section")
    return out


@pytest.mark.parametrize("name", [
    pytest.param(m, marks=pytest.mark.xfail(strict=True, reason=PENDING[m])) if m in PENDING
    else m for m in module_names()])
def test_docstrings(name):
    """The module's docstrings follow rules 1-6 (module docstring)."""
    problems = module_problems(name)
    assert not problems, f"{len(problems)} docstring problem(s) in {name}:\n" + "\n".join(problems)


def test_formula_functions_exist():
    """Every name in FORMULAS is a function of the package (a renamed one must be updated)."""
    missing = []
    for q in FORMULAS:
        mod, _, fn = q.rpartition(".")
        if not hasattr(importlib.import_module(mod), fn):
            missing.append(q)
    assert not missing, f"FORMULAS names functions that do not exist: {missing}"


def test_the_checker_finds_what_is_missing():
    """The check itself can fail: a function with each kind of defect is caught."""

    def undocumented(y):
        return y

    def no_unit(y, psi):
        """Lateral something.

        Parameters
        ----------
        y : float
            lateral displacement
        psi : float
            yaw angle [rad]

        Returns
        -------
        float
            a force [N]
        """
        return y + psi

    def stale(y):
        """Lateral something.

        Parameters
        ----------
        y : float
            lateral displacement [m]
        z : float
            vertical [m]
        """
        return y

    def fine(y, n=3):
        """Lateral something.

        Parameters
        ----------
        y : float
            lateral displacement [m], positive to the left
        n : int
            number of points

        Returns
        -------
        shift : ndarray
            shifted positions [m]
        """
        return y * n

    assert problems_of(undocumented, "t.undocumented", True) == ["t.undocumented: no docstring"]
    p = problems_of(no_unit, "t.no_unit", True)
    assert p == ["t.no_unit: parameter 'y' (float) has no unit in [...] (e.g. [m], [rad], [N], "
                 "[-] for dimensionless)"], p
    assert problems_of(no_unit, "t.no_unit", False) == []
    p = problems_of(stale, "t.stale", True)
    assert "t.stale: documents a parameter 'z' it does not have" in p
    assert "t.stale: returns a value but has no 'Returns' section" in p
    assert problems_of(fine, "t.fine", True) == []
