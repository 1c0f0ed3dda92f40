"""Do the located points still stand (``bevel-taichi check``): the study
measured into its results folder (or a folder of the same spec reused),
its located points compared with the expected ones by
:mod:`bevel_taichi.regression`, check.json, the JUnit file and the report
written. The matching rules and the reference format are described in
:mod:`bevel_taichi.regression`."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from .. import outdir
from ..errors import BevelError, InputError
from ..regression import (CHECK_RECORD, Expected, Row, check_record, compare, exit_code, expectations,
                          expected_points, line_keys, stored_summary, table, update_reference, write_junit)

__all__ = ["CHECK_RECORD", "CheckResult", "check", "continuation_rows", "measure"]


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


def measure(study, out: Path) -> dict:
    """Run ``study`` into ``out`` (replacing results of another spec there:
    the directory is the check's cache; the size guard still applies) and
    return its summary."""
    from ..pipeline import guard_size, run_study

    guard_size(study, False)
    run_study(study, out, force=True)   # no report: the check renders it once, with the check
    return stored_summary(out, study)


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
    measured = continue_study(study, out)["special_points"]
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
    (:func:`bevel_taichi.outdir.writing`)."""
    from ..spec import Study, load_study

    study = study if isinstance(study, Study) else load_study(study)
    if "omega" not in study.axes:
        raise InputError(f"{study.source or study.name}: the study has no omega axis, "
                         f"so no bifurcation points to check")
    if update and reference is None:
        raise InputError("--update needs --reference FILE (the file it rewrites)")
    reference = None if reference is None else Path(reference)
    expected, notes = expected_points(study, reference, update)
    where = Path(results) if results is not None else Path(out)
    with outdir.writing(where):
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
        update_reference(reference, study, expected, measured, rows)
    rows += continuation_rows(study, where, [e for e in points if e.source == "continuation"], keys)
    if junit_path is not None:
        write_junit(junit_path, rows, study.name, time.perf_counter() - t0, where)
    check_record(where, study=study, reference=reference, rows=rows)
    code = 0 if update else exit_code(rows)
    return CheckResult(rows, code, study.name, where, reference, update, tuple(notes),
                       show_line=bool(keys) or any(r.line for r in rows), report_error=_render(where))
