"""``bevel-taichi calibrate STUDY.yaml [-o OUT] [--maxiter N] [--popsize N] [--seed N]``: fit free parameters to target bifurcation points.

Reads the spec's ``calibrate:`` block (free parameters with bounds, targets),
searches by differential evolution (:mod:`bevel_taichi.calibrate`), writes
``OUT/calibration.json`` (best values, score, per-target distances and
measured omegas, evaluations, seconds) and prints a table. The command-line
options override the block's maxiter, popsize and seed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from pydantic import ValidationError

from .. import calibrate as cal
from .. import store
from ..files import write_atomic
from ..errors import InputError, RunError
from ..spec import CalibrateSpec, load_study
from ..textable import validation_problems

RESULT = "calibration.json"

HELP = """\
Fit free model parameters so that located bifurcation points land on targets.

Reads the spec's calibrate: block (free parameters with their bounds, and
targets: a bifurcation point of a kind at an omega, or no chaos in an omega
interval), searches the free parameters by differential evolution, each
generation's candidates integrated as one batch, and prints the best values
and each target's outcome. Writes OUT/calibration.json with the best values,
the score, per-target distances and measured points, the number of
candidates and the time taken. The options override the block's settings.
"""


def calibrate(path, out=None, *, progress=None, **overrides) -> dict:
    """Calibrate the study at ``path``; ``overrides`` replace fields of its
    calibrate: block (maxiter, popsize, seed). Writes ``out/calibration.json``
    (``out`` default: as for run) and returns its mapping."""
    study = load_study(path)
    if study.calibrate is None:
        raise InputError(f"{path}: the study has no calibrate: block")
    try:
        spec = CalibrateSpec.model_validate({**study.calibrate.model_dump(), **overrides})
    except ValidationError as exc:
        raise InputError(validation_problems(exc)) from None
    result = cal.run(study, spec, progress=progress)
    out = Path(out) if out is not None else study.results_dir
    target = out / RESULT
    try:
        out.mkdir(parents=True, exist_ok=True)
        if target.exists() and RESULT not in store.owned(out):
            raise InputError(f"{target} exists and bevel-taichi did not write it; move it away or choose "
                             f"another -o OUT")
        store.claim(out, RESULT, by="calibrate")
        write_atomic(target, json.dumps(result, indent=2, allow_nan=False) + "\n")
    except OSError as exc:
        raise RunError(f"cannot write {target}: {exc.strerror or exc}") from None
    result["path"] = str(target)
    return result


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML) with a calibrate: block")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="directory for calibration.json (default: the spec's output, else runs/<name>/)")
    parser.add_argument("--maxiter", type=int, metavar="N",
                        help="number of generations of the search (default: the block's maxiter)")
    parser.add_argument("--popsize", type=int, metavar="N",
                        help="candidates per generation and free parameter (default: the block's popsize)")
    parser.add_argument("--seed", type=int, metavar="N",
                        help="random seed of the search, for a repeatable result (default: the block's seed)")


def main(args) -> int:
    overrides = {k: v for k in ("maxiter", "popsize", "seed") if (v := getattr(args, k)) is not None}
    result = calibrate(args.study, args.out, progress=lambda line: print(line, file=sys.stderr), **overrides)
    print(cal.table(result))
    print(f"result: {result['path']}")
    return 0
