"""The basins of attraction on a plane of starts at one parameter point
(``bevel-taichi basins``): every cell integrated and classified by
:func:`bevel_taichi.attractors.basins.compute`, written as
``OUT/basins.zarr``."""

from __future__ import annotations

import os
from pathlib import Path

import xarray as xr

from .. import engine, outdir
from ..attractors.basins import compute, no_block, write

__all__ = ["basins"]


def basins(study, out: str | os.PathLike | None = None, *, quiet: bool = True,
           arch: str | None = None) -> xr.Dataset:
    """The basins of attraction of ``study``'s ``basins:`` block (a
    :class:`~bevel_taichi.spec.Study` or anything ``load_study`` accepts) as
    an xarray Dataset (:mod:`bevel_taichi.attractors.basins`); with
    ``out``, also ``out/basins.zarr`` (``out`` must be empty, missing or
    the tool's: nothing of a user's is overwritten; it is locked while the
    basins are computed and written, :func:`bevel_taichi.outdir.writing`).
    ``quiet=False`` shows a progress bar on stderr."""
    from ..spec import Study, load_study

    if not isinstance(study, Study):
        study = load_study(study)
    if study.basins is None:
        raise no_block(study)
    if out is not None:
        out = Path(out)
        outdir.check_out(out)
    with outdir.writing(out):
        engine.init(arch or study.arch, source="--arch" if arch else "spec key arch")
        ds = compute(study, quiet=quiet)
        if out is not None:
            write(out, ds)
    return ds
