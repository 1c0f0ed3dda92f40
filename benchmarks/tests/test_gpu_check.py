"""benchmarks/gpu_check.py must keep working between the occasions a GPU is
at hand: here it runs end to end on the CPU (every step, small grids)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

import bevel_taichi as bt

SCRIPT = Path(__file__).resolve().parents[1] / "gpu_check.py"


def _load():
    spec = importlib.util.spec_from_file_location("gpu_check", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_gpu_check_runs_end_to_end_on_the_cpu(tmp_path):
    check = _load()
    try:
        assert check.main(["--arch", "cpu", "--quick", "--out", str(tmp_path)]) == 0
    finally:
        bt.init("cpu")
    report = json.loads((tmp_path / "gpu_check.json").read_text())
    assert {"agreement", "throughput", "cli"} <= set(report["steps"])
    agree = report["steps"]["agreement"]["result"]
    assert set(agree) == {"rk4", "rk45"} and all(v["ok"] for v in agree.values())
    # on the CPU both sides run the same kernels: rk4 agrees to rounding
    assert agree["rk4"]["max_abs_diff"]["poincare"] <= 1e-12
    rows = report["steps"]["throughput"]["result"]
    assert len(rows) == 6 and all(r["steps_per_s"] > 0 and r["diverged"] == 0 for r in rows)
    assert {(r["method"], r["lyapunov"]) for r in rows} == {
        ("rk4", False), ("rk4", True), ("rk45", False), ("rk45", True)}
    assert [r["rc"] for r in report["steps"]["cli"]["result"]] == [0, 0]


def test_a_failed_step_fails_the_check_and_is_recorded(tmp_path, monkeypatch):
    check = _load()
    monkeypatch.setattr(check, "throughput", lambda arch, sizes: 1 / 0)
    monkeypatch.setattr(check, "cli_runs", lambda arch: [])
    monkeypatch.setattr(check, "agreement", lambda arch: {"rk4": {"ok": True}})
    assert check.main(["--arch", "cpu", "--quick", "--out", str(tmp_path)]) == 1
    report = json.loads((tmp_path / "gpu_check.json").read_text())
    assert "ZeroDivisionError" in report["steps"]["throughput"]["error"]
    assert report["steps"]["agreement"]["result"] == {"rk4": {"ok": True}}
