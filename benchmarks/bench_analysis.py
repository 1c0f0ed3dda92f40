"""Cost of the analysis relative to a plain sweep (the records in
benchmarks/NOTES.md give the budget and each measurement).

    python benchmarks/bench_analysis.py [--num 800] [--transient 400] [--record 64] [--repeats 3]
                                        [--quick] [--modelled]

Runs the article's baseline sweep (omega 0.1..2.5, default parameters, rk4
at 256 steps per period) three ways, interleaved, median of ``--repeats``:
plain (no Lyapunov, no analysis), + Lyapunov exponent, + full analysis
(classification, Floquet multipliers, bifurcation detection and
refinement). Wall time of run_study, compile excluded by a warm-up run.
``--quick``: 40 points, 40 + 16 periods, one repeat (a smoke run).

``--modelled``: the wall time a quiet machine with ``--threads`` cores
(default 2) would take, for a machine shared with other work, where wall
times scatter: the runs use one thread, and each kernel launch's CPU time
is divided by the parallelism the threads would get on it (lane groups
handed out two at a time: one thread for up to 16 rows at 8 lanes), the
rest of the CPU time counted as it is (in a fresh process: Taichi takes its
thread count when it starts). It leaves out what a real machine
adds (memory bandwidth shared by the threads, their start-up); how near it
comes to the wall clock: benchmarks/NOTES.md, section 32.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi.engine import runner  # noqa: E402


class Modelled:
    """CPU time of a one-thread run, each kernel launch's divided by the
    parallelism ``threads`` threads would get on it (module docs)."""

    def __init__(self, threads: int):
        self.threads, self.saved = threads, 0.0
        self.launch = launch = runner.Runner._launch

        def timed(r, kernel, b, *args):
            t0 = time.process_time()
            launch(r, kernel, b, *args)
            spent = time.process_time() - t0
            groups = -(-b.state.shape[0] // r.lanes)
            blocks = -(-groups // 2)                     # lane groups are handed out two at a time
            self.saved += spent - spent / min(self.threads, blocks)
        runner.Runner._launch = timed

    def clock(self) -> float:
        return time.process_time() - self.saved

    def close(self) -> None:
        """Launches are timed no more."""
        runner.Runner._launch = self.launch


def spec(num: int, transient: int, record: int, lyapunov: bool) -> dict:
    return {"name": "bench_analysis", "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": num}},
            "integration": {"steps_per_period": 256, "transient_periods": transient,
                            "record_periods": record},
            "analysis": {"lyapunov": lyapunov}}


def _measure(args, clock) -> tuple[dict, dict]:
    """Times per case (``clock`` around each run_study, interleaved) and
    the full analysis's motion counts."""
    cases = {"plain": (False, False), "lyapunov": (True, False), "full analysis": (True, True)}
    studies = {k: bt.load_study(spec(args.num, args.transient, args.record, lyap))
               for k, (lyap, _) in cases.items()}
    small = {k: bt.load_study(spec(4, 2, 2, lyap)) for k, (lyap, _) in cases.items()}
    for k, (_, full) in cases.items():          # warm-up: compile every kernel variant
        bt.run_study(small[k], analysis=full)
    times = {k: [] for k in cases}
    extra = {}
    for _ in range(args.repeats):
        for k, (_, full) in cases.items():
            t0 = clock()
            ds = bt.run_study(studies[k], analysis=full)
            times[k].append(clock() - t0)
            if full:
                extra["motion_counts"] = {str(m): int((ds.motion == m).sum()) for m in set(ds.motion.values.ravel())}
    return times, extra


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num", type=int, default=800)
    ap.add_argument("--transient", type=int, default=400)
    ap.add_argument("--record", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true", help="a smoke run: 40 points, 40 + 16 periods, 1 repeat")
    ap.add_argument("--modelled", action="store_true", help="model a quiet machine's wall time (module docs)")
    ap.add_argument("--threads", type=int, default=2, help="cores of the modelled machine")
    args = ap.parse_args(argv)
    if args.quick:
        args.num, args.transient, args.record, args.repeats = 40, 40, 16, 1
    bt.init("cpu", threads=1 if args.modelled else None)
    model = Modelled(args.threads) if args.modelled else None
    try:
        times, extra = _measure(args, model.clock if model else time.perf_counter)
    finally:
        if model is not None:
            model.close()
    med = {k: statistics.median(v) for k, v in times.items()}
    how = f"modelled on {args.threads} quiet cores" if args.modelled else "wall time"
    print(f"omega points {args.num}, {args.transient} + {args.record} periods, 256 steps/period; {how}; "
          f"load average {os.getloadavg()[0]:.2f}")
    for k in times:
        print(f"  {k:14} {med[k]:8.2f} s   x{med[k] / med['plain']:.2f} of plain")
    if args.json:
        Path(args.json).write_text(json.dumps({"median_s": med, "args": vars(args), **extra}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
