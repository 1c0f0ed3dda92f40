"""Throughput of the sweep kernels: trajectory RK steps per second.

    python benchmarks/bench_engine.py [--trajectories 1000 10000] [--repeats 5]
                                      [--lanes 1] [--json OUT.json]

Runs the omega sweep of the default model (0.1..2.5) from the static
equilibrium, RK4 at 256 steps per period, and reports the median of
``--repeats`` timed launches after one untimed compile launch; rk45 is timed
on the smallest grid. Kernel time only (no I/O); compile time separately.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import model  # noqa: E402
from bevel_taichi.kernels import sweep, tableaus  # noqa: E402


def setup(n: int, record_periods: int):
    params = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (n, 1))
    params[:, model.PARAM_INDEX["omega"]] = np.linspace(0.1, 2.5, n)
    cols = {k: params[:, i] for i, k in enumerate(model.PARAM_NAMES)}
    state = model.static_equilibrium(cols)
    return state, params, sweep.init_outputs(n, 1, record_periods)


def time_rk4(n: int, lanes: int, periods: int, repeats: int, recording: bool) -> dict:
    kernel = sweep.fixed_step_kernel(tableaus.RK4, lanes)
    table = sweep.forcing_table(256, tableaus.RK4)
    n = -(-n // lanes) * lanes
    state, params, out = setup(n, periods)
    codes = np.array([0], np.int32)
    transient = 0 if recording else 10**6
    t0 = time.perf_counter()
    kernel(state, params, table, 0, 0, transient, codes, *out, 1e6)
    compile_s = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        state, params, out = setup(n, periods)
        t0 = time.perf_counter()
        kernel(state, params, table, 0, periods, transient, codes, *out, 1e6)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    return {"method": "rk4", "lanes": lanes, "trajectories": n, "periods": periods,
            "recording": recording, "median_s": med, "steps_per_s": n * periods * 256 / med,
            "compile_s": compile_s}


def time_rk45(n: int, periods: int, repeats: int) -> dict:
    kernel = sweep.adaptive_kernel(tableaus.DOPRI5)
    codes = np.array([0], np.int32)
    args = lambda st, p, out, steps: (st, p, 0, periods, 0, codes, *out, 1e6,  # noqa: E731
                                      np.zeros(n), steps, 256.0, 1e-9, 1e-12, 1e9)
    state, params, out = setup(n, periods)
    t0 = time.perf_counter()
    kernel(state, params, 0, 0, 0, codes, *out, 1e6, np.zeros(n), np.zeros(n), 256.0, 1e-9, 1e-12, 1e9)
    compile_s = time.perf_counter() - t0
    times, counts = [], []
    for _ in range(repeats):
        state, params, out = setup(n, periods)
        steps = np.zeros(n)
        t0 = time.perf_counter()
        kernel(*args(state, params, out, steps))
        times.append(time.perf_counter() - t0)
        counts.append(steps.sum())
    med = statistics.median(times)
    return {"method": "rk45", "lanes": 1, "trajectories": n, "periods": periods, "recording": True,
            "median_s": med, "steps_per_s": statistics.median(counts) / med,
            "steps_per_period": statistics.median(counts) / (n * periods), "compile_s": compile_s}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trajectories", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--periods", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--lanes", type=int, nargs="+", default=[1])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    bt.init("cpu", threads=args.threads)
    rows = []
    for lanes in args.lanes:
        for n in args.trajectories:
            for recording in (False, True):
                rows.append(time_rk4(n, lanes, args.periods, args.repeats, recording))
    rows.append(time_rk45(min(args.trajectories), max(2, args.periods // 4), args.repeats))
    print(f"threads={args.threads}")
    print(f"{'method':6} {'lanes':>5} {'traj':>7} {'rec':>4} {'median s':>9} {'M steps/s':>10} {'compile s':>9}")
    for r in rows:
        print(f"{r['method']:6} {r['lanes']:>5} {r['trajectories']:>7} {str(r['recording'])[0]:>4} "
              f"{r['median_s']:>9.3f} {r['steps_per_s'] / 1e6:>10.2f} {r['compile_s']:>9.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"threads": args.threads, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
