"""Run a study (``bevel-taichi run``): every grid point integrated and
analysed into a results folder by :func:`bevel_taichi.pipeline.run_study`,
then the report rendered from what was written."""

from __future__ import annotations

import functools
from pathlib import Path

import xarray as xr

from .. import pipeline
from ..report import drawing
from ..spec import load_study

__all__ = ["render_report", "run", "run_study"]


def render_report(out: Path, helper=None) -> Path:
    """Write ``out/report.html`` from the results in ``out`` (``helper``: a
    :class:`bevel_taichi.report.drawing.Helper` that draws a share of the
    figures)."""
    if helper is not None:
        helper.ask(out)     # before the imports below: the helper has them already
    from ..report import render_report as render   # matplotlib and jinja2 load only when a report is made

    return render(out, helper)


def run_study(study, out=None, *, report: bool = True, helper=None, **options) -> xr.Dataset:
    """:func:`bevel_taichi.pipeline.run_study` (``options`` are its keywords),
    and with ``out`` the report ``out/report.html`` unless ``report`` is
    false (``helper``: a :class:`bevel_taichi.report.drawing.Helper` that
    draws a share of its figures). The report is rendered inside the run's
    lock, after the results are written, so an interrupt there keeps the
    results."""
    render = functools.partial(render_report, helper=helper) if report else None
    return pipeline.run_study(study, out, render=render, **options)


def run(path, out=None, *, arch: str | None = None, quiet: bool = False, report: bool = True,
        **options) -> tuple[Path, bool]:
    """Run the study at ``path`` into ``out`` (default: ``study.results_dir``),
    writing ``out/report.html`` unless ``report`` is false (a forked helper
    draws a share of its figures where a core is idle:
    :mod:`bevel_taichi.report.drawing`); return the
    results directory and whether anything was run (``--resume`` over
    complete results runs nothing). ``options`` go to
    :func:`~bevel_taichi.pipeline.run_study` (resume, force, keep_previous,
    executor, scheduler, chunk_trajectories)."""
    study = load_study(path)
    out = Path(out) if out is not None else study.results_dir
    ran = not (options.get("resume") and pipeline.complete(out, study))
    helper = drawing.start() if report and ran else None     # forked before Taichi starts its threads
    try:
        run_study(study, out, arch=arch, quiet=quiet, report=report, helper=helper, **options)
    finally:
        if helper is not None:
            helper.close()
    return out, ran
