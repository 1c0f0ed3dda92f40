"""The whole check: measure (or reuse results), compare, write check.json,
the JUnit file, the updated reference and the report."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from .. import store
from ..errors import BevelError, InputError, RunError, SpecError, SpecIssue
from ..files import write_atomic
from ..grid import Grid
from ..spec import ExpectSpec
from .compare import Expected, Row, compare, exit_code, expectations, line_keys
from .output import junit, table
from .reference import read_reference, reference_points, write_reference

#: What ``check`` writes next to the results it checked.
CHECK_RECORD = "check.json"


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
    grid = Grid.from_study(study)
    problems = [(f"points.{i}.{key}", why) for i, p in enumerate(expected.points)
                for key in p.model_extra or {} if (why := grid.line_key_problem(key))]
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
    from ..pipeline import guard_size, run_study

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
    from ..continuation.run import continue_study

    if study.continuation.parameter != "omega":
        raise InputError(f"{study.source or study.name}: continuation points are checked in omega, and "
                         f"continuation.parameter is {study.continuation.parameter}")
    measured = continue_study(study, out, report=False)["special_points"]
    return [replace(r, origin="continuation") for r in compare(expected, measured, line_keys=keys)]


def _render(out: Path) -> Exception | None:
    """Re-render ``out``'s report so that it shows the check; the error, if any."""
    from ..report import render_report   # matplotlib and jinja2 load only when a report is made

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
    report, and with ``update`` rewrite ``reference`` from the measured points.
    The results directory is locked for the whole check
    (:func:`bevel_taichi.store.writing`)."""
    from ..spec import Study, load_study

    study = study if isinstance(study, Study) else load_study(study)
    if "omega" not in study.axes:
        raise InputError(f"{study.source or study.name}: the study has no omega axis, "
                         f"so no bifurcation points to check")
    if update and reference is None:
        raise InputError("--update needs --reference FILE (the file it rewrites)")
    reference = None if reference is None else Path(reference)
    expected, notes = _expected(study, reference, update)
    where = Path(results) if results is not None else Path(out)
    with store.writing(where):
        return _check_locked(study, where, expected, notes, reference, results, junit_path, update)


def _check_locked(study, where: Path, expected, notes, reference, results, junit_path, update) -> CheckResult:
    """:func:`check` once its inputs are read and ``where`` is locked."""
    t0 = time.perf_counter()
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
