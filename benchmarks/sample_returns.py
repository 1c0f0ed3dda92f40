"""How accurate are the Poincaré samples? The return distances of the
periodic points of a study, from which ``analysis.period_atol`` is chosen.

    python benchmarks/sample_returns.py [STUDY.yaml] [--loose 1e-6]

Runs the study in memory with no extension (each point's own window) and
takes as periodic the points whose samples repeat at some lag p within a
loose tolerance (``--loose`` + 1e-3 x peak-to-peak; smallest such p). Prints,
per decade, how many period-1 points return within it at lag 1 (their
residue: round-off, or a transient not yet decayed), the largest of those
residues, and the smallest lag-1 return of the points that repeat at lag 2
only (the smallest period-2 splitting). An ``atol`` between the two keeps
the first periodic and the second period 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi.analysis import resolve_period  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study", nargs="?", default=str(Path(__file__).resolve().parents[1]
                                                    / "studies" / "seed_baseline.yaml"))
    ap.add_argument("--loose", type=float, default=1e-6)
    ap.add_argument("--quick", action="store_true", help="a smoke run: 16 omegas, 40 + 16 periods")
    args = ap.parse_args(argv)
    spec = yaml.safe_load(Path(args.study).read_text())
    spec.pop("output", None)
    if args.quick:        # a smoke run: its figures mean nothing
        spec["sweep"] = {"omega": {"start": 0.3, "stop": 2.0, "num": 16}}
        spec.setdefault("integration", {}).update(transient_periods=40, record_periods=16)
        spec.pop("calibrate", None)
    spec.setdefault("analysis", {}).update(max_extra_periods=0, refine=False, floquet=False)
    bt.init("cpu")
    ds = bt.run_study(bt.load_study(spec))
    x = ds[f"poincare_{spec.get('record', ['x_n'])[0]}"].values.reshape(-1, ds.sample.size)
    omega = ds.omega.broadcast_like(ds.motion).values.reshape(-1)
    period = resolve_period(x, atol=args.loose, rtol=1e-3)["period"]
    r1 = np.abs(np.diff(x, axis=-1)).max(axis=-1)
    p1 = r1[period == 1]
    edges = np.arange(-16, -4)
    counts = np.histogram(np.log10(np.maximum(p1, 1e-16)), bins=edges)[0]
    print(f"{len(p1)} period-1 points (loose tolerance {args.loose:g}); lag-1 returns per decade:")
    for lo, n in zip(edges, counts):
        print(f"  [1e{lo}, 1e{lo + 1}): {n}")
    k = int(np.argmax(np.where(period == 1, r1, -1)))
    print(f"largest: {r1[k]:.3g} at omega {omega[k]:.4g}")
    p2 = np.nonzero(period == 2)[0]
    if p2.size:
        k = p2[np.argmin(r1[p2])]
        print(f"{p2.size} period-2 points; smallest splitting (lag-1 return): {r1[k]:.3g} at omega {omega[k]:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
