"""Run a study (``bevel-taichi run``): every grid point integrated and
analysed into a results folder by :func:`bevel_taichi.pipeline.run_study`,
then the report rendered from what was written."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from .. import pipeline
from ..spec import load_study

__all__ = ["render_report", "run", "run_study"]


def render_report(out: Path) -> Path:
    """Write ``out/report.html`` from the results in ``out``."""
    from ..report import render_report as render   # matplotlib and jinja2 load only when a report is made

    return render(out)


def run_study(study, out=None, *, report: bool = True, **options) -> xr.Dataset:
    """:func:`bevel_taichi.pipeline.run_study` (``options`` are its keywords),
    and with ``out`` the report ``out/report.html`` unless ``report`` is
    false. The report is rendered inside the run's lock, after the results
    are written, so an interrupt there keeps the results."""
    return pipeline.run_study(study, out, render=render_report if report else None, **options)


def run(path, out=None, *, arch: str | None = None, quiet: bool = False, report: bool = True,
        **options) -> tuple[Path, bool]:
    """Run the study at ``path`` into ``out`` (default: ``study.results_dir``),
    writing ``out/report.html`` unless ``report`` is false; return the
    results directory and whether anything was run (``--resume`` over
    complete results runs nothing). ``options`` go to
    :func:`~bevel_taichi.pipeline.run_study` (resume, force, keep_previous,
    executor, scheduler, chunk_trajectories)."""
    study = load_study(path)
    out = Path(out) if out is not None else study.results_dir
    ran = not (options.get("resume") and pipeline.complete(out, study))
    run_study(study, out, arch=arch, quiet=quiet, report=report, **options)
    return out, ran
