"""Runs of rows at different stages of their integration, advanced in
shared launches.

A *run* is what :func:`~.runner.integrate_rows` (a transient from the start
state, then one window) or :func:`~.runner.extend_rows` (more windows from
a saved state and tangent) would integrate for a set of rows. :class:`Packed`
holds many runs at once and every :meth:`Packed.step` launches the next
periods of all of them together: the rows whose current segment runs the
plain kernel in one batch, those in a tangent segment in another, whatever
run each belongs to and however far it has come. A refinement's new points
(transient, window) and the extensions of earlier points (windows only)
then fill the same lane groups instead of running one after the other with
most lanes idle.

Each row's arithmetic is that of its run done alone: the 8-lane kernels
give a row the same bits whoever shares its lane group (the lanes are
independent SIMD lanes), a launch boundary only splits a period loop whose
state, tangent, statistics and exponent sum are carried exactly, and every
launch starts at period 0 (the kernels use the period index only for the
recorded sample's slot, the failure time and the exponent's start; this
module puts each back at the row's own period). So a row's result is bit
for bit the one its run alone gives, independent of what else is packed
(tests/measure/test_packed_launches.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import model
from ..layout import STATS_START, lyap_block_periods
from . import backend
from .runner import NEVER, Batch, Runner, finish_batch, guarded

__all__ = ["Packed", "Run", "Segment", "plan"]

_OMEGA = model.PARAM_INDEX["omega"]


@dataclass(frozen=True)
class Segment:
    """Periods of a run that one kernel variant integrates without an event
    inside: ``tangent`` (the tangent variant), ``record`` (inside the
    recorded window, which starts at a segment with ``window_start``),
    ``tangent_start`` (the tangent vector is set before it), ``first_block``
    (the exponent sum starts at zero before it) and ``block_end`` (the log
    growth since the previous block end is one block after it)."""

    periods: int
    tangent: bool = False
    record: bool = False
    window_start: bool = False
    tangent_start: bool = False
    first_block: bool = False
    block_end: bool = False


def plan(record: int, *, lyapunov: bool, transient: int, align: int, windows: int) -> list[Segment]:
    """The segments :meth:`.runner.Runner.run_window` integrates: ``transient``
    periods (the last ``align`` of them in the tangent variant, with
    ``lyapunov``), then ``windows`` windows of ``record`` periods, the last
    one recorded; with ``lyapunov`` the windows run in the blocks of
    ``windows`` times :func:`~bevel_taichi.layout.lyap_block_periods`."""
    last = transient + (windows - 1) * record          # the recorded window's first period
    if not lyapunov:
        return [s for s in (Segment(last), Segment(record, record=True, window_start=True)) if s.periods]
    align = min(transient, align)
    out = [Segment(transient - align)] if transient > align else []
    if align:
        out.append(Segment(align, tangent=True, tangent_start=True))
    q = transient
    for i, size in enumerate(windows * lyap_block_periods(record)):
        first = dict(first_block=i == 0, tangent_start=i == 0 and not align)
        end = q + int(size)
        if q < last < end:                              # the recorded window starts inside this block
            out.append(Segment(last - q, tangent=True, **first))
            out.append(Segment(end - last, tangent=True, record=True, window_start=True, block_end=True))
        else:
            out.append(Segment(int(size), tangent=True, record=q >= last, window_start=q == last,
                               block_end=True, **first))
        q = end
    return out


class Run:
    """One run's rows and where they are: the rows' arrays (state, tangent,
    window outputs, exponent sum and blocks), its segments and how many
    periods of the current one are done. ``result`` is set once it is
    finished (:meth:`Packed.step`)."""

    def __init__(self, b: Batch, segments: list[Segment], windows: int, lyapunov: bool, tangents, tag):
        self.b, self.segments, self.windows, self.lyapunov = b, segments, windows, lyapunov
        self.tangents = tangents            # set at the first tangent segment
        self.tag = tag
        self.segment, self.done, self.elapsed, self.window_at = 0, 0, 0, 0
        self.mark = np.zeros(b.rows)        # exponent sum at the last block end
        self.blocks: list[np.ndarray] = []
        self.result: dict | None = None

    @property
    def current(self) -> Segment:
        return self.segments[self.segment]

    def remaining(self) -> int:
        return self.current.periods - self.done


class Packed:
    """Runs advanced together (module docs). ``rows`` fixes the parameters
    the kernels read once per lane group (:meth:`.runner.Runner.shared`: those
    all of ``rows`` have at one value), so that which runs share a launch
    does not change the kernel."""

    def __init__(self, study, rows: np.ndarray, runner: Runner | None = None):
        backend.ensure(study.arch)
        self.study, self.record = study, study.integration.record_periods
        self.runner = runner or Runner(study)
        probe = self.runner.batch(rows, np.zeros((len(rows), model.N_STATE)))
        self.structure = self.runner.structure(probe)
        #: Whether plain segments may run in the tangent kernel: its state
        #: is the plain kernel's bit for bit with fixed stepped steps (not with
        #: located steps, whose tangent variant splits steps differently).
        self.fill = self.runner.fixed and not self.runner.located
        self.runs: list[Run] = []

    def submit(self, params: np.ndarray, states: np.ndarray, *, lyapunov: bool, transient: int, align: int,
               windows: int = 1, tangents: np.ndarray | None = None, tag=None) -> Run:
        """Queue a run of ``params`` from ``states`` (``plan``'s arguments)."""
        b = Batch.new(params, states, self.runner.n_record, self.record)     # one lane: no padding
        start = b.tangent.copy() if tangents is None else np.array(tangents, dtype=np.float64)
        run = Run(b, plan(self.record, lyapunov=lyapunov, transient=transient, align=align, windows=windows),
                  windows, lyapunov, start, tag)
        self.runs.append(run)
        if not run.segments:
            self._finish(run)
        return run

    @property
    def pending(self) -> bool:
        return any(r.result is None for r in self.runs)

    def step(self) -> list[Run]:
        """One launch of the plain kernel and one of the tangent kernel, each
        over every unfinished run whose current segment uses it, for the
        periods the nearest segment end among them allows; where the tangent
        kernel integrates the state as the plain one does (:attr:`fill`),
        plain runs take the tangent batch's idle lanes first. Returns the
        runs this finished, in the order they were submitted."""
        active = [r for r in self.runs if r.result is None]
        tangent = [r for r in active if r.current.tangent]
        plain = [r for r in active if not r.current.tangent]
        if tangent and self.fill:
            spare = -sum(r.b.rows for r in tangent) % self.runner.lanes
            for r in list(plain):
                if r.b.rows <= spare:
                    tangent.append(r)
                    plain.remove(r)
                    spare -= r.b.rows
        for runs, variant in ((plain, False), (tangent, True)):
            if runs:
                guarded(self._launch, runs, variant, min(r.remaining() for r in runs))
        finished = [r for r in active if r.result is not None]
        self.runs = [r for r in self.runs if r.result is None]
        return finished

    def _launch(self, runs: list[Run], tangent: bool, m: int) -> None:
        """``m`` periods of ``runs``' rows in one batch, from period 0."""
        for r in runs:
            self._enter(r)
        sizes = [r.b.rows for r in runs]
        b = self.runner.batch(np.concatenate([r.b.params for r in runs]), np.concatenate([r.b.state for r in runs]))
        at = np.concatenate([[0], np.cumsum(sizes)])
        for name in ("stats", "status", "tangent", "lyap", "step", "steps"):
            getattr(b, name)[:at[-1]] = np.concatenate([getattr(r.b, name) for r in runs])
        recording = any(r.current.record for r in runs)
        self.runner.advance(b, 0, m, 0 if recording else NEVER, tangent=tangent, lyap_from=0,
                            structure=self.structure)
        for k, r in enumerate(runs):
            self._leave(r, b, slice(at[k], at[k + 1]), m)

    def _enter(self, r: Run) -> None:
        """What the row arrays need before the current segment's first launch."""
        if r.done:
            return
        seg, b = r.current, r.b
        if seg.tangent_start:
            b.tangent = r.tangents.copy()
        if seg.first_block:
            b.lyap[:] = 0.0
            r.mark = np.zeros(b.rows)
        if seg.window_start:
            b.stats[:] = STATS_START
            r.window_at = r.elapsed

    def _leave(self, r: Run, b: Batch, rows: slice, m: int) -> None:
        """Take the run's rows back from launch batch ``b`` after ``m`` periods."""
        seg, mine = r.current, r.b
        failed = (mine.status == 0) & (b.status[rows] != 0)
        if failed.any():      # the kernel's (q + 1) T from period 0, put back at the row's own period
            period = 2 * np.pi / mine.params[failed, _OMEGA]
            q1 = np.rint(b.fail_time[rows][failed] / period)
            mine.fail_time[failed] = (r.elapsed + q1) * period
        for name in ("state", "status", "tangent", "lyap", "step", "steps"):
            setattr(mine, name, getattr(b, name)[rows].copy())
        if seg.record:
            mine.stats = b.stats[rows].copy()
            off = r.elapsed - r.window_at
            mine.poincare[:, :, off:off + m] = b.poincare[rows, :, :m]
        r.done += m
        r.elapsed += m
        if r.done < seg.periods:
            return
        if seg.block_end:
            r.blocks.append(mine.lyap - r.mark)
            r.mark = mine.lyap.copy()
        r.segment, r.done = r.segment + 1, 0
        if r.segment == len(r.segments):
            self._finish(r)

    def _finish(self, r: Run) -> None:
        """The run's dict, as :func:`.runner.extend_rows` gives it."""
        b = r.b
        b.blocks = np.stack(r.blocks, axis=1) if r.blocks else None
        out = finish_batch(b, b.rows, r.windows * self.record, r.lyapunov)
        out["tangent"] = b.tangent.copy() if r.lyapunov else None
        out["block_periods"] = r.windows * lyap_block_periods(self.record)
        out["periods"] = r.elapsed
        r.result = out
