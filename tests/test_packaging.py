"""The package list in pyproject.toml names every subpackage, so that a
plain (non-editable) install ships them all."""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "bevel_taichi").rglob("__init__.py")}
    assert found <= listed, sorted(found - listed)


def test_the_package_says_it_is_typed_and_ships_the_marker():
    assert (REPO / "bevel_taichi" / "py.typed").is_file()
    data = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "py.typed" in data["bevel_taichi"]
