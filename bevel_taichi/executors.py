"""Where chunks of a run execute: in this process, or on a Dask cluster.

A chunk is a contiguous slot range of a study's grid (see
:meth:`bevel_taichi.grid.Grid.chunks`). :func:`run_chunk` integrates one
chunk from a plain payload (the resolved spec as a dict, the arch, the slot
range), so it can be shipped to another process: a Dask worker initialises
Taichi on its first chunk and keeps it, with its compiled kernels, for the
rest (both live in module state of that worker process).

``executor.map(payloads)`` yields ``(payload, result)`` as chunks finish, in
any order. The Dask executor submits every chunk with retries, so a chunk
whose worker dies is run again elsewhere; the caller writes each chunk once
(by its id), so nothing is lost and nothing is duplicated.

Dask is optional (``pip install bevel-taichi[distributed]``): only
:class:`DaskExecutor` imports it.
"""

from __future__ import annotations

from typing import Iterator

from .errors import InputError, RunError

__all__ = ["RETRIES", "DaskExecutor", "LocalExecutor", "make_executor", "run_chunk"]

#: How often Dask re-runs a chunk whose worker died or whose task failed.
RETRIES = 3


def run_chunk(payload: dict, progress=None) -> dict:
    """Integrate one chunk; returns the engine's arrays (slot order) and
    timings. ``progress`` (a tqdm-like bar) is updated per kernel launch."""
    from . import engine
    from .grid import Grid
    from .spec import load_study

    study = load_study(payload["spec"])
    engine.init(payload["arch"])
    grid = Grid.from_study(study)
    with engine.lanes_set(payload.get("lanes")):
        run = engine.integrate(study, grid, lyapunov=payload["lyapunov"], slots=tuple(payload["slots"]),
                               progress=progress, compiled_values=payload.get("compiled_values", False))
    return {
        "poincare": run.poincare, "stats": run.stats, "status": run.status,
        "fail_time": run.fail_time, "final_state": run.final_state, "lle": run.lle,
        "lyap_blocks": run.lyap_blocks, **run.starts,
        "rk_steps": run.rk_steps, "seconds": run.seconds, "compile_seconds": run.compile_seconds,
    }


class LocalExecutor:
    """Chunks one after another in this process (the default); the progress
    bar, if any, updates per kernel launch."""

    name = "local"

    def __init__(self, progress=None):
        self.progress = progress

    def map(self, payloads: list[dict]) -> Iterator[tuple[dict, dict]]:
        for payload in payloads:
            yield payload, run_chunk(payload, self.progress)

    def close(self) -> None:
        pass


class DaskExecutor:
    """Chunks on a dask.distributed cluster: ``scheduler`` is its address
    (``tcp://host:port``), or None for a LocalCluster of processes on this
    machine. Works with any Dask deployment (dask-jobqueue on SLURM/PBS,
    dask-kubernetes, ...): start the cluster there and pass its address."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, *, n_workers: int | None = None,
                 timeout: float = 30.0):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise InputError("--executor dask needs Dask: pip install 'bevel-taichi[distributed]'") from exc
        self._cluster = None
        try:
            if scheduler is None:
                self._cluster = LocalCluster(n_workers=n_workers or 2, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
                self.client = Client(self._cluster)
            else:
                self.client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            raise RunError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from exc

    def map(self, payloads: list[dict]) -> Iterator[tuple[dict, dict]]:
        from dask.distributed import as_completed

        futures = {self.client.submit(run_chunk, p, retries=RETRIES, pure=False,
                                      key=f"bevel-chunk-{p['id']}-{p['spec_hash'][:12]}"): p
                   for p in payloads}
        try:
            for future in as_completed(futures):
                try:
                    result = future.result()
                except Exception as exc:  # a chunk failed on every retry
                    raise RunError(f"chunk {futures[future]['id']} failed on the cluster: {exc}") from exc
                yield futures[future], result
        finally:
            for future in futures:
                future.cancel()

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str, scheduler: str | None = None):
    if kind == "local":
        return LocalExecutor()
    if kind == "dask":
        return DaskExecutor(scheduler)
    raise InputError(f"unknown executor {kind!r}; choose local or dask")
