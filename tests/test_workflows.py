"""The workflows layer: one module per question, and every command a thin
layer over exactly one of them (it parses, calls, prints, exits)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

from bevel_taichi import workflows
from bevel_taichi.commands import COMMANDS

PACKAGE = Path(__file__).resolve().parents[1] / "bevel_taichi"


def _workflow_imports(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("workflows"):
            found.add(node.module.split(".")[1])
    return found


def test_the_module_list_is_the_package():
    files = {p.stem for p in (PACKAGE / "workflows").glob("*.py")} - {"__init__"}
    assert set(workflows.MODULES) == files


def test_every_command_calls_one_workflow_module():
    used = {name: _workflow_imports(PACKAGE / "commands" / f"{name}.py") for name in COMMANDS}
    assert {name: len(mods) for name, mods in used.items()} == {name: 1 for name in COMMANDS}
    assert set().union(*used.values()) == set(workflows.MODULES)


def test_every_workflow_names_plain_functions():
    for name in workflows.MODULES:
        module = importlib.import_module(f"bevel_taichi.workflows.{name}")
        assert module.__all__ and all(callable(getattr(module, n)) or n.isupper() for n in module.__all__), name
