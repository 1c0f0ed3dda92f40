"""A check's rows as a text table and as JUnit XML."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from numbers import Real

from ..textable import aligned, telling_digits
from .compare import CAPTURE, Row, exit_code

__all__ = ["junit", "line_label", "table"]


def line_label(line: Mapping) -> str:
    """``xi_p=1, down`` for a line dict ('-' for the only line)."""
    parts = [str(v) if k == "direction" else f"{k}={v:g}" if isinstance(v, Real) else f"{k}={v}"
             for k, v in line.items()]
    return ", ".join(parts) or "-"


def _num(x: float | None, fmt: str) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def table(rows: Sequence[Row], *, show_line: bool | None = None) -> str:
    """The rows as an aligned text table, with a one-line tally; the line
    column is left out when ``show_line`` is false (default: when no row has
    line keys)."""
    if show_line is None:
        show_line = any(r.line for r in rows)
    head = ("kind", "line", "expected", "measured", "difference", "tolerance", "status")
    body = []
    for r in rows:
        d = telling_digits(r.difference, r.tolerance)
        body.append((r.label, line_label(r.line), _num(r.expected, f".{3 + d}f"), _num(r.measured, f".{3 + d}f"),
                     _num(r.difference, f"+.{d}e"), _num(r.tolerance, f".{d if d > 2 else 1}e"),
                     r.status.upper() if r.status != "ok" else "ok"))
    lines = aligned(head, body, drop=() if show_line else ("line",))
    count = {s: sum(r.status == s for r in rows) for s in ("ok", "moved", "missing", "unexpected")}
    n_expected = len(rows) - count["unexpected"]
    verdict = "PASS" if exit_code(rows) == 0 else "FAIL"
    lines.append(f"{verdict}: {n_expected} expected ({count['ok']} ok, {count['moved']} moved, "
                 f"{count['missing']} missing), {count['unexpected']} unexpected")
    return "\n".join(lines)


def _case_name(r: Row) -> str:
    where = "" if not r.line else f" [{line_label(r.line)}]"
    if r.status == "unexpected":
        return f"unexpected {r.label} at omega={r.measured:.6g}{where}"
    return f"{r.label} at omega={r.expected:.6g}{where}"


def junit(rows: Sequence[Row], *, suite: str, seconds: float = 0.0) -> ET.ElementTree:
    """JUnit XML: one testcase per row, a <failure> on each row not ok."""
    failed = [r for r in rows if r.status != "ok"]
    root = ET.Element("testsuite", name=f"bevel-taichi check {suite}", tests=str(len(rows)),
                      failures=str(len(failed)), errors="0", skipped="0", time=f"{seconds:.3f}")
    for r in rows:
        case = ET.SubElement(root, "testcase", classname=f"bevel_taichi.check.{suite}", name=_case_name(r))
        if r.status == "ok":
            continue
        if r.status == "unexpected":
            message = f"unexpected {r.kind} at omega {r.measured:.6g} (no expected point matched it)"
        elif r.status == "missing":
            message = (f"expected {r.kind} at omega {r.expected:.6g}, none measured within "
                       f"{CAPTURE * r.tolerance:.3g} on this line")
        else:
            d = telling_digits(r.difference, r.tolerance)
            message = (f"expected {r.expected:.{4 + d}g}, measured {r.measured:.{4 + d}g}, "
                       f"difference {r.difference:+.{d}e} exceeds tolerance {r.tolerance:.{d}e}")
        ET.SubElement(case, "failure", message=message, type=r.status).text = message
    return ET.ElementTree(root)
