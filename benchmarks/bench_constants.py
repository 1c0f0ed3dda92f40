"""Kernels with the study's fixed parameters built in as numbers against the
generic kernels that read every parameter per trajectory (NOTES section 13).

    python benchmarks/bench_constants.py [--trajectories 10000] [--rounds 7]

Both variants run in one process (``BEVEL_TAICHI_CONSTANTS=0`` while a
Runner is built gives the generic kernels), alternating round by round:
rk4 (3 periods) and rk45 (1 period) of the default model's omega sweep,
without and with the tangent vector; medians of trajectory steps per second.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_engine as be  # noqa: E402
import bevel_taichi as bt  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trajectories", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    args = ap.parse_args(argv)
    bt.init("cpu", threads=args.threads)
    params, states = be.rows_for(args.trajectories)
    periods = {"rk4": 3, "rk45": 1}
    runners = {}
    for method in periods:
        for variant in ("generic", "constants"):
            if variant == "generic":
                os.environ["BEVEL_TAICHI_CONSTANTS"] = "0"
            runner = be.make_runner(method, 256, periods[method])
            os.environ.pop("BEVEL_TAICHI_CONSTANTS", None)
            for tangent in (False, True):
                runner.advance(runner.batch(params[:8], states[:8]), 0, 1, 0, tangent=tangent, lyap_from=0)
            runners[method, variant] = runner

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
    print(f"threads={args.threads}, {args.trajectories} trajectories, {args.rounds} rounds, "
          f"loadavg {os.getloadavg()[0]:.2f}; M steps/s, medians")
    print(f"{'method':6} {'tangent':>7} {'generic':>9} {'constants':>10} {'ratio':>6}")
    for method in periods:
        for tangent in (False, True):
            g = statistics.median(rates[method, tangent, "generic"]) / 1e6
            c = statistics.median(rates[method, tangent, "constants"]) / 1e6
            print(f"{method:6} {str(tangent):>7} {g:9.1f} {c:10.1f} {c / g:6.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
