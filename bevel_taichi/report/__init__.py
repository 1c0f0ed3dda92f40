"""The HTML design report of a results directory.

``render_report(OUT)`` writes ``OUT/report.html`` (one self-contained file)
and its figures (``OUT/figures/*.png``, ``*.svg``) from ``OUT/results.zarr`` and
``OUT/summary.json``; figures live in :mod:`.figures` (the bifurcation
diagram in :mod:`.diagram`), the tables in :mod:`.tables`, the one
Jinja environment and its filters in :mod:`.environment`, the context and the
writing in :mod:`.render`, the templates in the package's ``templates`` folder.
"""

__all__ = ["render_report"]


def render_report(out_dir, helper=None):
    """:func:`.render.render_report`, its modules (matplotlib, jinja2)
    imported on the first call, so that :mod:`.drawing` imports without them."""
    from .render import render_report as render

    return render(out_dir, helper)
