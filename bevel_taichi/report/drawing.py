"""Drawing a report's figures on two cores: the trajectory figures in a
second process while this one draws the rest.

A report's figures are independent of each other and drawing them is pure
Python (matplotlib), so one process draws them one after the other on one
core. On a machine with a second core, :func:`pool` forks one worker that
inherits every loaded module (no imports to pay) and draws the figures
handed to it (:func:`drawn`: PNG, SVG and the number links, the same bytes
wherever it runs); figures it has not started when this process is done
with its own are taken back and drawn here. Without ``fork`` (not Linux),
with one core, with no core idle (load average), or for fewer than two
figures to hand over, there is no worker and every figure is drawn here.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from . import figures

__all__ = ["Pending", "drawn", "pool"]


def drawn(draw, args: tuple) -> tuple[bytes, bytes, list[dict]]:
    """(PNG bytes, SVG bytes, number links) of the figure ``draw(*args)``."""
    fig = draw(*args)
    png = figures.png(fig)
    links = figures.mark_links(fig)     # on the PNG's canvas, as FigureSet.add takes them
    return png, figures.svg(fig), links


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _idle_cores() -> float:
    """Cores the last minute's load average leaves idle (this process's own
    work counted busy)."""
    try:
        return _cores() - os.getloadavg()[0]
    except OSError:
        return _cores() - 1.0


@contextlib.contextmanager
def pool(n_figures: int):
    """A one-worker process pool for ``n_figures`` figures to hand over, or
    None where a second process would not help (see the module docs): a
    worker on a busy machine finds no idle core and only adds the CPU of its
    own caches (10-25 % of the figures' time)."""
    usable = sys.platform == "linux" and "fork" in multiprocessing.get_all_start_methods()
    if n_figures < 2 or _cores() < 2 or _idle_cores() < 0.5 or not usable:
        yield None
        return
    executor = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("fork"))
    try:
        yield executor
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


class Pending:
    """A figure handed to the worker: its draw and the future of its
    :func:`drawn` result."""

    def __init__(self, executor: ProcessPoolExecutor | None, draw, args: tuple):
        self.draw, self.args = draw, args
        self.future: Future | None = None
        if executor is not None:
            try:
                self.future = executor.submit(drawn, draw, args)
            except (BrokenProcessPool, RuntimeError, OSError):
                self.future = None

    def take_back(self) -> bool:
        """Whether the worker has not started it (it is then drawn here)."""
        return self.future is None or self.future.cancel()

    def result(self) -> tuple[bytes, bytes, list[dict]]:
        """:func:`drawn`'s result: the worker's, or drawn here where it was
        taken back or the worker died."""
        if self.future is not None and not self.future.cancelled():
            try:
                return self.future.result()
            except BrokenProcessPool:
                pass
        return drawn(self.draw, self.args)
