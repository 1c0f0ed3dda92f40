"""Regression checks of located bifurcation points (``bevel-taichi check``).

A run's summary.json lists the bifurcation points it located (kind, omega,
the values of the other axes of its omega line, direction, ...; see
:mod:`bevel_taichi.analysis.bifurcations`). A check compares them with
expected points, which come from a study's ``expect:`` block
(:class:`~bevel_taichi.spec.ExpectSpec`) or from a reference file.

Matching (:func:`compare`, pure): for each expected point, the measured
points of the same kind on the same line (every line key of the expected
point equal to the measured entry's value, numbers within
:data:`LINE_ATOL`) are candidates and the one nearest in omega is its match:
``ok`` when |difference| <= tolerance, ``moved`` when outside, ``missing``
when there is no candidate. Measured points of a checked kind (``kinds``,
default: the kinds of the expected points) that matched no expected point
are ``unexpected``. Every status but ``ok`` fails the check.

Reference file (JSON), written by ``bevel-taichi check --update``::

    {
      "study": "ci_check",                  # informational
      "spec_hash": "3f2a...",               # hash of the spec that measured it (informational)
      "tolerance": 0.001,                   # default per-point tolerance in omega
      "kinds": ["grazing", "jump"],         # optional: kinds whose unexpected points fail
      "points": [
        {"kind": "grazing", "omega": 0.53209},
        {"kind": "jump", "omega": 1.2345, "xi_p": 1.0, "direction": "down", "tolerance": 0.002}
      ]
    }

``points`` entries are those of an ``expect:`` block: kind, omega, optional
tolerance and direction, and the other axes' values as extra keys.
"""

from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from pathlib import Path

from pydantic import ValidationError

from .errors import InputError
from .spec import ExpectSpec

#: Two line values (other axes' values) are equal within this.
LINE_ATOL = 1e-9
#: Keys of a reference file besides those of an expect: block.
_REFERENCE_INFO = ("study", "spec_hash")


@dataclass(frozen=True)
class Expected:
    """An expected point, resolved: ``line`` holds its line keys (other axes'
    values, and direction when given); ``tolerance`` is the effective one,
    ``own_tolerance`` the one given for the point alone (None: the default)."""

    kind: str
    omega: float
    tolerance: float
    line: dict
    own_tolerance: float | None = None


@dataclass(frozen=True)
class Row:
    """One line of a check: an expected point and its match, or an unexpected point."""

    kind: str
    line: dict
    expected: float | None
    measured: float | None
    tolerance: float | None
    status: str                       # ok | moved | missing | unexpected
    source: Expected | None = None    # the expected point (None: unexpected)
    index: int | None = None          # position of the measured entry in the measured list

    @property
    def difference(self) -> float | None:
        if self.expected is None or self.measured is None:
            return None
        return self.measured - self.expected


def expectations(spec: ExpectSpec) -> list[Expected]:
    """The points of an expect: block (or reference file), resolved."""
    out = []
    for p in spec.points:
        line = dict(p.model_extra or {})
        if p.direction is not None:
            line["direction"] = p.direction
        out.append(Expected(p.kind, p.omega, p.tolerance or spec.tolerance, line, p.tolerance))
    return out


def _same(a, b) -> bool:
    if isinstance(a, Real) and isinstance(b, Real) and not isinstance(a, bool) and not isinstance(b, bool):
        return abs(float(a) - float(b)) <= LINE_ATOL
    return a == b


def on_line(line: Mapping, record: Mapping) -> bool:
    """True when every key of ``line`` is in ``record`` with an equal value."""
    return all(k in record and _same(v, record[k]) for k, v in line.items())


def nearest(kind: str, line: Mapping, omega: float, records: Sequence[Mapping]) -> int | None:
    """Index of the record of ``kind`` on ``line`` nearest to ``omega`` (None: none)."""
    found = [i for i, r in enumerate(records) if r["kind"] == kind and on_line(line, r)]
    return min(found, key=lambda i: abs(records[i]["omega"] - omega)) if found else None


def compare(expected: Sequence[Expected], measured: Sequence[Mapping], *,
            kinds: Sequence[str] | None = None, line_keys: Sequence[str] = ()) -> list[Row]:
    """Rows of a check (see module docs); ``line_keys`` label unexpected rows."""
    rows, matched = [], set()
    for e in expected:
        i = nearest(e.kind, e.line, e.omega, measured)
        if i is None:
            rows.append(Row(e.kind, e.line, e.omega, None, e.tolerance, "missing", e))
            continue
        matched.add(i)
        omega = float(measured[i]["omega"])
        status = "ok" if abs(omega - e.omega) <= e.tolerance else "moved"
        rows.append(Row(e.kind, e.line, e.omega, omega, e.tolerance, status, e, i))
    checked = set(kinds) if kinds is not None else {e.kind for e in expected}
    for i, r in enumerate(measured):
        if r["kind"] in checked and i not in matched:
            line = {k: r[k] for k in line_keys if k in r}
            rows.append(Row(r["kind"], line, None, float(r["omega"]), None, "unexpected", None, i))
    return rows


def line_keys(study) -> list[str]:
    """Keys that name a line of ``study``: the other axes, and the direction
    when a continuation runs both ways."""
    both = study.integration.mode == "continuation" and study.integration.direction == "both"
    return [k for k in study.axes if k != "omega"] + (["direction"] if both else [])


def summary_rows(study, measured: Sequence[Mapping]) -> list[dict]:
    """The ``expect`` entries of summary.json for a study with an ``expect:``
    block: each row's kind, line, expected and measured omega, difference,
    tolerance and status (what the report shows beside the located points)."""
    spec = study.expect
    rows = compare(expectations(spec), measured, kinds=spec.kinds, line_keys=line_keys(study))
    return [{"kind": r.kind, **r.line, "omega_expected": r.expected, "omega_measured": r.measured,
             "difference": r.difference, "tolerance": r.tolerance, "status": r.status} for r in rows]


def exit_code(rows: Sequence[Row]) -> int:
    """0 when every row is ok, else 1."""
    return 0 if all(r.status == "ok" for r in rows) else 1


# --- reference files ----------------------------------------------------------

def read_reference(path: str | os.PathLike) -> tuple[ExpectSpec, dict]:
    """(expectations, informational keys) of a reference file; InputError
    (naming the file) when it cannot be read or does not have the
    documented format."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read reference file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"reference file {path} is not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"reference file {path} is not valid JSON: {exc.msg} "
                         f"(line {exc.lineno}, column {exc.colno})") from None
    if not isinstance(data, dict):
        raise InputError(f"reference file {path}: expected a JSON object with 'tolerance' and 'points'")
    body = {k: v for k, v in data.items() if k not in _REFERENCE_INFO}
    try:
        return ExpectSpec.model_validate(body), {k: data[k] for k in _REFERENCE_INFO if k in data}
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc'])) or '<root>'}: {e['msg']}"
                             for e in exc.errors(include_url=False))
        raise InputError(f"reference file {path}: {problems}") from None


def reference_points(measured: Sequence[Mapping], rows: Sequence[Row], kinds: Sequence[str] | None,
                     line_keys: Sequence[str]) -> list[dict]:
    """Reference entries for the measured points of ``kinds`` (all when
    None), in measured order; an expected point's own tolerance is kept on
    the point that matched it."""
    own = {r.index: r.source.own_tolerance for r in rows
           if r.source is not None and r.index is not None and r.source.own_tolerance is not None}
    points = []
    for i, rec in enumerate(measured):
        if kinds is not None and rec["kind"] not in kinds:
            continue
        point = {"kind": rec["kind"], "omega": float(rec["omega"])}
        point.update({k: rec[k] for k in line_keys if k in rec})
        if i in own:
            point["tolerance"] = own[i]
        points.append(point)
    return points


def write_reference(path: str | os.PathLike, *, study: str, spec_hash: str, tolerance: float,
                    kinds: Sequence[str] | None, points: list[dict]) -> Path:
    """Write a reference file atomically (temporary name, then rename)."""
    path = Path(path)
    body = {"study": study, "spec_hash": spec_hash, "tolerance": tolerance}
    if kinds is not None:
        body["kinds"] = list(kinds)
    body["points"] = points
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(body, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError(f"cannot write reference file {path}: {exc.strerror or exc}") from None
    return path


# --- output -------------------------------------------------------------------

def line_label(line: Mapping) -> str:
    """``xi_p=1, down`` for a line dict ('-' for the only line)."""
    parts = [str(v) if k == "direction" else f"{k}={v:g}" if isinstance(v, Real) else f"{k}={v}"
             for k, v in line.items()]
    return ", ".join(parts) or "-"


def _num(x: float | None, fmt: str) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def table(rows: Sequence[Row]) -> str:
    """The rows as an aligned text table, with a one-line tally."""
    head = ("kind", "line", "expected", "measured", "difference", "tolerance", "status")
    body = [(r.kind, line_label(r.line), _num(r.expected, ".5f"), _num(r.measured, ".5f"),
             _num(r.difference, "+.2e"), _num(r.tolerance, ".1e"), r.status.upper() if r.status != "ok" else "ok")
            for r in rows]
    widths = [max(len(x) for x in col) for col in zip(head, *body)]
    lines = ["  ".join(x.ljust(w) for x, w in zip(line, widths)).rstrip() for line in (head, *body)]
    lines.insert(1, "  ".join("-" * w for w in widths))
    count = {s: sum(r.status == s for r in rows) for s in ("ok", "moved", "missing", "unexpected")}
    n_expected = len(rows) - count["unexpected"]
    verdict = "PASS" if exit_code(rows) == 0 else "FAIL"
    lines.append(f"{verdict}: {n_expected} expected ({count['ok']} ok, {count['moved']} moved, "
                 f"{count['missing']} missing), {count['unexpected']} unexpected")
    return "\n".join(lines)


def _case_name(r: Row) -> str:
    where = "" if not r.line else f" [{line_label(r.line)}]"
    if r.status == "unexpected":
        return f"unexpected {r.kind} at omega={r.measured:.6g}{where}"
    return f"{r.kind} at omega={r.expected:.6g}{where}"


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
            message = f"expected {r.kind} at omega {r.expected:.6g}, none measured on this line"
        else:
            message = (f"expected {r.expected:.6g}, measured {r.measured:.6g}, "
                       f"difference {r.difference:+.3g} exceeds tolerance {r.tolerance:.3g}")
        ET.SubElement(case, "failure", message=message, type=r.status).text = message
    return ET.ElementTree(root)
