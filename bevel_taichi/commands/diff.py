"""``bevel-taichi diff OUT_A OUT_B [--html FILE] [--tolerance T]``: what changed between two runs."""

from __future__ import annotations

import os
import sys

from ..diff import CAPTURE_DISTANCE, TOLERANCE, text
from ..workflows.comparisons import diff

__all__ = ["HELP", "add_arguments", "main"]

HELP = """Compare two results directories of a study: what changed?

Prints the spec values that differ (long ones cut; whole in the HTML page),
the located bifurcation points that moved ("moved +0.045"), appeared or
disappeared (paired by kind and line, nearest first, within --capture), and
the grid points whose motion class changed (point by point when both runs
have the same grid, else by class counts). Reads stored results only.
Exit 0 when nothing changed, 1 when something did, 2 on invalid input.
"""


def add_arguments(parser) -> None:
    parser.add_argument("a", metavar="OUT_A", help="the first results directory (the one before the edit)")
    parser.add_argument("b", metavar="OUT_B", help="the second results directory")
    parser.add_argument("--html", metavar="FILE", help="also write the comparison as an HTML page")
    parser.add_argument("--tolerance", type=float, default=TOLERANCE, metavar="T",
                        help=f"located points within T in omega are the same point (default {TOLERANCE:g})")
    parser.add_argument("--capture", type=float, default=CAPTURE_DISTANCE, metavar="D",
                        help="located points of one kind and line within D in omega are one point that "
                             f"moved (default {CAPTURE_DISTANCE:g})")


def main(args) -> int:
    d = diff(args.a, args.b, html_path=args.html, tolerance=args.tolerance, capture=args.capture)
    try:
        print(text(d))
        if args.html:
            print(f"page: {args.html}")
        sys.stdout.flush()
    except BrokenPipeError:      # the reader left (`| head`): stop quietly, nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0 if d.unchanged else 1
