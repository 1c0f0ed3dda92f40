"""``bevel-taichi article [ROOT] [--runs DIR] [--check]``: the article's
claims beside the model's measured values.

Runs the shipped article studies of the checkout at ROOT and writes
docs/article.md and the generated blocks of README.md and of the studies'
headers (:mod:`bevel_taichi.article`); ``--check`` writes nothing and exits 1
when a committed file no longer agrees with the runs.
"""

from __future__ import annotations

import sys

from ..workflows.article_page import article

__all__ = ["HELP", "add_arguments", "main"]

HELP = """\
Write the article's claims beside the model's measured values.

Runs studies/seed_baseline.yaml, seed_damping.yaml, seed_damping_literal.yaml
(bevel-taichi run) and continuation.yaml (bevel-taichi continue) of the
checkout at ROOT into RUNS (default ROOT/runs/article; complete runs of the
same spec there are reused), then writes docs/article.md (every claim of the
article, the measured value, the difference and the verdict) and the
generated blocks of README.md and of those studies' headers. With --check it
writes nothing and exits 1 when a file no longer agrees with the runs
(numbers within rounding, words exactly).
"""


def add_arguments(parser) -> None:
    parser.add_argument("root", nargs="?", default=".", help="the checkout (default: the current directory)")
    parser.add_argument("--runs", metavar="RUNS", help="results directory of the runs (default: ROOT/runs/article)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 when a generated file no longer agrees with the runs")


def main(args) -> int:
    result = article(args.root, args.runs, check=args.check, progress=lambda line: print(line, file=sys.stderr))
    if args.check:
        for rel in result["stale"]:
            print(f"{rel}: does not agree with the runs (bevel-taichi article writes it anew)")
        return 1 if result["stale"] else 0
    print("\n".join(f"wrote {rel}" for rel in result["changed"]) or "every generated file is up to date")
    return 0
