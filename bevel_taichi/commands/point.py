"""``bevel-taichi point STUDY.yaml --omega W [--set key=value ...] [-o OUT]``: one point, in depth."""

from __future__ import annotations

from pathlib import Path

from .. import store
from ..errors import InputError
from ..point import analyze_point, write_point
from ..spec import load_study


def parse_sets(items: list[str] | None) -> dict[str, float]:
    """``["xi_p=1.0", ...]`` -> {"xi_p": 1.0}; InputError on malformed items."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            out[key.strip()] = float(value)
        except ValueError:
            raise InputError(f"--set {item!r}: expected key=number, e.g. --set xi_p=1.0") from None
    return out


def point(path, omega: float, sets: dict | None = None, out=None):
    """Analyse one point of the study at ``path`` and write its files;
    returns (PointResult, {kind: path}) (kinds: npz, json, html, png). The
    output directory is locked for the whole command
    (:func:`bevel_taichi.store.writing`)."""
    study = load_study(path)
    out = Path(out) if out is not None else study.results_dir
    with store.writing(out):
        result = analyze_point(study, omega, sets)
        paths = write_point(out, result, study)
    return result, paths


def _g(value) -> str:
    return "n/a" if value is None else f"{value:.4g}"


def describe(result) -> list[str]:
    """What the command prints about a point: class, lle and Kaplan-Yorke
    dimension to 4 significant digits, and the other axes taken at their
    first values."""
    s = result.summary
    lines = [f"{s['motion']} ({s.get('impact') or 'diverged'}), lle {_g(s.get('lle'))}, "
             f"Kaplan-Yorke {_g(s.get('kaplan_yorke'))}"]
    if result.first_values:
        axes = ", ".join(f"{k} = {v:g}" for k, v in result.first_values.items())
        lines.append(f"other axes at their first values: {axes} (use --set to choose)")
    return lines


HELP = """Analyse one point of a study in depth.

Integrates the study's model at mesh frequency --omega (other parameters from
the spec, overridden with --set) and writes OUT/point_<tag>.npz (time history,
Poincaré samples, amplitude spectrum), OUT/point_<tag>.json (motion, impact
class, Lyapunov spectrum, Kaplan-Yorke dimension) and the page
OUT/point_<tag>.html with its figure.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML): integration settings and base parameters")
    parser.add_argument("--omega", type=float, required=True, metavar="W",
                        help="mesh frequency omega of the point (dimensionless)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", dest="sets",
                        help="override a model parameter other than omega (repeatable)")
    parser.add_argument("-o", "--out", help="output directory (default: the spec's output, else runs/<name>/)")


def main(args) -> int:
    result, paths = point(args.study, args.omega, parse_sets(args.sets), args.out)
    print("\n".join(describe(result)))
    print(f"report: {paths['html']}  data: {paths['npz']}  summary: {paths['json']}")
    return 0
