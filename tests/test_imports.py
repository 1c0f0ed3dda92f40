"""Which part of the package may import which, read from the source.

Every import statement under bevel_taichi/ counts, at module level and
inside functions alike (a lazy import ties two parts together as firmly
as an eager one; it only hides it). A *unit* is a top-level module or
subpackage of bevel_taichi (``store``, ``analysis``, ``report``, ...).

* store, analysis, spec, regression and vocabulary import no Taichi:
  neither ``taichi`` itself nor the units that drive it (engine, kernels),
  apart from the one listed exception, and importing them loads none.
* The unit graph has no cycle beyond the listed imports that close the
  cycles there are today (:data:`CYCLE_EDGES`). Each entry says why it
  exists and where the import should go; an entry that no longer exists
  fails the test too, so the list only shrinks.
* No module imports another module's ``_private`` name.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "bevel_taichi"

#: Units that must run without Taichi (results I/O, judgements, the spec,
#: the comparison of results, the vocabulary).
NO_TAICHI = ("store", "analysis", "spec", "regression", "vocabulary")
#: The units that drive Taichi.
TAICHI_UNITS = ("engine", "kernels")
#: Imports of a Taichi unit that a no-Taichi unit may make: module -> why.
TAICHI_ALLOWED = {
    "bevel_taichi.kernels.tableaus": "the method registry is plain data (no Taichi); the spec validates "
                                     "method names against it",
}

#: Unit imports that close today's cycles: (importer, imported) -> why, and where it should go.
CYCLE_EDGES: dict[tuple[str, str], str] = {}

#: Cross-module imports of private names that remain: (importer, name) -> why.
PRIVATE_ALLOWED: dict[tuple[str, str], str] = {}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def _imports(module: str, path: Path):
    """(target module, imported name or None, line) of every import in
    ``module``; a ``from X import y`` where X.y is a module targets X.y."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, None, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module
            for alias in node.names:
                sub = f"{prefix}.{alias.name}"
                yield (sub, None, node.lineno) if sub in MODULES else (prefix, alias.name, node.lineno)


IMPORTS = {m: list(_imports(m, p)) for m, p in MODULES.items()}


def _unit_graph() -> dict[tuple[str, str], list[str]]:
    """(importer unit, imported unit) -> the import sites, "module:line"."""
    edges = defaultdict(list)
    for module, found in IMPORTS.items():
        for target, _, line in found:
            if target.split(".")[0] == "bevel_taichi" and _unit(target) != _unit(module):
                edges[(_unit(module), _unit(target))].append(f"{module}:{line}")
    return edges


def _cycles(edges) -> list[list[str]]:
    """The strongly connected components of more than one unit (Tarjan)."""
    graph = defaultdict(set)
    for a, b in edges:
        graph[a].add(b)
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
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
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def test_the_no_taichi_units_import_no_taichi():
    bad = []
    for module, found in IMPORTS.items():
        if _unit(module) not in NO_TAICHI:
            continue
        for target, _, line in found:
            if target.split(".")[0] == "taichi":
                bad.append(f"{module}:{line} imports taichi")
            elif (target.split(".")[0] == "bevel_taichi" and _unit(target) in TAICHI_UNITS
                  and target not in TAICHI_ALLOWED):
                bad.append(f"{module}:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_importing_the_no_taichi_units_loads_no_taichi():
    chosen = sorted(m for m in MODULES if _unit(m) in NO_TAICHI)
    code = "import sys\n" + "".join(f"import {m}\n" for m in chosen) + \
        "assert 'taichi' not in sys.modules, 'taichi loaded'\n"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_no_cycle_between_units_beyond_the_listed_ones():
    edges = _unit_graph()
    stale = [e for e in CYCLE_EDGES if e not in edges]
    assert not stale, f"listed cycle edges that no longer exist (delete them from CYCLE_EDGES): {stale}"
    rest = {e: sites for e, sites in edges.items() if e not in CYCLE_EDGES}
    cycles = _cycles(rest)
    detail = "\n".join(f"{a} -> {b}: {', '.join(s)}" for (a, b), s in sorted(rest.items())
                       if any(a in c and b in c for c in cycles))
    assert not cycles, f"new import cycles between units {cycles}:\n{detail}"
    # each listed edge closes a cycle today: without it the list is only a permission
    assert all(_cycles({**rest, e: edges[e]}) for e in CYCLE_EDGES)


def test_no_private_name_is_imported_from_another_module():
    bad = []
    for module, found in IMPORTS.items():
        for target, name, line in found:
            if (target.split(".")[0] == "bevel_taichi" and name and name.startswith("_")
                    and not name.startswith("__") and (module, name) not in PRIVATE_ALLOWED):
                bad.append(f"{module}:{line} imports {target}.{name}")
        tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
        bound = {alias.asname or alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                 for alias in node.names if f"{node.module}.{alias.name}" in MODULES or node.level}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                    and isinstance(node.value, (ast.Name, ast.Attribute))):
                base = node.value
                while isinstance(base, ast.Attribute):
                    base = base.value
                if isinstance(base, ast.Name) and base.id in bound and (module, node.attr) not in PRIVATE_ALLOWED:
                    bad.append(f"{module}:{node.lineno} uses {ast.unparse(node)}")
    assert not bad, "\n".join(bad)


def test_the_scan_sees_imports_inside_functions():
    # the engine's start states are imported inside a function
    assert any(t == "bevel_taichi.starts" for t, _, _ in IMPORTS["bevel_taichi.engine.runner"])
    assert set(_unit_graph()) >= set(CYCLE_EDGES)
