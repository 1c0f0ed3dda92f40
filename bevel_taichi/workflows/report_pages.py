"""Re-render a results folder's report without simulating (``bevel-taichi
report``)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["report"]


def report(out) -> Path:
    """Write ``out/report.html`` (and ``out/figures/*.png``) from
    ``out/results.zarr`` and ``out/summary.json``; return the report's path.
    InputError when ``out`` holds no results."""
    from ..report import render_report   # matplotlib and jinja2 load only when a report is made

    return render_report(out)
