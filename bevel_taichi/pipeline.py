"""Study -> chunks -> executor -> store -> analysis -> results: the function
behind ``bevel-taichi run``.

The grid is cut into chunks (:meth:`Grid.chunks`). With an output directory,
each finished chunk goes into ``OUT/.work`` at once (:class:`store.ChunkStore`),
so a rerun into the same OUT (or ``--resume``) skips finished chunks and an
interruption loses at most the chunks in flight; a partial run of another
spec is refused rather than mixed. Once every chunk is in, the analysis runs
and results.zarr + summary.json are written atomically. Results are
bitwise identical whatever the chunking, resume history or executor (every
trajectory is integrated independently of the others, or, in continuation,
with its own line).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from . import engine, executors, regression, store
from .analyze import analyze
from .errors import InputError
from .grid import Grid

#: Grids whose estimated memory exceeds this share of physical memory, or
#: whose estimated run time exceeds MAX_SECONDS, are refused unless forced.
MAX_MEMORY_SHARE = 0.5
MAX_SECONDS = 7 * 24 * 3600.0


def _progress_bar(total: int, initial: int, quiet: bool, label: str):
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="traj·period", unit_scale=True, desc=label,
                file=sys.stderr, mininterval=0.5, dynamic_ncols=True)


def guard_size(study, force: bool) -> None:
    """Refuse an absurd grid before anything is allocated (unless ``force``)."""
    from .commands.validate import estimate

    est = estimate(study, os.cpu_count() or 1)
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        physical = 16 * 2**30
    too_big = est["memory_bytes"] > MAX_MEMORY_SHARE * physical
    too_long = est["seconds_estimate"] > MAX_SECONDS
    if (too_big or too_long) and not force:
        raise InputError(
            f"study '{study.name}' is too large: {est['trajectories']:.3g} trajectories, "
            f"~{est['memory_bytes'] / 2**30:.1f} GiB of results (this machine has "
            f"{physical / 2**30:.0f} GiB), ~{est['seconds_estimate'] / 3600:.1f} h here; "
            f"shrink the grid or pass --force")


def _open_store(out, study, chunks, shapes, *, force: bool):
    """The chunk store of ``out`` and the ids of its finished chunks."""
    store.check_writable(Path(out))
    old = store.existing_hash(out)
    if old is not None and old != study.hash and not force:
        raise InputError(f"{out} holds results of another spec (hash {old[:12]}, this spec "
                         f"{study.hash[:12]}); use another output directory or --force to replace them")
    cs = store.ChunkStore(out)
    m = cs.manifest()
    if m is not None and m["spec_hash"] != study.hash and not force:
        raise InputError(f"{out} holds a partial run of another spec (hash {m['spec_hash'][:12]}); "
                         f"refusing to mix results: use another output directory or --force")
    if m is not None and m["spec_hash"] == study.hash and m["chunks"] == [list(c) for c in chunks]:
        return cs, {int(k): v for k, v in m["done"].items()}
    store.check_writable(Path(out))
    cs.create(study.hash, chunks, shapes)
    return cs, {}


def run_study(study, out: str | os.PathLike | None = None, *, arch: str | None = None,
              quiet: bool = True, analysis: bool = True, resume: bool = False, force: bool = False,
              executor=None, scheduler: str | None = None,
              chunk_trajectories: int | None = None) -> xr.Dataset:
    """Integrate every grid point of ``study`` (a :class:`~bevel_taichi.spec.Study`,
    or anything :func:`~bevel_taichi.spec.load_study` accepts) and return the
    results as an xarray Dataset (layout in :mod:`bevel_taichi.store`).

    With ``out``, also write ``out/results.zarr`` and ``out/summary.json``
    (atomically), resuming a partial run of the same spec in ``out``.
    ``resume`` with complete results of this spec in ``out`` returns them
    without recomputing. ``arch`` overrides the study's arch; ``executor``
    ("local" or "dask", or an executor object of :mod:`bevel_taichi.executors`,
    which is used and left open), ``scheduler`` and ``chunk_trajectories``
    override its ``executor:`` block. ``analysis`` (default on) classifies every
    point, computes Floquet multipliers, locates and refines bifurcation
    points and the requested spectra (:mod:`bevel_taichi.analyze`).
    ``quiet=False`` shows a progress bar on stderr. ``force`` replaces results
    of another spec and lifts the size guard.
    """
    from .kernels.sweep import STATS_FIELDS
    from .spec import Study, load_study

    if not isinstance(study, Study):
        study = load_study(study)
    if resume and out is not None and store.existing_hash(out) == study.hash \
            and store.ChunkStore(out).manifest() is None:
        return store.read(out)[0]
    guard_size(study, force)
    used = engine.init(arch or study.arch, source="--arch" if arch else "spec key arch")
    grid = Grid.from_study(study)
    integ = study.integration
    chunks = grid.chunks(chunk_trajectories or study.executor.chunk_trajectories)
    n, K, r = grid.size, integ.record_periods, len(study.record)
    lyapunov = study.analysis.lyapunov
    shapes = {"poincare": ((n, r, K), "f8"), "stats": ((n, len(STATS_FIELDS)), "f8"),
              "status": ((n,), "i4"), "fail_time": ((n,), "f8"), "final_state": ((n, 14), "f8"),
              "lle": ((n,), "f8")}
    if out is not None:
        cs, done = _open_store(out, study, chunks, shapes, force=force)
    else:
        cs, done = None, {}
        memory = {name: np.zeros(shape, dtype) for name, (shape, dtype) in shapes.items()}
    periods = integ.transient_periods + integ.record_periods
    finished = sum(chunks[c][1] - chunks[c][0] for c in done) * periods
    bar = _progress_bar(n * periods, finished, quiet, study.name)
    spec = study.to_dict()
    payloads = [{"id": cid, "spec": spec, "spec_hash": study.hash, "arch": used, "lyapunov": lyapunov,
                 "slots": [a, b]} for cid, (a, b) in enumerate(chunks) if cid not in done]
    if executor is not None and not isinstance(executor, str):   # a caller's executor: used, not closed
        ex, kind, owned = executor, getattr(executor, "name", type(executor).__name__), False
    else:
        kind, owned = executor or study.executor.kind, True
        ex = (executors.LocalExecutor(progress=bar) if kind == "local"
              else executors.make_executor(kind, scheduler or study.executor.scheduler))
    t0 = time.perf_counter()
    try:
        for payload, result in ex.map(payloads):
            cid = payload["id"]
            meta = {k: result[k] for k in ("rk_steps", "seconds", "compile_seconds")}
            if cs is not None:
                cs.write_chunk(cid, result, meta)
            else:
                a, b = chunks[cid]
                for name in shapes:
                    if result[name] is not None:
                        memory[name][a:b] = result[name]
            done[cid] = meta
            if bar is not None and kind != "local":
                bar.update((payload["slots"][1] - payload["slots"][0]) * periods)
    finally:
        if owned:
            ex.close()
        if bar is not None:
            bar.close()
    raw = cs.load() if cs is not None else memory
    run = _assemble(grid, raw, done, lyapunov, time.perf_counter() - t0)
    variables, extra = analyze(study, grid, run) if analysis else ({}, {})
    if analysis and study.expect is not None:
        extra["expect"] = regression.summary_rows(study, extra["bifurcations"])
    extra["executor"] = kind
    extra["chunks"] = len(chunks)
    ds = store.to_dataset(study, grid, run, used, variables)
    if out is not None:
        store.write(out, ds, store.summary(study, grid, run, used, extra))
        cs.remove()
    return ds


def _assemble(grid: Grid, raw: dict, done: dict, lyapunov: bool, wall: float) -> engine.Integration:
    """Slot-order raw arrays -> an Integration in grid order."""
    perm = grid.slot_order()
    grid_order = {}
    for name, values in raw.items():
        arr = np.empty_like(values)
        arr[perm] = values
        grid_order[name] = arr
    return engine.Integration(
        poincare=grid_order["poincare"], stats=grid_order["stats"], status=grid_order["status"],
        fail_time=grid_order["fail_time"], final_state=grid_order["final_state"],
        lle=grid_order["lle"] if lyapunov else None,
        rk_steps=float(sum(m["rk_steps"] for m in done.values())),
        seconds=float(sum(m["seconds"] for m in done.values())),
        compile_seconds=float(sum(m["compile_seconds"] for m in done.values())),
        timings={"wall_seconds": wall})
