"""Every benchmark that README.md or benchmarks/NOTES.md quotes still runs:
each script's smoke mode end to end, in this process (slow tests, so CI
runs them; their figures are not checked, only that the script completes
and says it did). Speed is measured by the benchmarks themselves, never here."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

import bevel_taichi as bt

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

#: script -> (arguments of its smoke run, text its output must contain)
SMOKE = {
    "bench_peers": (["--smoke"], "== Throughput"),
    "bench_engine": (["--quick"], "M steps/s"),
    "bench_engine --parameters": (["--quick", "--parameters", "all", "shared"], "shared/all"),
    "bench_analysis": (["--quick"], "full analysis"),
    "bench_attractors": (["--quick"], "basin plane"),
    "bench_executor": (["--quick"], "executor overhead"),
    "bench_report": (["--quick"], "render: median"),
    "flops": (["--n", "256", "--repeats", "1"], "GFLOP/s"),
    "grid_shift": (["--quick"], "located points"),
    "sample_returns": (["--quick"], "period-1 points"),
    "bench_switching": (["--quick"], "switching benchmark done"),
}


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"benchmark_{name}", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
@pytest.mark.parametrize("case", list(SMOKE))
def test_benchmark_smoke_run_completes(case, tmp_path, capsys, monkeypatch):
    args, expected = SMOKE[case]
    if case == "bench_peers":
        args = args + ["--json", str(tmp_path / "peers.json")]
    monkeypatch.chdir(tmp_path)
    path = list(sys.path)
    try:
        assert _load(case.split()[0]).main(args) in (0, None)
    finally:
        sys.path[:] = path
        bt.init("cpu")
    assert expected in capsys.readouterr().out
