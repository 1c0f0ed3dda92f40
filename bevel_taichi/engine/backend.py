"""The Taichi backend: :func:`init` is the one place ``ti.init`` is called
(never at import time), with the CPU tuning whenever the CPU is what runs,
whatever arch was asked for; :func:`backend_info` says what runs.
"""

from __future__ import annotations

import contextlib
import io
import os

from ..errors import InputError

__all__ = ["ARCHS", "LANES", "backend_info", "compile_options", "compile_options_set", "ensure", "init", "lanes",
           "lanes_set", "release", "taichi_version"]

ARCHS = ("cpu", "cuda", "vulkan", "auto")
_state = {"arch": None, "asked": None, "threads": None, "source": None, "lanes": None}

#: Trajectories per thread in the sweep kernels, by arch: on the CPU they are
#: the lanes of real SIMD vectors (8 lanes of float64 fill an AVX-512
#: register); a GPU already runs one trajectory per thread in lockstep.
LANES = {"cpu": 8, "cuda": 1, "vulkan": 1}
#: Taichi options set while a sweep kernel compiles on the CPU: Taichi's
#: whole-kernel CSE pass is quadratic in the kernel's size and LLVM does the
#: same job afterwards, so without it the 8-lane kernels compile several
#: times faster and run about as fast.
_CPU_COMPILE = {"advanced_optimization": False}
#: Taichi CPU scheduling: hand out the loop's iterations (lane groups) to
#: the threads one at a time, dynamically. The default cuts the loop into
#: fixed blocks of >= 512 per thread, so a small batch (a refinement round
#: of ~45 trajectories) would run on one core, and blocks of 2 would leave
#: a batch of two lane groups (9-16 rows at 8 lanes) on one; threads on
#: neighbouring groups (false sharing of their rows) cost no measurable CPU
#: time at 8 lanes (benchmarks/NOTES.md, "The analysis's tails").
#: real_matrix_scalarize=False keeps lane vectors as LLVM vectors, so each
#: arithmetic operation acts on all lanes in one SIMD instruction.
_CPU_TUNING = dict(make_cpu_multithreading_loop=False, cpu_block_dim_adaptive=False,
                   default_cpu_block_dim=1, real_matrix_scalarize=False)
#: Taichi options on every arch: IEEE float semantics (Taichi's default is
#: fast math). Under fast math LLVM may reassociate sums, contract a
#: multiply and an add into one FMA where the CPU has it, and fold NaN
#: tests away, so a trajectory's last bits depended on the code's shape
#: (8 lanes against 1: a row's result on how many rows shared its batch)
#: and on the CPU (FMA on one machine, none on another). With strict
#: semantics every lane computes the same correctly rounded operations in
#: the same order whatever the lane count, and the divergence tests
#: (x != x) stay in the code.
_STRICT_FLOAT = dict(fast_math=False)


def _ti_init(ti, target, threads: int) -> str:
    """ti.init on ``target`` (float64; the CPU tuning for the CPU); returns
    the arch Taichi actually took (it falls back to the CPU by itself when
    a GPU is missing, without the CPU tuning)."""
    names = {ti.x64: "cpu", ti.arm64: "cpu", ti.cuda: "cuda", ti.vulkan: "vulkan"}
    with contextlib.redirect_stdout(io.StringIO()):  # ti.init prints "Starting on arch=..."
        ti.init(arch=target, default_fp=ti.f64, default_ip=ti.i32, cpu_max_num_threads=threads, **_STRICT_FLOAT,
                **(_CPU_TUNING if target == ti.cpu else {}))
    return names.get(ti.lang.impl.current_cfg().arch, "cpu")


def _start(ti, arch: str, threads: int) -> str:
    """Initialise Taichi for ``arch``; the arch in use. A GPU request that
    lands on the CPU is reset and, for ``auto`` only, initialised again as a
    CPU run, so the CPU always runs with its tuning."""
    if arch == "cpu":
        return _ti_init(ti, ti.cpu, threads)
    # "auto" tries CUDA, then Vulkan. (Not ti.gpu: its probe list includes
    # OpenGL/GLES, whose probing crashed the process on a machine without a
    # GPU or display.)
    for target in {"cuda": [ti.cuda], "vulkan": [ti.vulkan], "auto": [ti.cuda, ti.vulkan]}[arch]:
        used = _ti_init(ti, target, threads)
        if used != "cpu":
            return used
        ti.reset()
    if arch != "auto":
        return "cpu"          # Taichi is left reset: the caller refuses the request
    return _ti_init(ti, ti.cpu, threads)


def init(arch: str = "cpu", *, threads: int | None = None, source: str = "--arch") -> str:
    """Initialise Taichi for ``arch`` (cpu, cuda, vulkan or auto) in float64.

    Calling it again with the same arch does nothing; another arch resets
    Taichi first. ``auto`` takes a GPU when Taichi finds one and falls back to
    the CPU; an explicit GPU arch that is unavailable is an
    :class:`~bevel_taichi.errors.InputError` whose message names ``source``,
    where the choice came from (``"--arch"``, ``"spec key arch"``, ...).
    Returns the arch in use.
    """
    import taichi as ti

    from . import positions

    if arch not in ARCHS:
        raise InputError(f"unknown arch {arch!r}; choose one of {', '.join(ARCHS)}")
    if _state["arch"] is not None:
        if arch in (_state["arch"], "auto"):
            return _state["arch"]
        ti.reset()
        _state["arch"] = None
    threads = threads or int(os.environ.get("BEVEL_TAICHI_THREADS", os.cpu_count() or 1))
    positions.install()     # Taichi's error-position messages built once each
    used = _start(ti, arch, threads)
    if used != arch and arch != "auto":
        raise InputError(_unavailable(arch, source))
    _state.update(arch=used, asked=arch, threads=threads, source=source)
    return used


def _unavailable(arch: str, source: str) -> str:
    """The message for a GPU arch that Taichi cannot start here."""
    where = f"arch: {arch} in the spec" if source == "spec key arch" else f"{source} {arch}"
    fix = ("set arch: cpu (or arch: auto, which falls back to the CPU) in the spec"
           if source == "spec key arch" else
           "use --arch cpu, or --arch auto, which falls back to the CPU")
    return f"{where}: Taichi found no usable {arch} backend on this machine ({fix})"


def release() -> None:
    """Reset Taichi if it was initialised: it writes the kernels compiled in
    this process to its offline cache and frees them."""
    if _state["arch"] is not None:
        import taichi as ti

        ti.reset()
        _state["arch"] = None


def ensure(arch: str, source: str = "spec key arch") -> str:
    """The arch in use, initialising Taichi for ``arch`` first if nothing has."""
    return _state["arch"] or init(arch, source=source)


def lanes() -> int:
    """Trajectories per thread of the sweep kernels: the arch's
    :data:`LANES`, or what :func:`lanes_set` chose for the block running now
    (``BEVEL_TAICHI_LANES`` overrides both, for benchmarks and tests)."""
    if os.environ.get("BEVEL_TAICHI_LANES"):
        return int(os.environ["BEVEL_TAICHI_LANES"])
    return _state["lanes"] or LANES.get(_state["arch"] or "cpu", 1)


@contextlib.contextmanager
def lanes_set(n: int | None):
    """Kernels launched inside the block run at ``n`` lanes (None: the
    arch's). A run chooses its lanes once for all its kernels
    (:func:`bevel_taichi.estimate.run_lanes`); every lane count gives the
    same bits (IEEE arithmetic, :data:`_STRICT_FLOAT`), so the choice moves
    only the time."""
    before = _state["lanes"]
    _state["lanes"] = n
    try:
        yield
    finally:
        _state["lanes"] = before


def compile_options() -> dict:
    """Taichi options set while the sweep kernels compile on the arch in use."""
    return dict(_CPU_COMPILE) if _state["arch"] == "cpu" else {}


def backend_info() -> dict:
    """What runs: the arch in use and the one asked for (and where that
    choice came from), lanes and threads of the sweep kernels, and the Taichi
    options in force (init options and those set while kernels compile).
    Empty values (None) before :func:`init`."""
    import taichi as ti

    arch = _state["arch"]
    init_options = {}
    if arch is not None:
        cfg = ti.lang.impl.current_cfg()
        keys = [*_STRICT_FLOAT, *(_CPU_TUNING if arch == "cpu" else ("real_matrix_scalarize",))]
        init_options = {k: getattr(cfg, k) for k in keys}
    return {"arch": arch, "arch_requested": _state["asked"], "arch_source": _state["source"],
            "lanes": lanes() if arch else None, "threads": _state["threads"],
            "init_options": init_options, "compile_options": compile_options()}


@contextlib.contextmanager
def compile_options_set(options: dict):
    """Taichi compile options set for the kernels compiled inside (Taichi
    reads its config when a kernel compiles, and its offline cache keys on
    it), restored afterwards."""
    import taichi as ti

    cfg = ti.lang.impl.current_cfg()
    before = {k: getattr(cfg, k) for k in options}
    try:
        for k, v in options.items():
            setattr(cfg, k, v)
        yield
    finally:
        for k, v in before.items():
            setattr(cfg, k, v)


def taichi_version() -> str:
    """The version of the Taichi that runs the kernels, e.g. "1.7.4"."""
    import taichi as ti

    return ".".join(map(str, ti.__version__))
