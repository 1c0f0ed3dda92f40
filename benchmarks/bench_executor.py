"""Overhead of the Dask executor against local runs, and per-worker throughput.

    python benchmarks/bench_executor.py [--num 400] [--chunk 50] [--repeats 3]

The same study (omega sweep of the default model, rk4 at 256 steps per
period, 100 + 16 periods, no analysis) runs (a) locally in this process and
(b) on a Dask LocalCluster of 2 single-threaded worker processes, chunked
the same way, interleaved, median of ``--repeats`` wall times after a
warm-up of each (workers compile their kernels once). Per-worker throughput
is each worker's RK steps over its kernel seconds (from the chunks it ran).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import executors  # noqa: E402


def study(num: int):
    return bt.load_study({"name": "bench_executor",
                          "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": num}},
                          "integration": {"steps_per_period": 256, "transient_periods": 100,
                                          "record_periods": 16},
                          "analysis": {"lyapunov": False}})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=400)
    ap.add_argument("--chunk", type=int, default=50)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a smoke run: 40 points in chunks of 20, 1 repeat")
    args = ap.parse_args(argv)
    if args.quick:
        args.num, args.chunk, args.repeats = 40, 20, 1
    os.environ.setdefault("BEVEL_TAICHI_THREADS", "1")   # workers: one thread each
    bt.init("cpu", threads=2)                             # local: both cores
    s = study(args.num)
    dask = executors.DaskExecutor(n_workers=2)
    times = {"local": [], "dask": []}
    kernel = {"local": [], "dask": []}
    try:
        for i in range(args.repeats + 1):                 # first round: warm-up
            for kind in ("local", "dask"):
                with tempfile.TemporaryDirectory() as out:
                    t0 = time.perf_counter()
                    bt.run_study(s, out, executor=dask if kind == "dask" else kind,
                                 chunk_trajectories=args.chunk, analysis=False)
                    wall = time.perf_counter() - t0
                    summary = __import__("json").loads((Path(out) / "summary.json").read_text())
                if i:
                    times[kind].append(wall)
                    kernel[kind].append(summary["kernel_seconds"])
                    steps = summary["rk_steps"]
    finally:
        dask.close()
    med = {k: statistics.median(v) for k, v in times.items()}
    kmed = {k: statistics.median(v) for k, v in kernel.items()}
    print(f"{args.num} trajectories in chunks of {args.chunk}, {steps:.3g} RK steps; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"  local (1 process, 2 threads): wall {med['local']:.2f} s, kernel {kmed['local']:.2f} s, "
          f"{steps / med['local'] / 1e6:.1f} M steps/s wall")
    print(f"  dask (2 workers x 1 thread):  wall {med['dask']:.2f} s, kernel {kmed['dask']:.2f} s "
          f"(summed over workers), {steps / med['dask'] / 1e6:.1f} M steps/s wall")
    print(f"  per-worker throughput {steps / kmed['dask'] / 1e6:.1f} M steps per kernel second; "
          f"executor overhead (dask wall / local wall) x{med['dask'] / med['local']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
