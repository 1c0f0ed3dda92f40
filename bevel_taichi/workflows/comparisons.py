"""What changed between two runs (``bevel-taichi diff``): the stored
results compared by :func:`bevel_taichi.diff.diff_runs`, and the
comparison as a page in the report's style."""

from __future__ import annotations

from pathlib import Path

from ..diff import CAPTURE_DISTANCE, TOLERANCE, RunDiff, diff_runs, line_text, status_text
from ..errors import RunError
from ..files import write_atomic

__all__ = ["diff", "html"]


def diff(a, b, *, html_path=None, tolerance: float = TOLERANCE, capture: float = CAPTURE_DISTANCE):
    """Compare ``a`` and ``b``; write the HTML page to ``html_path`` when given."""
    d = diff_runs(a, b, tolerance=tolerance, capture=capture)
    if html_path is not None:
        try:
            write_atomic(Path(html_path), html(d))
        except OSError as exc:
            raise RunError(f"cannot write {html_path}: {exc.strerror or exc}") from None
    return d


def html(d: RunDiff) -> str:
    """The differences as a self-contained HTML page (the report's style)."""
    from ..report.environment import environment

    return environment().get_template("diff.html.j2").render(
        d=d, tally={s: sum(p["status"] == s for p in d.points) for s in ("same", "moved", "removed", "added")},
        line_text=line_text, status_text=status_text, capture=d.capture)
