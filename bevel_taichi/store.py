"""Results on disk: ``OUT/results.zarr`` (an xarray Dataset) and
``OUT/summary.json``, both written atomically (temporary name, then rename),
so a failed run never leaves a half-written result in place.

Layout of results.zarr: one dimension per sweep axis in spec order (values as
coordinates), ``direction`` when a continuation runs both ways, ``sample``
for Poincaré samples and ``state`` for final states. Variables:
``poincare_<var>`` per recorded variable, ``x_n_min/max/rms``,
``F_min/max/rms``, ``separation_fraction`` (share of the window with
|x_n| <= b), ``bearing_gap_min`` (per bearing coordinate, min |q| - b_j:
<= 0 means contact loss inside the clearance), ``lle`` (when computed),
``motion``/``period``/``impact``/``floquet_*`` (the analysis, when run),
``diverged`` (bool), ``status`` (code, see
``attrs['status_codes']``), ``fail_time`` and ``final_state``. Attributes: the
resolved spec (JSON), its hash, package and Taichi versions, arch, timings.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from .engine.backend import backend_info
from .errors import RunError
from .model import STATE_NAMES

RESULTS = "results.zarr"
SUMMARY = "summary.json"
#: Zarr v2 on disk: its string and consolidated-metadata encodings are
#: stable, where zarr v3 still flags both as unspecified.
ZARR_FORMAT = 2


def to_dataset(study, grid, run, arch: str, extra: dict | None = None) -> xr.Dataset:
    """Gridded xarray Dataset of one run (``run`` is an engine.Integration);
    ``extra`` adds flat per-point variables (the analysis: motion, period,
    impact, floquet_*)."""
    import taichi as ti

    from .kernels.sweep import BEARING_COORDS, STATUS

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
        data["x_n_min"] = (dims, st[:, 0].reshape(shape))
        data["x_n_max"] = (dims, st[:, 1].reshape(shape))
        data["x_n_rms"] = (dims, np.sqrt(st[:, 2] / st[:, 6]).reshape(shape))
        data["F_min"] = (dims, st[:, 3].reshape(shape))
        data["F_max"] = (dims, st[:, 4].reshape(shape))
        data["F_rms"] = (dims, np.sqrt(st[:, 5] / st[:, 6]).reshape(shape))
        data["separation_fraction"] = (dims, (st[:, 7] / st[:, 6]).reshape(shape))
    data["bearing_gap_min"] = (dims + ("bearing",), st[:, 8:].reshape(shape + (-1,)))
    if run.lle is not None:
        data["lle"] = (dims, run.lle.reshape(shape))
    data["diverged"] = (dims, (run.status != 0).reshape(shape))
    data["status"] = (dims, run.status.reshape(shape))
    data["fail_time"] = (dims, run.fail_time.reshape(shape))
    data["final_state"] = (dims + ("state",), run.final_state.reshape(shape + (-1,)))
    for name, values in (extra or {}).items():
        data[name] = (dims, np.asarray(values).reshape(shape))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "study": study.name,
        "spec": json.dumps(study.to_dict()),
        "spec_hash": study.hash,
        "bevel_taichi_version": __version__,
        "taichi_version": ".".join(map(str, ti.__version__)),
        "arch": arch,
        "backend": json.dumps(backend_info()),
        "status_codes": json.dumps(STATUS),
        "rk_steps": run.rk_steps,
        "kernel_seconds": run.seconds,
        "compile_seconds": run.compile_seconds,
    })
    return ds


def summary(study, grid, run, arch: str, extra: dict | None = None) -> dict:
    """The summary.json mapping of one run (``extra``: analysis additions)."""
    return {**_summary_core(study, grid, run, arch), **(extra or {})}


def _summary_core(study, grid, run, arch: str) -> dict:
    return {
        "study": study.name,
        "spec_hash": study.hash,
        "arch": arch,
        "backend": backend_info(),
        "method": study.integration.method,
        "grid_shape": list(grid.shape),
        "dims": list(grid.dims),
        "trajectories": int(grid.size),
        "rk_steps": float(run.rk_steps),
        "seconds": run.seconds,
        "steps_per_s": run.rk_steps / run.seconds if run.seconds > 0 else None,
        "compile_seconds": run.compile_seconds,
        "wall_seconds": run.timings.get("wall_seconds"),
        "diverged": int((run.status != 0).sum()),
        "version": __version__,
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
        (tmp / SUMMARY).write_text(json.dumps(summary_, indent=2, allow_nan=False, default=float) + "\n")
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
    return out


def read(out: str | os.PathLike) -> tuple[xr.Dataset, dict]:
    """(Dataset, summary) of a results directory, loaded into memory."""
    out = Path(out)
    ds = xr.open_zarr(out / RESULTS, consolidated=True).load()
    return ds, json.loads((out / SUMMARY).read_text())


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
        tmp = self.manifest_path.with_suffix(".tmp")
        tmp.write_text(json.dumps(manifest, indent=1))
        os.replace(tmp, self.manifest_path)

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

    def remove(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)


def existing_hash(out: str | os.PathLike) -> str | None:
    """The spec hash of complete results in ``out``, if any."""
    try:
        return json.loads((Path(out) / SUMMARY).read_text()).get("spec_hash")
    except (OSError, ValueError):
        return None
