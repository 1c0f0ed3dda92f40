"""The prepared GPU check (benchmarks/gpu/) must not rot between the sessions
that get a device: it runs here on the CPU end to end, and the wheel slimmer
drops exactly what it claims to."""

from __future__ import annotations

import importlib.util
import json
import zipfile
from pathlib import Path

import pytest

GPU = Path(__file__).resolve().parents[1] / "benchmarks" / "gpu"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"gpu_{name}", GPU / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_gpu_check_runs_end_to_end_on_the_cpu(tmp_path):
    check = _load("check")
    assert check.main(["--arch", "cpu", "--quick", "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "gpu_check.json").read_text())
    assert {"agreement", "throughput", "cli"} <= set(report["steps"])
    assert all(v["ok"] for v in report["steps"]["agreement"]["result"].values())
    rates = [row["steps_per_s"] for row in report["steps"]["throughput"]["result"]]
    assert len(rates) == 8 and min(rates) > 0
    assert [r["rc"] for r in report["steps"]["cli"]["result"]] == [0, 0]


def test_slim_wheel_drops_the_unused_parts_and_their_record_lines(tmp_path):
    slim = _load("slim_wheel")
    wheel = tmp_path / "taichi-1.7.4-cp312-cp312-manylinux_2_27_x86_64.whl"
    kept = ["taichi/__init__.py", "taichi/_lib/core/taichi_python.so", "taichi/_lib/runtime/runtime_cuda.bc"]
    dropped = ["taichi/_lib/c_api/lib/libtaichi_c_api.so", "taichi/examples/a.py",
               "taichi/assets/font.ttf", "taichi-1.7.4.data/data/include/x.h"]
    record = "taichi-1.7.4.dist-info/RECORD"
    with zipfile.ZipFile(wheel, "w") as z:
        for name in kept + dropped:
            z.writestr(name, "x" * 1000)
        z.writestr(record, "".join(f"{n},sha256=abc,1000\n" for n in kept + dropped) + f"{record},,\n")
    slim.slim(wheel)
    with zipfile.ZipFile(wheel) as z:
        assert sorted(z.namelist()) == sorted(kept + [record])
        lines = [ln.split(",")[0] for ln in z.read(record).decode().splitlines()]
    assert lines == kept + [record]
