"""Time to render the HTML report, and its size.

    python benchmarks/bench_report.py [--study SPEC.yaml] [--repeats 5] [--out DIR] [--quick]

Without ``--study`` it runs an omega x xi_p sweep of 800 x 3 points (rk4,
64 steps per period, 20 transient + 64 recorded periods: few periods, so the
results are made in seconds, but the data have the full size: 800 x 3 x 64
Poincaré samples per recorded variable); with ``--study`` it runs that spec
as written (e.g. studies/seed_baseline.yaml, the 481-point baseline, with
its whole analysis). Then it renders OUT/report.html ``--repeats`` times
(PNG and SVG of every figure) and prints the median time and the size of
report.html. Targets: under 5 s and under 5 MB for a 481-point study.
``--quick``: the built-in sweep at 40 x 3 points, one render (a smoke run;
the exit status then says only that it ran).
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
TARGET_S = 5.0
TARGET_MB = 5.0


def measure(out: Path, repeats: int) -> tuple[list[float], float]:
    """Render times (s) of ``repeats`` renders of OUT and the report's size (MB, 10^6 bytes)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        report = render_report(out)
        times.append(time.perf_counter() - t0)
    return times, report.stat().st_size / 1e6


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", help="spec to run (default: the built-in 800 x 3 sweep)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", help="results directory to use (default: a temporary one)")
    parser.add_argument("--quick", action="store_true", help="a smoke run: 40 x 3 points, one render")
    args = parser.parse_args(argv)
    spec = STUDY
    if args.quick:
        args.repeats = 1
        spec = {**STUDY, "sweep": {**STUDY["sweep"], "omega": {"start": 0.1, "stop": 2.5, "num": 40}}}
    study = bt.load_study(args.study or spec)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        t0 = time.perf_counter()
        ds = bt.run_study(study, out, arch="cpu", report=False)
        print(f"results: {time.perf_counter() - t0:.1f} s for {int(ds['failed'].size)} trajectories ({study.name})")
        times, size = measure(out, args.repeats)
        med = statistics.median(times)
        ok = med < TARGET_S and size < TARGET_MB
        print(f"render: median {med:.2f} s of {args.repeats} ({', '.join(f'{t:.2f}' for t in times)}); "
              f"report.html {size:.2f} MB; targets < {TARGET_S:.0f} s, < {TARGET_MB:.0f} MB: "
              f"{'ok' if ok else 'MISSED'}")
    return 0 if ok or args.quick else 1


if __name__ == "__main__":
    sys.exit(main())
