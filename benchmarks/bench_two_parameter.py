"""Cost of two-parameter continuation: fold curves of the gear model in (omega, xi_p).

    python benchmarks/bench_two_parameter.py [--points 100] [--repeats 3] [--json FILE]

The study is the one of tests/continuation/test_two_parameter_gear.py (the
default physical data, eps 0.3, xi_p 0.08: two P1 folds near omega 0.659
and 0.712). The omega continuation runs once (it locates the folds); then,
``--repeats`` times, median reported:

1. one curve alone: the lower fold continued down in xi_p with steps
   ds 0.002-0.005 until ``--points`` points (wall time, flow calls);
2. all four curves of the two folds (both directions) in one batch, each
   up to ``--points`` points (wall time, points, flow calls).

Kernel compilation is excluded by a warm-up curve of each batch size.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import model  # noqa: E402
from bevel_taichi.continuation import two_parameter as tp  # noqa: E402
from bevel_taichi.continuation.run import continue_study  # noqa: E402

SPEC = {
    "name": "bench_two_parameter", "model": {"eps": 0.3, "xi_p": 0.08, "b": 1.0, "b_j": 1.0},
    "sweep": {"omega": {"start": 0.6, "stop": 0.78, "num": 10}},
    "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 100, "record_periods": 8},
    "record": ["x_n"],
    "continuation": {"transient_periods": 200, "probes": 4, "ds": 0.02, "ds_max": 0.04, "max_period": 1},
}


def timed(problem, points, settings, directions):
    calls = len(problem.batches)
    t0 = time.perf_counter()
    curves = tp.advance(problem, tp.start(problem, points, model.PARAM_INDEX["xi_p"], settings, directions),
                        settings)
    return time.perf_counter() - t0, sum(len(c) for c in curves), len(problem.batches) - calls, curves


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    args = ap.parse_args()
    line = continue_study(bt.load_study(SPEC))["lines"][0]
    special = sorted((p for b in line.branches for p in b.special if p.kind == "fold"), key=lambda p: p.p)
    one = tp.CurveSettings(ds=0.002, ds_max=0.005, q_min=0.0, q_max=0.3, p_min=0.3, p_max=1.0,
                           max_points=args.points, tol=1e-9)
    four = tp.CurveSettings(ds=0.01, ds_max=0.05, q_min=0.0, q_max=0.3, p_min=0.3, p_max=1.0,
                            max_points=args.points, tol=1e-9)
    cases = {"one curve": (one, special[:1], (-1.0,)), "four curves": (four, special, (1.0, -1.0))}
    out = {}
    for name, (settings, points, directions) in cases.items():
        timed(line.problem, points, settings, directions)             # warm-up: kernels of every batch size
        runs = [timed(line.problem, points, settings, directions) for _ in range(args.repeats)]
        seconds = statistics.median(r[0] for r in runs)
        _, n, calls, curves = runs[0]
        out[name] = {"seconds": seconds, "points": n, "flow_calls": calls,
                     "status": [c.status for c in curves], "seconds_per_100_points": 100 * seconds / n}
        print(f"{name}: {n} points in {seconds:.2f} s ({100 * seconds / n:.2f} s per 100 points), "
              f"{calls} flow calls, status {[c.status for c in curves]}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
