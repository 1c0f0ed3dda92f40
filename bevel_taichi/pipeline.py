"""Study -> chunks -> executor -> store -> analysis -> results: the function
behind ``bevel-taichi run``.

The grid is cut into chunks (:meth:`Grid.chunks`). With an output directory,
each finished chunk goes into ``OUT/.work`` at once (:class:`store.ChunkStore`),
so a rerun into the same OUT (or ``--resume``) skips finished chunks and an
interruption loses at most the chunks in flight; a partial run of another
spec is discarded rather than mixed. OUT is touched only when it is empty,
missing or marked as the tool's (:func:`bevel_taichi.outdir.owned`). Once every chunk is in, the analysis runs,
then the dense windows (the spectrum map of every point and the
representative points, :mod:`.dense_windows`, :mod:`.representative`), and
results.zarr + summary.json are written atomically. Results are
bitwise identical whatever the chunking, resume history or executor (every
trajectory is integrated independently of the others, or, in continuation,
with its own line). With ``analysis.starts`` > 1 every chunk also integrates
the extra starts of its points (``start_*`` arrays beside start 0's), and
:func:`bevel_taichi.attractors.multistart.measure_starts` analyses them
after the grid-level measurement.
"""

from __future__ import annotations

import os
from collections.abc import Callable
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from . import dense_windows, engine, estimate, executors, outdir, regression, representative, store
from .errors import InputError
from .progress import progress_bar
from .grid import Grid
from .layout import STATS_FIELDS, lyap_block_periods
from .attractors.multistart import measure_starts
from .measure import measure_run
from .measure.hysteresis import hysteresis_of_run

__all__ = ["RunInterrupted", "complete", "guard_size", "run_study"]

def guard_size(study, force: bool) -> None:
    """Refuse an absurd grid before anything is allocated (unless ``force``)."""
    from .estimate import cores, size_problem

    problem = size_problem(study, cores())
    if problem is not None and not force:
        raise InputError(f"{problem}; shrink the grid or pass --force")


class RunInterrupted(KeyboardInterrupt):
    """A KeyboardInterrupt of :func:`run_study` that says what was kept
    (``message``), so callers still see an interrupt."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


def complete(out, study) -> bool:
    """Whether ``out`` holds the complete results of ``study`` (no partial run)."""
    return out is not None and store.existing_hash(out) == study.hash \
        and store.ChunkStore(out).manifest() is None


def _previous_dir(out: Path, old: str) -> Path:
    base = out.parent / f"{out.name}.previous-{old[:12]}"
    target, n = base, 2
    while target.exists():
        target, n = base.with_name(f"{base.name}-{n}"), n + 1
    return target


def _keep_previous(out: Path, old: str) -> Path:
    """Move the tool's files of the previous results (all but .work) from
    ``out`` to a marked sibling directory; return it."""
    target = _previous_dir(out, old)
    moving = [rel for rel in sorted(outdir.owned(out) - {store.WORK}) if (out / rel).exists()]
    target.mkdir()
    outdir.claim(target, *moving, spec_hash=old)   # marked before anything lands there
    for rel in moving:
        (target / rel).parent.mkdir(parents=True, exist_ok=True)
        os.replace(out / rel, target / rel)
    outdir.disown(out, *moving)
    return target


def _take_over(out: Path, study, keep_previous: bool) -> bool:
    """Make ``out`` ready for ``study``'s results: sweep temporary leftovers,
    replace results of another spec (saying so on stderr, moving them aside
    with ``keep_previous``) and discard a partial run of another spec.
    True when results of another spec are being replaced."""
    outdir.check_writable(out)
    outdir.sweep(out)
    old = store.existing_hash(out)
    manifest = store.ChunkStore(out).manifest()
    said = []
    if old is not None and old != study.hash:
        said.append(f"replacing the results of spec {old[:12]} in {out} with spec {study.hash[:12]}")
        if keep_previous:
            said[-1] += f" (the previous results are kept in {_keep_previous(out, old)})"
    if manifest is not None and manifest["spec_hash"] != study.hash:
        said.append(f"discarding the partial run of spec {manifest['spec_hash'][:12]} in {out}"
                    + ("" if said else f" (this spec: {study.hash[:12]})"))
        store.ChunkStore(out).remove()
    if said:
        print("bevel-taichi: " + "; ".join(said), file=sys.stderr)
    outdir.claim(out)
    return old is not None and old != study.hash


def _open_store(out, study, chunks, shapes):
    """The chunk store of ``out`` and the ids of its finished chunks (a
    partial run of this spec with the same chunks resumes)."""
    cs = store.ChunkStore(out)
    m = cs.manifest()
    if m is not None and m["spec_hash"] == study.hash and m["chunks"] == [list(c) for c in chunks]:
        return cs, {int(k): v for k, v in m["done"].items()}
    cs.create(study.hash, chunks, shapes)
    return cs, {}


def _interrupt_message(out, cs, n_chunks: int, written: bool) -> str:
    if out is None:
        return "interrupted; nothing was kept (no output directory)"
    if written:
        return (f"interrupted after the results were written to {out}; render the report with "
                f"`bevel-taichi report {out}`")
    done = cs.done_count() if cs is not None else 0
    if done == 0:
        return f"interrupted before any chunk had finished; no partial results were kept in {out}"
    return (f"interrupted: {done} of {n_chunks} chunks kept in {Path(out) / store.WORK}; "
            f"run the same command again to resume")


def _executor_kind(executor, study, scheduler) -> str:
    """The executor kind of a run; InputError for a scheduler without Dask."""
    if executor is not None and not isinstance(executor, str):
        return getattr(executor, "name", type(executor).__name__)
    kind = executor or study.executor.kind
    if scheduler is not None and kind != "dask":
        raise InputError(f"--scheduler {scheduler} needs the dask executor (this run's executor is "
                         f"{kind}): add --executor dask, or drop --scheduler")
    return kind


def _make_executor(executor, kind: str, scheduler):
    """(executor, owned): a caller's executor object is used, not closed."""
    if executor is not None and not isinstance(executor, str):
        return executor, False
    return executors.make_executor(kind, scheduler), True


def run_study(study, out: str | os.PathLike | None = None, *, arch: str | None = None,
              quiet: bool = True, analysis: bool = True, resume: bool = False, force: bool = False,
              executor=None, scheduler: str | None = None, chunk_trajectories: int | None = None,
              render: Callable[[Path], object] | None = None,
              keep_previous: bool = False) -> xr.Dataset:
    """Integrate every grid point of ``study`` (a :class:`~bevel_taichi.spec.Study`,
    or anything :func:`~bevel_taichi.spec.load_study` accepts) and return the
    results as an xarray Dataset (layout in :mod:`bevel_taichi.store`) whose
    ``attrs["summary"]`` is the summary mapping (summary.json's content).

    With ``out``, also write ``out/results.zarr``, ``out/summary.json``
    (atomically), then call ``render(out)`` (the report, which the run
    workflow passes in: the run does not import the report), resuming a
    partial run of the same spec in ``out``. ``out`` must be empty, missing
    or a results directory the tool made (its marker lists everything in
    it); there, results of another spec are replaced (moved to
    ``OUT.previous-<hash>`` first with ``keep_previous``) and a partial run
    of another spec is discarded, each said in one line on stderr.
    ``resume`` with complete results of this spec in ``out`` returns them
    without recomputing. ``arch`` overrides the study's arch; ``executor``
    ("local" or "dask", or an executor object of :mod:`bevel_taichi.executors`,
    which is used and left open), ``scheduler`` (Dask only) and
    ``chunk_trajectories`` override its ``executor:`` block. ``analysis``
    (default on) classifies every point, computes Floquet multipliers,
    locates and refines bifurcation points and the requested spectra
    (:mod:`bevel_taichi.measure`). ``quiet=False`` shows a progress bar on
    stderr. ``force`` lifts the size guard. An interrupt raises
    :class:`RunInterrupted` (a KeyboardInterrupt saying what was kept).
    ``out`` is locked for the whole run (:func:`bevel_taichi.outdir.writing`):
    while another process writes it, FolderBusy, and nothing is touched.
    """
    from .spec import Study, load_study

    if not isinstance(study, Study):
        study = load_study(study)
    out = Path(out) if out is not None else None
    if out is not None:
        outdir.check_out(out)
    with outdir.writing(out), store.without_dask_probe():
        if out is not None and resume and complete(out, study):
            if render is not None and not (out / "report.html").exists():
                render(out)
            return store.read(out)[0]
        kind = _executor_kind(executor, study, scheduler)
        guard_size(study, force)
        return _run_locked(study, out, arch, kind, quiet=quiet, analysis=analysis, executor=executor,
                           scheduler=scheduler, chunk_trajectories=chunk_trajectories, render=render,
                           keep_previous=keep_previous)


def _run_locked(study, out, arch, kind, *, quiet, analysis, executor, scheduler, chunk_trajectories,
                render, keep_previous) -> xr.Dataset:
    """:func:`run_study` once its inputs are checked and ``out`` is locked:
    the executor's life, the report, and what an interrupt kept."""
    used = engine.init(arch or study.arch, source="--arch" if arch else "spec key arch")
    ex, owned = _make_executor(executor, kind, scheduler or study.executor.scheduler)
    state = {"cs": None, "written": False}
    try:
        with engine.lanes_set(estimate.run_lanes(study, engine.LANES.get(used, 1))):
            ds = _run(study, out, used, ex, kind, state, quiet=quiet, analysis=analysis,
                      keep_previous=keep_previous, chunk_trajectories=chunk_trajectories)
        if out is not None and render is not None:
            render(out)
        elif state.get("replaced"):
            _drop_report(out)
        return ds
    except KeyboardInterrupt as exc:
        n_chunks = len(Grid.from_study(study).chunks(chunk_trajectories
                                                     or study.executor.chunk_trajectories))
        raise RunInterrupted(_interrupt_message(out, state["cs"], n_chunks, state["written"])) from exc
    finally:
        if owned:
            ex.close()
        cs = state["cs"]
        if cs is not None and not state["written"] and cs.done_count() == 0:
            cs.remove()


def _drop_report(out: Path) -> None:
    """Remove the tool's report and figures of replaced results (they
    describe another spec)."""
    stale = [rel for rel in outdir.owned(out, by="report") if rel == "report.html" or rel.startswith("figures/")]
    for rel in stale:
        (out / rel).unlink(missing_ok=True)
    outdir.disown(out, *stale)


def _run(study, out, used, ex, kind, state, *, quiet, analysis, keep_previous,
         chunk_trajectories) -> xr.Dataset:
    """The body of :func:`run_study` once its inputs are checked: chunks
    through ``ex`` (into ``out/.work`` or memory), analysis, results."""

    grid = Grid.from_study(study)
    integ = study.integration
    chunks = grid.chunks(chunk_trajectories or study.executor.chunk_trajectories)
    n, K, r = grid.size, integ.record_periods, len(study.record)
    lyapunov = study.analysis.lyapunov
    shapes = {"poincare": ((n, r, K), "f8"), "stats": ((n, len(STATS_FIELDS)), "f8"),
              "status": ((n,), "i4"), "fail_time": ((n,), "f8"), "final_state": ((n, 14), "f8"),
              "lle": ((n,), "f8"), "lyap_blocks": ((n, len(lyap_block_periods(K))), "f8")}
    n_starts = study.analysis.starts
    if n_starts > 1:   # starts 1..S-1 of every point, beside start 0's arrays
        shapes.update({f"start_{name}": ((n, n_starts - 1) + shape[1:], dtype)
                       for name, (shape, dtype) in list(shapes.items())})
    if out is not None:
        state["replaced"] = _take_over(out, study, keep_previous)
        cs, done = _open_store(out, study, chunks, shapes)
        state["cs"] = cs
    else:
        cs, done = None, {}
        memory = {name: np.zeros(shape, dtype) for name, (shape, dtype) in shapes.items()}
    periods = (integ.transient_periods + integ.record_periods) * n_starts
    finished = sum(chunks[c][1] - chunks[c][0] for c in done) * periods
    bar = progress_bar(n * periods, finished, quiet, study.name)
    if isinstance(ex, executors.LocalExecutor):
        ex.progress = bar
    spec = study.to_dict()
    compiled = estimate.compiles_values(study, estimate.cores())
    payloads = [{"id": cid, "spec": spec, "spec_hash": study.hash, "arch": used, "lyapunov": lyapunov,
                 "compiled_values": compiled, "lanes": engine.lanes(), "slots": [a, b]}
                for cid, (a, b) in enumerate(chunks) if cid not in done]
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
            if bar is not None and not isinstance(ex, executors.LocalExecutor):
                bar.update((payload["slots"][1] - payload["slots"][0]) * periods)
    finally:
        if bar is not None:
            bar.close()
    raw = cs.load() if cs is not None else memory
    run = _assemble(grid, raw, done, lyapunov, time.perf_counter() - t0)
    variables, extra, per_start = _analyse(study, grid, run, n_starts, quiet) if analysis else ({}, {}, {})
    if analysis and study.expect is not None:
        extra["expect"] = regression.summary_rows(study, extra["bifurcations"])
    extra["executor"] = kind
    extra["chunks"] = len(chunks)
    ds = store.to_dataset(study, grid, run, used, variables, per_start, backend=engine.backend_info(),
                          taichi_version=engine.taichi_version())
    if analysis:
        _dense_windows(study, grid, run, ds, variables, extra, out, quiet)
    summary = store.summary(study, grid, run, used, extra, backend=engine.backend_info())
    if out is not None:
        store.write(out, ds, summary)
        state["written"] = True
        cs.remove()
    ds.attrs["summary"] = store.summary_mapping(summary)
    return ds


def _dense_windows(study, grid, run, ds, variables: dict, extra: dict, out, quiet: bool) -> None:
    """After the analysis: the spectrum map's window of every point (into
    ``ds`` and summary ``spectrum_map``) and the representative points
    (summary ``points``), each integrated in one batch; their npz files are
    written only with an output directory."""
    bar = progress_bar(grid.size * dense_windows.SPECTRUM_PERIODS, 0, quiet, "spectrum map")
    try:
        data = dense_windows.spectrum_map(study, grid.parameters(), run.final_state, run.status, bar)
    finally:
        if bar is not None:
            bar.close()
    dense_windows.attach_spectrum(ds, grid, data)
    extra["spectrum_map"] = dense_windows.summary_entry(data)
    facts = {**variables, **({"lle": run.lle} if run.lle is not None else {}),
             **store.impact_variables(run.stats)}
    extra.update(representative.write_points(out, study, grid, run, facts, quiet))


def _analyse(study, grid: Grid, run, n_starts: int, quiet: bool) -> tuple[dict, dict, dict]:
    """The measurement of a finished run (classification and extension,
    Floquet, located points, the extra starts' attractors, hysteresis), its
    batches shown on one progress bar: (variables, summary additions,
    per-start variables)."""
    bar = progress_bar(None, 0, quiet, "analysis")
    try:
        with engine.reporting(bar):
            variables, extra = measure_run(study, grid, run)
            per_start = {}
            if n_starts > 1:
                per_start, more = measure_starts(study, grid, run, variables, extra)
                extra.update(more)
            extra["hysteresis"] = hysteresis_of_run(study, grid, run, variables["motion"], extra["bifurcations"])
    finally:
        if bar is not None:
            bar.close()
    return variables, extra, per_start


def _assemble(grid: Grid, raw: dict, done: dict, lyapunov: bool, wall: float) -> engine.Integration:
    """Slot-order raw arrays -> an Integration in grid order."""
    perm = grid.slot_order()
    grid_order = {}
    for name, values in raw.items():
        arr = np.empty_like(values)
        arr[perm] = values
        grid_order[name] = arr
    exponent = ("start_lle", "start_lyap_blocks")
    starts = {name: None if name in exponent and not lyapunov else values
              for name, values in grid_order.items() if name.startswith("start_")}
    return engine.Integration(
        poincare=grid_order["poincare"], stats=grid_order["stats"], status=grid_order["status"],
        fail_time=grid_order["fail_time"], final_state=grid_order["final_state"],
        lle=grid_order["lle"] if lyapunov else None,
        lyap_blocks=grid_order.get("lyap_blocks") if lyapunov else None,
        rk_steps=float(sum(m["rk_steps"] for m in done.values())),
        seconds=float(sum(m["seconds"] for m in done.values())),
        compile_seconds=float(sum(m["compile_seconds"] for m in done.values())),
        timings={"wall_seconds": wall}, starts=starts)
