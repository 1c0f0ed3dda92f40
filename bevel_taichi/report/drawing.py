"""Drawing a report's figures on two cores: a helper process draws a share
of them while this one draws the rest.

A report's figures are independent pure-Python matplotlib draws, so one
process draws them one after the other on one core. ``bevel-taichi run``
forks a :class:`Helper` (:func:`start`) before Taichi starts, so the helper
inherits no Taichi threads; while the run integrates (a continuation sweep
keeps one core busy), the helper imports the report's modules and draws a
small figure once (matplotlib's fonts and text caches) on the other core,
then waits. When the run renders its report, the helper reads the same
stored results and draws the figures :func:`handed` names
(:func:`.render.draw_share`); this process draws the others and then takes
the helper's bytes (:meth:`.render.FigureSet.finish`). A figure is the same
bytes in either process: the same code, fonts and style draw it.

The wait is bounded: a helper that has not answered :data:`WAIT_SECONDS`
after this process finished its own share is killed, and the figures it
held are drawn here, as they are when it died or failed. There is no
helper without ``os.fork``, with one core, where the load average
leaves less than :data:`IDLE_CORES` idle (on a busy machine a helper finds
no core and only adds the CPU of its own imports), or with
``BEVEL_TAICHI_REPORT_HELPER=0``; then every figure is drawn here.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import time
import warnings
from pathlib import Path

__all__ = ["IDLE_CORES", "WAIT_SECONDS", "Helper", "handed", "start"]

#: Seconds a helper may take, after this process has drawn its own share,
#: before its figures are drawn here instead.
WAIT_SECONDS = 20.0
#: Idle cores (cores less the last minute's load average) a helper needs.
IDLE_CORES = 0.5


def handed(number: int) -> bool:
    """Whether the helper draws figure ``number`` (counted in the order the
    render adds the figures it may hand over): two of every three, the
    third drawn here. The helper is asked before this process imports the
    report's modules (:func:`bevel_taichi.workflows.studies.render_report`),
    and this process also fills the page and writes it, so the helper takes
    the larger share (benchmarks/NOTES.md, section 52)."""
    return number % 3 != 2


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _idle_cores() -> float:
    try:
        return _cores() - os.getloadavg()[0]
    except OSError:
        return _cores() - 1.0


def start(always: bool = False) -> "Helper | None":
    """A forked helper, or None where one would not help (module docs);
    ``always`` skips the test of cores and load (for tests)."""
    if not hasattr(os, "fork") or os.environ.get("BEVEL_TAICHI_REPORT_HELPER") == "0":
        return None
    if not always and (_cores() < 2 or _idle_cores() < IDLE_CORES):
        return None
    jobs_r, jobs_w = os.pipe()
    answers_r, answers_w = os.pipe()
    with warnings.catch_warnings():
        # Python 3.12+ warns of a fork beside other threads (here numpy's
        # BLAS and allocator threads, idle): a child that then deadlocks
        # costs the bounded wait, after which its figures are drawn here.
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:                                    # the helper: never returns
        os.close(jobs_w)
        os.close(answers_r)
        _serve(jobs_r, answers_w)
    os.close(jobs_r)
    os.close(answers_w)
    return Helper(pid, jobs_w, answers_r)


def _serve(jobs: int, answers: int) -> None:
    """The helper's life: imports, a warm-up draw and store read, one job (the results
    folder whose report to share), its drawings written back, exit. Any
    failure ends it silently: this process then draws those figures and
    meets the error itself."""
    try:
        from . import figures, render

        _warm(figures)
        _warm_store()
        job = _read_all(jobs)
        if job:
            drawn = render.draw_share(Path(pickle.loads(job)))
            _write_all(answers, pickle.dumps(drawn, protocol=pickle.HIGHEST_PROTOCOL))
    except BaseException:                           # noqa: BLE001 - the parent draws instead
        pass
    finally:
        os._exit(0)


def _warm(figures) -> None:
    """Draw a small styled figure once: matplotlib loads its fonts and fills
    its text caches on the first draw of a process."""
    import matplotlib as mpl
    from matplotlib.figure import Figure

    with mpl.rc_context(figures.STYLE):
        fig = Figure(figsize=(2, 2), dpi=50)
        ax = fig.add_subplot()
        ax.plot([0.0, 1.0], [0.0, 1.0])
        ax.set(xlabel="ω", ylabel="x_n", title="λ₁")
        figures.png(fig)


def _warm_store() -> None:
    """Write a tiny results store into a private temporary folder and read
    it back as the report reads one (:func:`bevel_taichi.store.read`): zarr,
    its codecs and xarray's zarr backend are then imported and set up
    before the job comes, not on the way to the first figure."""
    import tempfile

    import numpy as np
    import xarray as xr

    from .. import store

    with tempfile.TemporaryDirectory(prefix="bevel-taichi-helper-") as tmp, store.without_dask_probe():
        xr.Dataset({"x": ("i", np.zeros(2))}).to_zarr(Path(tmp) / store.RESULTS, mode="w", consolidated=True,
                                                       zarr_format=store.ZARR_FORMAT)
        (Path(tmp) / store.SUMMARY).write_text("{}")
        store.read(tmp)


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    os.close(fd)
    return b"".join(chunks)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]
    os.close(fd)


class Helper:
    """A forked helper's process id and its two pipes (module docs)."""

    def __init__(self, pid: int, jobs: int, answers: int):
        self.pid, self.jobs, self.answers = pid, jobs, answers
        self.asked = False

    def ask(self, out: Path) -> bool:
        """Hand the helper the report of the results in ``out`` (once);
        whether it has the job (False, and the helper closed, when it is
        gone)."""
        if self.jobs is None:
            return self.asked
        try:
            _write_all(self.jobs, pickle.dumps(str(out)))
            self.asked = True
        except OSError:
            self.close()
        finally:
            self.jobs = None
        return self.asked

    def answer(self, wait: float = WAIT_SECONDS) -> dict | None:
        """The helper's drawings (:func:`.render.draw_share`), waiting at
        most ``wait`` seconds; None when it failed, died or took longer.
        The helper is closed either way."""
        if self.answers is None:
            return None
        chunks, deadline, complete = [], time.monotonic() + wait, False
        try:
            while (left := deadline - time.monotonic()) > 0:
                if not select.select([self.answers], [], [], left)[0]:
                    break
                chunk = os.read(self.answers, 1 << 20)
                if not chunk:
                    complete = True
                    break
                chunks.append(chunk)
        finally:
            self.close()
        try:
            drawn = pickle.loads(b"".join(chunks)) if complete and chunks else None
        except (pickle.UnpicklingError, EOFError, ValueError):
            return None
        return drawn if isinstance(drawn, dict) else None

    def close(self) -> None:
        """End the helper (killed if it still runs) and close its pipes."""
        for name in ("jobs", "answers"):
            fd = getattr(self, name)
            if fd is not None:
                os.close(fd)
                setattr(self, name, None)
        if self.pid:
            try:
                if os.waitpid(self.pid, os.WNOHANG) == (0, 0):
                    os.kill(self.pid, signal.SIGKILL)
                    os.waitpid(self.pid, 0)
            except ChildProcessError:
                pass
            self.pid = 0
