"""Which part of the package may import which, read from the source.

Every import statement under bevel_taichi/ counts, at module level and
inside functions alike (a lazy import ties two parts together as firmly
as an eager one; it only hides it). A *unit* is a top-level module or
subpackage of bevel_taichi (``store``, ``analysis``, ``report``, ...).

* Every unit has a place in :data:`LAYERS`, and every import runs to the
  importer's own layer or one below it. Within a layer the unit graph has
  no cycle: together the two rules make the package a stack. Only the
  workflows call the report.
* outdir, store, analysis, spec, regression and vocabulary import no Taichi:
  neither ``taichi`` itself nor the units that drive it (engine, kernels),
  apart from the one listed exception, and importing them loads none.
* No module imports another module's ``_private`` name, and every module
  names its public API in ``__all__``: a name imported from another module
  is one that module lists there.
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
NO_TAICHI = ("outdir", "store", "analysis", "spec", "regression", "vocabulary")
#: The units that drive Taichi.
TAICHI_UNITS = ("engine", "kernels")
#: Imports of a Taichi unit that a no-Taichi unit may make: module -> why.
TAICHI_ALLOWED = {
    "bevel_taichi.kernels.tableaus": "the method registry is plain data (no Taichi); the spec validates "
                                     "method names against it",
}

#: The layers, top to bottom; a unit may import its own layer and those below.
LAYERS = (
    ("__main__", "bevel_taichi", "cli"),      # the entry points and the package's public names
    ("commands",),                            # parse, call one workflow, print, exit code
    ("workflows",),                           # one module per question; the only callers of the report
    ("report", "article"),                    # pages and figures from stored results
    ("pipeline",),                            # the run: chunks -> executor -> store -> measurement
    ("calibration", "representative", "windows", "point", "attractors", "continuation", "measure"),
    ("regression", "diff", "export"),         # readers and comparers of stored results; they run nothing
    ("outdir", "store", "executors", "estimate"),
    ("engine",),
    ("spec", "grid", "starts"),               # above kernels: the spec checks method names in its tableaus
    ("kernels",),
    ("analysis", "layout"),                   # pure numpy judgements; the raw result's fields
    ("model", "vocabulary"),
    ("errors", "files", "progress", "textable", "_version"),
)
RANK = {unit: depth for depth, layer in enumerate(LAYERS) for unit in layer}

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
    return _imports_of_source(module, path, path.read_text(encoding="utf-8"))


def _imports_of_source(module: str, path: Path, source: str):
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(ast.parse(source)):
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


def upward_imports(imports) -> list[str]:
    """The imports of ``imports`` (module -> [(target, name, line)]) that run
    up the stack of :data:`LAYERS`, and the units that have no layer."""
    bad = []
    for module, found in imports.items():
        unit = _unit(module)
        for target, _, line in found:
            if target.split(".")[0] != "bevel_taichi" or _unit(target) == unit:
                continue
            other = _unit(target)
            if unit not in RANK or other not in RANK:
                bad.append(f"{module}:{line}: {unit if unit not in RANK else other} has no place in LAYERS")
            elif RANK[other] < RANK[unit]:
                bad.append(f"{module}:{line} imports {target}, a layer above it")
    return bad


def test_every_unit_has_a_layer():
    assert sorted({_unit(m) for m in MODULES} - set(RANK)) == []
    assert sorted(set(RANK) - {_unit(m) for m in MODULES}) == []


def test_every_import_runs_down_the_layers():
    assert upward_imports(IMPORTS) == []


def test_the_layer_check_catches_an_upward_import():
    # the engine importing the report, once at module level and once inside a function
    synthetic = {**IMPORTS, "bevel_taichi.engine.runner": IMPORTS["bevel_taichi.engine.runner"]
                 + [("bevel_taichi.report.render", "render_report", 1)]}
    assert upward_imports(synthetic) == ["bevel_taichi.engine.runner:1 imports bevel_taichi.report.render, "
                                         "a layer above it"]
    lazy = ("import numpy\n\ndef f():\n    from .workflows.studies import run_study\n    return run_study\n")
    path = PACKAGE / "store.py"
    found = list(_imports_of_source("bevel_taichi.store", path, lazy))
    assert upward_imports({"bevel_taichi.store": found}) == [
        "bevel_taichi.store:4 imports bevel_taichi.workflows.studies, a layer above it"]
    assert upward_imports({"bevel_taichi.store": [("bevel_taichi.newunit", None, 3)]}) == [
        "bevel_taichi.store:3: newunit has no place in LAYERS"]


def test_only_the_workflows_call_the_report():
    callers = {_unit(m) for m, found in IMPORTS.items() for t, _, _ in found
               if t.startswith("bevel_taichi.report") and _unit(m) != "report"}
    assert callers == {"workflows"}


def test_no_cycle_between_units():
    edges = _unit_graph()
    cycles = _cycles(edges)
    detail = "\n".join(f"{a} -> {b}: {', '.join(s)}" for (a, b), s in sorted(edges.items())
                       if any(a in c and b in c for c in cycles))
    assert not cycles, f"import cycles between units {cycles}:\n{detail}"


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


def _top_level_names(tree: ast.Module) -> set[str]:
    """Names bound at a module's top level (inside top-level if/try too,
    not inside functions or classes)."""
    bound: set[str] = set()
    pending = list(tree.body)
    while pending:
        node = pending.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            bound.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            bound |= {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
        elif isinstance(node, (ast.If, ast.Try)):
            pending += node.body + node.orelse + getattr(node, "finalbody", []) + \
                [b for h in getattr(node, "handlers", []) for b in h.body]
    return bound


def _public_api(module: str) -> list[str] | None:
    """The literal ``__all__`` of ``module``; None when it has none."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] \
            if isinstance(node, ast.AnnAssign) else []
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return list(ast.literal_eval(node.value))
    return None


def test_every_module_names_its_public_api():
    bad = []
    for module in sorted(MODULES):
        if module == "bevel_taichi.__main__":
            continue
        names = _public_api(module)
        if names is None:
            bad.append(f"{module}: no __all__")
            continue
        bound = _top_level_names(ast.parse(MODULES[module].read_text(encoding="utf-8")))
        bad += [f"{module}: __all__ lists {n!r}, which it does not define" for n in names if n not in bound]
        bad += [f"{module}: __all__ lists the private {n!r}" for n in names
                if n.startswith("_") and not n.startswith("__")]
    assert not bad, "\n".join(bad)


def test_names_imported_from_another_module_are_its_public_api():
    bad = []
    for module, found in IMPORTS.items():
        for target, name, line in found:
            if name is None or target == module or target not in MODULES:
                continue
            api = _public_api(target) or []
            if name != "*" and name not in api:
                bad.append(f"{module}:{line} imports {target}.{name}, which {target}.__all__ does not list")
    assert not bad, "\n".join(bad)

