"""How close ``validate``'s kernel estimate comes to a continuation sweep's
measured kernel time.

    python benchmarks/bench_estimate.py [--study SPEC.yaml ...] [--repeats 3] [--quick]

Without ``--study`` it runs the shipped quickstart and seed baseline and five
60-point continuation sweeps of 7k to 178k RK steps per point (one or two
lines), the sweeps the cost model (bevel_taichi.estimate.continuation_kernel)
was fitted to. Each spec's trajectories are integrated ``--repeats`` times,
the specs interleaved, without the analysis or the report (their kernel time
alone: the launches' time the runner measures); it prints the estimate's
range, the median measured time and where it falls: ``inside``, or the
factor by which the range misses it. ``--quick``: the five small sweeps at
12 points, once (a smoke run).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import estimate  # noqa: E402
from bevel_taichi.engine import runner  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("studies/quickstart.yaml", "studies/seed_baseline.yaml")
#: (steps per period, transient, record periods, lines) of the small sweeps.
SMALL = (("A", 256, 300, 48, 1), ("B", 128, 400, 64, 1), ("C", 64, 100, 16, 1), ("D", 512, 300, 48, 1),
         ("E", 128, 400, 64, 2))


def small(name: str, spp: int, transient: int, record: int, lines: int, num: int) -> dict:
    sweep = {"omega": {"start": 0.1, "stop": 2.5, "num": num}}
    if lines > 1:
        sweep["xi_p"] = [0.08 + 0.02 * k for k in range(lines)]
    return {"name": f"estimate_{name}", "model": {"b": 1.0, "b_j": 1.0}, "sweep": sweep,
            "integration": {"method": "rk4", "steps_per_period": spp, "transient_periods": transient,
                            "record_periods": record, "mode": "continuation", "direction": "up",
                            "initial_state": "static"},
            "report": {"auto_points": False}, "record": ["x_n"]}


def kernel_seconds(study) -> float:
    """The measured kernel time of one integration of the study's grid."""
    return runner.integrate(study, lyapunov=study.analysis.lyapunov).seconds


def verdict(measured: float, low: float, high: float) -> str:
    if low <= measured <= high:
        return "inside"
    return f"{measured / high:.2f}x above" if measured > high else f"{low / measured:.2f}x below"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", action="append", help="spec to measure (repeatable; default: see above)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="a smoke run: the small sweeps at 12 points, once")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats = 1
    specs = [bt.load_study(ROOT / s if not Path(s).is_absolute() else s) for s in args.study or
             ([] if args.quick else SHIPPED)]
    specs += [] if args.study else [bt.load_study(small(*row, num=12 if args.quick else 60)) for row in SMALL]
    cores = estimate.cores()
    for study in specs:                      # compile every kernel variant first: no compile in a timed run
        kernel_seconds(study)
    times: dict[str, list[float]] = {s.name: [] for s in specs}
    for _ in range(args.repeats):
        for study in specs:
            times[study.name].append(kernel_seconds(study))
    print(f"continuation kernel time against the estimate ({cores} threads)")
    for study in specs:
        low, high = estimate.stages(study, cores)["kernel"]
        med = statistics.median(times[study.name])
        print(f"  {study.name:<22} estimate {low:6.2f}-{high:6.2f} s  measured {med:6.2f} s "
              f"({', '.join(f'{t:.2f}' for t in times[study.name])})  {verdict(med, low, high)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
