"""Time to render the HTML report of a full-size sweep.

    python benchmarks/bench_report.py [--repeats 3] [--out DIR]

Runs an omega x xi_p sweep of 800 x 3 points (rk4, 64 steps per period,
20 transient + 64 recorded periods: few periods, so the results are made in
seconds, but the data have the full size: 800 x 3 x 64 Poincaré samples per
recorded variable), then renders OUT/report.html ``--repeats`` times and
prints the median. Target: under 30 s on the project's 2-core machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi.report import render_report  # noqa: E402

STUDY = {
    "name": "bench_report",
    "description": "800 x 3 omega x damping sweep for the report benchmark",
    "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": 800}, "xi_p": [0.08, 1.0, 1.2]},
    "integration": {"method": "rk4", "steps_per_period": 64, "transient_periods": 20, "record_periods": 64},
    "record": ["x_n"],
}
TARGET_S = 30.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", help="results directory to use (default: a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        t0 = time.perf_counter()
        bt.run_study(bt.load_study(STUDY), out, arch="cpu")
        print(f"results: {time.perf_counter() - t0:.1f} s for 800 x 3 trajectories")
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            report = render_report(out)
            times.append(time.perf_counter() - t0)
        med = statistics.median(times)
        size = report.stat().st_size / 2**20
        print(f"render: median {med:.2f} s of {args.repeats} ({', '.join(f'{t:.2f}' for t in times)}); "
              f"report.html {size:.1f} MiB; target < {TARGET_S:.0f} s: {'ok' if med < TARGET_S else 'MISSED'}")
    return 0 if med < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
