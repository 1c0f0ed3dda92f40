"""Running trajectories: :func:`integrate` runs every trajectory of a
:class:`~bevel_taichi.grid.Grid` (or any set of parameter rows, see
:func:`integrate_rows`) with the study's method, in chunks of periods between
kernel launches so a progress bar updates and Ctrl-C (KeyboardInterrupt)
stops between chunks; continuation runs launch once per omega step with all
lines in parallel. The kernels are compiled once per process, method and
variant, never per point.

With ``lyapunov`` on, the last ``align + record`` periods run the tangent
variant of the kernel: the tangent vector aligns with the most expanding
direction during ``align`` periods, then the log of its per-period growth is
summed over the recorded window, lle = sum / (record_periods T) (Benettin et
al. 1980). The window is cut into blocks of whole periods
(:func:`~bevel_taichi.layout.lyap_block_periods`) and the kernel copies the
running sum at each block's end, so the result also holds the log growth of
every block (``lyap_blocks``): the exponent's standard error comes from
them, the exponent itself is still the one running sum.
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from .. import model
from ..errors import RunError
from ..grid import Grid
from ..layout import RECORD_CODES, RawResult, init_outputs, lyap_block_periods
from . import backend
from .launch import Launcher

__all__ = ["FOLDED_ZEROS", "NEVER", "START_FIELDS", "Batch", "Integration", "Runner", "extend_rows", "finish_batch",
           "guarded", "initial_states", "integrate", "integrate_line", "integrate_rows", "pad_rows", "reporting",
           "run_continuation", "split_starts", "start_rows"]

#: Aim for kernel launches of about this many trajectory-steps, so progress
#: updates roughly every half second on 2 cores.
_STEPS_PER_LAUNCH = 1.0e7
#: Initial tangent vector (unit, every direction excited).
_TANGENT0 = np.full(model.N_STATE, 1.0 / np.sqrt(model.N_STATE))
NEVER = 2**30  # a period index no run reaches
#: (lyap_ends, lyap_marks) of a launch that marks no block ends.
NO_MARKS = (np.full(1, -1, np.int32), np.zeros((1, 1)))
#: Parameters whose value +0.0 the kernels take as a compile-time number
#: when a batch shares it (:meth:`Runner.constants`); every other shared
#: parameter is a run-time value. Empty: folding the default model's zeros
#: (f_a, phi, psi1, phi_a) changed the kernel time by 0-3 %, within the
#: noise, so no value is compiled in (benchmarks/NOTES.md, "Fixed
#: parameters as run-time values"; ``bench_engine.py --parameters``).
FOLDED_ZEROS: tuple = ()


def _positive_zero(x: float) -> bool:
    return x == 0.0 and not np.signbit(x)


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
    lanes: int = 1  # trajectories per lane group of the kernel that runs the batch
    blocks: np.ndarray | None = None  # (n, n_blocks) log growth per window block (Lyapunov runs)

    @classmethod
    def new(cls, params: np.ndarray, states: np.ndarray, n_record: int, record_periods: int,
            lanes: int = 1) -> "Batch":
        n = -(-params.shape[0] // lanes) * lanes
        out = init_outputs(n, n_record, record_periods)
        return cls(pad_rows(states, n), pad_rows(params, n), *out, np.tile(_TANGENT0, (n, 1)),
                   np.zeros(n), np.zeros(n), np.zeros(n), params.shape[0], lanes)


def pad_rows(a: np.ndarray, n: int) -> np.ndarray:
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
#: The progress bar a Runner made without one updates (:func:`reporting`).
_reporting_to = None


@contextmanager
def reporting(progress):
    """Inside this block every :class:`Runner` made without a progress bar of
    its own updates ``progress`` (a tqdm-like bar, or None): the analysis's
    batches (extension, refinement, Floquet, the extra starts) show their
    work like the sweep, however deep they create their runners."""
    global _reporting_to
    before, _reporting_to = _reporting_to, progress
    try:
        yield progress
    finally:
        _reporting_to = before


class Runner:
    """Launches one study's kernels (plain and tangent variants), chunked,
    timing kernel time and compile time separately."""

    def __init__(self, study, progress=None, switching: str | None = None, compiled_values: bool = False):
        """``switching`` overrides the study's ``integration.switching``
        (stepped or located) for a fixed-step method; an adaptive one keeps
        its own steps. ``compiled_values``: every shared parameter is a
        compile-time number (:meth:`constants`; a long sweep's choice,
        :func:`bevel_taichi.estimate.compiles_values`), the same bits as
        run-time values."""
        from ..kernels import lanes, sweep, tableaus

        self.integ = study.integration
        self.tableau = tableaus.METHODS[self.integ.method]
        self.codes = np.array([RECORD_CODES[r] for r in study.record], np.int32)
        self.n_record = len(study.record)
        self.progress = progress if progress is not None else _reporting_to
        self.kernel_seconds = 0.0
        self.compile_seconds = 0.0
        self.rk_steps = 0.0
        self._kernels: dict = {}   # (tangent, constants, shared names, lanes) -> compiled kernel
        self.fixed = not self.tableau.adaptive
        self.lanes = backend.lanes()
        self._compile = backend.compile_options()
        self._factory = sweep.kernel_family(self.tableau)
        self.located = self.fixed and (switching or self.integ.switching) == "located"
        if self.fixed:
            self.table = sweep.forcing_table(self.integ.steps_per_period, self.tableau)
        # parameters a batch may share: off the sweep axes (omega sets the
        # step and the table, so it always stays a per-trajectory value)
        self._mode = os.environ.get("BEVEL_TAICHI_CONSTANTS", "all" if compiled_values else "")
        self._scalars = lanes.BATCH_SCALARS
        self._fixed_values = ({} if self._mode == "0" else
                              {name: float(v) for name, v in study.base_parameters.items()
                               if name not in study.axes and name != "omega"})

    def shared(self, b: Batch) -> tuple:
        """Names of the parameters that the study fixes and that all of batch
        ``b``'s rows have at one value: the kernel for ``b`` reads each once
        per lane group as a scalar instead of a lane vector per trajectory
        (fewer live per-trajectory values, fewer register spills, the
        coefficients derived from them computed once per lane group). Rows
        that differ (calibration's free parameters, a test's overrides) keep
        the parameter per trajectory. The kernel depends on these names only,
        so an edited value reuses the compiled kernel."""
        rows = b.params[:b.rows]
        every = self._mode == "all"
        return tuple(name for name in self._fixed_values
                     if (every or name in self._scalars)
                     and (rows[:, model.PARAM_INDEX[name]] == rows[0, model.PARAM_INDEX[name]]).all())

    def constants(self, b: Batch, shared: tuple | None = None) -> tuple:
        """(name, value) of the shared parameters (:meth:`shared`, or
        ``shared`` when given) that the kernel for ``b`` takes as
        compile-time numbers: those of :data:`FOLDED_ZEROS` at +0.0, which
        remove terms from the right-hand side; with
        ``BEVEL_TAICHI_CONSTANTS=all`` or ``compiled_values``, every shared
        parameter at its value (a kernel per set of values). The results are
        the same bits either way (IEEE arithmetic: constant folding rounds as
        the run-time operation does)."""
        values = b.params[0]
        every = self._mode == "all"
        return tuple((name, float(values[model.PARAM_INDEX[name]]))
                     for name in (self.shared(b) if shared is None else shared)
                     if every or (name in FOLDED_ZEROS
                                  and _positive_zero(values[model.PARAM_INDEX[name]])))

    def structure(self, b: Batch) -> tuple:
        """(shared run-time names, compile-time constants) of the kernel for
        ``b``: the key of the kernel cache."""
        shared = self.shared(b)
        constants = self.constants(b, shared)
        folded = {name for name, _ in constants}
        return tuple(n for n in shared if n not in folded), constants

    def batch(self, params: np.ndarray, states: np.ndarray) -> Batch:
        return Batch.new(params, states, self.n_record, self.integ.record_periods, self.lanes)

    def _chunk(self, n: int) -> int:
        if self.integ.periods_per_launch:
            return self.integ.periods_per_launch
        work = max(n, 1) * self.integ.steps_per_period * (1 if self.fixed else 3)
        return max(1, int(_STEPS_PER_LAUNCH / work))

    def _launch(self, kernel, b: Batch, period0: int, n_periods: int, transient: int,
                lyap_from: int, renormalize: bool, marks: tuple = NO_MARKS):
        integ = self.integ
        head = (b.state, b.params) + ((self.table,) if self.fixed else ())
        tail = (transient, self.codes, b.poincare, b.stats, b.status, b.fail_time,
                integ.divergence_bound, b.tangent, b.lyap, lyap_from, int(renormalize), *marks)
        if not self.fixed:
            tail += (b.step, b.steps, float(integ.steps_per_period), integ.rtol, integ.atol,
                     float(integ.max_steps))
        kernel(*head, period0, n_periods, *tail)

    def advance(self, b: Batch, period0: int, n_periods: int, transient: int, *,
                tangent: bool = False, lyap_from: int = NEVER, renormalize: bool = True,
                marks: tuple = NO_MARKS) -> None:
        """Integrate periods [period0, period0 + n_periods) of batch ``b``;
        ``marks``: (lyap_ends, lyap_marks) for the tangent kernel, the
        running Lyapunov sum copied at the end of each period
        ``lyap_ends[j] - 1`` into column j."""
        if n_periods <= 0:
            return
        shared, constants = self.structure(b)
        key = (tangent, constants, shared, b.lanes)
        kernel = self._kernels.get(key)
        if kernel is None:  # a zero-period launch compiles without doing work
            options = {"located": True} if self.located else {}
            kernel = Launcher(self._factory(self.tableau, b.lanes, tangent, constants, shared, **options))
            t0 = time.perf_counter()
            with backend.compile_options_set(self._compile):
                self._launch(kernel, b, period0, 0, transient, lyap_from, renormalize)
            self.compile_seconds += time.perf_counter() - t0
            self._kernels[key] = kernel
        chunk = self._chunk(b.state.shape[0])
        steps_before = b.steps[:b.rows].sum()
        q = period0
        while q < period0 + n_periods:
            m = min(chunk, period0 + n_periods - q)
            t0 = time.perf_counter()
            self._launch(kernel, b, q, m, transient, lyap_from, renormalize, marks)
            self.kernel_seconds += time.perf_counter() - t0
            q += m
            if self.progress is not None:
                self.progress.update(b.rows * m)
        if self.fixed:
            self.rk_steps += float(b.rows) * n_periods * self.integ.steps_per_period
        else:
            self.rk_steps += float(b.steps[:b.rows].sum() - steps_before)

    def run_window(self, b: Batch, *, lyapunov: bool, align: int | None = None,
                   transient: int | None = None, windows: int = 1) -> None:
        """Transient (the study's, or ``transient`` periods) plus ``windows``
        windows of ``record_periods`` for batch ``b``, the samples and
        statistics of the last one recorded; with ``lyapunov``, the tangent
        variant for the last ``align + windows * record`` periods (align at
        most the transient), the log growth summed over all the windows in
        :data:`LYAP_BLOCKS` blocks of ``windows`` times the one-window
        sizes (``b.blocks``)."""
        record = self.integ.record_periods
        transient = self.integ.transient_periods if transient is None else transient
        span = windows * record
        recorded = transient + span - record     # the last window is recorded
        if not lyapunov:
            self.advance(b, 0, transient + span, recorded)
            return
        align = min(transient, record if align is None else align)
        start = transient - align
        self.advance(b, 0, start, recorded)
        sizes = windows * lyap_block_periods(record)
        ends = (transient + np.cumsum(sizes)).astype(np.int32)
        marks = (ends, np.zeros((b.state.shape[0], len(sizes))))
        before = b.lyap.copy()
        if self.fixed:
            self.advance(b, start, align + span, recorded, tangent=True, lyap_from=transient, marks=marks)
        else:
            # The adaptive kernel starts its step size and first stage afresh
            # at each launch: the blocks stay launches of their own.
            self.advance(b, start, align, recorded, tangent=True, lyap_from=transient)
            for q0, m in zip(ends - sizes, sizes):
                self.advance(b, int(q0), int(m), recorded, tangent=True, lyap_from=transient, marks=marks)
        b.blocks = np.diff(np.concatenate([before[:, None], marks[1]], axis=1), axis=1)


@dataclass
class Integration(RawResult):
    """Raw outputs of one run, flat over trajectories (grid order), with
    the work done and the time it took."""

    rk_steps: float = 0.0
    seconds: float = 0.0        # kernel time
    compile_seconds: float = 0.0
    timings: dict = field(default_factory=dict)
    #: Multi-start runs: the raw fields of starts 1..S-1 as ``start_<field>``,
    #: each ``(n, S - 1, ...)``; empty for one start.
    starts: dict = field(default_factory=dict)


#: Raw fields a multi-start run keeps per extra start.
START_FIELDS = ("poincare", "stats", "status", "fail_time", "final_state", "lle", "lyap_blocks")


def start_rows(study, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, states) of a multi-start run over ``params``: each row
    repeated ``analysis.starts`` times (point-major: row i's start s is
    i S + s), start 0 from the study's initial state, the others from the
    static state plus the seeded offsets (:mod:`bevel_taichi.starts`)."""
    from ..starts import start_offsets, start_states

    n_starts = study.analysis.starts
    states = start_states(params, initial_states(study, params), start_offsets(study))
    return np.repeat(params, n_starts, axis=0), states.reshape(-1, model.N_STATE)


def split_starts(out: dict, n_starts: int) -> tuple[dict, dict]:
    """Rows of a multi-start integration (point-major) -> (start 0's fields,
    ``start_<field>`` of starts 1..S-1 shaped (n, S - 1, ...))."""
    first, rest = {}, {}
    for name, values in out.items():
        if values is None:
            first[name] = None
            if name in START_FIELDS:
                rest[f"start_{name}"] = None
            continue
        per = values.reshape((-1, n_starts) + values.shape[1:])
        first[name] = np.ascontiguousarray(per[:, 0])
        if name in START_FIELDS:
            rest[f"start_{name}"] = np.ascontiguousarray(per[:, 1:])
    return first, rest


def finish_batch(b: Batch, n: int, record_periods: int, lyapunov: bool):
    """Trim padding, compute lle, mask failed trajectories."""
    lle = None
    if lyapunov:
        period = 2 * np.pi / b.params[:n, model.PARAM_INDEX["omega"]]
        lle = b.lyap[:n] / (record_periods * period)
    blocks = b.blocks[:n].copy() if lyapunov and b.blocks is not None else None
    out = dict(poincare=b.poincare[:n], stats=b.stats[:n], status=b.status[:n],
               fail_time=b.fail_time[:n], final_state=b.state[:n], lle=lle, lyap_blocks=blocks)
    bad = out["status"] != 0
    out["poincare"][bad] = np.nan
    out["stats"][bad] = np.nan
    if lle is not None:
        lle[bad] = np.nan
    if blocks is not None:
        blocks[bad] = np.nan
    return out


def guarded(fn, *args, **kwargs):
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
    refinement. Returns the :class:`Integration` fields as a dict, with the
    final (aligned) tangent vectors of a Lyapunov run, so that an extension
    continues them."""
    backend.ensure(study.arch)
    runner = runner or Runner(study)
    states = initial_states(study, params) if states is None else states
    b = runner.batch(params, states)
    guarded(runner.run_window, b, lyapunov=lyapunov)
    out = finish_batch(b, params.shape[0], study.integration.record_periods, lyapunov)
    out["final_tangent"] = b.tangent[:params.shape[0]].copy() if lyapunov else None
    return out


def extend_rows(study, params: np.ndarray, states: np.ndarray, tangents: np.ndarray | None = None, *,
                lyapunov: bool = False, runner: Runner | None = None, windows: int = 1) -> dict:
    """``windows`` more windows of ``record_periods`` of rows that stopped
    at ``states``, a whole number of forcing periods from t = 0 (the forcing
    is periodic, so the windows are counted from the states' time); the
    samples and statistics are the last window's. With ``lyapunov`` the
    tangent vectors continue from ``tangents`` (their alignment carries
    over); without them, one window of ``record_periods`` aligns them first,
    integrated before the windows. Returns :func:`integrate_rows`' dict
    (``lle`` and ``lyap_blocks`` over all the windows), ``fail_time`` from
    the states' time, plus ``tangent`` (the final tangent vectors, with
    lyapunov), ``block_periods`` (periods per block) and ``periods``
    (periods integrated per row)."""
    backend.ensure(study.arch)
    runner = runner or Runner(study)
    record = study.integration.record_periods
    b = runner.batch(params, states)
    align = 0
    if lyapunov and tangents is not None:
        b.tangent = pad_rows(tangents, b.state.shape[0])
    elif lyapunov:
        align = record
    guarded(runner.run_window, b, lyapunov=lyapunov, align=align, transient=align, windows=windows)
    out = finish_batch(b, params.shape[0], windows * record, lyapunov)
    out["tangent"] = b.tangent[:params.shape[0]].copy() if lyapunov else None
    out["block_periods"] = windows * lyap_block_periods(record)
    out["periods"] = align + windows * record
    return out


def integrate(study, grid: Grid | None = None, *, progress=None, lyapunov: bool = False,
              slots: tuple[int, int] | None = None, compiled_values: bool = False) -> Integration:
    """Integrate the trajectories of the study's grid (all of them, or the
    slot range ``slots`` of :meth:`Grid.slot_order`: one chunk of a chunked
    run); arrays come back in slot order. ``compiled_values``: the fixed
    values compiled into the kernels (:class:`Runner`). See module docs."""
    backend.ensure(study.arch)
    grid = grid or Grid.from_study(study)
    params = grid.parameters()
    a, b = slots or (0, grid.size)
    runner = Runner(study, progress, compiled_values=compiled_values)
    t0 = time.perf_counter()
    extra = {}
    if study.integration.mode == "continuation":
        n_omega = grid.line_order().shape[0]
        order = grid.line_order()[:, a // n_omega: b // n_omega]
        out = guarded(run_continuation, study, params, order, runner, lyapunov)
    elif study.analysis.starts > 1:   # every start of the chunk's points in the same batch
        rows, states = start_rows(study, params[a:b])
        out, extra = split_starts(integrate_rows(study, rows, states, lyapunov=lyapunov, runner=runner),
                                  study.analysis.starts)
    else:
        out = integrate_rows(study, params[a:b], lyapunov=lyapunov, runner=runner)
    return Integration(**out, rk_steps=runner.rk_steps, seconds=runner.kernel_seconds,
                       compile_seconds=runner.compile_seconds,
                       timings={"wall_seconds": time.perf_counter() - t0}, starts=extra)


def integrate_line(study, params: np.ndarray, *, lyapunov: bool = False, runner: Runner | None = None) -> dict:
    """Integrate parameter rows ``params`` as one continuation line, in
    their order: each row for the study's transient and recorded window from
    the previous row's final state, the first from the study's initial
    state, a failed row's successor from the initial state again. The very
    launches a continuation sweep makes for one of its lines (so a point
    started from the last row's final state is the sweep's next point);
    returns the arrays :func:`integrate_rows` does, one per row."""
    backend.ensure(study.arch)
    runner = runner or Runner(study)
    order = np.arange(params.shape[0])[:, None]
    return guarded(run_continuation, study, params, order, runner, lyapunov)


def run_continuation(study, params, order: np.ndarray, runner: Runner, lyapunov: bool) -> dict:
    """One launch family per omega step; every line (a column of ``order``)
    advances together, each point starting from its predecessor's final state
    on the same line. A point that fails restarts its line from the initial
    state. Arrays come back line after line (slot order)."""
    record = study.integration.record_periods
    n_omega, n_lines = order.shape
    poincare, stats, status, fail_time = init_outputs(n_omega * n_lines, len(study.record), record)
    final = np.zeros((n_omega * n_lines, model.N_STATE))
    lle = np.full(n_omega * n_lines, np.nan) if lyapunov else None
    blocks = (np.full((n_omega * n_lines, len(lyap_block_periods(record))), np.nan)
              if lyapunov else None)
    state = initial_states(study, params[order[0]])
    slot = np.arange(n_lines) * n_omega                     # slot of line j's k-th point: j n_omega + k
    for k, row in enumerate(order):
        b = runner.batch(params[row], state)
        runner.run_window(b, lyapunov=lyapunov)
        out = finish_batch(b, n_lines, record, lyapunov)
        at = slot + k
        poincare[at], stats[at], status[at], fail_time[at] = (
            out["poincare"], out["stats"], out["status"], out["fail_time"])
        final[at] = out["final_state"]
        if lyapunov:
            lle[at] = out["lle"]
            blocks[at] = out["lyap_blocks"]
        state = out["final_state"].copy()
        failed = out["status"] != 0
        if failed.any():
            state[failed] = initial_states(study, params[row][failed])
    return dict(poincare=poincare, stats=stats, status=status, fail_time=fail_time,
                final_state=final, lle=lle, lyap_blocks=blocks)


