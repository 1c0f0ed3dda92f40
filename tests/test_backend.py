"""The Taichi backend: whatever path leads to the CPU (``cpu`` or the
``auto`` fallback), the same tuned kernels run and give bitwise the same
results; backend_info says what ran; an unusable GPU arch is refused with
advice that names where the choice came from and an option that works."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import engine
from bevel_taichi.errors import InputError

REPO = Path(__file__).resolve().parents[1]
NO_GPU = pytest.mark.skipif(shutil.which("nvidia-smi") is not None,
                            reason="this machine has an NVIDIA GPU")

#: The arrays compared bitwise, from the kernels of both methods.
OUTPUTS = ("poincare", "stats", "status", "fail_time", "final_state", "lle")

SCRIPT = """
import json, sys
import numpy as np
import bevel_taichi as bt
from bevel_taichi import engine
sys.path.insert(0, sys.argv[4])
from test_backend import arch_outputs
used = bt.init(sys.argv[1])
np.savez(sys.argv[2], **arch_outputs())
open(sys.argv[3], "w").write(json.dumps({"used": used, "info": engine.backend_info()}))
"""


def arch_outputs() -> dict:
    """The raw kernel outputs of a small rk4 and rk45 sweep with tangents,
    on whatever runtime is initialised."""
    out = {}
    for method in ("rk4", "rk45"):
        study = bt.load_study({"name": "arch", "sweep": {"omega": [0.4, 0.9, 1.3, 1.9, 2.2]},
                               "integration": {"method": method, "steps_per_period": 32,
                                               "transient_periods": 12, "record_periods": 6}})
        run = engine.integrate(study, lyapunov=True)
        for key in OUTPUTS:
            out[method + "_" + key] = getattr(run, key)
    return out


def _fresh_run(arch: str, tmp_path: Path) -> tuple[dict, dict]:
    arrays, info = tmp_path / f"{arch}.npz", tmp_path / f"{arch}.json"
    proc = subprocess.run([sys.executable, "-c", SCRIPT, arch, str(arrays), str(info), str(Path(__file__).parent)],
                          capture_output=True, text=True, timeout=600, cwd=REPO,
                          env={**os.environ, "PYTHONPATH": str(REPO)})
    assert proc.returncode == 0, proc.stderr
    with np.load(arrays) as data:
        return dict(data), json.loads(info.read_text())


@NO_GPU
@pytest.mark.slow
def test_auto_fallback_runs_the_cpu_kernels_bitwise(tmp_path):
    """--arch auto without a GPU falls back to the CPU with the CPU tuning
    (SIMD lanes, scheduling, compile options): a fresh process, so Taichi
    really chooses (this session's runtime is already on cpu, through the
    same :func:`bevel_taichi.init`); the raw outputs are bitwise those of
    cpu in this session, which runs first and writes its kernels to the
    cache, so that the fresh process loads them rather than compiling."""
    from conftest import write_kernel_cache

    cpu, cpu_info = arch_outputs(), {"used": engine.backend_info()["arch"], "info": engine.backend_info()}
    write_kernel_cache()
    auto, auto_info = _fresh_run("auto", tmp_path)
    assert cpu_info["used"] == auto_info["used"] == "cpu"
    for key in cpu:
        assert np.array_equal(cpu[key], auto[key], equal_nan=True), key
    assert auto_info["info"]["arch_requested"] == "auto" and cpu_info["info"]["arch_requested"] == "cpu"
    for key in ("arch", "lanes", "threads", "init_options", "compile_options"):
        assert auto_info["info"][key] == cpu_info["info"][key], key
    assert auto_info["info"]["init_options"]["real_matrix_scalarize"] is False
    assert auto_info["info"]["compile_options"] == {"advanced_optimization": False}
    assert auto_info["info"]["lanes"] == engine.LANES["cpu"]


def test_backend_info_describes_the_session_runtime():
    info = engine.backend_info()
    assert info["arch"] == "cpu" and info["lanes"] == engine.lanes()
    assert info["threads"] >= 1
    assert info["init_options"] == {**engine.backend._STRICT_FLOAT, **engine.backend._CPU_TUNING}
    assert info["init_options"]["fast_math"] is False
    json.dumps(info)   # recorded in the dataset attributes and the summary


@pytest.mark.slow
def test_dataset_and_summary_record_the_backend(tmp_path):
    from conftest import TINY

    ds = bt.run_study(bt.load_study(TINY), tmp_path / "out", quiet=True)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert json.loads(ds.attrs["backend"]) == summary["backend"]
    assert summary["backend"]["arch"] == summary["arch"] == "cpu"


@pytest.fixture
def restore_cpu():
    """A refused GPU arch leaves Taichi reset: back on the CPU afterwards."""
    yield
    engine.backend._state["arch"] = None
    bt.init("cpu")


@NO_GPU
@pytest.mark.parametrize("source, named, advice", [
    ("--arch", "--arch cuda:", "use --arch cpu, or --arch auto"),
    ("spec key arch", "arch: cuda in the spec:", "set arch: cpu (or arch: auto"),
])
@pytest.mark.slow
def test_unusable_gpu_names_where_the_choice_came_from(restore_cpu, source, named, advice):
    with pytest.raises(InputError) as info:
        bt.init("cuda", source=source)
    message = str(info.value)
    assert message.startswith(named) and advice in message
    if source != "--arch":
        assert "--arch" not in message


@NO_GPU
def test_spec_arch_cuda_is_reported_as_the_spec_key(tmp_path, restore_cpu):
    from conftest import TINY

    with pytest.raises(InputError, match=r"^arch: cuda in the spec: "):
        bt.run_study(bt.load_study({**TINY, "arch": "cuda"}), tmp_path / "out", quiet=True)
    assert not (tmp_path / "out" / "results.zarr").exists()
