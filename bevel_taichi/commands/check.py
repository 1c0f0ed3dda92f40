"""``bevel-taichi check``: parse the options, call
:func:`bevel_taichi.workflows.checks.check`, print its table and notes.

The matching rules, the reference format and check.json are described in
:mod:`bevel_taichi.regression`.
"""

from __future__ import annotations

import sys

from .. import regression
from ..spec import load_study
from ..workflows.checks import check

__all__ = ["HELP", "add_arguments", "main"]

HELP = f"""\
Regression check of located bifurcation points.

Runs the study into its results directory (replacing results of an earlier
version of the spec there), or reuses a results directory made by the same
spec with --results, and compares the bifurcation points it located with the
expected ones: those of a reference file given with --reference, else the
spec's expect: block. A measured point stands for an expected one of the same
kind on the same line within {regression.CAPTURE:g} times the point's tolerance; nearer than the
tolerance it is ok, farther it has moved; an expected point with no measured
point in reach is missing, and a measured point of a checked kind that stands
for none is unexpected. Expected points marked source: continuation are
compared the same way with the special points of bevel-taichi continue
(folds, period doublings, Neimark-Sacker points, grazings, branch points),
which the check then also runs into OUT. Prints a table and writes
OUT/check.json and the report.

Exit status: 0 when every expected point is ok and nothing unexpected
appeared, 1 otherwise, 2 on invalid input. With --update it rewrites the
reference file from the measured points instead and exits 0.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML); its expect: block holds the expected points")
    parser.add_argument("--reference", metavar="REF.json",
                        help="read the expected points from this reference file instead of the expect: block")
    parser.add_argument("--results", metavar="OUT",
                        help="reuse this results directory instead of running the study "
                             "(it must have been made by the same spec)")
    parser.add_argument("--junit", metavar="FILE", help="also write the outcome as JUnit XML to FILE")
    parser.add_argument("--update", action="store_true",
                        help="rewrite the --reference file from the measured points of the checked kinds; "
                             "its tolerance, its kinds and its points of other kinds are kept")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="results directory of the run (default: the spec's output, else runs/<name>/)")


def main(args) -> int:
    study = load_study(args.study)
    out = args.out if args.out is not None else study.results_dir
    result = check(study, out, reference=args.reference, results=args.results,
                   junit_path=args.junit, update=args.update)
    for note in result.notes:
        print(note)
    print(f"{result.study}: bifurcation points of {result.results}")
    print(result.table)
    if result.updated:
        print(f"reference updated: {result.reference} (the table compares with what it held before)")
    print(f"check: {result.results / regression.CHECK_RECORD}")
    if result.report_error is not None:
        print(f"bevel-taichi check: error: {result.report_error}", file=sys.stderr)
        return max(result.exit_code, result.report_error.exit_code)
    return result.exit_code
