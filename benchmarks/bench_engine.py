"""Throughput of the sweep kernels: trajectory RK steps per second.

    python benchmarks/bench_engine.py [--trajectories 1000 10000] [--repeats 5]
                                      [--lanes 4] [--json OUT.json] [--quick]
    python benchmarks/bench_engine.py --parameters [--trajectories 10000] [--repeats 7]
    python benchmarks/bench_engine.py --launch [--repeats 7] [--lanes 4]

Runs the omega sweep of the default model (0.1..2.5) from the static
equilibrium, RK4 at 256 steps per period, through engine.Runner (the code
path of a real run), and reports the median kernel time of ``--repeats``
runs after one untimed compile launch: without observers (transient), with
observers (recorded window) and with the tangent vector (Lyapunov); rk45 on
the smallest grid. Compile time is reported separately, and the median CPU
time of the process over the same launches (``cpu s``: less disturbed than
the wall-clock time on a machine shared with other work).

``--parameters`` compares, in one process and in alternating order within
each round, how the parameters that a study fixes reach the kernels
(engine.Runner.constants): ``all`` every one a compile-time number (a kernel
per set of values), ``shared`` run-time scalars shared by the batch (one
kernel per structure), ``zeros`` shared plus the parameters at 0 of the
default model (f_a, phi, psi1, phi_a) as numbers, ``generic`` every
parameter per trajectory. Reported: median kernel seconds per mode, the
ratio to ``all``, and the compile time of each variant.

``--launch``: the cost of one launch of the sweep kernel (one lane group,
the rk4 kernel with observers), through Taichi's own call
(``BEVEL_TAICHI_DIRECT_LAUNCH=0``) and directly (engine.launch), by turns:
the median per launch of zero periods (the launch alone) and of one period
of 256 steps, over ``--repeats`` rounds of 400 launches.

``--quick``: a smoke run (200 trajectories, 2 periods, 2 repeats; with
``--parameters`` and no ``--cases``, the cases rk4-tangent and rk45-rec
only: both methods and both tangent flags, half the kernels to compile).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import engine, model  # noqa: E402


def make_runner(method: str, steps: int, record: int):
    study = bt.load_study({"name": "bench", "sweep": {"omega": [1.0]},
                           "integration": {"method": method, "steps_per_period": steps,
                                           "transient_periods": 0, "record_periods": record}})
    return engine.Runner(study)


def rows_for(n: int) -> tuple[np.ndarray, np.ndarray]:
    params = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (n, 1))
    params[:, model.PARAM_INDEX["omega"]] = np.linspace(0.1, 2.5, n)
    cols = {k: params[:, i] for i, k in enumerate(model.PARAM_NAMES)}
    return params, model.static_equilibrium(cols)


def time_case(method: str, n: int, periods: int, repeats: int, *, recording: bool,
              tangent: bool) -> dict:
    """Median kernel time of ``periods`` periods of n trajectories."""
    runner = make_runner(method, 256, periods)
    params, states = rows_for(n)
    transient = 0 if recording else 10**6
    runner.advance(runner.batch(params, states), 0, 1, transient, tangent=tangent, lyap_from=0)
    compile_s = runner.compile_seconds
    times, steps, cpu = [], [], []
    for _ in range(repeats):
        runner.kernel_seconds, runner.rk_steps = 0.0, 0.0
        b = runner.batch(params, states)
        c0 = time.process_time()
        runner.advance(b, 0, periods, transient, tangent=tangent, lyap_from=0)
        cpu.append(time.process_time() - c0)
        times.append(runner.kernel_seconds)
        steps.append(runner.rk_steps)
    med = statistics.median(times)
    return {"method": method, "lanes": runner.lanes, "trajectories": n, "periods": periods,
            "recording": recording, "tangent": tangent, "median_s": med,
            "steps_per_s": statistics.median(steps) / med,
            "steps_per_period": statistics.median(steps) / (n * periods), "compile_s": compile_s,
            "cpu_s": statistics.median(cpu)}


#: Parameter modes of --parameters: BEVEL_TAICHI_CONSTANTS and FOLDED_ZEROS
#: (a "-noimpacts" suffix builds the fixed-step kernel without the impact
#: observers, as bench_peers pairs it with the peers).
MODES = {"all": ("all", ()), "shared": ("", ()), "zeros": ("", ("f_a", "phi", "psi1", "phi_a")),
         "generic": ("0", ())}
MODES.update({f"{k}-noimpacts": v for k, v in list(MODES.items())})


def mode_runner(mode: str, method: str, periods: int):
    """A Runner whose kernels take the fixed parameters as ``mode`` says."""
    from bevel_taichi.engine import runner as runner_module

    env, zeros = MODES[mode]
    os.environ["BEVEL_TAICHI_CONSTANTS"] = env
    runner_module.FOLDED_ZEROS = zeros
    try:
        runner = make_runner(method, 256, periods)
    finally:
        os.environ.pop("BEVEL_TAICHI_CONSTANTS")
    if mode.endswith("-noimpacts") and runner.fixed:
        runner._factory = functools.partial(runner._factory, impacts=False)
    return runner


#: --parameters cases: (method, periods, transient, tangent); "rk4-6+1" is
#: bench_peers' throughput window (6 transient periods, then 1 observed)
PARAMETER_CASES = {"rk4": ("rk4", 8, 10**6, False), "rk4-rec": ("rk4", 8, 0, False),
                   "rk4-6+1": ("rk4", 7, 6, False), "rk4-tangent": ("rk4", 8, 0, True),
                   "rk45-rec": ("rk45", 2, 0, False), "rk45-tangent": ("rk45", 2, 0, True)}
#: --parameters --quick: one case per method, one of them with the tangent
QUICK_CASES = ["rk4-tangent", "rk45-rec"]


def compare_parameters(n: int, repeats: int, modes: list[str], cases: list[str]) -> list[dict]:
    """Median kernel time (wall, and the process's CPU time over the same
    launch) of every case in every parameter mode, the modes of one case
    timed in a rotated order inside each round."""
    from bevel_taichi.engine import runner as runner_module

    shipped = runner_module.FOLDED_ZEROS
    cases = [PARAMETER_CASES[c] for c in cases]
    params, states = rows_for(n)
    rows = []
    for method, periods, transient, tangent in cases:
        runners, compile_s, times, cpu = {}, {}, {m: [] for m in modes}, {m: [] for m in modes}
        for mode in modes:
            runners[mode] = r = mode_runner(mode, method, periods)
            runner_module.FOLDED_ZEROS = MODES[mode][1]
            r.advance(r.batch(params, states), 0, 1, transient, tangent=tangent, lyap_from=0)
            compile_s[mode] = r.compile_seconds
        for k in range(repeats):
            for mode in modes[k % len(modes):] + modes[:k % len(modes)]:
                r = runners[mode]
                runner_module.FOLDED_ZEROS = MODES[mode][1]
                r.kernel_seconds = 0.0
                b = r.batch(params, states)
                c0 = time.process_time()
                r.advance(b, 0, periods, transient, tangent=tangent, lyap_from=0)
                cpu[mode].append(time.process_time() - c0)
                times[mode].append(r.kernel_seconds)
        med = {m: statistics.median(t) for m, t in times.items()}
        rows.append({"method": method, "periods": periods, "transient": transient, "tangent": tangent,
                     "trajectories": n, "median_s": med, "compile_s": compile_s, "loadavg": os.getloadavg()[0],
                     "median_cpu_s": {m: statistics.median(t) for m, t in cpu.items()},
                     "times": times, "cpu_times": cpu})
    runner_module.FOLDED_ZEROS = shipped
    print(f"{'case':24} " + " ".join(f"{m + ' s':>10}" for m in modes)
          + " " + " ".join(f"{m + '/all':>11}" for m in modes if m != "all") + "   load")
    for r in rows:
        window = ("transient" if r["transient"] >= r["periods"] else "rec" if not r["transient"]
                  else f"{r['transient']}+{r['periods'] - r['transient']}")
        name = f"{r['method']} {window}{' tangent' if r['tangent'] else ''}"
        base = r["median_s"].get("all")
        print(f"{name:24} " + " ".join(f"{r['median_s'][m]:>10.4f}" for m in modes) + " "
              + " ".join(f"{r['median_s'][m] / base:>11.3f}" for m in modes if m != "all" and base)
              + f"   {r['loadavg']:.2f}")
        cpu = r["median_cpu_s"]
        print(f"{'  cpu s':24} " + " ".join(f"{cpu[m]:>10.4f}" for m in modes) + " "
              + " ".join(f"{cpu[m] / cpu['all']:>11.3f}" for m in modes if m != "all" and "all" in cpu))
        print(f"{'  compile s':24} " + " ".join(f"{r['compile_s'][m]:>10.2f}" for m in modes))
    return rows


def compare_study(path: str, repeats: int, modes: list[str]) -> dict:
    """A study's whole sweep (engine.integrate, the Lyapunov exponent as
    the study asks) in every parameter mode, alternating: median kernel
    seconds, and each mode's compile seconds in this process."""
    from bevel_taichi.engine import runner as runner_module

    shipped = runner_module.FOLDED_ZEROS
    study = bt.load_study(path)
    lyapunov = bool(study.analysis.lyapunov)
    times = {m: [] for m in modes}
    compile_s = {m: [] for m in modes}
    for k in range(repeats):
        for mode in modes[k % len(modes):] + modes[:k % len(modes)]:
            env, zeros = MODES[mode]
            os.environ["BEVEL_TAICHI_CONSTANTS"] = env
            runner_module.FOLDED_ZEROS = zeros
            try:
                run = engine.integrate(study, lyapunov=lyapunov)
            finally:
                os.environ.pop("BEVEL_TAICHI_CONSTANTS")
            times[mode].append(run.seconds)
            compile_s[mode].append(run.compile_seconds)
    runner_module.FOLDED_ZEROS = shipped
    med = {m: statistics.median(t) for m, t in times.items()}
    print(f"{study.name}: kernel seconds, median of {repeats} (load {os.getloadavg()[0]:.2f})")
    for m in modes:
        print(f"  {m:8} {med[m]:8.3f} s  x{med[m] / med[modes[0]]:.3f} of {modes[0]}; "
              f"compile s per run {', '.join(f'{c:.2f}' for c in compile_s[m])}")
    return {"study": path, "median_s": med, "times": times, "compile_s": compile_s}


def compare_launches(repeats: int, launches: int) -> dict:
    """Median seconds per launch of one lane group's sweep kernel, through
    Taichi's call and directly, zero and one period, the paths by turns."""
    from bevel_taichi.engine.runner import NEVER

    params, states = rows_for(1)
    paths = {"taichi": "0", "direct": "1"}
    runners = {}
    for name, flag in paths.items():
        os.environ["BEVEL_TAICHI_DIRECT_LAUNCH"] = flag
        runner = make_runner("rk4", 256, 1)
        b = runner.batch(params, states)
        runner.advance(b, 0, 1, 0)
        runners[name] = (runner, b, next(iter(runner._kernels.values())))
    os.environ.pop("BEVEL_TAICHI_DIRECT_LAUNCH")
    per = {(name, m): [] for name in paths for m in (0, 1)}
    for k in range(repeats):
        for name in (list(paths) if k % 2 == 0 else list(paths)[::-1]):
            runner, b, kernel = runners[name]
            for m in (0, 1):
                t0 = time.perf_counter()
                for _ in range(launches):
                    runner._launch(kernel, b, 0, m, 0, NEVER, True)
                per[(name, m)].append((time.perf_counter() - t0) / launches)
    med = {f"{name}_{m}": statistics.median(t) for (name, m), t in per.items()}
    print(f"seconds per launch, one lane group of {runners['direct'][0].lanes}, median of {repeats} x {launches} "
          f"(load {os.getloadavg()[0]:.2f})")
    for m in (0, 1):
        taichi, direct = med[f"taichi_{m}"] * 1e3, med[f"direct_{m}"] * 1e3
        print(f"  {m} period{'s' if m != 1 else ''}: Taichi's call {taichi:.3f} ms, direct {direct:.3f} ms, "
              f"saved {taichi - direct:.3f} ms")
    return med


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trajectories", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--periods", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--lanes", type=int, nargs="+", default=[engine.LANES["cpu"]])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true", help="a smoke run: 200 trajectories, 2 repeats")
    ap.add_argument("--parameters", nargs="*", choices=list(MODES), default=None,
                    help="compare how fixed parameters reach the kernels (default: all four modes)")
    ap.add_argument("--launch", action="store_true", help="time one launch through Taichi's call and directly")
    ap.add_argument("--study", help="with --parameters: time this study's whole sweep instead")
    ap.add_argument("--cases", nargs="+", choices=list(PARAMETER_CASES), default=None,
                    help="with --parameters: the kernels to time (default: all; --quick: rk4-tangent rk45-rec)")
    args = ap.parse_args(argv)
    if args.quick:
        args.trajectories, args.repeats, args.periods = [200], 2, 2
    if args.cases is None:
        args.cases = QUICK_CASES if args.quick else list(PARAMETER_CASES)
    bt.init("cpu", threads=args.threads)
    if args.launch:
        os.environ["BEVEL_TAICHI_LANES"] = str(args.lanes[0])
        out = compare_launches(args.repeats, 40 if args.quick else 400)
        if args.json:
            Path(args.json).write_text(json.dumps(out, indent=2))
        return 0
    if args.parameters is not None:
        modes = args.parameters or ["all", "shared", "zeros", "generic"]
        if args.study:
            out = compare_study(args.study, args.repeats, modes)
            if args.json:
                Path(args.json).write_text(json.dumps(out, indent=2))
            return 0
        rows = compare_parameters(max(args.trajectories), args.repeats, modes, args.cases)
        if args.json:
            Path(args.json).write_text(json.dumps({"threads": args.threads, "parameters": rows}, indent=2))
        return 0
    rows = []
    for lanes in args.lanes:
        os.environ["BEVEL_TAICHI_LANES"] = str(lanes)
        for n in args.trajectories:
            for recording, tangent in ((False, False), (True, False), (True, True)):
                rows.append(time_case("rk4", n, args.periods, args.repeats,
                                      recording=recording, tangent=tangent))
    os.environ.pop("BEVEL_TAICHI_LANES")
    n = min(args.trajectories)
    for tangent in (False, True):
        rows.append(time_case("rk45", n, max(2, args.periods // 4), args.repeats,
                              recording=True, tangent=tangent))
    print(f"threads={args.threads}")
    print(f"{'method':6} {'lanes':>5} {'traj':>7} {'rec':>4} {'tan':>4} {'median s':>9} "
          f"{'M steps/s':>10} {'steps/T':>8} {'compile s':>9} {'cpu s':>7}")
    for r in rows:
        print(f"{r['method']:6} {r['lanes']:>5} {r['trajectories']:>7} {str(r['recording'])[0]:>4} "
              f"{str(r['tangent'])[0]:>4} {r['median_s']:>9.3f} {r['steps_per_s'] / 1e6:>10.2f} "
              f"{r['steps_per_period']:>8.0f} {r['compile_s']:>9.2f} {r['cpu_s']:>7.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"threads": args.threads, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
