"""The parts of a check that read and write files beside the comparison:
the expected points (expect: block or reference file), the stored summary
a check compares, check.json, the JUnit file and the updated reference.
Running the study and rendering the report belong to the check workflow
(:mod:`bevel_taichi.workflows.checks`)."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

from .. import outdir, store
from ..errors import InputError, RunError, SpecError, SpecIssue
from ..files import write_atomic
from ..grid import Grid
from ..spec import ExpectSpec
from .compare import Row, exit_code, line_keys
from .output import junit
from .reference import read_reference, reference_points, write_reference

__all__ = ["CHECK_RECORD", "check_lines", "check_record", "expected_points", "stored_summary", "update_reference",
           "write_junit"]

#: What ``check`` writes next to the results it checked.
CHECK_RECORD = "check.json"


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


def expected_points(study, reference: Path | None, update: bool) -> tuple[ExpectSpec | None, list[str]]:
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
    outdir.claim(out, CHECK_RECORD, by="check")
    try:
        write_atomic(target, json.dumps(body, indent=2, allow_nan=False) + "\n")
    except OSError as exc:
        raise RunError(f"cannot write {target}: {exc.strerror or exc}") from None
    return target


def write_junit(path, rows: Sequence[Row], suite: str, seconds: float, out: Path) -> None:
    """Write the JUnit XML to ``path``; claimed as the tool's when it lies in
    the results directory ``out`` (so a later run may replace it)."""
    tree = junit(rows, suite=suite, seconds=seconds)
    rel = Path(os.path.relpath(Path(path).resolve(), out.resolve()))
    try:
        if rel.parts[0] != "..":
            outdir.claim(out, rel.as_posix(), by="check")
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        tree.write(path, encoding="utf-8", xml_declaration=True)
    except OSError as exc:
        raise InputError(f"--junit {path}: cannot write ({exc.strerror or exc})") from None


def update_reference(reference: Path, study, expected: ExpectSpec | None, measured, rows) -> None:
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


