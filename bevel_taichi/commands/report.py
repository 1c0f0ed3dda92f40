"""``bevel-taichi report OUT``: re-render OUT/report.html from the stored results, without simulating."""

from __future__ import annotations

from ..workflows.report_pages import report

__all__ = ["HELP", "add_arguments", "main"]

HELP = """\
Re-render the design report of a results directory without simulating.

Reads OUT/results.zarr and OUT/summary.json (and OUT/check.json when a check
wrote one) and writes OUT/report.html, a self-contained page to open from
disk, with its figures in OUT/figures/. Exits 2 when OUT holds no results.
"""


def add_arguments(parser) -> None:
    parser.add_argument("out", help="results directory of a run (holding results.zarr and summary.json)")


def main(args) -> int:
    print(f"report: {report(args.out)}")
    return 0
