"""The package's layers: every module imports only from its own or a lower rank, no two modules
import each other (directly or round a longer cycle), Exudyn is imported only in ``mbs`` and
matplotlib only in ``outputs``, and the pure layers import in a fresh interpreter where
``exudyn`` and ``matplotlib`` cannot be imported.

Ranks, lowest first (issue 10, README "Layout"): ``errors`` (and any ``conventions``, and the
package's own ``__init__``); ``geometry``, ``mechanics``, ``track``; ``methods``, ``vehicle``;
``outputs``, ``modelfile``, ``rigs``; ``mbs``; ``scenarios``; ``cli`` (and ``__main__``).

Every import is counted, at module level or inside a function, absolute or relative, except those
under ``if TYPE_CHECKING:``, which only annotations read and which never run.
"""

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "exurail"

RANKS = {
    "exurail": 0, "exurail.errors": 0, "exurail.conventions": 0,
    "exurail.geometry": 1, "exurail.mechanics": 1, "exurail.track": 1,
    "exurail.methods": 2, "exurail.vehicle": 2,
    "exurail.outputs": 3, "exurail.modelfile": 3, "exurail.rigs": 3,
    "exurail.mbs": 4,
    "exurail.scenarios": 5,
    "exurail.cli": 6, "exurail.__main__": 6,
}
PURE = ("exurail.geometry", "exurail.mechanics", "exurail.track", "exurail.methods")


def _modules() -> dict:
    """Dotted module name -> file, for every ``.py`` file of the package."""
    out = {}
    for f in sorted(PKG.rglob("*.py")):
        parts = list(f.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


MODULES = _modules()


def rank_of(module: str) -> int:
    """The rank of a module: that of its longest ranked prefix (a subpackage's modules share
    its rank). A module outside every ranked name fails, so a new one must be placed."""
    parts = module.split(".")
    for k in range(len(parts), 0, -1):
        name = ".".join(parts[:k])
        if name in RANKS and (k > 1 or module == "exurail"):
            return RANKS[name]
    raise AssertionError(f"{module} has no rank: add it (or its subpackage) to RANKS and the "
                         "README's layout table")


def _type_checking_nodes(tree) -> set:
    """The import nodes under ``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``)."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            t = node.test
            name = t.id if isinstance(t, ast.Name) else t.attr if isinstance(t, ast.Attribute) else ""
            if name == "TYPE_CHECKING":
                for sub in node.body:
                    for n in ast.walk(sub):
                        if isinstance(n, (ast.Import, ast.ImportFrom)):
                            skip.add(n)
    return skip


def _resolve(name: str) -> str:
    """The package module an import names: itself, or its longest prefix that is a module."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        cand = ".".join(parts[:k])
        if cand in MODULES:
            return cand
    raise AssertionError(f"import of {name}, which is no module of the package")


def imports_of(module: str) -> list:
    """``(line, imported module)`` for every import of a package module in ``module``."""
    f = MODULES[module]
    tree = ast.parse(f.read_text(), str(f))
    skip = _type_checking_nodes(tree)
    package = module if f.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(tree):
        if node in skip:
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "exurail" or a.name.startswith("exurail."):
                    out.append((node.lineno, _resolve(a.name)))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                if node.level > 1:
                    base = base[:-(node.level - 1)]
                assert base, f"{f}:{node.lineno}: relative import beyond the package"
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
                if not (base == "exurail" or base.startswith("exurail.")):
                    continue
            for a in node.names:          # ``from pkg import module`` imports that module
                sub = f"{base}.{a.name}"
                out.append((node.lineno, sub if sub in MODULES else _resolve(base)))
    return out


GRAPH = {m: imports_of(m) for m in MODULES}


def test_every_module_has_a_rank():
    for m in MODULES:
        rank_of(m)


def test_no_import_points_to_a_higher_rank():
    bad = [f"{MODULES[m].relative_to(PKG.parent)}:{line}: {m} (rank {rank_of(m)}) imports {t} "
           f"(rank {rank_of(t)})"
           for m, edges in GRAPH.items() for line, t in edges if rank_of(t) > rank_of(m)]
    assert not bad, "imports towards a higher rank:\n" + "\n".join(bad)


def _cycles(graph: dict) -> list:
    """The strongly connected components with more than one module, or one that imports
    itself (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph[v]:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    graph = {m: sorted({t for _l, t in edges if t != m}) for m, edges in GRAPH.items()}
    cycles = _cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_cycle_finder_finds_cycles():
    """The check itself can fail: a two-module and a three-module cycle are found."""
    assert _cycles({"a": ["b"], "b": ["a"], "c": []}) == [["a", "b"]]
    assert _cycles({"a": ["b"], "b": ["c"], "c": ["a"]}) == [["a", "b", "c"]]
    assert _cycles({"a": ["b"], "b": [], "c": ["a"]}) == []


def _third_party(module: str) -> set:
    """Top-level names of the packages outside exurail that ``module`` imports (anywhere)."""
    f = MODULES[module]
    tree = ast.parse(f.read_text(), str(f))
    skip = _type_checking_nodes(tree)
    out = set()
    for node in ast.walk(tree):
        if node in skip:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module.split(".")[0])
    return out - {"exurail"}


@pytest.mark.parametrize("library, home", [("exudyn", "exurail.mbs"),
                                           ("matplotlib", "exurail.outputs")])
def test_exudyn_only_in_mbs_and_matplotlib_only_in_outputs(library, home):
    bad = [m for m in MODULES if library in _third_party(m)
           and not (m == home or m.startswith(home + "."))]
    assert not bad, f"{library} imported outside {home}: {bad}"


@pytest.mark.parametrize("contract", [
    "exurail.geometry.conicity.equivalent_conicity", "exurail.geometry.readers.read_profile",
    "exurail.mechanics.hertz.hertz_ellipse", "exurail.mechanics.kalker.kalker_coefficients",
    "exurail.mechanics.polach.polach", "exurail.methods.make_method",
    "exurail.errors.ExurailError"])
def test_documented_contracts_are_where_the_issue_puts_them(contract):
    import importlib
    module, name = contract.rsplit(".", 1)
    assert callable(getattr(importlib.import_module(module), name))


def test_no_top_level_name_is_also_a_module_name():
    """A subpackage's re-export must not shadow one of its modules."""
    import importlib
    for m in MODULES:
        if MODULES[m].name != "__init__.py":
            continue
        pkg = importlib.import_module(m)
        for name in getattr(pkg, "__all__", []):
            assert f"{m}.{name}" not in MODULES, f"{m} re-exports {name}, which is also a module"


def test_pure_layers_import_without_exudyn_and_matplotlib():
    """In a fresh interpreter where importing ``exudyn`` or ``matplotlib`` raises, every module
    of ``geometry``, ``mechanics``, ``track`` and ``methods`` imports."""
    names = sorted(m for m in MODULES if any(m == p or m.startswith(p + ".") for p in PURE))
    assert len(names) > 15, names
    code = textwrap.dedent(f"""
        import importlib, importlib.abc, sys

        BLOCKED = ("exudyn", "matplotlib")

        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in BLOCKED:
                    raise ImportError(f"{{name}} is blocked in this test")
                return None

        sys.meta_path.insert(0, Block())
        for name in {names!r}:
            importlib.import_module(name)
        loaded = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
        assert not loaded, loaded
        try:
            import exudyn  # noqa: F401
        except ImportError:
            print("blocked ok")
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, cwd=str(PKG.parent))
    assert res.returncode == 0, res.stdout + res.stderr
    assert "blocked ok" in res.stdout
