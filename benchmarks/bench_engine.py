"""Throughput of the sweep kernels: trajectory RK steps per second.

    python benchmarks/bench_engine.py [--trajectories 1000 10000] [--repeats 5]
                                      [--lanes 4] [--json OUT.json]

Runs the omega sweep of the default model (0.1..2.5) from the static
equilibrium, RK4 at 256 steps per period, through engine.Runner (the code
path of a real run), and reports the median kernel time of ``--repeats``
runs after one untimed compile launch: without observers (transient), with
observers (recorded window) and with the tangent vector (Lyapunov); rk45 on
the smallest grid. Compile time is reported separately, and the median CPU
time of the process over the same launches (``cpu s``: less disturbed than
the wall-clock time on a machine shared with other work).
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
from bevel_taichi import engine, model  # noqa: E402


def make_runner(method: str, steps: int, record: int):
    study = bt.load_study({"name": "bench", "sweep": {"omega": [1.0]},
                           "integration": {"method": method, "steps_per_period": steps,
                                           "transient_periods": 0, "record_periods": record}})
    return engine.Runner(study)


def rows_for(n: int) -> tuple[np.ndarray, np.ndarray]:
    params = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (n, 1))
    params[:, model.PARAM_INDEX["omega"]] = np.linspace(0.1, 2.5, n)
    cols = {k: params[:, i] for i, k in enumerate(model.PARAM_NAMES)}
    return params, model.static_equilibrium(cols)


def time_case(method: str, n: int, periods: int, repeats: int, *, recording: bool,
              tangent: bool) -> dict:
    """Median kernel time of ``periods`` periods of n trajectories."""
    runner = make_runner(method, 256, periods)
    params, states = rows_for(n)
    transient = 0 if recording else 10**6
    runner.advance(runner.batch(params, states), 0, 1, transient, tangent=tangent, lyap_from=0)
    compile_s = runner.compile_seconds
    times, steps, cpu = [], [], []
    for _ in range(repeats):
        runner.kernel_seconds, runner.rk_steps = 0.0, 0.0
        b = runner.batch(params, states)
        c0 = time.process_time()
        runner.advance(b, 0, periods, transient, tangent=tangent, lyap_from=0)
        cpu.append(time.process_time() - c0)
        times.append(runner.kernel_seconds)
        steps.append(runner.rk_steps)
    med = statistics.median(times)
    return {"method": method, "lanes": runner.lanes, "trajectories": n, "periods": periods,
            "recording": recording, "tangent": tangent, "median_s": med,
            "steps_per_s": statistics.median(steps) / med,
            "steps_per_period": statistics.median(steps) / (n * periods), "compile_s": compile_s,
            "cpu_s": statistics.median(cpu)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trajectories", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--periods", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--lanes", type=int, nargs="+", default=[engine.LANES["cpu"]])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    bt.init("cpu", threads=args.threads)
    rows = []
    for lanes in args.lanes:
        os.environ["BEVEL_TAICHI_LANES"] = str(lanes)
        for n in args.trajectories:
            for recording, tangent in ((False, False), (True, False), (True, True)):
                rows.append(time_case("rk4", n, args.periods, args.repeats,
                                      recording=recording, tangent=tangent))
    os.environ.pop("BEVEL_TAICHI_LANES")
    n = min(args.trajectories)
    for tangent in (False, True):
        rows.append(time_case("rk45", n, max(2, args.periods // 4), args.repeats,
                              recording=True, tangent=tangent))
    print(f"threads={args.threads}")
    print(f"{'method':6} {'lanes':>5} {'traj':>7} {'rec':>4} {'tan':>4} {'median s':>9} "
          f"{'M steps/s':>10} {'steps/T':>8} {'compile s':>9} {'cpu s':>7}")
    for r in rows:
        print(f"{r['method']:6} {r['lanes']:>5} {r['trajectories']:>7} {str(r['recording'])[0]:>4} "
              f"{str(r['tangent'])[0]:>4} {r['median_s']:>9.3f} {r['steps_per_s'] / 1e6:>10.2f} "
              f"{r['steps_per_period']:>8.0f} {r['compile_s']:>9.2f} {r['cpu_s']:>7.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"threads": args.threads, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
