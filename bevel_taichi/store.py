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

The folder itself (the ownership marker, the lock, the guard, writes with
rollback) is :mod:`bevel_taichi.outdir`'s: one process writes a results
directory at a time, and every command that writes into OUT holds its lock
for the whole command.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from . import outdir
from ._version import __version__
from .errors import RunError
from .files import write_atomic
from .layout import BEARING_COORDS, STATUS, stat
from .model import DESCRIPTIONS, RECORDABLE, STATE_NAMES

__all__ = ["MANIFEST", "RESULTS", "SUMMARY", "UNITS", "VARIABLES", "WORK", "ZARR_FORMAT", "ChunkStore", "describe",
           "existing_hash", "impact_variables", "read", "summary", "summary_mapping", "summary_text", "to_dataset",
           "without_dask_probe", "write"]

RESULTS = "results.zarr"
SUMMARY = "summary.json"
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


class _DaskIfLoaded:
    """xarray's duck-array registry entry for Dask (module, version, array
    type, available) that imports nothing: Dask's as it is when dask.array
    is loaded, else none (no array can be a Dask array then)."""

    @property
    def module(self):
        return sys.modules["dask"] if "dask.array" in sys.modules else None

    @property
    def version(self):
        from packaging.version import Version

        return Version(self.module.__version__ if self.module is not None else "0")

    @property
    def type(self) -> tuple:
        return (sys.modules["dask.array"].Array,) if "dask.array" in sys.modules else ()

    @property
    def available(self) -> bool:
        return self.module is not None


@contextlib.contextmanager
def without_dask_probe():
    """Run a block without xarray importing dask.array.

    xarray asks of every array it wraps (building a Dataset, any arithmetic
    on one) whether it is a Dask array, and to ask it imports dask.array
    (with scipy.sparse: a third of a second or more) wherever Dask is
    installed. While dask.array is not imported no array can be one, so for
    the block xarray's registry entry for Dask says so (:class:`_DaskIfLoaded`,
    Dask's own type once something loads dask.array); the entry is removed
    after, and the first question outside the block imports dask.array as
    before. Nothing is changed when xarray has asked already, or where it
    keeps no such registry."""
    try:
        from xarray.namedarray import pycompat
        cache = pycompat._cached_duck_array_modules
    except (ImportError, AttributeError):
        cache = None
    if not isinstance(cache, dict) or "dask" in cache:
        yield
        return
    entry = cache["dask"] = _DaskIfLoaded()
    try:
        yield
    finally:
        if cache.get("dask") is entry:
            del cache["dask"]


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


def write(out: str | os.PathLike, ds: xr.Dataset, summary_: dict) -> Path:
    """Write results.zarr and summary.json into ``out`` together
    (:func:`bevel_taichi.outdir.replace_together`): ``out`` holds either the
    old pair or the new pair, never a mix, and a failed write leaves the
    old pair in place."""
    out = Path(out)
    outdir.check_writable(out)

    def results(path: Path) -> None:
        ds.to_zarr(path, mode="w", consolidated=True, zarr_format=ZARR_FORMAT)

    def summary_file(path: Path) -> None:
        path.write_text(summary_text(summary_))

    try:
        outdir.replace_together(out, {RESULTS: results, SUMMARY: summary_file})
    except OSError as exc:
        raise RunError(f"writing results to {out} failed: {exc.strerror or exc}") from exc
    outdir.claim(out, RESULTS, SUMMARY, spec_hash=summary_.get("spec_hash"))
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
    ds = xr.open_zarr(out / RESULTS, consolidated=True, chunks=None).load()   # into numpy arrays, no Dask graph
    summary_ = json.loads((out / SUMMARY).read_text())
    ds.attrs["summary"] = summary_
    return ds, summary_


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

        outdir.claim(self.root.parent, WORK)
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
        outdir.disown(self.root.parent, WORK)


def existing_hash(out: str | os.PathLike) -> str | None:
    """The spec hash of complete results in ``out``, if any."""
    try:
        return json.loads((Path(out) / SUMMARY).read_text()).get("spec_hash")
    except (OSError, ValueError):
        return None
