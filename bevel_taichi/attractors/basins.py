"""Basins of attraction: a plane of initial states at one parameter point,
each cell integrated and labelled with the attractor it settles on.

The ``basins:`` block of a study names the point (``at``: omega and any
other model parameter; the rest are the study's base values and the first
value of every other sweep axis), the plane (two state variables, default
``[th, vth]``), its ``resolution`` and ``range`` (default: the start box
around the static state, ``analysis.start_box``) and the ``fixed`` values
of the other coordinates (default: the static state). Every cell is one
trajectory in one batch (the study's method and step; transient and
recorded periods from the block or the integration), classified as grid
points are (:mod:`bevel_taichi.measure.classification`) and grouped into
attractors (:func:`~bevel_taichi.attractors.grouping.group_cells`). The
result is an xarray Dataset on the plane's two coordinates:
``attractor`` (index, -1 failed), ``motion``, ``period``, ``x_n_min``,
``x_n_max``, ``lle``, with the attractors and their basin fractions in
``attrs["attractors"]`` (JSON). ``OUT/basins.zarr`` is written atomically
and claimed in the directory's marker, under the same rules as ``run``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import xarray as xr

from .. import engine, model, outdir, store
from ..errors import RunError, SpecError, SpecIssue
from ..layout import stat
from ..measure import classification
from ..progress import progress_bar
from . import grouping
from .multistart import attractor_table
from ..starts import box

__all__ = ["BASINS", "compute", "no_block", "plane_states", "point_row", "write"]

BASINS = "basins.zarr"
_B = model.PARAM_INDEX["b"]


def no_block(study) -> SpecError:
    file = str(study.source) if study.source is not None else "<dict>"
    return SpecError([SpecIssue("basins", "the study has no basins: block; add one, e.g. "
                                "'basins: {at: {omega: 1.7}, plane: [th, vth], resolution: [200, 200]}'",
                                file)])


def point_row(study) -> np.ndarray:
    """The parameter row of the basins' point (module docs)."""
    values = {k: float(v[0]) for k, v in study.axes.items()}
    values.update({k: float(v) for k, v in study.basins.at.items()})
    merged = {**study.base_parameters, **values}
    return np.array([merged[name] for name in model.PARAM_NAMES])


def plane_states(study, row: np.ndarray) -> tuple[dict, np.ndarray]:
    """({coordinate: values} of the plane's axes, (n1 * n0, 14) initial
    states, the second coordinate varying slowest)."""
    spec = study.basins
    static = model.static_equilibrium({n: row[i] for i, n in enumerate(model.PARAM_NAMES)})
    base = static.copy()
    for name, value in spec.fixed.items():
        base[model.STATE_NAMES.index(name)] = value
    half = box(study.analysis.start_box)
    axes = {}
    for name, n in zip(spec.plane, spec.resolution):
        i = model.STATE_NAMES.index(name)
        lo, hi = spec.range.get(name, (static[i] - half[i], static[i] + half[i]))
        axes[name] = np.linspace(lo, hi, n) if n > 1 else np.array([(lo + hi) / 2])
    first, second = spec.plane
    g0, g1 = np.meshgrid(axes[first], axes[second], indexing="xy")
    states = np.tile(base, (g0.size, 1))
    states[:, model.STATE_NAMES.index(first)] = g0.ravel()
    states[:, model.STATE_NAMES.index(second)] = g1.ravel()
    return axes, states


def _window_study(study):
    """The study with the basins block's transient and recorded periods."""
    from ..spec import load_study

    b = study.basins
    if b.transient_periods is None and b.record_periods is None:
        return study
    spec = study.to_dict()
    for key in ("transient_periods", "record_periods"):
        if getattr(b, key) is not None:
            spec["integration"][key] = getattr(b, key)
    return load_study(spec)


def compute(study, *, quiet: bool = True) -> xr.Dataset:
    """The basins Dataset of ``study`` (module docs); integrates one batch."""
    if study.basins is None:
        raise no_block(study)
    work = _window_study(study)
    row = point_row(study)
    axes, states = plane_states(study, row)
    rows = np.tile(row, (states.shape[0], 1))
    integ = work.integration

    bar = progress_bar(len(rows) * (integ.transient_periods + integ.record_periods), 0, quiet,
                        f"{study.name} basins")
    runner = engine.Runner(work, bar)
    lyapunov = work.analysis.lyapunov
    t0 = time.perf_counter()
    try:
        out = engine.integrate_rows(work, rows, states, lyapunov=lyapunov, runner=runner)
        got = classification.classify(work, rows, out, lyapunov=lyapunov)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    return _dataset(study, work, axes, row, out, got, runner, seconds)


def _dataset(study, work, axes, row, out, got, runner, seconds) -> xr.Dataset:
    """Label the cells and lay them out on the plane."""
    a = work.analysis
    x_min, x_max = stat(out["stats"], "x_n_min"), stat(out["stats"], "x_n_max")
    ok = (out["status"] == 0) & ~np.isin(got["motion"], ("DIV", "FAIL"))
    label = grouping.group_cells(out["poincare"], ok, x_min, x_max, got["period"],
                                 atol=a.period_atol, rtol=a.period_rtol)
    starts = {"motion": got["motion"][None], "x_n_min": x_min[None], "x_n_max": x_max[None]}
    if out.get("lle") is not None:
        starts["lle"] = out["lle"][None]
    table = attractor_table(starts, 0, label[None], float(row[_B]))
    first, second = work.basins.plane
    shape = (len(axes[second]), len(axes[first]))
    dims = (second, first)
    data = {"attractor": (dims, label.reshape(shape)), "motion": (dims, got["motion"].reshape(shape)),
            "period": (dims, got["period"].reshape(shape)),
            "x_n_min": (dims, x_min.reshape(shape)), "x_n_max": (dims, x_max.reshape(shape))}
    if out.get("lle") is not None:
        data["lle"] = (dims, out["lle"].reshape(shape))
    ds = xr.Dataset(data, coords={first: axes[first], second: axes[second]})
    ds.attrs.update({
        "study": study.name, "spec_hash": study.hash, "plane": json.dumps(list(work.basins.plane)),
        "at": json.dumps({n: float(row[i]) for i, n in enumerate(model.PARAM_NAMES)}),
        "attractors": json.dumps(table), "failed_fraction": float((label < 0).mean()),
        "transient_periods": work.integration.transient_periods,
        "record_periods": work.integration.record_periods,
        "rk_steps": runner.rk_steps, "kernel_seconds": runner.kernel_seconds,
        "compile_seconds": runner.compile_seconds, "seconds": seconds,
    })
    return ds


def write(out: Path, ds: xr.Dataset) -> Path:
    """``out/basins.zarr``, atomically (built under a temporary name, then
    renamed over the tool's previous one, which is put back when the write
    fails: :func:`bevel_taichi.outdir.replace_together`), claimed in the
    marker."""
    target = out / BASINS

    def basins_store(path: Path) -> None:
        ds.to_zarr(path, mode="w", consolidated=True, zarr_format=store.ZARR_FORMAT)

    try:
        outdir.replace_together(out, {BASINS: basins_store}, by="basins")
    except OSError as exc:
        raise RunError(f"writing {target} failed: {exc.strerror or exc}") from exc
    return target
