"""Tasks that each integrate at their own pace, their integrations packed
into shared launches.

The refinement narrows every bracket on its own: a bisection round needs
only that bracket's points. Run as one batch per round, all brackets wait
for the round's slowest point, often one undecided point extended for
thousands of periods in a lane group of its own. :class:`Concurrent` runs
each bracket's refinement as a task of its own instead. A task is plain
sequential code (:func:`~bevel_taichi.analysis.bifurcations.refine` of one
bracket, with the measurement's classification inside it) that asks for
trajectories through :meth:`Concurrent.integrate_rows` and
:meth:`Concurrent.extend_rows`; there it waits while every launch advances
all tasks' pending integrations together (:class:`~bevel_taichi.engine.packed.Packed`),
and resumes once its own are done. A bracket whose points were decided
goes on to its next round while another's undecided point is still being
extended, in the same lane groups.

Tasks run in threads of their own, but only one at a time, handed control
in turn (a task runs until it waits on an integration or ends), and every
kernel launch is made by the calling thread: the tasks interleave in an
order fixed by their own results, never by timing. Each row's arithmetic
is its own run's (:mod:`bevel_taichi.engine.packed`), so every task
computes what it would alone.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Sequence

import numpy as np

from .. import engine
from ..engine.packed import Packed

__all__ = ["Concurrent"]


class _Stopped(Exception):
    """Raised in a waiting task when it is cancelled or the calling thread gives up."""


class _Task:
    """One task's thread and the semaphores that hand control to and fro."""

    def __init__(self, owner: "Concurrent", fn: Callable, spawned: bool):
        self.owner, self.fn, self.spawned = owner, fn, spawned
        self.go = threading.Semaphore(0)
        self.result = self.error = None
        self.ended = self.cancelled = False
        self.waiters: list[_Task] = []
        self.thread = threading.Thread(target=self._main, daemon=True)

    def _main(self) -> None:
        self.go.acquire()
        try:
            if not (self.owner.stopped or self.cancelled):
                self.result = self.fn()
        except _Stopped:
            pass
        except BaseException as exc:        # handed to the calling thread, which raises it
            self.error = exc
        finally:
            self.ended = True
            self.owner.back.release()

    def resume(self) -> None:
        """Let the task run until it waits (on an integration or a task) or ends."""
        if self.ended:
            return
        if self.thread.ident is None and self.cancelled:
            self.ended = True
            return
        self.owner.current = self
        if self.thread.ident is None:
            self.thread.start()
        self.go.release()
        self.owner.back.acquire()


class Concurrent:
    """Runs tasks whose integrations share launches (module docs), with
    :class:`~bevel_taichi.engine.packed.Packed` for ``study``; ``rows``: the
    parameter rows the tasks integrate at other omegas (their lines' rows),
    which fix the kernel's shared parameters. A task may start others
    (:meth:`spawn`), wait for one (:meth:`join`) or cancel one (:meth:`cancel`)."""

    def __init__(self, study, rows: np.ndarray):
        self.study = study
        self.packed = Packed(study, rows)
        self.back = threading.Semaphore(0)
        self.current: _Task | None = None
        self.stopped = False
        self._tasks: list[_Task] = []
        self._ready: deque[_Task] = deque()

    def run(self, tasks: Sequence[Callable]) -> list:
        """Every task's return value, in the order of ``tasks``; the first
        error a task raised is raised here."""
        mine = [self._add(fn, spawned=False) for fn in tasks]
        try:
            while self._ready or self.packed.pending:
                while self._ready:
                    task = self._ready.popleft()
                    task.resume()
                    if task.error is not None:
                        raise task.error
                    if task.ended:
                        self._ready.extend(task.waiters)
                if self.packed.pending:
                    self._ready.extend(run.tag for run in self.packed.step())
        finally:
            self.stopped = True
            for task in self._tasks:        # a task still waiting ends with _Stopped
                if task.thread.ident is not None and not task.ended:
                    task.resume()
        return [task.result for task in mine]

    def live(self) -> int:
        """Tasks given to :meth:`run` that have not ended."""
        return sum(not (t.spawned or t.ended) for t in self._tasks)

    def spawn(self, fn: Callable) -> _Task:
        """Start ``fn`` as a task of its own (it runs once the caller waits)."""
        return self._add(fn, spawned=True)

    def join(self, task: _Task):
        """Wait for ``task`` to end; its return value."""
        if not task.ended:
            me = self.current
            task.waiters.append(me)
            self._pause(me)
        if task.error is not None:
            raise task.error
        return task.result

    def cancel(self, task: _Task) -> None:
        """Drop ``task``'s integrations and end it (with _Stopped where it waits)."""
        if task.ended or task.cancelled:
            return
        task.cancelled = True
        self.packed.runs = [r for r in self.packed.runs if r.tag is not task]
        self._ready.append(task)

    def _add(self, fn: Callable, spawned: bool) -> _Task:
        task = _Task(self, fn, spawned)
        self._tasks.append(task)
        self._ready.append(task)
        return task

    def _pause(self, task: _Task) -> None:
        """Hand control back until the run loop resumes ``task``."""
        self.back.release()
        task.go.acquire()
        self.current = task
        if self.stopped or task.cancelled:
            raise _Stopped

    def _wait(self, params: np.ndarray, states: np.ndarray, **how) -> dict:
        """Queue a run for the task now running and wait until it is done."""
        task = self.current
        run = self.packed.submit(params, states, tag=task, **how)
        if run.result is None:
            self._pause(task)
        return run.result

    def integrate_rows(self, study, params: np.ndarray, states: np.ndarray | None = None, *,
                       lyapunov: bool = False) -> dict:
        """:func:`bevel_taichi.engine.integrate_rows`, packed."""
        integ = study.integration
        states = engine.initial_states(study, params) if states is None else states
        out = self._wait(params, states, lyapunov=lyapunov, transient=integ.transient_periods,
                         align=integ.record_periods)
        out["final_tangent"] = out.pop("tangent")
        del out["block_periods"], out["periods"]
        return out

    def extend_rows(self, study, params: np.ndarray, states: np.ndarray, tangents: np.ndarray | None = None, *,
                    lyapunov: bool = False, windows: int = 1) -> dict:
        """:func:`bevel_taichi.engine.extend_rows`, packed."""
        align = study.integration.record_periods if lyapunov and tangents is None else 0
        return self._wait(params, states, lyapunov=lyapunov, transient=align, align=align, windows=windows,
                          tangents=tangents if lyapunov else None)
