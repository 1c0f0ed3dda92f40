"""Running trajectories on a Taichi backend.

:func:`init` is the one place ``ti.init`` is called (never at import time).
:func:`integrate` runs every trajectory of a :class:`~bevel_taichi.grid.Grid`
(or any set of parameter rows, see :func:`integrate_rows`) with the study's
method, in chunks of periods between kernel launches so a progress bar
updates and Ctrl-C (KeyboardInterrupt) stops between chunks; continuation
runs launch once per omega step with all lines in parallel. The kernels are
compiled once per process, method and variant, never per point.

With ``lyapunov`` on, the last ``align + record`` periods run the tangent
variant of the kernel: the tangent vector aligns with the most expanding
direction during ``align`` periods, then the log of its per-period growth is
summed over the recorded window, lle = sum / (record_periods T) (Benettin et
al. 1980). :func:`monodromy` and :func:`lyapunov_spectrum` drive 14 tangent
vectors (as 14 copies of a trajectory) for Floquet multipliers and the full
spectrum (QR re-orthonormalisation on the host, once per period).
"""

from __future__ import annotations

import contextlib
import io
import os
import time
from dataclasses import dataclass, field

import numpy as np

from . import model
from .errors import InputError, RunError
from .grid import Grid

ARCHS = ("cpu", "cuda", "vulkan", "auto")
_state = {"arch": None}

#: Trajectories per thread in the sweep kernels, by arch: on the CPU they are
#: the lanes of real SIMD vectors (benchmarks/NOTES.md, sections 9, 12 and
#: 16); a GPU already runs one trajectory per thread in lockstep. 8 lanes
#: fill an AVX-512 register; since the kernels' spills are aligned (section
#: 15) rk4 runs 26 % faster on 8 than on 4, and rk45 50 %.
LANES = {"cpu": 8, "cuda": 1, "vulkan": 1}
#: Taichi options set while a sweep kernel compiles on the CPU: its
#: whole-kernel CSE pass took 93 % of rk45's 14 s compile (quadratic in the
#: kernel's size; LLVM does the same job afterwards). Without it the 8-lane
#: kernels compile in 2-5 s instead of 25-45 s and run ~5 % slower
#: (sections 12 and 16).
_CPU_COMPILE = {"advanced_optimization": False}
#: Aim for kernel launches of about this many trajectory-steps, so progress
#: updates roughly every half second on 2 cores.
_STEPS_PER_LAUNCH = 1.0e7
#: Initial tangent vector (unit, every direction excited).
_TANGENT0 = np.full(model.N_STATE, 1.0 / np.sqrt(model.N_STATE))
_NEVER = 2**30  # a period index no run reaches


#: Taichi CPU scheduling measured to be faster here (benchmarks/NOTES.md,
#: sections 6, 14 and 16): hand out blocks of 2 iterations (lane groups: 16
#: trajectories at 8 lanes) to the threads dynamically. The default cuts the
#: loop into fixed blocks of >= 512 per thread, so small batches ran on one
#: core; blocks of 32 still put a refinement round (~45 trajectories) on one
#: core; blocks of 1 made threads write neighbouring rows of the statistics
#: array (false sharing).
#: real_matrix_scalarize=False keeps lane vectors as LLVM vectors, so each
#: arithmetic operation acts on all lanes in one SIMD instruction (section 9).
_CPU_TUNING = dict(make_cpu_multithreading_loop=False, cpu_block_dim_adaptive=False,
                   default_cpu_block_dim=2, real_matrix_scalarize=False)


def init(arch: str = "cpu", *, threads: int | None = None) -> str:
    """Initialise Taichi for ``arch`` (cpu, cuda, vulkan or auto) in float64.

    Calling it again with the same arch does nothing; another arch resets
    Taichi first. ``auto`` takes a GPU when Taichi finds one and falls back to
    the CPU; an explicit GPU arch that is unavailable is an
    :class:`~bevel_taichi.errors.InputError`. Returns the arch in use.
    """
    import taichi as ti

    if arch not in ARCHS:
        raise InputError(f"unknown arch {arch!r}; choose one of {', '.join(ARCHS)}")
    if _state["arch"] is not None:
        if arch in (_state["arch"], "auto"):
            return _state["arch"]
        ti.reset()
        _state["arch"] = None
    threads = threads or int(os.environ.get("BEVEL_TAICHI_THREADS", os.cpu_count() or 1))
    names = {ti.x64: "cpu", ti.arm64: "cpu", ti.cuda: "cuda", ti.vulkan: "vulkan"}
    # "auto" tries CUDA, then Vulkan, each falling back to the CPU. (Not ti.gpu:
    # its probe list includes OpenGL/GLES, whose probing crashed the process
    # on a machine without a GPU or display.)
    candidates = {"cpu": [ti.cpu], "cuda": [ti.cuda], "vulkan": [ti.vulkan],
                  "auto": [ti.cuda, ti.vulkan]}[arch]
    for i, target in enumerate(candidates):
        if i:
            ti.reset()
        with contextlib.redirect_stdout(io.StringIO()):  # ti.init prints "Starting on arch=..."
            ti.init(arch=target, default_fp=ti.f64, default_ip=ti.i32, cpu_max_num_threads=threads,
                    **(_CPU_TUNING if target == ti.cpu else {}))
        used = names.get(ti.lang.impl.current_cfg().arch, "cpu")
        if used != "cpu":
            break
    if arch != "auto" and used != arch:
        ti.reset()  # leaves Taichi uninitialised: the next init() starts afresh
        raise InputError(f"--arch {arch}: Taichi found no usable {arch} backend on this machine "
                         f"(use --arch cpu, or --arch auto to fall back to the CPU)")
    _state["arch"] = used
    return used


def lanes() -> int:
    """Trajectories per thread of the sweep kernels for the arch in use
    (``BEVEL_TAICHI_LANES`` overrides it, for benchmarks and tests)."""
    return int(os.environ.get("BEVEL_TAICHI_LANES", LANES.get(_state["arch"] or "cpu", 1)))


@contextlib.contextmanager
def _compile_options(options: dict):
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


@dataclass
class Batch:
    """All per-trajectory arrays of one set of trajectories (kernel in/out)."""

    state: np.ndarray
    params: np.ndarray
    poincare: np.ndarray
    stats: np.ndarray
    status: np.ndarray
    fail_time: np.ndarray
    tangent: np.ndarray
    lyap: np.ndarray
    step: np.ndarray
    steps: np.ndarray
    rows: int  # trajectories asked for; the arrays are padded to full lanes

    @classmethod
    def new(cls, params: np.ndarray, states: np.ndarray, n_record: int, record_periods: int,
            lanes: int = 1) -> "Batch":
        from .kernels import sweep

        n = -(-params.shape[0] // lanes) * lanes
        pad = lambda a: _pad(a, n)  # noqa: E731
        out = sweep.init_outputs(n, n_record, record_periods)
        return cls(pad(states), pad(params), *out, np.tile(_TANGENT0, (n, 1)),
                   np.zeros(n), np.zeros(n), np.zeros(n), params.shape[0])


def _pad(a: np.ndarray, n: int) -> np.ndarray:
    """Rows padded to n by repeating the last row (lanes must be full)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.shape[0] == n:
        return a.copy()
    return np.ascontiguousarray(np.concatenate([a, np.repeat(a[-1:], n - a.shape[0], axis=0)]))


def initial_states(study, params: np.ndarray) -> np.ndarray:
    """(n, 14) starting states for the study's ``initial_state`` setting."""
    choice = study.integration.initial_state
    n = params.shape[0]
    if isinstance(choice, str) and choice == "zeros":
        return np.zeros((n, model.N_STATE))
    if isinstance(choice, str) and choice == "static":
        cols = {name: params[:, i] for i, name in enumerate(model.PARAM_NAMES)}
        return model.static_equilibrium(cols)
    return np.tile(np.asarray(choice, dtype=float), (n, 1))


class Runner:
    """Launches one study's kernels (plain and tangent variants), chunked,
    timing kernel time and compile time separately."""

    def __init__(self, study, progress=None):
        from .kernels import sweep, tableaus

        self.integ = study.integration
        self.tableau = tableaus.METHODS[self.integ.method]
        self.codes = np.array([sweep.RECORD_CODES[r] for r in study.record], np.int32)
        self.n_record = len(study.record)
        self.progress = progress
        self.kernel_seconds = 0.0
        self.compile_seconds = 0.0
        self.rk_steps = 0.0
        self._kernels: dict = {}   # (tangent, constants) -> compiled kernel
        self.fixed = self.integ.method == "rk4"
        self.lanes = lanes()
        self._compile = _CPU_COMPILE if _state["arch"] == "cpu" else {}
        self._factory = sweep.fixed_step_kernel if self.fixed else sweep.adaptive_kernel
        if self.fixed:
            self.table = sweep.forcing_table(self.integ.steps_per_period, self.tableau)
        # parameters a kernel may take as numbers: off the sweep axes (omega
        # sets the step and the table, so it always stays a per-trajectory value)
        self._fixed_values = ({} if os.environ.get("BEVEL_TAICHI_CONSTANTS") == "0" else
                              {name: float(v) for name, v in study.base_parameters.items()
                               if name not in study.axes and name != "omega"})

    def constants(self, b: Batch) -> tuple:
        """(name, value) of every parameter that the study fixes and that all
        of batch ``b``'s rows have at that value: the kernel for ``b`` takes
        them as compile-time numbers (fewer live per-trajectory values, fewer
        register spills; NOTES section 13). Rows that differ (calibration's
        free parameters, a test's overrides) keep the parameter per
        trajectory, so the result never depends on this choice beyond
        rounding."""
        rows = b.params[:b.rows]
        return tuple((name, v) for name, v in self._fixed_values.items()
                     if (rows[:, model.PARAM_INDEX[name]] == v).all())

    def batch(self, params: np.ndarray, states: np.ndarray) -> Batch:
        return Batch.new(params, states, self.n_record, self.integ.record_periods, self.lanes)

    def _chunk(self, n: int) -> int:
        if self.integ.chunk_periods:
            return self.integ.chunk_periods
        work = max(n, 1) * self.integ.steps_per_period * (1 if self.fixed else 3)
        return max(1, int(_STEPS_PER_LAUNCH / work))

    def _launch(self, kernel, b: Batch, period0: int, n_periods: int, transient: int,
                lyap_from: int, renormalize: bool):
        integ = self.integ
        head = (b.state, b.params) + ((self.table,) if self.fixed else ())
        tail = (transient, self.codes, b.poincare, b.stats, b.status, b.fail_time,
                integ.divergence_bound, b.tangent, b.lyap, lyap_from, int(renormalize))
        if not self.fixed:
            tail += (b.step, b.steps, float(integ.steps_per_period), integ.rtol, integ.atol,
                     float(integ.max_steps))
        kernel(*head, period0, n_periods, *tail)

    def advance(self, b: Batch, period0: int, n_periods: int, transient: int, *,
                tangent: bool = False, lyap_from: int = _NEVER, renormalize: bool = True) -> None:
        """Integrate periods [period0, period0 + n_periods) of batch ``b``."""
        if n_periods <= 0:
            return
        key = (tangent, self.constants(b))
        kernel = self._kernels.get(key)
        if kernel is None:  # a zero-period launch compiles without doing work
            kernel = self._factory(self.tableau, self.lanes, *key)
            t0 = time.perf_counter()
            with _compile_options(self._compile):
                self._launch(kernel, b, period0, 0, transient, lyap_from, renormalize)
            self.compile_seconds += time.perf_counter() - t0
            self._kernels[key] = kernel
        chunk = self._chunk(b.state.shape[0])
        steps_before = b.steps[:b.rows].sum()
        q = period0
        while q < period0 + n_periods:
            m = min(chunk, period0 + n_periods - q)
            t0 = time.perf_counter()
            self._launch(kernel, b, q, m, transient, lyap_from, renormalize)
            self.kernel_seconds += time.perf_counter() - t0
            q += m
            if self.progress is not None:
                self.progress.update(b.rows * m)
        if self.fixed:
            self.rk_steps += float(b.rows) * n_periods * self.integ.steps_per_period
        else:
            self.rk_steps += float(b.steps[:b.rows].sum() - steps_before)

    def run_window(self, b: Batch, *, lyapunov: bool, align: int | None = None) -> None:
        """Transient plus recorded window for batch ``b``; with ``lyapunov``,
        the tangent variant for the last ``align + record`` periods."""
        transient, record = self.integ.transient_periods, self.integ.record_periods
        if not lyapunov:
            self.advance(b, 0, transient + record, transient)
            return
        align = min(transient, record if align is None else align)
        start = transient - align
        self.advance(b, 0, start, transient)
        self.advance(b, start, align + record, transient, tangent=True, lyap_from=transient)


@dataclass
class Integration:
    """Raw outputs of one run, flat over trajectories (grid order)."""

    poincare: np.ndarray        # (n, n_record, record_periods)
    stats: np.ndarray           # (n, len(STATS_FIELDS))
    status: np.ndarray          # (n,) int32, codes of kernels.sweep.STATUS
    fail_time: np.ndarray       # (n,) time of failure, NaN when ok
    final_state: np.ndarray     # (n, 14)
    lle: np.ndarray | None      # (n,) largest Lyapunov exponent per unit t, or None
    rk_steps: float
    seconds: float              # kernel time
    compile_seconds: float
    timings: dict = field(default_factory=dict)


def _finish(b: Batch, n: int, record_periods: int, lyapunov: bool):
    """Trim padding, compute lle, mask failed trajectories."""
    lle = None
    if lyapunov:
        period = 2 * np.pi / b.params[:n, model.PARAM_INDEX["omega"]]
        lle = b.lyap[:n] / (record_periods * period)
    out = dict(poincare=b.poincare[:n], stats=b.stats[:n], status=b.status[:n],
               fail_time=b.fail_time[:n], final_state=b.state[:n], lle=lle)
    bad = out["status"] != 0
    out["poincare"][bad] = np.nan
    out["stats"][bad] = np.nan
    if lle is not None:
        lle[bad] = np.nan
    return out


def _guard(fn, *args, **kwargs):
    """Run ``fn``; a Taichi/LLVM failure becomes a RunError (no traceback)."""
    try:
        return fn(*args, **kwargs)
    except (KeyboardInterrupt, RunError):
        raise
    except Exception as exc:
        raise RunError(f"kernel launch failed: {type(exc).__name__}: {exc}") from exc


def integrate_rows(study, params: np.ndarray, states: np.ndarray | None = None, *,
                   lyapunov: bool = False, runner: Runner | None = None) -> dict:
    """Integrate arbitrary parameter rows (independently, each from its own
    state, default the study's initial state): the building block of
    refinement. Returns the :class:`Integration` fields as a dict."""
    if _state["arch"] is None:
        init(study.arch)
    runner = runner or Runner(study)
    states = initial_states(study, params) if states is None else states
    b = runner.batch(params, states)
    _guard(runner.run_window, b, lyapunov=lyapunov)
    return _finish(b, params.shape[0], study.integration.record_periods, lyapunov)


def integrate(study, grid: Grid | None = None, *, progress=None, lyapunov: bool = False,
              slots: tuple[int, int] | None = None) -> Integration:
    """Integrate the trajectories of the study's grid (all of them, or the
    slot range ``slots`` of :meth:`Grid.slot_order`: one chunk of a chunked
    run); arrays come back in slot order. See module docs."""
    if _state["arch"] is None:
        init(study.arch)
    grid = grid or Grid.from_study(study)
    params = grid.parameters()
    a, b = slots or (0, grid.size)
    runner = Runner(study, progress)
    t0 = time.perf_counter()
    if study.integration.mode == "continuation":
        n_omega = grid.line_order().shape[0]
        order = grid.line_order()[:, a // n_omega: b // n_omega]
        out = _guard(_continuation, study, params, order, runner, lyapunov)
    else:
        out = integrate_rows(study, params[a:b], lyapunov=lyapunov, runner=runner)
    return Integration(**out, rk_steps=runner.rk_steps, seconds=runner.kernel_seconds,
                       compile_seconds=runner.compile_seconds,
                       timings={"wall_seconds": time.perf_counter() - t0})


def _continuation(study, params, order: np.ndarray, runner: Runner, lyapunov: bool) -> dict:
    """One launch family per omega step; every line (a column of ``order``)
    advances together, each point starting from its predecessor's final state
    on the same line. A point that fails restarts its line from the initial
    state. Arrays come back line after line (slot order)."""
    from .kernels import sweep

    record = study.integration.record_periods
    n_omega, n_lines = order.shape
    poincare, stats, status, fail_time = sweep.init_outputs(n_omega * n_lines, len(study.record), record)
    final = np.zeros((n_omega * n_lines, model.N_STATE))
    lle = np.full(n_omega * n_lines, np.nan) if lyapunov else None
    state = initial_states(study, params[order[0]])
    slot = np.arange(n_lines) * n_omega                     # slot of line j's k-th point: j n_omega + k
    for k, row in enumerate(order):
        b = runner.batch(params[row], state)
        runner.run_window(b, lyapunov=lyapunov)
        out = _finish(b, n_lines, record, lyapunov)
        at = slot + k
        poincare[at], stats[at], status[at], fail_time[at] = (
            out["poincare"], out["stats"], out["status"], out["fail_time"])
        final[at] = out["final_state"]
        if lyapunov:
            lle[at] = out["lle"]
        state = out["final_state"].copy()
        failed = out["status"] != 0
        if failed.any():
            state[failed] = initial_states(study, params[row][failed])
    return dict(poincare=poincare, stats=stats, status=status, fail_time=fail_time,
                final_state=final, lle=lle)


def _tangent_copies(study, params_rows: np.ndarray, states: np.ndarray, runner: Runner):
    """A batch of 14 copies of each trajectory, copy j carrying e_j."""
    k = model.N_STATE
    b = runner.batch(np.repeat(params_rows, k, axis=0), np.repeat(states, k, axis=0))
    b.tangent[: len(params_rows) * k] = np.tile(np.eye(k), (len(params_rows), 1))
    return b


#: Points per monodromy batch (x 14 tangent copies, ~1.1 kB each): bounds the
#: memory of Floquet multipliers over a large grid (~64 MB per batch) while
#: keeping launches long (benchmarks/NOTES.md, section 10).
MONODROMY_BLOCK = 4096


def monodromy(study, params_rows: np.ndarray, states: np.ndarray, periods: int) -> np.ndarray:
    """(m, 14, 14) monodromy matrices over ``periods`` periods, starting from
    ``states`` at a period start: column j is the image of e_j under the
    linearised flow. Their eigenvalues are the Floquet multipliers. Points
    run in blocks of :data:`MONODROMY_BLOCK`."""
    if _state["arch"] is None:
        init(study.arch)
    runner = Runner(study)
    m, k = len(params_rows), model.N_STATE
    out = np.empty((m, k, k))
    for a in range(0, m, MONODROMY_BLOCK):
        z = min(a + MONODROMY_BLOCK, m)
        b = _tangent_copies(study, params_rows[a:z], states[a:z], runner)
        _guard(runner.advance, b, 0, periods, _NEVER, tangent=True, renormalize=False)
        cols = b.tangent[: (z - a) * k].reshape(z - a, k, k)      # [point, copy j, component]
        out[a:z] = np.transpose(cols, (0, 2, 1))
        out[a:z][b.status[: (z - a) * k].reshape(z - a, k).any(axis=1)] = np.nan
    return out


def lyapunov_spectrum(study, params_row: np.ndarray, state: np.ndarray, periods: int,
                      align: int = 20) -> np.ndarray:
    """All 14 Lyapunov exponents (descending, per unit t) of one trajectory:
    14 tangent vectors advanced one period at a time and re-orthonormalised by
    QR on the host; log|R_ii| summed over ``periods`` periods after ``align``."""
    if _state["arch"] is None:
        init(study.arch)
    runner = Runner(study)
    k = model.N_STATE
    b = _tangent_copies(study, params_row[None, :], state[None, :], runner)
    sums = np.zeros(k)
    for q in range(align + periods):
        _guard(runner.advance, b, q, 1, _NEVER, tangent=True, renormalize=False)
        if b.status[:k].any():
            return np.full(k, np.nan)
        qm, r = np.linalg.qr(b.tangent[:k].T)
        if q >= align:
            sums += np.log(np.abs(np.diag(r)))
        b.tangent[:k] = qm.T
    T = 2 * np.pi / params_row[model.PARAM_INDEX["omega"]]
    return np.sort(sums / (periods * T))[::-1]


def trace(study, params_row: np.ndarray, state: np.ndarray, periods: int) -> np.ndarray:
    """(periods * N, 17) dense history of every recordable quantity
    (model.RECORDABLE order) at the step starts of ``periods`` periods from
    ``state`` at a period start; fixed-step RK4 at the study's
    steps_per_period, whatever the study's method."""
    from .kernels import sweep, tableaus

    if _state["arch"] is None:
        init(study.arch)
    n_steps = study.integration.steps_per_period
    out = np.zeros((1, periods * n_steps, len(model.RECORDABLE)))
    kernel = sweep.trace_kernel(tableaus.RK4)
    _guard(kernel, _pad(state[None, :], 1), _pad(params_row[None, :], 1),
           sweep.forcing_table(n_steps, tableaus.RK4), periods, out)
    return out[0]
