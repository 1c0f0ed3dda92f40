"""Regression checks of located bifurcation points (``bevel-taichi check``).

A run's summary.json lists the bifurcation points it located (kind, omega,
the values of the other axes of its omega line, direction, ...; see
:mod:`bevel_taichi.analysis.bifurcations`). A check compares them with
expected points, which come from a study's ``expect:`` block
(:class:`~bevel_taichi.spec.ExpectSpec`) or from a reference file.

Matching (:func:`compare`, pure): a measured point can stand for an expected
one when it has the same kind, lies on the same line (every line key of the
expected point equal to the measured entry's value, numbers within
:data:`LINE_ATOL`) and is within the capture distance, :data:`CAPTURE`
times the point's tolerance, of its omega. Pairing is one to one, nearest
pairs first: a measured point serves at most one expected point. A paired
expected point is ``ok`` when |difference| <= tolerance and ``moved`` when
outside; an unpaired one is ``missing``. Measured points of a checked kind
(``kinds``, default: the kinds of the expected points) that serve no
expected point are ``unexpected``. Every status but ``ok`` fails the check.

:func:`check` runs the whole check: it measures the study into its results
directory (a cache it replaces when it holds another spec's results), or
reuses a results directory of the same spec, compares, and writes
``OUT/check.json`` (:func:`check_record`), the JUnit file, the rewritten
reference (``--update``) and the report.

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
tolerance and direction, the other axes' values as extra keys, and
``source``: ``sweep`` (default) or ``continuation``. Continuation points
(kinds fold, period_doubling, neimark_sacker, grazing, branch_point) are
compared, by the same rules, with the special points of ``bevel-taichi
continue``, which the check runs into the results directory when there are
any (:func:`continuation_rows`); their rows carry ``source`` in check.json
and ``--update`` keeps them as they were.
``--update`` rewrites the points of the checked kinds from the measured ones
and keeps the points of every other kind as they were.
"""

from __future__ import annotations

import json
import math
import os
import time
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from pathlib import Path

from pydantic import ValidationError

from . import store
from .errors import BevelError, InputError, RunError, SpecError, SpecIssue
from .spec import ExpectSpec
from .files import write_atomic
from .textable import aligned, validation_problems

#: Two line values (other axes' values) are equal within this.
LINE_ATOL = 1e-9
#: A measured point can stand for an expected one within this many times the
#: expected point's tolerance (its capture distance); farther, the expected
#: point is missing and the measured one unexpected.
CAPTURE = 10.0
#: What ``check`` writes next to the results it checked.
CHECK_RECORD = "check.json"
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
        raise InputError(f"reference file {path}: {validation_problems(exc)}") from None


def reference_points(measured: Sequence[Mapping], rows: Sequence[Row], kinds: Sequence[str] | None,
                     line_keys: Sequence[str], keep: Sequence[dict] = ()) -> list[dict]:
    """Reference entries for the measured points of ``kinds`` (all when
    None), in measured order, then the entries ``keep`` as they are (the
    expected points of kinds not checked); an expected point's own tolerance
    is kept on the point that matched it."""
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
    return points + [dict(p) for p in keep]


def write_reference(path: str | os.PathLike, *, study: str, spec_hash: str, tolerance: float,
                    kinds: Sequence[str] | None, points: list[dict]) -> Path:
    """Write a reference file atomically (temporary name, then rename)."""
    path = Path(path)
    body = {"study": study, "spec_hash": spec_hash, "tolerance": tolerance}
    if kinds is not None:
        body["kinds"] = list(kinds)
    body["points"] = points
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, json.dumps(body, indent=2, allow_nan=False) + "\n")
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


def table(rows: Sequence[Row], *, show_line: bool | None = None) -> str:
    """The rows as an aligned text table, with a one-line tally; the line
    column is left out when ``show_line`` is false (default: when no row has
    line keys)."""
    if show_line is None:
        show_line = any(r.line for r in rows)
    head = ("kind", "line", "expected", "measured", "difference", "tolerance", "status")
    body = [(r.label, line_label(r.line), _num(r.expected, ".5f"), _num(r.measured, ".5f"),
             _num(r.difference, "+.2e"), _num(r.tolerance, ".1e"), r.status.upper() if r.status != "ok" else "ok")
            for r in rows]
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
            message = (f"expected {r.expected:.6g}, measured {r.measured:.6g}, "
                       f"difference {r.difference:+.3g} exceeds tolerance {r.tolerance:.3g}")
        ET.SubElement(case, "failure", message=message, type=r.status).text = message
    return ET.ElementTree(root)


# --- the check ----------------------------------------------------------------

@dataclass(frozen=True)
class CheckResult:
    """Outcome of :func:`check`: the rows, the exit code and where things went."""

    rows: list[Row]
    exit_code: int
    study: str
    results: Path
    reference: Path | None = None   # the reference read, or written by update
    updated: bool = False
    notes: tuple[str, ...] = ()     # e.g. a reference measured with another spec
    show_line: bool = True          # False for a study with one line (no line column)
    report_error: Exception | None = None   # the report could not be re-rendered

    @property
    def table(self) -> str:
        return table(self.rows, show_line=self.show_line)


def check_lines(study, expected: ExpectSpec, where: str | None) -> None:
    """Every extra key of an expected point must name another sweep axis;
    SpecError (``where`` None: the spec's expect: block) or InputError (a
    reference file) naming each offending key."""
    allowed = [k for k in study.axes if k != "omega"]
    problems = []
    for i, p in enumerate(expected.points):
        for key in p.model_extra or {}:
            if key not in allowed:
                problems.append((f"points.{i}.{key}", f"'{key}' is not another sweep axis of the study "
                                 f"(line keys: {', '.join(allowed) or 'none, the study has one line'})"))
    if not problems:
        return
    if where is None:
        file = str(study.source) if study.source else "<dict>"
        raise SpecError([SpecIssue(f"expect.{loc}", msg, file) for loc, msg in problems])
    raise InputError(f"reference file {where}: " + "; ".join(f"{loc}: {msg}" for loc, msg in problems))


def stored_summary(results: Path, study) -> dict:
    """summary.json of ``results``; InputError unless ``study``'s spec made it, with analysis."""
    try:
        summary = json.loads((results / store.SUMMARY).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"--results {results}: cannot read {store.SUMMARY} "
                         f"({getattr(exc, 'strerror', None) or exc})") from None
    if summary.get("spec_hash") != study.hash:
        raise InputError(f"--results {results}: the results belong to another spec (hash "
                         f"{str(summary.get('spec_hash'))[:12]}, {study.name} has {study.hash[:12]}); "
                         f"run the check without --results to measure this spec")
    if "bifurcations" not in summary:
        raise InputError(f"--results {results}: the run was made without analysis (no 'bifurcations')")
    return summary


def _expected(study, reference: Path | None, update: bool) -> tuple[ExpectSpec | None, list[str]]:
    """The expectations to check (None: --update creates the reference) and notes."""
    if reference is not None and (reference.exists() or not update):
        expected, info = read_reference(reference)
        check_lines(study, expected, str(reference))
        made_by = info.get("spec_hash")
        notes = [] if made_by == study.hash else [
            f"note: {reference} was measured with another spec (hash {str(made_by)[:12]}); comparing anyway"]
        return expected, notes
    if study.expect is not None:
        check_lines(study, study.expect, None)
        return study.expect, []
    if update:
        return None, []
    raise InputError(f"{study.source or study.name}: nothing to check: the study has no expect: block; "
                     f"give --reference FILE, or --update --reference FILE to create one")


def measure(study, out: Path) -> dict:
    """Run ``study`` into ``out`` (replacing results of another spec there:
    the directory is the check's cache; the size guard still applies) and
    return its summary."""
    from .pipeline import guard_size, run_study

    guard_size(study, False)
    run_study(study, out, force=True, report=False)   # check renders the report once, with the check
    return stored_summary(out, study)


def check_record(out: Path, *, study, reference: Path | None, rows: Sequence[Row]) -> Path:
    """Write ``out/check.json`` atomically: the study, its spec hash, the
    reference (None: the expect: block), the verdict and every row."""
    body = {
        "study": study.name, "spec_hash": study.hash,
        "reference": None if reference is None else str(reference),
        "passed": exit_code(rows) == 0,
        "rows": [{"kind": r.kind, "line": dict(r.line), "expected": r.expected, "measured": r.measured,
                  "difference": r.difference, "tolerance": r.tolerance, "status": r.status,
                  **({} if r.origin == "sweep" else {"source": r.origin})} for r in rows],
    }
    target = out / CHECK_RECORD
    store.claim(out, CHECK_RECORD, by="check")
    try:
        write_atomic(target, json.dumps(body, indent=2, allow_nan=False) + "\n")
    except OSError as exc:
        raise RunError(f"cannot write {target}: {exc.strerror or exc}") from None
    return target


def _write_junit(path, rows: Sequence[Row], suite: str, seconds: float, out: Path) -> None:
    """Write the JUnit XML to ``path``; claimed as the tool's when it lies in
    the results directory ``out`` (so a later run may replace it)."""
    tree = junit(rows, suite=suite, seconds=seconds)
    rel = Path(os.path.relpath(Path(path).resolve(), out.resolve()))
    try:
        if rel.parts[0] != "..":
            store.claim(out, rel.as_posix(), by="check")
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        tree.write(path, encoding="utf-8", xml_declaration=True)
    except OSError as exc:
        raise InputError(f"--junit {path}: cannot write ({exc.strerror or exc})") from None


def _update(reference: Path, study, expected: ExpectSpec | None, measured, rows) -> None:
    """Rewrite ``reference``: measured points of the checked kinds, the
    expected points of every other kind untouched."""
    if expected is None:
        checked, keep, tolerance, kinds = None, [], ExpectSpec().tolerance, None
    else:
        sweep_points = [p for p in expected.points if p.source == "sweep"]
        checked = expected.kinds or sorted({p.kind for p in sweep_points}) or None
        keep = [p.model_dump(mode="json", exclude_unset=True) for p in expected.points
                if p.source == "continuation" or (checked is not None and p.kind not in checked)]
        tolerance, kinds = expected.tolerance, expected.kinds
    write_reference(reference, study=study.name, spec_hash=study.hash, tolerance=tolerance, kinds=kinds,
                    points=reference_points(measured, rows, checked, line_keys(study), keep))


def continuation_rows(study, out: Path, expected: Sequence[Expected], keys: Sequence[str]) -> list[Row]:
    """Rows of the continuation points among the expectations: ``bevel-taichi
    continue`` runs into ``out`` (omega as the parameter) and its special
    points are compared with them by the same pairing rules; unexpected are
    the special points of the kinds expected."""
    if not expected:
        return []
    from dataclasses import replace

    from .continuation.run import continue_study

    if study.continuation.parameter != "omega":
        raise InputError(f"{study.source or study.name}: continuation points are checked in omega, and "
                         f"continuation.parameter is {study.continuation.parameter}")
    measured = continue_study(study, out, report=False)["special_points"]
    return [replace(r, origin="continuation") for r in compare(expected, measured, line_keys=keys)]


def _render(out: Path) -> Exception | None:
    """Re-render ``out``'s report so that it shows the check; the error, if any."""
    from .report import render_report   # matplotlib and jinja2 load only when a report is made

    try:
        render_report(out)
    except BevelError as exc:
        return exc
    return None


def check(study, out, *, reference=None, results=None, junit_path=None, update: bool = False) -> CheckResult:
    """Check ``study`` (a Study or a spec path; see module docs): measure it
    into ``out``, or reuse ``results`` (a results directory of the same
    spec), compare with ``reference`` (a reference file) or the spec's
    expect: block, write check.json, the JUnit XML at ``junit_path`` and the
    report, and with ``update`` rewrite ``reference`` from the measured points."""
    from .spec import Study, load_study

    study = study if isinstance(study, Study) else load_study(study)
    if "omega" not in study.axes:
        raise InputError(f"{study.source or study.name}: the study has no omega axis, "
                         f"so no bifurcation points to check")
    if update and reference is None:
        raise InputError("--update needs --reference FILE (the file it rewrites)")
    reference = None if reference is None else Path(reference)
    expected, notes = _expected(study, reference, update)
    t0 = time.perf_counter()
    where = Path(results) if results is not None else Path(out)
    summary = stored_summary(where, study) if results is not None else measure(study, where)
    measured, keys = summary["bifurcations"], line_keys(study)
    points = expectations(expected) if expected is not None else []
    rows = compare([e for e in points if e.source == "sweep"], measured,
                   kinds=None if expected is None else expected.kinds, line_keys=keys)
    if update:
        _update(reference, study, expected, measured, rows)
    rows += continuation_rows(study, where, [e for e in points if e.source == "continuation"], keys)
    if junit_path is not None:
        _write_junit(junit_path, rows, study.name, time.perf_counter() - t0, where)
    check_record(where, study=study, reference=reference, rows=rows)
    code = 0 if update else exit_code(rows)
    return CheckResult(rows, code, study.name, where, reference, update, tuple(notes),
                       show_line=bool(keys) or any(r.line for r in rows), report_error=_render(where))
