"""Every benchmark that README.md or benchmarks/NOTES.md quotes still runs:
each script's smoke mode end to end, in this process (slow tests, so CI
runs them; their figures are not checked, only that the script completes
and says it did). Speed is measured by the benchmarks themselves, never here.
The table of current figures (benchmarks/README.md) gives every figure its
command, date, CPU and the NOTES.md section that records it."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest
from conftest import write_kernel_cache

import bevel_taichi as bt

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

#: script -> (arguments of its smoke run, text its output must contain)
SMOKE = {
    "bench_peers": (["--smoke"], "== Throughput"),
    "bench_engine": (["--quick"], "M steps/s"),
    "bench_engine --parameters": (["--quick", "--parameters", "all", "shared"], "shared/all"),
    "bench_engine --launch": (["--quick", "--launch"], "direct"),
    "bench_analysis": (["--quick"], "extension off"),
    "bench_analysis --modelled": (["--quick", "--modelled"], "modelled on 2 quiet cores"),
    "bench_analysis --launches": (["--quick", "--launches"], "plain lane-group periods"),
    "bench_analysis --tails": (["--quick", "--tails"], "serial tail"),
    "bench_attractors": (["--quick"], "basin plane"),
    "bench_executor": (["--quick"], "executor overhead"),
    "bench_report": (["--quick"], "render: median"),
    "bench_report --figures": (["--quick", "--figures"], "per figure"),
    "bench_quickstart": (["--quick"], "stages done"),
    "bench_estimate": (["--quick"], "continuation kernel time"),
    "flops": (["--n", "256", "--repeats", "1"], "GFLOP/s"),
    "grid_shift": (["--quick"], "located points"),
    "sample_returns": (["--quick"], "period-1 points"),
    "bench_switching": (["--quick"], "switching benchmark done"),
    "bench_kernel_cpu": (["--quick"], "kernel CPU benchmark done"),
    "bench_located_build": (["--quick"], "| tree | switching | family |"),
}


#: Smoke runs that start processes of their own (the quick start's run, Dask
#: workers): they load the kernels this session has written to the cache.
FRESH_PROCESSES = ("bench_quickstart", "bench_executor")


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
    if case in FRESH_PROCESSES:
        write_kernel_cache()
    monkeypatch.chdir(tmp_path)
    path = list(sys.path)
    try:
        assert _load(case.split()[0]).main(args) in (0, None)
    finally:
        sys.path[:] = path
        bt.init("cpu")
    assert expected in capsys.readouterr().out


def _records() -> list[list[str]]:
    """The rows of benchmarks/README.md's table of current figures."""
    lines = (BENCHMARKS / "README.md").read_text(encoding="utf-8").splitlines()
    start = lines.index("| what | figure | command | date | CPU | record |")
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip().strip("|").split("|")])
    return rows


def test_every_current_figure_has_its_command_date_cpu_and_record():
    notes = (BENCHMARKS / "NOTES.md").read_text(encoding="utf-8")
    headings = re.findall(r"^## (\d+)\.|^## (.+)$", notes, flags=re.M)
    sections = {a for a, _ in headings if a} | {b for _, b in headings if b}
    rows = _records()
    assert len(rows) >= 10
    for what, figure, command, date, cpu, record in rows:
        assert figure and cpu, what
        assert re.fullmatch(r"`[^`]+`( \(.*\))?", command), what
        script = re.search(r"benchmarks/(\w+)\.py", command)
        assert script is None or (BENCHMARKS / f"{script.group(1)}.py").is_file(), what
        assert re.fullmatch(r"\d{4}-\d\d-\d\d", date) or figure == "not measured yet", what
        named = re.fullmatch(r'NOTES\.md (?:section (\d+)|"(.+)")', record)
        assert named and (named.group(1) or named.group(2)) in sections, what


def test_the_project_readme_keeps_no_second_table_of_figures():
    readme = (BENCHMARKS.parent / "README.md").read_text(encoding="utf-8")
    assert "| figure | measured | command | machine |" not in readme
    assert "benchmarks/README.md" in readme
