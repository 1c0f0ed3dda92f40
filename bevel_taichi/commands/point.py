"""``bevel-taichi point STUDY.yaml --omega W [--set key=value ...] [--direction up|down] [--results RUN]
[-o OUT]``: one point, in depth, started where the study's sweep would be."""

from __future__ import annotations

from ..errors import InputError
from ..workflows.deep_point import point

__all__ = ["HELP", "add_arguments", "describe", "main", "parse_sets"]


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


def _g(value) -> str:
    return "n/a" if value is None else f"{value:.4g}"


def describe(result) -> list[str]:
    """What the command prints about a point: class, lle and Kaplan-Yorke
    dimension to 4 significant digits, where the integration started, the
    recorded window's x_n range (the sweep's numbers for a grid point), the
    attractors of a multi-start study and the other axes taken at their
    first values."""
    s = result.summary
    lines = [f"{s['motion']} ({s.get('impact') or 'diverged'}), lle {_g(s.get('lle'))}, "
             f"Kaplan-Yorke {_g(s.get('kaplan_yorke'))}"]
    if s.get("start"):
        lines.append(f"start: {s['start']['text']}")
    if s.get("window_x_n_min") is not None:
        lines.append(f"x_n {_g(s['window_x_n_min'])} to {_g(s['window_x_n_max'])} over the recorded window")
    if s.get("attractors") is not None:
        lines.append(f"attractors from {s['starts']} starts: {len(s['attractors'])}")
        lines += [f"  {k + 1}. {att['motion']} ({att['impact']}), {_share(att['fraction'], s['starts'])} of the "
                  f"starts, x_n {_g(att['x_n_min'])} to {_g(att['x_n_max'])}, lle {_g(att['lle'])}"
                  for k, att in enumerate(s["attractors"])]
    if result.first_values:
        axes = ", ".join(f"{k} = {v:g}" for k, v in result.first_values.items())
        lines.append(f"other axes at their first values: {axes} (use --set to choose)")
    return lines


def _share(fraction: float, starts: int) -> str:
    """``7/16``: a fraction of the starts as a count of them."""
    return f"{round(fraction * starts)}/{starts}"


HELP = """Analyse one point of a study in depth.

Integrates the study's model at mesh frequency --omega (other parameters from
the spec, overridden with --set) and writes OUT/point_<tag>.npz (time history,
Poincaré samples, amplitude spectrum), OUT/point_<tag>.json (motion, impact
class, Lyapunov spectrum, Kaplan-Yorke dimension) and the page
OUT/point_<tag>.html with its figure.

A continuation study (integration.mode: continuation) sweeps each omega from
the last one's final state, so inside a hysteresis loop its attractor depends
on the path: the point starts where the sweep would be. By default the
study's own path is integrated up to --omega (the grid omegas before it in
the sweep's direction; --direction picks up or down for direction: both);
--results RUN reads the final state that RUN's results.zarr stored at the
grid point before --omega instead (RUN must hold results of this very spec).
An independent study starts from its initial state. With analysis.starts > 1
every attractor the starts find at the point is listed.
"""


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML): integration settings and base parameters")
    parser.add_argument("--omega", type=float, required=True, metavar="W",
                        help="mesh frequency omega of the point (dimensionless)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", dest="sets",
                        help="override a model parameter other than omega (repeatable)")
    parser.add_argument("--direction", choices=("up", "down"),
                        help="continuation study: the sweep direction whose state the point starts from "
                             "(default the study's; up for direction: both)")
    parser.add_argument("--results", metavar="RUN",
                        help="continuation study: start from the final state RUN's results.zarr stored at the "
                             "grid point before --omega (default: integrate the sweep's path up to it)")
    parser.add_argument("-o", "--out", help="output directory (default: the spec's output, else runs/<name>/)")


def main(args) -> int:
    result, paths = point(args.study, args.omega, parse_sets(args.sets), args.out, direction=args.direction,
                          results=args.results)
    print("\n".join(describe(result)))
    print(f"report: {paths['html']}  data: {paths['npz']}  summary: {paths['json']}")
    return 0
