"""Study -> engine -> results: the one function behind ``bevel-taichi run``."""

from __future__ import annotations

import os
import sys

import xarray as xr

from . import engine, store
from .analyze import analyze
from .grid import Grid


def _progress_bar(total: int, quiet: bool, label: str):
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="traj·period", unit_scale=True, desc=label,
                file=sys.stderr, mininterval=0.5, dynamic_ncols=True)


def run_study(study, out: str | os.PathLike | None = None, *, arch: str | None = None,
              quiet: bool = True, analysis: bool = True) -> xr.Dataset:
    """Integrate every grid point of ``study`` (a :class:`~bevel_taichi.spec.Study`,
    or anything :func:`~bevel_taichi.spec.load_study` accepts) and return the
    results as an xarray Dataset (layout in :mod:`bevel_taichi.store`).

    With ``out``, also write ``out/results.zarr`` and ``out/summary.json``
    (atomically). ``arch`` overrides the study's arch. ``analysis`` (default
    on) classifies every point, computes Floquet multipliers, locates and
    refines bifurcation points and the requested spectra
    (:mod:`bevel_taichi.analyze`); the located points and spectra go to
    summary.json. ``quiet=False`` shows a
    progress bar (trajectories x periods done, rate, ETA) on stderr.
    """
    from .spec import Study, load_study

    if not isinstance(study, Study):
        study = load_study(study)
    used = engine.init(arch or study.arch)
    grid = Grid.from_study(study)
    integ = study.integration
    bar = _progress_bar(grid.size * (integ.transient_periods + integ.record_periods), quiet, study.name)
    try:
        run = engine.integrate(study, grid, progress=bar, lyapunov=study.analysis.lyapunov)
    finally:
        if bar is not None:
            bar.close()
    variables, extra = analyze(study, grid, run) if analysis else ({}, {})
    ds = store.to_dataset(study, grid, run, used, variables)
    if out is not None:
        store.write(out, ds, store.summary(study, grid, run, used, extra))
    return ds
