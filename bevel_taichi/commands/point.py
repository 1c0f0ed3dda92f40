"""``bevel-taichi point STUDY.yaml --omega W [--set key=value ...] [-o OUT]``: one point, in depth."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..point import analyze_point, write_point
from ..spec import load_study
from .run import default_out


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
    """Analyse one point of the study at ``path``; returns (npz, json) paths."""
    study = load_study(path)
    result = analyze_point(study, omega, sets)
    return write_point(Path(out) if out is not None else default_out(study), result)


def add_arguments(parser) -> None:
    parser.add_argument("study", help="study spec (YAML): integration settings and base parameters")
    parser.add_argument("--omega", type=float, required=True, help="mesh frequency of the point")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", dest="sets",
                        help="override a model parameter (repeatable)")
    parser.add_argument("-o", "--out", help="output directory (default: as for run)")


def main(args) -> int:
    npz, js = point(args.study, args.omega, parse_sets(args.sets), args.out)
    import json

    s = json.loads(js.read_text())
    lle = "n/a" if s.get("lle") is None else f"{s['lle']:.4g}"
    print(f"{s['motion']} ({s.get('impact') or 'diverged'}), lle {lle}, "
          f"Kaplan-Yorke {s.get('kaplan_yorke')}")
    print(f"data: {npz}  summary: {js}")
    return 0
