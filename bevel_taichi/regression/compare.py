"""Matching expected bifurcation points with measured ones (pure): see the
package docs for the rules."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Real

from ..grid import Grid
from ..spec import ExpectSpec

__all__ = ["CAPTURE", "LINE_ATOL", "Expected", "Row", "compare", "exit_code", "expectations", "line_keys", "nearest",
           "on_line", "pairs", "summary_rows"]

#: Two line values (other axes' values) are equal within this.
LINE_ATOL = 1e-9
#: A measured point can stand for an expected one within this many times the
#: expected point's tolerance (its capture distance); farther, the expected
#: point is missing and the measured one unexpected.
CAPTURE = 10.0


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
    source: str = "sweep"             # sweep | continuation: which measured points it is compared with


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
    origin: str = "sweep"             # sweep | continuation: where the measured points came from

    @property
    def label(self) -> str:
        """The kind, marked ``(continuation)`` for a continuation point."""
        return self.kind if self.origin == "sweep" else f"{self.kind} ({self.origin})"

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
        out.append(Expected(p.kind, p.omega, p.tolerance or spec.tolerance, line, p.tolerance, p.source))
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


def pairs(expected: Sequence[Expected], measured: Sequence[Mapping]) -> dict[int, int]:
    """Expected index -> measured index, one to one, nearest pairs first,
    among pairs of one kind and line within the capture distance."""
    candidates = []
    for j, e in enumerate(expected):
        reach = CAPTURE * e.tolerance
        for i, r in enumerate(measured):
            if r["kind"] == e.kind and on_line(e.line, r):
                gap = abs(float(r["omega"]) - e.omega)
                if gap <= reach:
                    candidates.append((gap, j, i))
    chosen, used = {}, set()
    for _, j, i in sorted(candidates):
        if j not in chosen and i not in used:
            chosen[j] = i
            used.add(i)
    return chosen


def compare(expected: Sequence[Expected], measured: Sequence[Mapping], *,
            kinds: Sequence[str] | None = None, line_keys: Sequence[str] = ()) -> list[Row]:
    """Rows of a check (see module docs): the expected points in order, then
    the unexpected ones in measured order; ``line_keys`` label unexpected rows."""
    paired = pairs(expected, measured)
    rows = []
    for j, e in enumerate(expected):
        i = paired.get(j)
        if i is None:
            rows.append(Row(e.kind, e.line, e.omega, None, e.tolerance, "missing", e))
            continue
        omega = float(measured[i]["omega"])
        status = "ok" if abs(omega - e.omega) <= e.tolerance else "moved"
        rows.append(Row(e.kind, e.line, e.omega, omega, e.tolerance, status, e, i))
    checked = set(kinds) if kinds is not None else {e.kind for e in expected}
    served = set(paired.values())
    for i, r in enumerate(measured):
        if r["kind"] in checked and i not in served:
            line = {k: r[k] for k in line_keys if k in r}
            rows.append(Row(r["kind"], line, None, float(r["omega"]), None, "unexpected", None, i))
    return rows


def line_keys(study) -> list[str]:
    """Keys that name a line of ``study`` (:attr:`bevel_taichi.grid.Grid.line_keys`)."""
    return Grid.from_study(study).line_keys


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
