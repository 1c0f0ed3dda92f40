"""``bevel-taichi check STUDY.yaml [--reference REF.json] [--results OUT] [--junit FILE] [--update] [-o OUT]``: regression check of located bifurcation points.

Runs the study (or, with ``--results``, reuses a results directory made by
the same spec), compares the located bifurcation points with the expected
ones (the reference file when given, else the spec's ``expect:`` block) and
prints a table. Exit 0 when every expected point is within its tolerance and
nothing unexpected appeared, 1 otherwise, 2 on invalid input. ``--update``
rewrites the reference file from the measured points instead (exit 0).
Matching rules and the reference format: :mod:`bevel_taichi.regression`.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from .. import regression as reg
from ..errors import InputError, SpecError, SpecIssue
from ..spec import ExpectSpec, Study, load_study
from ..store import SUMMARY
from .run import default_out


@dataclass(frozen=True)
class CheckResult:
    """Outcome of :func:`check`: the rows, the exit code and where things went."""

    rows: list[reg.Row]
    exit_code: int
    study: str
    results: Path
    reference: Path | None = None   # the reference read, or written by --update
    updated: bool = False
    notes: tuple[str, ...] = ()     # e.g. a reference measured with another spec

    @property
    def table(self) -> str:
        return reg.table(self.rows)


def _check_lines(study: Study, expected: ExpectSpec, where: str | None) -> None:
    """Every extra key of an expected point must name another sweep axis."""
    allowed = [k for k in study.axes if k != "omega"]
    problems = []
    for i, p in enumerate(expected.points):
        for key in p.model_extra or {}:
            if key not in allowed:
                problems.append((f"points.{i}.{key}", f"'{key}' is not another sweep axis of the study "
                                 f"(line keys: {', '.join(allowed) or 'none, the study has one line'})"))
    if not problems:
        return
    if where is None:   # the spec's own expect: block
        file = str(study.source) if study.source else "<dict>"
        raise SpecError([SpecIssue(f"expect.{loc}", msg, file) for loc, msg in problems])
    raise InputError(f"reference file {where}: " + "; ".join(f"{loc}: {msg}" for loc, msg in problems))


def _summary(results: Path, study: Study) -> dict:
    """summary.json of ``results``; InputError unless it was made by ``study``'s spec."""
    try:
        summary = json.loads((results / SUMMARY).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"--results {results}: cannot read {SUMMARY} ({getattr(exc, 'strerror', None) or exc})"
                         ) from None
    if summary.get("spec_hash") != study.hash:
        raise InputError(f"--results {results}: the results belong to another spec (hash "
                         f"{str(summary.get('spec_hash'))[:12]}, {study.name} has {study.hash[:12]}); "
                         f"run the check without --results to measure this spec")
    if "bifurcations" not in summary:
        raise InputError(f"--results {results}: the run was made without analysis (no 'bifurcations')")
    return summary


def check(path, *, reference=None, results=None, junit=None, update: bool = False, out=None) -> CheckResult:
    """Check the study at ``path`` (see module docs); the table is ``result.table``."""
    study = load_study(path)
    if "omega" not in study.axes:
        raise InputError(f"{path}: the study has no omega axis, so no bifurcation points to check")
    if update and reference is None:
        raise InputError("--update needs --reference FILE (the file it rewrites)")
    reference = None if reference is None else Path(reference)
    notes = []
    if reference is not None and (reference.exists() or not update):
        expected, info = reg.read_reference(reference)
        _check_lines(study, expected, str(reference))
        made_by = info.get("spec_hash")
        if made_by != study.hash:
            notes.append(f"note: {reference} was measured with another spec (hash {str(made_by)[:12]}); "
                         f"comparing anyway")
    elif study.expect is not None:
        expected = study.expect
        _check_lines(study, expected, None)
    elif update:
        expected = None
    else:
        raise InputError(f"{path}: nothing to check: the study has no expect: block; give --reference FILE, "
                         f"or --update --reference FILE to create one")

    t0 = time.perf_counter()
    if results is not None:
        results = Path(results)
        summary = _summary(results, study)
    else:
        from ..pipeline import run_study

        results = Path(out) if out is not None else default_out(study)
        run_study(study, results)
        summary = _summary(results, study)
    measured = summary["bifurcations"]
    keys = reg.line_keys(study)
    points = reg.expectations(expected) if expected is not None else []
    kinds = None if expected is None else expected.kinds
    rows = reg.compare(points, measured, kinds=kinds, line_keys=keys)
    seconds = time.perf_counter() - t0

    if junit is not None:
        tree = reg.junit(rows, suite=study.name, seconds=seconds)
        try:
            Path(junit).parent.mkdir(parents=True, exist_ok=True)
            tree.write(junit, encoding="utf-8", xml_declaration=True)
        except OSError as exc:
            raise InputError(f"--junit {junit}: cannot write ({exc.strerror or exc})") from None
    if update:
        checked = None if expected is None else (expected.kinds or sorted({p.kind for p in points}) or None)
        reg.write_reference(reference, study=study.name, spec_hash=study.hash,
                            tolerance=ExpectSpec().tolerance if expected is None else expected.tolerance,
                            kinds=None if expected is None else expected.kinds,
                            points=reg.reference_points(measured, rows, checked, keys))
        return CheckResult(rows, 0, study.name, results, reference, True, tuple(notes))
    return CheckResult(rows, reg.exit_code(rows), study.name, results, reference, False, tuple(notes))


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML); its expect: block holds the expected points")
    parser.add_argument("--reference", metavar="REF.json",
                        help="expected points from this reference file instead of the expect: block")
    parser.add_argument("--results", metavar="OUT",
                        help="reuse this results directory (it must have been made by the same spec)")
    parser.add_argument("--junit", metavar="FILE", help="also write the outcome as JUnit XML")
    parser.add_argument("--update", action="store_true",
                        help="rewrite --reference from the measured points (keeps its tolerance and kinds)")
    parser.add_argument("-o", "--out", help="results directory of the run (default: as for run)")


def main(args) -> int:
    result = check(args.study, reference=args.reference, results=args.results, junit=args.junit,
                   update=args.update, out=args.out)
    for note in result.notes:
        print(note)
    print(f"{result.study}: bifurcation points of {result.results}")
    print(result.table)
    if result.updated:
        print(f"reference updated: {result.reference} (the table compares with what it held before)")
    return result.exit_code
