"""Plain-text output shared by the commands: aligned tables (``check``,
``calibrate``) and a one-line rendering of a pydantic validation error for
input that is not a spec file (reference files, command-line overrides)."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["aligned", "validation_problems"]


def aligned(head: Sequence[str], body: Sequence[Sequence[str]], *, drop: Sequence[str] = ()) -> list[str]:
    """``head`` and the rows of ``body`` as left-aligned columns two spaces
    apart, a rule of dashes under the head; the columns named in ``drop``
    are left out."""
    keep = [i for i, name in enumerate(head) if name not in drop]
    rows = [[row[i] for i in keep] for row in (head, *body)]
    widths = [max(len(x) for x in col) for col in zip(*rows)]
    lines = ["  ".join(x.ljust(w) for x, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return lines


def validation_problems(exc) -> str:
    """A pydantic ``ValidationError`` as ``key.path: message; ...`` on one line."""
    return "; ".join(f"{'.'.join(map(str, e['loc'])) or '<root>'}: {e['msg']}"
                     for e in exc.errors(include_url=False))
