"""What the located kernels cost before they run: Taichi's front-end
transform and the cold compile, and their kernel time against the stepped
ones.

    python benchmarks/bench_located_build.py [--tree DIR ...] [--rounds 3] [--trajectories 800] [--quickstart] [--quick]

For each kernel family of ``integration.switching: located`` (the 8-lane
sweep kernel, ``plain``, and its one-tangent variant, ``tangent``; the
stepped ones beside them for scale), in a fresh process per measurement:

* ``cold``: the first launch with an empty offline kernel cache (a new
  ``TI_OFFLINE_CACHE_FILE_PATH``): Taichi's Python-AST -> frontend-IR
  transform, its passes and LLVM;
* ``warm``: the first launch in a fresh process on that now-filled cache,
  less a second launch of the same kernel (the launch itself), which is
  what every process start pays: the cache is keyed by the frontend IR, so
  the transform always runs;
* ``ast``: of each, the seconds inside Taichi's ``transform_tree`` (the
  AST -> frontend-IR transform).

All three in CPU seconds of the process (``time.process_time``; Taichi
compiles a kernel on one thread), which a loaded machine inflates far less
than wall seconds; the cold and warm wall seconds are printed beside them.

Then the kernel time located / stepped (the sweep kernel with its
observers and the tangent kernel, ``--trajectories`` impacting orbits of
the calibrated baseline over omega 0.55-1.05, 64 periods at 128 steps,
the two switchings alternately, median of 5), and with ``--quickstart``
the quick start's ``analysis_seconds`` (warm cache, median of 3). The
trees of ``--tree`` (default: this one) are measured by turns in each of
``--rounds`` rounds, each by its own package (``PYTHONPATH``); the load
average is printed beside every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FAMILIES = ("plain", "tangent")
SWITCHINGS = ("stepped", "located")


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _study(switching: str, steps: int, periods: int):
    import bevel_taichi as bt

    spec = bt.load_study(ROOT / "studies" / "continuation.yaml").to_dict()
    spec["integration"].update(switching=switching, steps_per_period=steps, transient_periods=0,
                               record_periods=periods, mode="independent")
    spec["sweep"] = {"omega": [0.6]}
    for key in ("expect", "calibrate", "output", "continuation"):
        spec.pop(key, None)
    return bt.load_study(spec)


def _rows(n: int, transient: int = 0):
    """(parameter rows, start states) of ``n`` orbits over omega 0.55-1.05,
    after ``transient`` stepped periods at 128 steps (zero states without)."""
    import numpy as np

    from bevel_taichi import engine, model

    base = _study("stepped", 128, max(transient, 1))
    params = np.tile([base.base_parameters[name] for name in model.PARAM_NAMES], (n, 1))
    params[:, model.PARAM_INDEX["omega"]] = np.linspace(0.55, 1.05, n)
    if not transient:
        return params, np.zeros((n, model.N_STATE))
    return params, engine.integrate_rows(base, params)["final_state"]


def _timed_transform() -> list:
    """Patch Taichi's AST -> frontend-IR transform to sum its seconds into the returned cell."""
    from taichi.lang import kernel_impl

    total, inner = [0.0], kernel_impl.transform_tree

    def timed(tree, ctx):
        t0 = time.process_time()
        try:
            return inner(tree, ctx)
        finally:
            total[0] += time.process_time() - t0

    kernel_impl.transform_tree = timed
    return total


def worker_compile(switching: str, family: str) -> dict:
    """First and second launch of one kernel family in this process."""
    import bevel_taichi as bt
    from bevel_taichi import engine

    bt.init("cpu")
    ast = _timed_transform()
    params, states = _rows(8)
    tangent = family == "tangent"
    first, second = (engine.Runner(_study(switching, 128, 1)) for _ in range(2))
    cpu = []
    for runner in (first, second):      # the second launches the same kernel object
        t0 = time.process_time()
        runner.advance(runner.batch(params, states), 0, 1, 0, tangent=tangent)
        cpu.append(time.process_time() - t0)
    return {"first": cpu[0], "second": cpu[1], "first_wall": first.compile_seconds, "ast": ast[0]}


def worker_run(n: int, repeats: int, periods: int = 64) -> dict:
    """Median kernel seconds per (family, switching), the switchings alternately."""
    import bevel_taichi as bt
    from bevel_taichi import engine

    bt.init("cpu")
    params, states = _rows(n, transient=150)
    runners = {s: engine.Runner(_study(s, 128, periods)) for s in SWITCHINGS}
    out = {}
    for family in FAMILIES:
        tangent = family == "tangent"
        times = {s: [] for s in SWITCHINGS}
        for r in runners.values():            # compile outside the timing
            r.advance(r.batch(params, states), 0, 1, 0, tangent=tangent)
        for k in range(repeats):
            for s in (SWITCHINGS if k % 2 == 0 else SWITCHINGS[::-1]):
                r = runners[s]
                r.kernel_seconds = 0.0
                r.advance(r.batch(params, states), 0, periods, 0, tangent=tangent)
                times[s].append(r.kernel_seconds)
        out[family] = {s: statistics.median(v) for s, v in times.items()}
    return out


def _in_tree(tree: Path, args: list, cache: Path | None = None) -> dict:
    """This script's worker ``args`` run by ``tree``'s package in a fresh process; its JSON answer."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    if cache is not None:
        env["TI_OFFLINE_CACHE_FILE_PATH"] = str(cache)
    done = subprocess.run([sys.executable, __file__, "--worker", *args], env=env, cwd=tree,
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def _analysis_seconds(tree: Path, out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, "-m", "bevel_taichi", "run", "studies/quickstart.yaml", "-o", str(out),
                    "--quiet", "--force"], check=True, env=env, cwd=tree, stdout=subprocess.DEVNULL)
    summary = json.loads(next(out.rglob("summary.json")).read_text())
    return float(summary["timing"]["analysis_seconds"] if "timing" in summary else summary["analysis_seconds"])


def builds(trees: list[Path], rounds: int, switchings, families=FAMILIES) -> None:
    print(f"== Build cost: CPU seconds of the first launch (cold: empty cache; warm: filled cache, less a second "
          f"launch) and of Taichi's AST transform in it, median of {rounds} rounds, trees by turns")
    results = {}
    for k in range(rounds):
        for tree in (trees if k % 2 == 0 else trees[::-1]):
            for s in switchings:
                for family in families:
                    with tempfile.TemporaryDirectory() as cache:
                        cold = _in_tree(tree, ["compile", s, family], Path(cache))
                        warm = _in_tree(tree, ["compile", s, family], Path(cache))
                    row = results.setdefault((str(tree), s, family), [])
                    row.append((cold["first"], cold["ast"], warm["first"] - warm["second"], warm["ast"], _load()))
                    print(f"  round {k + 1} {tree} {s} {family}: cold {cold['first']:.2f} s CPU "
                          f"(ast {cold['ast']:.2f}; "
                          f"wall {cold['first_wall']:.2f}), warm {row[-1][2]:.2f} s CPU (ast {warm['ast']:.2f}; "
                          f"wall {warm['first_wall']:.2f}), load {_load()}", flush=True)
    print("| tree | switching | family | cold CPU s | of it AST | warm CPU s | of it AST | load |")
    print("|---|---|---|---:|---:|---:|---:|---|")
    for (tree, s, family), row in results.items():
        med = [statistics.median(r[i] for r in row) for i in range(4)]
        print(f"| {tree} | {s} | {family} | {med[0]:.2f} | {med[1]:.2f} | {med[2]:.2f} | {med[3]:.2f} | "
              f"{row[0][4]} .. {row[-1][4]} |")


def runs(trees: list[Path], rounds: int, n: int, repeats: int) -> None:
    print(f"== Kernel time: {n} impacting orbits, 64 periods at 128 steps, median of {repeats} per round, "
          f"ratio located / stepped, {rounds} rounds, trees by turns")
    ratios = {}
    for k in range(rounds):
        for tree in (trees if k % 2 == 0 else trees[::-1]):
            got = _in_tree(tree, ["run", str(n), str(repeats)])
            for family, t in got.items():
                ratios.setdefault((str(tree), family), []).append(t["located"] / t["stepped"])
                print(f"  round {k + 1} {tree} {family}: stepped {t['stepped']:.3f} s, located "
                      f"{t['located']:.3f} s, x{t['located'] / t['stepped']:.2f}, load {_load()}", flush=True)
    for (tree, family), r in ratios.items():
        print(f"| {tree} | {family} | located / stepped x{statistics.median(r):.2f} (rounds: "
              f"{', '.join(f'{x:.2f}' for x in r)}) |")


def quickstart(trees: list[Path], repeats: int) -> None:
    print(f"== Quick start's analysis_seconds, warm cache (one warm-up run each), median of {repeats}, trees by turns")
    seconds = {str(t): [] for t in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for tree in trees:
            _analysis_seconds(tree, Path(tmp) / "warm-up")
        for k in range(repeats):
            for tree in (trees if k % 2 == 0 else trees[::-1]):
                seconds[str(tree)].append(_analysis_seconds(tree, Path(tmp) / f"qs{k}"))
                print(f"  {tree}: {seconds[str(tree)][-1]:.2f} s, load {_load()}", flush=True)
    for tree, v in seconds.items():
        print(f"| {tree} | analysis_seconds {statistics.median(v):.2f} ({', '.join(f'{x:.2f}' for x in v)}) |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", action="append", type=Path, help="a source tree to measure (repeatable)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--trajectories", type=int, default=800)
    ap.add_argument("--located-only", action="store_true", help="build cost of the located kernels only")
    ap.add_argument("--quickstart", action="store_true", help="also the quick start's analysis_seconds")
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: one round, located only, the plain family's build, 16 orbits")
    ap.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        sys.path.insert(0, os.getcwd())
        mode, *rest = args.worker
        got = worker_compile(*rest) if mode == "compile" else worker_run(int(rest[0]), int(rest[1]))
        print(json.dumps(got))
        return 0
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    rounds = 1 if args.quick else args.rounds
    builds(trees, rounds, ("located",) if args.quick or args.located_only else SWITCHINGS,
           FAMILIES[:1] if args.quick else FAMILIES)
    runs(trees, rounds, 16 if args.quick else args.trajectories, 1 if args.quick else 5)
    if args.quickstart and not args.quick:
        quickstart(trees, 3)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
