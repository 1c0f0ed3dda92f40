"""Grid independence of the located points: run a study, then the same
study with its omega axis shifted by half a grid step (same ``num``), and
count the points of the first run that the second reproduces.

    python benchmarks/grid_shift.py [STUDY.yaml] [--within 2e-3] [--json FILE]

A point matches when the shifted run located a point of the same kind on
the same line (the same values of the other axes and direction) within
``--within`` in omega, each shifted point standing for at most one
(nearest pairs first). Prints the counts, the matched fraction and the
analysis seconds of each run; both run in memory (nothing is written).
The study's omega axis must be a linspace (start, stop, num).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402

_NOT_LINE = {"kind", "omega", "omega_lo", "omega_hi", "from", "to", "refined", "evidence"}


def shifted(spec: dict) -> dict:
    """The spec with sweep.omega's start and stop moved up by half a step."""
    axis = dict(spec["sweep"]["omega"])
    step = (axis["stop"] - axis["start"]) / (axis["num"] - 1)
    axis["start"] += 0.5 * step
    axis["stop"] += 0.5 * step
    return {**spec, "sweep": {**spec["sweep"], "omega": axis}}


def _line(rec: dict) -> tuple:
    return tuple(sorted((k, str(v)) for k, v in rec.items()
                        if k not in _NOT_LINE and not k.startswith("floquet_")))


def matched(first: list[dict], second: list[dict], within: float) -> int:
    """Points of ``first`` with a partner in ``second`` (same kind and line,
    |omega difference| <= within), one to one, nearest pairs first."""
    pairs = sorted((abs(a["omega"] - b["omega"]), i, j) for i, a in enumerate(first)
                   for j, b in enumerate(second)
                   if a["kind"] == b["kind"] and _line(a) == _line(b)
                   and abs(a["omega"] - b["omega"]) <= within)
    used_a, used_b = set(), set()
    for _, i, j in pairs:
        if i not in used_a and j not in used_b:
            used_a.add(i)
            used_b.add(j)
    return len(used_a)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(Path(__file__).resolve().parents[1]
                                                    / "studies" / "seed_baseline.yaml"))
    ap.add_argument("--within", type=float, default=2e-3)
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true", help="a smoke run: 16 omegas, 40 + 16 periods")
    args = ap.parse_args(argv)
    spec = yaml.safe_load(Path(args.study).read_text())
    spec.pop("output", None)
    if args.quick:        # a smoke run: its figures mean nothing
        spec["sweep"] = {"omega": {"start": 0.3, "stop": 2.0, "num": 16}}
        spec.setdefault("integration", {}).update(transient_periods=40, record_periods=16)
        spec.pop("calibrate", None)
    bt.init("cpu")
    studies = [bt.load_study(s) for s in (spec, shifted(spec))]
    axes = [s.axes for s in studies]
    summaries = [bt.run_study(s).attrs["summary"] for s in studies]
    first, second = (s["bifurcations"] for s in summaries)
    hits = matched(first, second, args.within)
    frac = hits / len(first) if first else 1.0
    print(f"{spec['name']}: {len(first)} located points, {len(second)} on the shifted grid; "
          f"{hits} matched within {args.within:g} (fraction {frac:.3f}); analysis "
          f"{summaries[0]['analysis_seconds']:.1f} s and {summaries[1]['analysis_seconds']:.1f} s")
    lo, hi = max(a["omega"][0] for a in axes), min(a["omega"][-1] for a in axes)
    common = [b for b in first if lo <= b["omega"] <= hi]
    both = matched(common, second, args.within)
    print(f"  within the omega range both grids cover, [{lo:.5g}, {hi:.5g}]: {len(common)} located, "
          f"{both} matched (fraction {both / len(common) if common else 1.0:.3f})")
    kinds = sorted({b["kind"] for b in first})
    for k in kinds:
        sub = [b for b in first if b["kind"] == k]
        print(f"  {k:24} {len(sub):3} located, {matched(sub, second, args.within):3} matched")
    if args.json:
        Path(args.json).write_text(json.dumps({"located": len(first), "shifted": len(second),
                                               "matched": hits, "fraction": frac,
                                               "first": first, "second": second}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
