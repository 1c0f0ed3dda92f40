"""Results on disk: ``OUT/results.zarr`` (an xarray Dataset) and
``OUT/summary.json``, both written atomically (temporary name, then rename),
so a failed run never leaves a half-written result in place.

Layout of results.zarr: one dimension per sweep axis in spec order (values as
coordinates), ``direction`` when a continuation runs both ways, ``sample``
for Poincaré samples and ``state`` for final states. Variables:
``poincare_<var>`` per recorded variable, ``x_n_min/max/rms``,
``F_min/max/rms``, ``separation_fraction`` (share of the window with
|x_n| <= b), ``bearing_gap_min`` (per bearing coordinate, min |q| - b_j:
<= 0 means contact loss inside the clearance), the impact statistics
(``impacts_front``/``impacts_back`` per period, ``back_contact_fraction``,
``impact_velocity_max``/``mean``), ``spectrum_x_n`` over ``order`` (the
spectrum map, added by the run's analysis), ``lle`` (when computed),
``motion``/``period``/``impact``/``floquet_*`` (the analysis, when run),
``failed`` (bool: status != 0), ``diverged`` (bool: status 1), ``status`` (code, see
``attrs['status_codes']``), ``fail_time`` and ``final_state``. A multi-start run
(``analysis.starts`` > 1) adds a ``start`` dimension and ``start_*`` variables
per start, ``attractor`` (per start) and ``n_attractors`` (per point); with one
start neither exists and the layout is the single-start one. Attributes: the
resolved spec (JSON), its hash, package and Taichi versions, arch, timings.

One process writes a results directory at a time: every command that writes
into OUT holds its lock (:func:`writing`) for the whole command, and a
second writer is refused at once.
"""

from __future__ import annotations

import fnmatch
import json
import os
import shutil
import socket
import tempfile
import threading
import time
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import numpy as np
import xarray as xr

from ._version import __version__
from .errors import FolderBusy, InputError, RunError
from .files import write_atomic
from .layout import BEARING_COORDS, STATUS, stat
from .model import DESCRIPTIONS, RECORDABLE, STATE_NAMES

RESULTS = "results.zarr"
SUMMARY = "summary.json"
#: The marker of a results directory the tool made: its spec hash and every
#: path (relative to the directory) the tool wrote there.
MARKER = ".bevel-taichi.json"
#: The lock file of a results directory being written (:func:`writing`):
#: its holder's pid, host and start time, removed when the holder is done.
LOCK = ".bevel-taichi.lock"
#: Temporary names the tool's writers use; a run sweeps leftovers of them.
TEMP_PATTERNS = (".results-*", ".old-*", ".figures-*", ".*.tmp")
#: Zarr v2 on disk: its string and consolidated-metadata encodings are
#: stable, where zarr v3 still flags both as unspecified.
ZARR_FORMAT = 2


def to_dataset(study, grid, run, arch: str, extra: dict | None = None,
               per_start: dict | None = None, *, backend: dict, taichi_version: str) -> xr.Dataset:
    """Gridded xarray Dataset of one run (``run`` is an engine.Integration);
    ``extra`` adds flat per-point variables (the analysis: motion, period,
    impact, floquet_*); ``per_start`` (multi-start runs) maps a name to
    (dims after the grid's, array of shape (n, ...)), or to (None, array)
    for a variable of its own dims (``start_offset``: start, state).
    ``backend`` (``engine.backend_info()``) and ``taichi_version`` say what
    ran; the caller passes them, so the store needs no Taichi."""
    dims, shape = grid.dims, grid.shape
    coords = grid.coords()
    coords["sample"] = np.arange(study.integration.record_periods)
    coords["state"] = list(STATE_NAMES)
    coords["bearing"] = list(BEARING_COORDS)
    data = {}
    for r, name in enumerate(study.record):
        data[f"poincare_{name}"] = (dims + ("sample",), run.poincare[:, r, :].reshape(shape + (-1,)))
    st = run.stats
    with np.errstate(invalid="ignore", divide="ignore"):
        weight = stat(st, "weight")
        data["x_n_min"] = (dims, stat(st, "x_n_min").reshape(shape))
        data["x_n_max"] = (dims, stat(st, "x_n_max").reshape(shape))
        data["x_n_rms"] = (dims, np.sqrt(stat(st, "x_n_sumsq") / weight).reshape(shape))
        data["F_min"] = (dims, stat(st, "F_min").reshape(shape))
        data["F_max"] = (dims, stat(st, "F_max").reshape(shape))
        data["F_rms"] = (dims, np.sqrt(stat(st, "F_sumsq") / weight).reshape(shape))
        data["separation_fraction"] = (dims, (stat(st, "separated") / weight).reshape(shape))
        data.update({name: (dims, values.reshape(shape)) for name, values in impact_variables(st).items()})
    data["bearing_gap_min"] = (dims + ("bearing",), stat(st, "bearing_gap_min").reshape(shape + (-1,)))
    if run.lle is not None:
        data["lle"] = (dims, run.lle.reshape(shape))
    data["failed"] = (dims, (run.status != 0).reshape(shape))
    data["diverged"] = (dims, (run.status == 1).reshape(shape))
    data["status"] = (dims, run.status.reshape(shape))
    data["fail_time"] = (dims, run.fail_time.reshape(shape))
    data["final_state"] = (dims + ("state",), run.final_state.reshape(shape + (-1,)))
    for name, values in (extra or {}).items():
        data[name] = (dims, np.asarray(values).reshape(shape))
    if per_start:
        coords["start"] = np.arange(study.analysis.starts)
        for name, (tail, values) in per_start.items():
            values = np.asarray(values)
            data[name] = (("start", "state"), values) if tail is None else \
                (dims + tail, values.reshape(shape + values.shape[1:]))
    ds = xr.Dataset(data, coords=coords)
    describe(ds)
    ds.attrs.update({
        "study": study.name,
        "spec": json.dumps(study.to_dict()),
        "spec_hash": study.hash,
        "bevel_taichi_version": __version__,
        "taichi_version": taichi_version,
        "arch": arch,
        "backend": json.dumps(backend),
        "status_codes": json.dumps(STATUS),
        "rk_steps": run.rk_steps,
        "kernel_seconds": run.seconds,
        "compile_seconds": run.compile_seconds,
    })
    return ds


def impact_variables(st: np.ndarray) -> dict[str, np.ndarray]:
    """The impact statistics of a ``stats`` array (flat over trajectories):
    entries into contact per recorded mesh period on each side, the share of
    the window in back-side contact, and the largest and mean |v_n| at an
    entry (NaN where the window holds no entry)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        weight = stat(st, "weight")
        count = stat(st, "impacts_front") + stat(st, "impacts_back")
        return {"impacts_front": stat(st, "impacts_front") / weight,
                "impacts_back": stat(st, "impacts_back") / weight,
                "back_contact_fraction": stat(st, "back_contact") / weight,
                "impact_velocity_max": np.where(count > 0, stat(st, "impact_v_max"), np.nan),
                "impact_velocity_mean": np.where(count > 0, stat(st, "impact_v_sum") / count, np.nan)}


#: Dimensionless model: every quantity has units "1" (CF's dimensionless).
UNITS = "1"
_RECORDED = {
    "x_n": "mesh-normal relative displacement", "v_n": "mesh-normal relative velocity",
    "F": "dimensionless mesh force",
    **{name: f"state variable {name}" for name in STATE_NAMES},
}
#: (long_name, description) of every variable and coordinate a results
#: Dataset can hold; :func:`describe` attaches them with units.
VARIABLES: dict[str, tuple[str, str]] = {
    **{f"poincare_{v}": (f"Poincaré samples of {v}",
                         f"{_RECORDED[v]} at t = (transient_periods + extra_periods + sample) T, "
                         f"T = 2 pi / omega")
       for v in RECORDABLE},
    "x_n_min": ("minimum of x_n", "smallest mesh-normal displacement over the recorded window"),
    "x_n_max": ("maximum of x_n", "largest mesh-normal displacement over the recorded window"),
    "x_n_rms": ("RMS of x_n", "root mean square mesh-normal displacement over the recorded window"),
    "F_min": ("minimum of F", "smallest mesh force over the recorded window"),
    "F_max": ("maximum of F", "largest mesh force over the recorded window"),
    "F_rms": ("RMS of F", "root mean square mesh force over the recorded window"),
    "separation_fraction": ("tooth separation fraction",
                            "share of the recorded window with |x_n| <= b (teeth apart)"),
    "impacts_front": ("front-side impacts per period",
                      "entries into front-side contact (x_n rising through b) per mesh period "
                      "of the recorded window, counted between consecutive integration steps"),
    "impacts_back": ("back-side impacts per period",
                     "entries into back-side contact (x_n falling through -b) per mesh period "
                     "of the recorded window, counted between consecutive integration steps"),
    "back_contact_fraction": ("back-side contact fraction",
                              "share of the recorded window with x_n < -b (back flanks in contact)"),
    "impact_velocity_max": ("largest impact velocity",
                            "largest |v_n| at an entry into contact (either side) over the recorded "
                            "window, interpolated to the crossing; NaN without an impact"),
    "impact_velocity_mean": ("mean impact velocity",
                             "mean |v_n| over the entries into contact (either side) of the recorded "
                             "window, interpolated to the crossing; NaN without an impact"),
    "spectrum_x_n": ("amplitude spectrum of x_n",
                     "single-sided amplitude of x_n (Hann window, mean removed) over 16 periods "
                     "integrated on from final_state, 32 samples per period; NaN for a failed point"),
    "order": ("frequency order", "frequency in multiples of the mesh frequency omega / 2 pi"),
    "bearing_gap_min": ("minimum bearing gap",
                        "per bearing coordinate, min |q| - b_j over the window (<= 0: contact lost)"),
    "lle": ("largest Lyapunov exponent", "largest Lyapunov exponent per unit of dimensionless time"),
    "lle_se": ("standard error of lle", "batch-means standard error of lle over the recorded "
               "window's blocks of whole periods (per unit of dimensionless time)"),
    "motion": ("motion class", "P1, P2, ... periodic; QP quasi-periodic; CH chaotic; UN unresolved "
               "(motion_reason says why); DIV diverged (status 1); FAIL stopped early (status 2, 3)"),
    "motion_reason": ("reason a point is unresolved", "why motion is UN: drifting, period_margin, "
                      "negative_nonperiodic, exponent_uncertain or no_invariant_curve; empty otherwise"),
    "converged": ("classification converged", "false where the point is still UN for a reason more "
                  "integration could settle after analysis.max_extra_periods"),
    "extra_periods": ("extra periods", "forcing periods integrated beyond transient_periods + "
                      "record_periods to decide the point (its stored window is the last one)"),
    "k01": ("0-1 test K", "K of the 0-1 test for chaos on the first recorded variable's samples "
            "(near 1 chaotic, near 0 regular); NaN when the window has fewer than 256 samples"),
    "period": ("period", "number of forcing periods of a periodic motion (0 when not periodic)"),
    "impact": ("impact class", "no_impact, single_sided or double_sided tooth impacts"),
    "floquet_abs_max": ("largest |Floquet multiplier|", "largest modulus of the Floquet multipliers"),
    "floquet_neg": ("Floquet multiplier nearest -1", "real Floquet multiplier nearest -1"),
    "floquet_pos": ("Floquet multiplier nearest +1", "real Floquet multiplier nearest +1"),
    "failed": ("failed", "true where the trajectory did not complete its window (status != 0)"),
    "diverged": ("diverged", "true where the state left the divergence bound or turned non-finite (status 1)"),
    "status": ("integration status", "0 ok, 1 diverged, 2 rk45 step budget, 3 step underflow"),
    "fail_time": ("failure time", "dimensionless time at which the trajectory failed (NaN if none)"),
    "final_state": ("final state", "the 14 state variables at the end of the recorded window"),
    "sample": ("Poincaré sample", "index k of the sample at t = (transient_periods + k) T"),
    "state": ("state variable", "name of one of the 14 state variables"),
    "bearing": ("bearing coordinate", "bearing coordinate whose clearance is watched"),
    "direction": ("continuation direction", "up or down: the order omega is swept in"),
    "start": ("start", "index of a start of a multi-start run (0: the study's initial state)"),
    "n_attractors": ("number of attractors", "distinct attractors the starts of a grid point settled "
                     "on (failed or diverged starts not counted)"),
    "attractor": ("attractor index", "per start, the attractor it settled on, numbered by basin "
                  "fraction then x_n minimum (0 the largest basin); -1 diverged or failed"),
    "start_offset": ("start offset", "per start, the initial state minus the static equilibrium "
                     "(start 0: zero; it begins at the study's initial state)"),
    "start_motion": ("motion class per start", "motion of each start, as motion"),
    "start_lle": ("largest Lyapunov exponent per start", "lle of each start, per unit of "
                  "dimensionless time"),
    "start_x_n_min": ("minimum of x_n per start", "x_n_min of each start's recorded window"),
    "start_x_n_max": ("maximum of x_n per start", "x_n_max of each start's recorded window"),
    "start_impact": ("impact class per start", "impact of each start's recorded window"),
    "start_final_state": ("final state per start", "the 14 state variables at the end of each "
                          "start's recorded window"),
    **{f"start_poincare_{v}": (f"Poincaré samples of {v} per start",
                               f"{_RECORDED[v]} of each start, sampled as poincare_{v}")
       for v in RECORDABLE},
    **{name: (name, text) for name, text in DESCRIPTIONS.items()},
}


def describe(ds: xr.Dataset) -> xr.Dataset:
    """Attach ``long_name``, ``units`` and ``description`` to every variable
    and coordinate of ``ds`` (in place; also returned). KeyError names a
    variable the table lacks."""
    for name, var in ds.variables.items():
        long_name, description = VARIABLES[name]
        var.attrs.update({"long_name": long_name, "units": UNITS, "description": description})
    return ds


def summary(study, grid, run, arch: str, extra: dict | None = None, *, backend: dict) -> dict:
    """The summary.json mapping of one run (``extra``: analysis additions;
    ``backend``: ``engine.backend_info()``)."""
    return {**_summary_core(study, grid, run, arch, backend), **(extra or {})}


def _summary_core(study, grid, run, arch: str, backend: dict) -> dict:
    return {
        "study": study.name,
        "spec_hash": study.hash,
        "arch": arch,
        "backend": backend,
        "method": study.integration.method,
        "grid_shape": list(grid.shape),
        "dims": list(grid.dims),
        "trajectories": int(grid.size),
        "rk_steps": float(run.rk_steps),
        "kernel_seconds": run.seconds,
        "steps_per_s": run.rk_steps / run.seconds if run.seconds > 0 else None,
        "compile_seconds": run.compile_seconds,
        "wall_seconds": run.timings.get("wall_seconds"),
        "failed": int((run.status != 0).sum()),
        "diverged": int((run.status == 1).sum()),
        "bevel_taichi_version": __version__,
    }


def check_writable(out: Path) -> None:
    """Create ``out`` if needed; RunError when it cannot be created or written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunError(f"cannot create output directory {out}: {exc.strerror or exc}") from exc
    if not os.access(out, os.W_OK):
        raise RunError(f"output directory {out} is not writable")


def write(out: str | os.PathLike, ds: xr.Dataset, summary_: dict) -> Path:
    """Write results.zarr and summary.json into ``out`` atomically: both are
    built under a temporary name in ``out`` and renamed into place; an older
    result is moved aside first and put back if any rename fails, so ``out``
    holds either the old pair or the new pair, never a mix."""
    out = Path(out)
    check_writable(out)
    tmp = Path(tempfile.mkdtemp(prefix=".results-", dir=out))
    target, old = out / RESULTS, out / (".old-" + tmp.name.removeprefix(".results-"))
    try:
        ds.to_zarr(tmp / RESULTS, mode="w", consolidated=True, zarr_format=ZARR_FORMAT)
        (tmp / SUMMARY).write_text(summary_text(summary_))
        claim(out, RESULTS, SUMMARY)   # before the renames: never an unlisted result in out
        had_old = target.exists()
        if had_old:
            os.replace(target, old)
        try:
            os.replace(tmp / RESULTS, target)
            os.replace(tmp / SUMMARY, out / SUMMARY)
        except OSError:
            if had_old:
                if target.exists():
                    shutil.rmtree(target, ignore_errors=True)
                os.replace(old, target)
            raise
    except OSError as exc:
        raise RunError(f"writing results to {out} failed: {exc.strerror or exc}") from exc
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(old, ignore_errors=True)
    claim(out, RESULTS, SUMMARY, spec_hash=summary_.get("spec_hash"))
    return out


def summary_text(summary_: dict) -> str:
    """summary.json's text for the mapping ``summary_`` (strict JSON)."""
    return json.dumps(summary_, indent=2, allow_nan=False, default=float) + "\n"


def summary_mapping(summary_: dict) -> dict:
    """``summary_`` as summary.json holds it (lists, plain floats): what
    ``ds.attrs["summary"]`` carries, with or without an output directory."""
    return json.loads(json.dumps(summary_, default=float))


def read(out: str | os.PathLike) -> tuple[xr.Dataset, dict]:
    """(Dataset, summary) of a results directory, loaded into memory; the
    Dataset carries the summary as ``attrs["summary"]`` too."""
    out = Path(out)
    ds = xr.open_zarr(out / RESULTS, consolidated=True).load()
    summary_ = json.loads((out / SUMMARY).read_text())
    ds.attrs["summary"] = summary_
    return ds, summary_


# --- ownership of a results directory -------------------------------------------

def _marker(out: Path) -> dict | None:
    try:
        data = json.loads((out / MARKER).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("paths"), list) else None


def _update_marker(out: str | os.PathLike, paths, spec_hash=None, *, drop=(), by: str | None = None) -> None:
    """Add ``paths`` to (and remove ``drop`` from) the marker of ``out``,
    atomically; set its spec hash when one is given; ``by`` also files
    ``paths`` under that writer's name."""
    out = Path(out)
    marker = _marker(out) or {"tool": "bevel-taichi", "spec_hash": None, "paths": []}
    added, dropped = {str(p) for p in paths}, {str(p) for p in drop}
    marker["paths"] = sorted((set(marker["paths"]) | added) - dropped)
    writers = {name: set(files) - dropped for name, files in marker.get("writers", {}).items()}
    if by is not None:
        writers[by] = writers.get(by, set()) | added
    marker["writers"] = {name: sorted(files) for name, files in sorted(writers.items()) if files}
    if spec_hash is not None:
        marker["spec_hash"] = spec_hash
    marker["version"] = __version__
    write_atomic(out / MARKER, json.dumps(marker, indent=1) + "\n")


def claim(out: str | os.PathLike, *relative_paths: str, spec_hash: str | None = None,
          by: str | None = None) -> None:
    """Record that the tool wrote ``relative_paths`` (relative to ``out``)
    into ``out``: every writer calls this after writing a file there, so a
    later run may replace or delete exactly those. Creates the marker (spec
    hash null) when ``out`` has none yet; ``spec_hash`` sets the hash of the
    results the directory holds; ``by`` names the writer ("report",
    "point", ...), so that it can tell its own files from another writer's
    (the report removes only the figures the report wrote)."""
    _update_marker(out, relative_paths, spec_hash, by=by)


def disown(out: str | os.PathLike, *relative_paths: str) -> None:
    """Remove ``relative_paths`` from the marker (the tool deleted them)."""
    if _marker(Path(out)) is not None:
        _update_marker(out, (), drop=relative_paths)


def owned(out: str | os.PathLike, by: str | None = None) -> set[str]:
    """The paths the marker of ``out`` lists (empty set without a marker);
    with ``by``, only those claimed by that writer."""
    marker = _marker(Path(out))
    if not marker:
        return set()
    return set(marker["paths"]) if by is None else set(marker.get("writers", {}).get(by, ()))


def marked(out: str | os.PathLike) -> bool:
    """Whether ``out`` carries the marker of a bevel-taichi results directory."""
    return _marker(Path(out)) is not None


def is_temporary(name: str) -> bool:
    """Whether ``name`` is one of the tool's temporary names."""
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in TEMP_PATTERNS)


def check_out(out: Path) -> None:
    """Refuse an output path that is a file, or a directory holding anything
    the tool cannot prove it wrote; touch nothing."""
    if out.exists() and not out.is_dir():
        raise InputError(f"output directory {out} is an existing file; give -o a directory")
    theirs = foreign(out)
    if theirs:
        shown = ", ".join(theirs[:5]) + (f" and {len(theirs) - 5} more" if len(theirs) > 5 else "")
        raise InputError(f"{out} holds files bevel-taichi did not write ({shown}); refusing to "
                         f"touch them: choose another -o (or move them away)")


def foreign(out: str | os.PathLike) -> list[str]:
    """Paths in ``out`` (relative, sorted) the tool cannot prove it wrote:
    neither listed in the marker, nor the marker or the lock file, nor a
    temporary name, nor a directory holding only such paths."""
    out = Path(out)
    mine = owned(out)

    def walk(folder: Path, prefix: str) -> tuple[list[str], bool]:
        """(foreign paths under folder, whether folder holds anything owned)."""
        found, any_owned = [], False
        for entry in sorted(os.listdir(folder)):
            rel, path = prefix + entry, folder / entry
            if rel in mine or rel in (MARKER, LOCK) or is_temporary(entry):
                any_owned = any_owned or rel in mine
                continue
            if not path.is_dir() or path.is_symlink():
                found.append(rel)
                continue
            inner, inner_owned = walk(path, rel + "/")
            found += inner if inner_owned or not inner else [rel]
            any_owned = any_owned or inner_owned
        return found, any_owned

    return walk(out, "")[0] if out.is_dir() else []


def sweep(out: str | os.PathLike) -> list[str]:
    """Remove leftovers of the tool's temporary names in ``out`` and
    ``out/figures`` (an interrupted write); return what was removed. An
    ``.old-*`` results store is put back when ``results.zarr`` is missing."""
    out, removed = Path(out), []
    for folder in (out, out / "figures"):
        if not folder.is_dir():
            continue
        for entry in sorted(os.listdir(folder)):
            if not is_temporary(entry):
                continue
            path = folder / entry
            if folder == out and entry.startswith(".old-") and not (out / RESULTS).exists():
                os.replace(path, out / RESULTS)
                continue
            shutil.rmtree(path) if path.is_dir() and not path.is_symlink() else path.unlink()
            removed.append(str(path.relative_to(out)))
    return removed


# --- one writer per results directory ---------------------------------------------

try:
    import fcntl
except ImportError:        # Windows: no flock; the folder is written unlocked
    fcntl = None

#: Locks this process holds, by the directory's real path: [fd, depth, dirs
#: created to hold the lock]. A command that calls another (run renders the
#: report, check runs the study) takes the same lock again, and flock would
#: refuse a second descriptor of one process.
_HELD: dict[str, list] = {}
_HELD_GUARD = threading.Lock()


@contextmanager
def writing(out: str | os.PathLike | None):
    """Hold the lock of results directory ``out`` while the block writes it.

    The lock is an OS file lock (``flock``) on ``out/LOCK``, so it goes
    with its holder: a killed process leaves no stale lock, only a file the
    next writer locks again. Taking it does not wait: while another process
    holds it, :class:`~bevel_taichi.errors.FolderBusy` (exit 2) names the
    folder and the holder's pid and start time, and nothing in ``out`` is
    touched. The same process may take it again inside the block. ``out``
    is created if needed; on release the lock file is removed, and so are
    the directories made for it that are still empty. Without ``fcntl``
    (Windows), where ``out`` cannot be created or the lock file cannot be
    opened (the command's own checks report that), or on a file system
    without locks, the block runs unlocked. ``out`` None: no lock."""
    if out is None or fcntl is None:
        yield
        return
    key = os.path.realpath(out)
    with _HELD_GUARD:
        held = _HELD.get(key)
        if held is not None:
            held[1] += 1
    if held is None:
        held = _acquire(Path(out))
        if held is not None:
            with _HELD_GUARD:
                _HELD[key] = held
    try:
        yield
    finally:
        if held is not None:
            with _HELD_GUARD:
                held[1] -= 1
                last = held[1] == 0
                if last:
                    del _HELD[key]
            if last:
                _release(Path(out), held)


def _acquire(out: Path) -> list | None:
    """Lock ``out`` (see :func:`writing`): [fd, 1, created dirs], or None
    where the folder is written unlocked. FolderBusy while another holds it."""
    if out.exists() and not out.is_dir():
        return None
    created = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    path = out / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError:
            _remove_empty(created)
            return None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise FolderBusy(f"{out} is being written by another bevel-taichi process ({holder}); "
                             f"wait until it has finished, or use another results folder") from None
        except OSError:                     # a file system without locks
            os.close(fd)
            _remove_empty(created)
            return None
        try:                                # the holder before us may have removed the file meanwhile
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    started = datetime.now().astimezone().isoformat(timespec="seconds")
    record = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": started}) + "\n"
    os.ftruncate(fd, 0)
    os.pwrite(fd, record.encode(), 0)
    return [fd, 1, created]


def _holder(fd: int) -> str:
    """Who holds the lock of ``fd``'s file, from its record: the holder
    writes it just after locking, so an empty record is read again briefly."""
    for _ in range(40):
        try:
            data = json.loads(os.pread(fd, 4096, 0) or b"null")
        except (OSError, ValueError):
            data = None
        if isinstance(data, dict) and "pid" in data:
            host = f" on {data['host']}" if data.get("host") not in (None, socket.gethostname()) else ""
            return f"pid {data['pid']}{host}, started {data.get('started', 'at an unknown time')}"
        time.sleep(0.025)
    return "pid unknown"


def _release(out: Path, held: list) -> None:
    """Remove the lock file (still locked, so that a writer waiting on it
    sees it gone and locks a new one), unlock, and remove the directories
    created for the lock that nothing else went into."""
    fd, _, created = held
    try:
        (out / LOCK).unlink(missing_ok=True)
    except OSError:
        pass
    os.close(fd)
    _remove_empty(created)


def _remove_empty(folders: list[Path]) -> None:
    """rmdir each of ``folders`` (deepest first) while it is empty."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


WORK = ".work"
MANIFEST = "manifest.json"


class ChunkStore:
    """The in-progress store of a chunked run: ``OUT/.work/raw.zarr`` (one
    zarr array per raw field, slot order, zarr chunks aligned with run
    chunks so each chunk's write touches only its own files) and
    ``OUT/.work/manifest.json`` (spec hash, chunk ranges, finished chunks and
    their timings), rewritten atomically after each chunk's region write.

    A chunk is done once it is in the manifest; a crash or Ctrl-C in the
    middle of a region write leaves it out, so at most the chunks in flight
    are redone on resume.
    """

    def __init__(self, out: str | os.PathLike):
        self.root = Path(out) / WORK
        self.raw = self.root / "raw.zarr"
        self.manifest_path = self.root / MANIFEST

    def manifest(self) -> dict | None:
        try:
            return json.loads(self.manifest_path.read_text())
        except (OSError, ValueError):
            return None

    def create(self, spec_hash: str, chunks: list[tuple[int, int]], shapes: dict[str, tuple]) -> None:
        """Start afresh (removing any older partial run)."""
        import zarr

        claim(self.root.parent, WORK)
        shutil.rmtree(self.root, ignore_errors=True)
        self.root.mkdir(parents=True)
        size = chunks[0][1] - chunks[0][0]
        group = zarr.open_group(str(self.raw), mode="w", zarr_format=ZARR_FORMAT)
        for name, (shape, dtype) in shapes.items():
            group.create_array(name, shape=shape, chunks=(size,) + tuple(shape[1:]), dtype=dtype,
                               fill_value=np.nan if np.dtype(dtype).kind == "f" else 0)
        self._write_manifest({"spec_hash": spec_hash, "chunks": [list(c) for c in chunks],
                              "done": {}, "version": __version__})

    def _write_manifest(self, manifest: dict) -> None:
        write_atomic(self.manifest_path, json.dumps(manifest, indent=1))

    def write_chunk(self, cid: int, arrays: dict, meta: dict) -> None:
        """Write chunk ``cid``'s arrays into its region, then mark it done."""
        import zarr

        manifest = self.manifest()
        a, b = manifest["chunks"][cid]
        group = zarr.open_group(str(self.raw), mode="r+")
        for name in group.array_keys():
            if arrays.get(name) is not None:
                group[name][a:b] = arrays[name]
        manifest["done"][str(cid)] = meta
        self._write_manifest(manifest)

    def load(self) -> dict[str, np.ndarray]:
        import zarr

        group = zarr.open_group(str(self.raw), mode="r")
        return {name: group[name][...] for name in group.array_keys()}

    def done_count(self) -> int:
        """How many chunks the manifest lists as finished (0 without one)."""
        manifest = self.manifest()
        return len(manifest["done"]) if manifest else 0

    def remove(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)
        disown(self.root.parent, WORK)


def existing_hash(out: str | os.PathLike) -> str | None:
    """The spec hash of complete results in ``out``, if any."""
    try:
        return json.loads((Path(out) / SUMMARY).read_text()).get("spec_hash")
    except (OSError, ValueError):
        return None
