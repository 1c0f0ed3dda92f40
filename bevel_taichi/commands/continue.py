"""``bevel-taichi continue``: parse the options, call
:func:`bevel_taichi.continuation.run.continue_study`, print the branches."""

from __future__ import annotations

import sys

from ..spec import load_study

HELP = """\
Continue the study's periodic orbits over a parameter range.

Integrates the study at a few values of the range (the spec's continuation:
block: parameter, default omega; range, default the span of that sweep
axis), and from every periodic attractor found there follows its branch of
periodic orbits by shooting and pseudo-arclength continuation, through
folds, stable and unstable, switching onto the doubled branch at every
period doubling. Other sweep axes are held at each of their values in turn.
Writes OUT/branches.zarr (every branch point: parameter, state, x_n range,
stability, Floquet multipliers), OUT/continuation.json (branches with their
stable intervals, located folds, period doublings, Neimark-Sacker points,
grazings and branch points) and re-renders OUT/report.html with the
bifurcation diagram of the branches (over the sweep's Poincare cloud when a
run of the same spec is in OUT).

Exit status: 0 ok; 1 when the range's first value has no periodic orbit on
some line or no branch could be followed (the branches found are kept);
2 on invalid input.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML); its continuation: block holds the settings")
    parser.add_argument("-o", "--out", metavar="OUT",
                        help="results directory (default: the spec's output, else runs/<name>/)")
    parser.add_argument("--parameter", metavar="NAME",
                        help="continue in this model parameter instead of the block's (default omega)")


def _line(values: dict) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in values.items()) or "the study's line"


def main(args) -> int:
    from ..continuation.run import continue_study

    study = load_study(args.study)
    out = args.out if args.out is not None else study.results_dir
    result = continue_study(study, out, parameter=args.parameter)
    par = result["parameter"]
    for b in result["branches"]:
        lo, hi = b[f"{par}_min"], b[f"{par}_max"]
        span = "no points" if lo is None else f"{par} {lo:.5g} .. {hi:.5g}"
        print(f"branch {b['id']}: P{b['period']}, {b['n_points']} points, {span}, status {b['status']}")
    for s in result["special_points"]:
        note = "" if s["smooth"] else f" ({s.get('evidence', {}).get('reading', 'non-smooth')})"
        print(f"  {s['kind']} at {par} = {s[par]:.6g} on branch {s['branch']}{note}")
    print(f"continuation: {out}/continuation.json, {out}/branches.zarr ({result['seconds']:.1f} s)")
    code = 0
    for values in result["missing_start"]:
        print(f"bevel-taichi continue: no periodic orbit at {par} = {result['range'][0]:g} on "
              f"{_line(values)}: nothing to start from there", file=sys.stderr)
        code = 1
    if not any(b["n_points"] for b in result["branches"]):
        print("bevel-taichi continue: no branch could be followed", file=sys.stderr)
        code = 1
    if result.get("report_error"):
        print(f"bevel-taichi continue: error: {result['report_error']}", file=sys.stderr)
        code = max(code, 2)
    elif result.get("report"):
        print(f"report: {result['report']}")
    return code
