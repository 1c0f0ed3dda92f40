"""docs/api.md's examples run: every ```python block, in order, in one
namespace, in an empty working folder (the page says so), and together they
cover every entry point the page documents."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import bevel_taichi as bt

API = Path(__file__).resolve().parents[1] / "docs" / "api.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", API.read_text(), flags=re.S | re.M)
ENTRY_POINTS = ("bt.init(", "bt.load_study(", "bt.run_study(", 'ds.attrs["summary"]', "store.read(",
                "analysis.resolve_period(", "analysis.decide(", "analysis.impact_regime(",
                "floquet.multipliers(", "lyapunov.kaplan_yorke(", "bt.basins(")


def test_the_examples_cover_every_documented_entry_point():
    code = "\n".join(BLOCKS)
    assert len(BLOCKS) >= 8
    assert [e for e in ENTRY_POINTS if e not in code] == []


@pytest.mark.slow
def test_every_python_block_of_the_api_page_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "api_md"}
    try:
        for i, block in enumerate(BLOCKS, 1):
            try:
                exec(compile(block, f"docs/api.md, python block {i}", "exec"), namespace)
            except Exception as exc:  # name the block that failed
                pytest.fail(f"docs/api.md python block {i} failed: {type(exc).__name__}: {exc}\n{block}")
    finally:
        bt.init("cpu")
    # the blocks ran to the end and left what they promise
    assert (tmp_path / "runs" / "demo" / "summary.json").is_file()
    assert namespace["lyapunov"].kaplan_yorke([0.2, 0.0, -0.5]) == pytest.approx(2.4)
