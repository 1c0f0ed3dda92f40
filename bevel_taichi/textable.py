"""Plain-text output shared by the commands: aligned tables (``check``,
``calibrate``), the digits that tell a difference from its tolerance
(``check`` and the report's check table) and a one-line rendering of a pydantic validation error for
input that is not a spec file (reference files, command-line overrides)."""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["aligned", "telling_digits", "validation_problems"]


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


def telling_digits(difference: float | None, tolerance: float | None, most: int = 10) -> int:
    """Digits after the point of the difference's mantissa (2 at least):
    enough that |difference| and the tolerance print differently, so a row
    on the edge shows which side of it the point fell ("-1.000004e-03"
    against "1.000000e-03", not "-1.00e-03" against "1.00e-03")."""
    if difference is None or tolerance is None or not (math.isfinite(difference) and math.isfinite(tolerance)):
        return 2
    for d in range(2, most + 1):
        if format(abs(difference), f".{d}e") != format(tolerance, f".{d}e"):
            return d
    return most
