"""The sweep kernels realign their stack frame (kernels.lanes.aligned_frame),
so the lane vectors LLVM spills are moved with aligned instructions; without
the helper the frame keeps the 16-byte alignment it is entered with and the
spills straddle cache lines. Checked on the
machine code Taichi prints, in a fresh process (print_kernel_asm is an
ti.init option, and the session's runtime must stay as it is).

The premise is that LLVM compiles the kernels with AVX vectors for the host
CPU. Taichi's LLVM 15 knows no CPU newer than its release (AMD Zen 4 and
Zen 5 among them) and compiles generic x86-64 code there: SSE2 vectors of
16 bytes, which a 16-byte frame already aligns. On such a CPU the tests
skip and say so (:func:`_needs_avx`)."""

from __future__ import annotations

import platform
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {root!r})
    import numpy as np
    import bevel_taichi as bt
    from bevel_taichi import engine, model
    from bevel_taichi.kernels import lanes
    if {identity!r}:
        lanes.aligned_frame = lambda x: x
    engine.backend._CPU_TUNING.update(print_kernel_asm=True, offline_cache=False)
    bt.init("cpu", threads=1)
    rows = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (8, 1))
    states = model.static_equilibrium({{k: rows[:, i] for i, k in enumerate(model.PARAM_NAMES)}})
    study = bt.load_study({{"name": "asm", "sweep": {{"omega": [1.0]}},
                           "integration": {{"method": {method!r}, "steps_per_period": 16,
                                            "transient_periods": 0, "record_periods": 1}}}})
    runner = engine.Runner(study)
    runner.advance(runner.batch(rows, states), 0, 1, 10**6)
""")

_SPILL = re.compile(r"^\s*vmov(u|a)pd\s+.*\(%rsp\)", re.M)
_WIDE = re.compile(r"%[yz]mm\d+")


def _needs_avx(asm: str) -> None:
    """Skip unless the kernel uses 32- or 64-byte vectors (module docs)."""
    if not _WIDE.search(asm):
        pytest.skip("LLVM compiled generic x86-64 (SSE2) code for this CPU: no 32/64-byte vectors, "
                    "so no wide spills whose alignment the frame could change")


def _kernel_asm(tmp_path: Path, method: str, identity: bool) -> str:
    script = SCRIPT.format(root=str(ROOT), method=method, identity=identity)
    subprocess.run([sys.executable, "-c", script], cwd=tmp_path, check=True, capture_output=True,
                   timeout=600)
    texts = [p.read_text() for p in sorted(tmp_path.glob("*.s"))]
    body = [t for t in texts if "function_body:" in t]
    assert len(body) == 1, f"expected one kernel, got {len(texts)} asm files"
    return body[0]


@pytest.fixture(scope="module")
def listing(tmp_path_factory):
    """The kernel listing of (method, identity), each compiled once. LLVM
    compiles every kernel of a process for the same target, so rk4's listing
    settles the premise (wide vectors) for all of them: on a CPU without it
    one kernel is compiled, not three."""
    built = {}

    def get(method: str, identity: bool) -> str:
        if (method, identity) not in built:
            built[method, identity] = _kernel_asm(tmp_path_factory.mktemp("asm"), method, identity)
        return built[method, identity]

    _needs_avx(get("rk4", False))
    return get


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 machine code")
@pytest.mark.parametrize("method", ["rk4", "rk45"])
@pytest.mark.slow
def test_kernel_frame_is_realigned_and_spills_are_aligned(listing, method):
    asm = listing(method, False)
    _needs_avx(asm)
    assert re.search(r"andq\s+\$-(32|64), %rsp", asm), "the kernel's frame is not realigned"
    moves = [m.group(0) for m in _SPILL.finditer(asm)]
    if not moves:
        pytest.skip("the kernel spills no vectors on this CPU: nothing whose alignment the frame changes")
    unaligned = [m for m in moves if "vmovupd" in m]
    assert not unaligned, f"{len(unaligned)} of {len(moves)} stack moves unaligned"


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 machine code")
@pytest.mark.slow
def test_without_the_helper_the_frame_keeps_its_entry_alignment(listing):
    """The reason for the helper: if this starts failing, Taichi/LLVM
    realign on their own and _aligned_frame can go."""
    asm = listing("rk45", True)
    _needs_avx(asm)
    assert not re.search(r"andq\s+\$-(32|64), %rsp", asm)
    moves = [m.group(0) for m in _SPILL.finditer(asm)]
    if not moves:
        pytest.skip("the kernel spills no vectors on this CPU: nothing whose alignment the frame changes")
    assert any("vmovupd" in m for m in moves)
