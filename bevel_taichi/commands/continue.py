"""``bevel-taichi continue``: parse the options, call
:func:`bevel_taichi.workflows.continuations.continue_study`, print the branches."""

from __future__ import annotations

import sys

from ..errors import InputError
from ..spec import load_study
from ..workflows.continuations import continue_study

__all__ = ["HELP", "add_arguments", "main"]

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

With --two-parameter NAME (or the block's continuation.two_parameter.parameter)
it then continues every fold and period doubling found in the plane of omega
and NAME: the fold and doubling curves, with their cusps (where a hysteresis
loop closes), fold-flip and resonance points and grazing ends, into
OUT/curves.zarr and continuation.json's curves and codim2_points; the report
draws them as a design chart. The block's two_parameter: sub-block gives
NAME's range and the curves' steps.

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
    parser.add_argument("--two-parameter", metavar="NAME", nargs="?", const="",
                        help="then continue the folds and doublings in (omega, NAME) (NAME omitted: the "
                             "block's continuation.two_parameter.parameter)")


def _line(values: dict) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in values.items()) or "the study's line"


def main(args) -> int:
    study = load_study(args.study)
    out = args.out if args.out is not None else study.results_dir
    second = getattr(args, "two_parameter", None)
    if second == "":
        second = study.continuation.two_parameter.parameter
        if second is None:
            raise InputError("--two-parameter without NAME needs continuation.two_parameter.parameter in the spec")
    result = continue_study(study, out, parameter=args.parameter, two_parameter=second)
    par = result["parameter"]
    for b in result["branches"]:
        lo, hi = b[f"{par}_min"], b[f"{par}_max"]
        span = "no points" if lo is None else f"{par} {lo:.5g} .. {hi:.5g}"
        print(f"branch {b['id']}: P{b['period']}, {b['n_points']} points, {span}, status {b['status']}")
    for s in result["special_points"]:
        note = "" if s["smooth"] else f" ({s.get('evidence', {}).get('reading', 'non-smooth')})"
        print(f"  {s['kind']} at {par} = {s[par]:.6g} on branch {s['branch']}{note}")
    _print_curves(result)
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


def _print_curves(result: dict) -> None:
    """One line per two-parameter curve and per codimension-2 point."""
    if "curves" not in result:
        return
    name = result["two_parameter"]["parameter"]
    for c in result["curves"]:
        pts = c["points"]
        span = f"{name} {min(p[name] for p in pts):.5g} .. {max(p[name] for p in pts):.5g}"
        print(f"curve {c['id']}: {c['kind']} of P{c['period']}, {c['n_points']} points, {span}, "
              f"status {c['status']}")
    for p in result["codim2_points"]:
        print(f"  {p['kind']} at omega = {p['omega']:.6g}, {name} = {p[name]:.6g} on curve {p['curve']}")
    print(f"curves: {result['two_parameter']['points']} points in {result['two_parameter']['seconds']:.1f} s")
