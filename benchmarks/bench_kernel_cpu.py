"""CPU time of the sweep kernels per batch, one thread, for one or more
source trees by turns: a comparison that holds on a shared machine better
than wall time does (a busy neighbour stretches wall time, much less the
CPU time of a single thread).

    python benchmarks/bench_kernel_cpu.py [--tree DIR ...] [--rounds 3] [--rows 256] [--quick]

Each round runs, for every tree in turn, a fresh process with that tree's
package (``PYTHONPATH``) and ``BEVEL_TAICHI_THREADS=1``; it integrates
``--rows`` omegas of the default model (60 + 16 periods at 256 RK4 steps)
once to load the kernels, then ``--repeats`` times, and reports the median
CPU seconds (``time.process_time``) per batch for the plain kernel, the
tangent (Lyapunov) kernel with stepped switching and the tangent kernel
with located switching. ``--quick``: a smoke run (16 rows, 4 + 2 periods,
one round, one repeat; without ``--tree`` the plain kernel alone, in this
process).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = (("plain, stepped", "stepped", False), ("tangent, stepped", "stepped", True),
         ("tangent, located", "located", True))

def cases(rows_n: int, transient: int, record: int, repeats: int, which=CASES) -> dict[str, float]:
    """Median CPU seconds per batch of each case, measured by the package this process imports."""
    import time

    import numpy as np

    import bevel_taichi as bt
    from bevel_taichi import engine, model

    out = {}
    for name, switching, tangent in which:
        study = bt.load_study({"name": "kernel_cpu", "sweep": {"omega": [1.0]},
                               "integration": {"steps_per_period": 256, "transient_periods": transient,
                                               "record_periods": record, "switching": switching},
                               "analysis": {"lyapunov": tangent}})
        rows = np.tile([study.base_parameters[k] for k in model.PARAM_NAMES], (rows_n, 1))
        rows[:, model.PARAM_INDEX["omega"]] = np.linspace(0.3, 2.4, rows_n)
        engine.integrate_rows(study, rows, lyapunov=tangent)
        times = []
        for _ in range(repeats):
            t0 = time.process_time()
            engine.integrate_rows(study, rows, lyapunov=tangent)
            times.append(time.process_time() - t0)
        out[name] = float(np.median(times))
    return out


def measure(tree: Path, rows: int, transient: int, record: int, repeats: int) -> dict[str, float]:
    """:func:`cases` by ``tree``'s package in a fresh process with one thread."""
    env = {**os.environ, "PYTHONPATH": str(tree), "BEVEL_TAICHI_THREADS": "1"}
    proc = subprocess.run([sys.executable, __file__, "--child", str(rows), str(transient), str(record), str(repeats)],
                          check=True, env=env, capture_output=True, text=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tree", action="append", type=Path, help="a source tree (repeatable; default: this one)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--rows", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--child", nargs=4, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(cases(*args.child)))
        return 0
    trees = args.tree or [ROOT]
    rows, transient, record, repeats, rounds = args.rows, 60, 16, args.repeats, args.rounds
    if args.quick:
        rows, transient, record, repeats, rounds = 16, 4, 2, 1, 1
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    results = {tree: [] for tree in trees}
    for _ in range(rounds):
        for tree in trees:
            if args.quick and not args.tree:     # the smoke run: this process, its kernels already loaded
                results[tree].append(cases(rows, transient, record, repeats, CASES[:1]))
            else:
                results[tree].append(measure(tree, rows, transient, record, repeats))
    for name in results[trees[0]][0]:
        cells = "; ".join(f"{tree.name or tree}: " + ", ".join(f"{r[name] * 1e3:.1f}" for r in results[tree])
                          for tree in trees)
        print(f"{name:18s} ms CPU per batch of {rows} rows by round -- {cells}")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("kernel CPU benchmark done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
