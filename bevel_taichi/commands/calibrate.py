"""``bevel-taichi calibrate STUDY.yaml [-o OUT] [--screen] [--maxiter N] [--popsize N] [--seed N]``:
fit free parameters to target bifurcation sequences.

Reads the spec's ``calibrate:`` block (free parameters with bounds, targets),
screens a coarse grid of candidates (``--screen``: ``OUT/screening.json``)
or searches by differential evolution (:mod:`bevel_taichi.calibration`),
resuming an interrupted screening or search of the same calibration in OUT,
writes ``OUT/calibration.json`` (best values, score, per-target details,
evaluations, seconds) and prints a table. The command-line options override
the block's maxiter, popsize and seed.
"""

from __future__ import annotations

import sys

from .. import calibration as cal
from ..workflows.calibrations import calibrate

__all__ = ["HELP", "add_arguments", "main"]

HELP = """\
Fit free model parameters so that located bifurcation points land on targets.

Reads the spec's calibrate: block (free parameters with their bounds: model
parameters or physical data fields; targets: ordered sequences of
bifurcation points, interval claims, single points), searches the free
parameters by differential evolution, each generation's candidates
integrated as one batch, and prints the best values and each target's
outcome. --screen scores a coarse grid of candidates on a cheap integration
instead (OUT/screening.json); its best candidates seed a later search. An
interrupted screening or search resumes when the same command runs again
(OUT/screening.json, OUT/calibration.state.json). Writes
OUT/calibration.json. The options override the block's settings.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML) with a calibrate: block")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="directory for calibration.json (default: the spec's output, else runs/<name>/)")
    parser.add_argument("--screen", action="store_true",
                        help="score the coarse screening grid instead of searching (OUT/screening.json)")
    parser.add_argument("--maxiter", type=int, metavar="N",
                        help="number of generations of the search (default: the block's maxiter)")
    parser.add_argument("--popsize", type=int, metavar="N",
                        help="candidates per generation and free parameter (default: the block's popsize)")
    parser.add_argument("--seed", type=int, metavar="N",
                        help="random seed of the search, for a repeatable result (default: the block's seed)")


def main(args) -> int:
    overrides = {k: v for k in ("maxiter", "popsize", "seed") if (v := getattr(args, k)) is not None}
    result = calibrate(args.study, args.out, screen=args.screen,
                       progress=lambda line: print(line, file=sys.stderr), **overrides)
    print(cal.screening_table(result) if args.screen else cal.table(result))
    print(f"result: {result['path']}")
    return 0
