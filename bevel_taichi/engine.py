"""Running a study's trajectories on a Taichi backend.

:func:`init` is the one place ``ti.init`` is called (never at import time).
:func:`integrate` runs every trajectory of a :class:`~bevel_taichi.grid.Grid`
with the study's method, in chunks of periods between kernel launches so a
progress bar updates and Ctrl-C (KeyboardInterrupt) stops between chunks;
continuation runs launch once per omega step with all lines in parallel.
The kernels are compiled once per process and method, never per point.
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

#: Fixed-step kernels hold this many trajectories per thread (SIMD lanes).
#: 1 is the fastest to compile; see benchmarks/NOTES.md for the trade-off.
LANES = 1
#: Aim for kernel launches of about this many trajectory-steps, so progress
#: updates roughly every half second on 2 cores.
_STEPS_PER_LAUNCH = 1.0e7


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
    targets = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan, "auto": ti.gpu}
    threads = threads or int(os.environ.get("BEVEL_TAICHI_THREADS", os.cpu_count() or 1))
    with contextlib.redirect_stdout(io.StringIO()):  # ti.init prints "Starting on arch=..."
        ti.init(arch=targets[arch], default_fp=ti.f64, default_ip=ti.i32,
                cpu_max_num_threads=threads)
    used = {ti.x64: "cpu", ti.arm64: "cpu", ti.cuda: "cuda", ti.vulkan: "vulkan"}.get(
        ti.lang.impl.current_cfg().arch, str(ti.lang.impl.current_cfg().arch))
    if arch != "auto" and used != arch:
        ti.reset()  # leaves Taichi uninitialised: the next init() starts afresh
        raise InputError(f"--arch {arch}: Taichi found no usable {arch} backend on this machine "
                         f"(use --arch cpu, or --arch auto to fall back to the CPU)")
    if arch == "auto" and used not in ("cpu", "cuda", "vulkan"):
        used = "cpu"
    _state["arch"] = used
    return used


def current_arch() -> str | None:
    return _state["arch"]


@dataclass
class Integration:
    """Raw outputs of one run, flat over trajectories (grid order)."""

    poincare: np.ndarray        # (n, n_record, record_periods)
    stats: np.ndarray           # (n, len(STATS_FIELDS))
    status: np.ndarray          # (n,) int32, codes of kernels.sweep.STATUS
    fail_time: np.ndarray       # (n,) time of failure, NaN when ok
    final_state: np.ndarray     # (n, 14)
    rk_steps: float
    seconds: float              # kernel time
    compile_seconds: float
    timings: dict = field(default_factory=dict)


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


class _Runner:
    """Launches one method's kernel over a set of trajectories, chunked."""

    def __init__(self, study, n_total_periods: int, progress):
        from .kernels import sweep, tableaus

        self.sweep = sweep
        self.integ = study.integration
        self.tableau = tableaus.METHODS[self.integ.method]
        self.codes = np.array([sweep.RECORD_CODES[r] for r in study.record], np.int32)
        self.progress = progress
        self.n_total_periods = n_total_periods
        self.kernel_seconds = 0.0
        self.compile_seconds = 0.0
        self.compiled = False
        if self.integ.method == "rk4":
            self.kernel = sweep.fixed_step_kernel(self.tableau, LANES)
            self.table = sweep.forcing_table(self.integ.steps_per_period, self.tableau)
        else:
            self.kernel = sweep.adaptive_kernel(self.tableau)

    def chunk_periods(self, n: int) -> int:
        if self.integ.chunk_periods:
            return self.integ.chunk_periods
        work = max(n, 1) * self.integ.steps_per_period * (1 if self.integ.method == "rk4" else 3)
        return max(1, int(_STEPS_PER_LAUNCH / work))

    def run(self, state, params, out, period0: int, n_periods: int, transient: int, extra):
        """Integrate periods [period0, period0 + n_periods) of these trajectories."""
        poincare, stats, status, fail_time = out
        bound = self.integ.divergence_bound
        if self.integ.method == "rk4":
            args = (state, params, self.table)
        else:
            args = (state, params)
        tail = (transient, self.codes, poincare, stats, status, fail_time, bound)
        if self.integ.method != "rk4":
            step, steps = extra
            tail = tail + (step, steps, float(self.integ.steps_per_period),
                           self.integ.rtol, self.integ.atol, float(self.integ.max_steps))
        if not self.compiled:  # a zero-period launch compiles without doing work
            t0 = time.perf_counter()
            self.kernel(*args, period0, 0, *tail)
            self.compile_seconds = time.perf_counter() - t0
            self.compiled = True
        chunk = self.chunk_periods(state.shape[0])
        q = period0
        while q < period0 + n_periods:
            m = min(chunk, period0 + n_periods - q)
            t0 = time.perf_counter()
            self.kernel(*args, q, m, *tail)
            self.kernel_seconds += time.perf_counter() - t0
            q += m
            if self.progress is not None:
                self.progress.update(state.shape[0] * m)


def _pad(a: np.ndarray, n: int) -> np.ndarray:
    """Rows padded to n by repeating the last row (lanes must be full)."""
    if a.shape[0] == n:
        return np.ascontiguousarray(a)
    return np.ascontiguousarray(np.concatenate([a, np.repeat(a[-1:], n - a.shape[0], axis=0)]))


def integrate(study, grid: Grid | None = None, *, progress=None) -> Integration:
    """Integrate every trajectory of the study's grid; see module docs."""
    from .kernels import sweep

    if _state["arch"] is None:
        init(study.arch)
    grid = grid or Grid.from_study(study)
    integ = study.integration
    params = grid.parameters()
    n = params.shape[0]
    transient, record = integ.transient_periods, integ.record_periods
    periods = transient + record
    lanes = LANES if integ.method == "rk4" else 1

    runner = _Runner(study, periods, progress)
    t_start = time.perf_counter()
    try:
        if integ.mode == "continuation":
            outs = _continuation(study, grid, params, runner, lanes)
        else:
            npad = -(-n // lanes) * lanes
            state = _pad(initial_states(study, params), npad)
            p = _pad(params, npad)
            out = sweep.init_outputs(npad, len(study.record), record)
            extra = (np.zeros(npad), np.zeros(npad))
            runner.run(state, p, out, 0, periods, transient, extra)
            outs = [a[:n] for a in out] + [state[:n], extra[1][:n]]
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a Taichi/LLVM failure is a run failure, not a traceback
        raise RunError(f"kernel launch failed: {type(exc).__name__}: {exc}") from exc
    poincare, stats, status, fail_time, final, steps = outs
    if integ.method == "rk4":
        rk_steps = float(n) * periods * integ.steps_per_period
    else:
        rk_steps = float(steps.sum())
    bad = status != 0
    poincare[bad] = np.nan
    stats[bad] = np.nan
    return Integration(poincare, stats, status, fail_time, final, rk_steps,
                       runner.kernel_seconds, runner.compile_seconds,
                       {"wall_seconds": time.perf_counter() - t_start})


def _continuation(study, grid: Grid, params, runner: _Runner, lanes: int):
    """One launch family per omega step; every line advances together, each
    point starting from its predecessor's final state on the same line."""
    from .kernels import sweep

    integ = study.integration
    transient, record = integ.transient_periods, integ.record_periods
    order = grid.line_order()                    # (n_omega, n_lines)
    n, n_lines = params.shape[0], order.shape[1]
    npad = -(-n_lines // lanes) * lanes
    poincare, stats, status, fail_time = sweep.init_outputs(n, len(study.record), record)
    final = np.zeros((n, model.N_STATE))
    steps_all = np.zeros(n)
    state = _pad(initial_states(study, params[order[0]]), npad)
    step = np.zeros(npad)
    for row in order:
        p = _pad(params[row], npad)
        out = sweep.init_outputs(npad, len(study.record), record)
        steps = np.zeros(npad)
        runner.run(state, p, out, 0, transient + record, transient, (step, steps))
        poincare[row], stats[row], status[row], fail_time[row] = (a[:n_lines] for a in out)
        final[row] = state[:n_lines]
        steps_all[row] = steps[:n_lines]
        # a diverged point restarts its line from the initial state
        failed = out[2] != 0
        if failed.any():
            fresh = _pad(initial_states(study, p), npad)
            state[failed] = fresh[failed]
            step[failed] = 0.0
    return [poincare, stats, status, fail_time, final, steps_all]
