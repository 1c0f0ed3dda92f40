"""Cost of coexisting-attractor analysis: multi-start throughput and a basin plane.

    python benchmarks/bench_attractors.py [--starts 16] [--repeats 3] [--resolution 200] [--json FILE]
                                          [--quick]

1. The article's baseline sweep (studies/seed_baseline.yaml: 481 omegas,
   400 + 64 periods, 128 steps per period, Lyapunov on) as independent
   runs, integration only (``analysis=False``), from 1 start and from
   ``--starts`` starts per point, interleaved, median of ``--repeats``: the
   runner's trajectory RK steps per second of kernel time (summary
   ``steps_per_s``) of each.
2. studies/basins.yaml's plane at ``--resolution`` squared cells (300 + 32
   periods): wall time of ``bt.basins`` (integration, classification with
   extension, grouping), its kernel time and the attractors' fractions.
Compile time is excluded by a warm-up run of each kernel variant.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bevel_taichi as bt  # noqa: E402


#: --quick: integration settings of a smoke run (its figures mean nothing)
QUICK = {"transient_periods": 20, "record_periods": 16}
_quick = False


def _shrunk(spec: dict, num: int | None = None) -> dict:
    """``spec`` with the smoke run's periods (and ``num`` omegas) under --quick."""
    if _quick:
        spec["integration"].update(QUICK)
        if "sweep" in spec and num is None:
            spec["sweep"] = {"omega": {"start": 0.1, "stop": 2.5, "num": 16}}
    return spec


def sweep_spec(starts: int, num: int | None = None) -> dict:
    spec = yaml.safe_load((ROOT / "studies" / "seed_baseline.yaml").read_text())
    for key in ("output", "calibrate"):
        spec.pop(key, None)
    # the study is an up-sweep; several starts need independent rows, and
    # 1 start runs the same way so that the two rates compare like for like
    spec["integration"]["mode"] = "independent"
    spec["integration"].pop("direction", None)
    if num is not None:
        spec["sweep"] = {"omega": {"start": 0.1, "stop": 2.5, "num": num}}
    if starts > 1:
        spec["analysis"]["starts"] = starts
    return _shrunk(spec, num)


def basins_spec(resolution: int) -> dict:
    spec = yaml.safe_load((ROOT / "studies" / "basins.yaml").read_text())
    spec["basins"]["resolution"] = [resolution, resolution]
    if _quick:
        spec["integration"].update(QUICK)
    return spec


def throughput(starts: int, repeats: int) -> dict:
    """Median steps/s of 1 and ``starts`` starts on the 481-point sweep."""
    for s in (1, starts):                       # warm-up: compile
        bt.run_study(bt.load_study(sweep_spec(s, num=4)), analysis=False)
    rates = {1: [], starts: []}
    for _ in range(repeats):
        for s in (1, starts):
            summary = bt.run_study(bt.load_study(sweep_spec(s)), analysis=False).attrs["summary"]
            rates[s].append(summary["steps_per_s"])
    return {str(s): statistics.median(v) for s, v in rates.items()}


def basin_plane(resolution: int) -> dict:
    bt.basins(bt.load_study(basins_spec(4)))     # warm-up: compile
    t0 = time.perf_counter()
    ds = bt.basins(bt.load_study(basins_spec(resolution)))
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "kernel_s": ds.attrs["kernel_seconds"], "rk_steps": ds.attrs["rk_steps"],
            "attractors": json.loads(ds.attrs["attractors"]), "failed_fraction": ds.attrs["failed_fraction"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--resolution", type=int, default=200)
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: 16 points, 4 starts, an 8 x 8 plane, 20 + 16 periods, 1 repeat")
    args = ap.parse_args(argv)
    if args.quick:
        global _quick
        _quick = True
        args.starts, args.repeats, args.resolution = 4, 1, 8
    bt.init("cpu")
    result = {"args": vars(args), "load_start": os.getloadavg()[0]}
    if not args.skip_sweep:
        rates = throughput(args.starts, args.repeats)
        result["steps_per_s"] = rates
        one, many = rates["1"], rates[str(args.starts)]
        print("481-point sweep, 400 + 64 periods, 128 steps/period, Lyapunov on, integration only:")
        print(f"  1 start   {one / 1e6:8.1f} M steps/s")
        print(f"  {args.starts} starts {many / 1e6:8.1f} M steps/s  ({100 * (many / one - 1):+.1f} %)")
    plane = basin_plane(args.resolution)
    result["basins"] = plane
    print(f"basin plane {args.resolution} x {args.resolution}, 300 + 32 periods: {plane['wall_s']:.1f} s wall, "
          f"{plane['kernel_s']:.1f} s kernel ({plane['rk_steps'] / plane['kernel_s'] / 1e6:.1f} M steps/s)")
    for k, a in enumerate(plane["attractors"]):
        print(f"  attractor {k}: {a['motion']} {100 * a['fraction']:.1f} %")
    result["load_end"] = os.getloadavg()[0]
    print(f"load average {result['load_start']:.2f} -> {result['load_end']:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
