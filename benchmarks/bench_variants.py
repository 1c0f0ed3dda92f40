"""Two builds of the sweep kernels timed side by side in one process: a
baseline and a change, alternating round by round (separate processes here
differ by up to 30 %, NOTES "Measurement").

    python benchmarks/bench_variants.py constants [--trajectories 10000] [--rounds 7]
    python benchmarks/bench_variants.py frame     [--trajectories 10000] [--rounds 7]

constants (NOTES section 13): the generic kernels, which read every
parameter per trajectory (``BEVEL_TAICHI_CONSTANTS=0`` while the Runner is
built), against kernels with the study's fixed parameters built in.
frame (NOTES section 15): kernels whose stack frame keeps the 16-byte
alignment it is entered with (``sweep._aligned_frame`` replaced by the
identity while they compile) against the shipped, realigned ones.

Each case: rk4 (3 periods) and rk45 (1 period) of the default model's omega
sweep, without and with the tangent vector; medians of trajectory steps per
second and their ratio.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_engine as be  # noqa: E402
import bevel_taichi as bt  # noqa: E402
from bevel_taichi.kernels import sweep  # noqa: E402


@contextlib.contextmanager
def _generic_kernels():
    os.environ["BEVEL_TAICHI_CONSTANTS"] = "0"
    try:
        yield
    finally:
        os.environ.pop("BEVEL_TAICHI_CONSTANTS", None)


@contextlib.contextmanager
def _unaligned_frame():
    saved = sweep._aligned_frame
    sweep._aligned_frame = lambda x: x
    for factory in (sweep.fixed_step_kernel, sweep.adaptive_kernel):
        factory.cache_clear()
    try:
        yield
    finally:
        sweep._aligned_frame = saved
        for factory in (sweep.fixed_step_kernel, sweep.adaptive_kernel):
            factory.cache_clear()


#: comparison -> (baseline name, how its kernels are built, change name)
COMPARISONS = {"constants": ("generic", _generic_kernels, "constants"),
               "frame": ("unaligned", _unaligned_frame, "aligned")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("comparison", choices=list(COMPARISONS))
    ap.add_argument("--trajectories", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    args = ap.parse_args(argv)
    before, baseline, after = COMPARISONS[args.comparison]
    bt.init("cpu", threads=args.threads)
    params, states = be.rows_for(args.trajectories)
    periods = {"rk4": 3, "rk45": 1}

    def build(method):
        runner = be.make_runner(method, 256, periods[method])
        for tangent in (False, True):   # compile now, in the variant's setting
            runner.advance(runner.batch(params[:8], states[:8]), 0, 1, 0, tangent=tangent, lyap_from=0)
        return runner

    runners = {}
    for method in periods:
        with baseline():
            runners[method, before] = build(method)
        runners[method, after] = build(method)

    def rate(runner, method, tangent):
        runner.kernel_seconds, runner.rk_steps = 0.0, 0.0
        runner.advance(runner.batch(params, states), 0, periods[method], 0 if tangent else 10**6,
                       tangent=tangent, lyap_from=0)
        return runner.rk_steps / runner.kernel_seconds

    rates: dict = {}
    for _ in range(args.rounds):
        for (method, variant), runner in runners.items():
            for tangent in (False, True):
                rates.setdefault((method, tangent, variant), []).append(rate(runner, method, tangent))
    print(f"{args.comparison}: threads={args.threads}, {args.trajectories} trajectories, "
          f"{args.rounds} rounds, loadavg {os.getloadavg()[0]:.2f}; M steps/s, medians")
    print(f"{'method':6} {'tangent':>7} {before:>10} {after:>10} {'ratio':>6}")
    for method in periods:
        for tangent in (False, True):
            b = statistics.median(rates[method, tangent, before]) / 1e6
            a = statistics.median(rates[method, tangent, after]) / 1e6
            print(f"{method:6} {str(tangent):>7} {b:10.1f} {a:10.1f} {a / b:6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
