"""Measurements behind the kernel suggestions of benchmarks/NOTES.md ("Peer
comparison"): what the shipped fixed-step kernel compiles to, and what two
small changes would buy. Nothing in bevel_taichi/ is edited; the variants
are built in this process (or a subprocess) by swapping a building block
before the kernel is compiled.

    python benchmarks/taichi_experiments.py [--n 4000] [--repeats 5] [--json OUT]

* ``gap``: the gap function f(x; b) = x - min(max(x, -b), b) as shipped
  (``ti.min``/``ti.max``, which LLVM lowers to minnum/maxnum: IEEE NaN
  semantics, a compare-unordered + blend per call on x86) against the same
  clamp written with two ``ti.select`` (x - select(x < -b, -b, select(x > b,
  b, x)): compare + blend, NaN still propagates),
  lanes 1 and 4; both kernels in one process, interleaved, median of the
  per-round ratios. The Poincaré samples of both must agree (rounding).
* ``fast_math``: the shipped kernel under ti.init(fast_math=True) (the
  default) and fast_math=False, alternating subprocesses.
* ``threads``: how Taichi (1.7, CPU) splits the trajectory loop. With
  dynamic bounds (state.shape[0] // lanes) its make_cpu_multithreading_loop
  pass cuts the range into one static chunk per thread of at least 512
  iterations (chunk = max(ceil(n / threads), 512), visible in the kernel's
  LLVM IR as ``max_i32(..., 512)``): a launch of <= 512 trajectories runs on
  one thread, and a thread whose core is shared with another process holds
  up the whole launch (no work stealing). Alternating subprocesses: the
  shipped ti.init against ti.init(make_cpu_multithreading_loop=False,
  cpu_block_dim_adaptive=False, default_cpu_block_dim=1) (one trajectory
  group per task, tasks taken dynamically), offline cache off in both; the
  "cores" figure (CPU time / wall) shows the threads actually used.
* ``combined``: the three changes together (select gap, fast_math off,
  dynamic tasks) against the shipped kernel, alternating subprocesses.
* ``asm``: instruction mix of the compiled lanes-1 and lanes-4 kernels
  (ti.init(print_kernel_asm=True) in a subprocess): packed (ymm/zmm) against
  scalar double arithmetic, unordered compares, stack traffic.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

CHECK = (0.3, 0.55, 1.8, 2.0)


def _select_gap(x, b):
    """x - clamp(x, -b, b) with the clamp as two selects: a NaN x fails both
    compares, the clamp returns x and x - x is NaN, so NaN propagates as in
    the shipped form."""
    import taichi as ti

    return x - ti.select(x < -b, -b, ti.select(x > b, b, x))


def gap_experiment(n: int, repeats: int, lanes=(1, 4)) -> dict:
    import bevel_taichi as bt
    from bevel_taichi.kernels import rhs, sweep

    from peers import taichi_engine
    from peers.common import Problem

    bt.init("cpu")
    p = Problem.sweep(n, 6, 1)
    chk = Problem.at(CHECK, 56, 8)
    shipped = {L: taichi_engine.Contender(L) for L in lanes}
    for c in shipped.values():
        c.compile(p)
        c.compile(chk)
    original = rhs.gap
    rhs.gap = _select_gap
    sweep.fixed_step_kernel.cache_clear()
    try:
        variant = {L: taichi_engine.Contender(L) for L in lanes}
        for c in variant.values():
            c.compile(p)
            c.compile(chk)
    finally:
        rhs.gap = original
        sweep.fixed_step_kernel.cache_clear()
    out = {}
    for L in lanes:
        diff = float(np.max(np.abs(shipped[L].run(chk).poincare - variant[L].run(chk).poincare)))
        rows = []
        for r in range(repeats):
            pair = [("shipped", shipped[L]), ("select", variant[L])]
            if r % 2:
                pair.reverse()
            t = {}
            for name, c in pair:
                t0 = time.perf_counter()
                c.run(p)
                t[name] = time.perf_counter() - t0
            rows.append({**t, "loadavg": os.getloadavg()[0]})
        out[f"lanes{L}"] = {
            "max_abs_diff_poincare": diff,
            "shipped_steps_per_s": p.rk_steps / statistics.median(x["shipped"] for x in rows),
            "select_steps_per_s": p.rk_steps / statistics.median(x["select"] for x in rows),
            "speedup": statistics.median(x["shipped"] / x["select"] for x in rows),
            "runs": rows}
    return {"n": n, "transient": 6, "record": 1, **out}


def _fast_math_worker(fast: bool, n: int, repeats: int) -> dict:
    import taichi as ti

    from bevel_taichi import engine

    from peers import taichi_engine
    from peers.common import Problem

    ti.init(arch=ti.cpu, default_fp=ti.f64, default_ip=ti.i32, fast_math=fast)
    engine._state["arch"] = "cpu"       # engine.init would re-initialise with its defaults
    p = Problem.sweep(n, 6, 1)
    c = taichi_engine.Contender(1)
    c.compile(p)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        c.run(p)
        ts.append(time.perf_counter() - t0)
    x = c.run(Problem.at(CHECK, 56, 8)).poincare
    return {"fast_math": fast, "steps_per_s": p.rk_steps / statistics.median(ts), "seconds": ts,
            "poincare": x.tolist(), "loadavg": os.getloadavg()[0]}


BLOCK_CASES = ((1, 100), (1, 500), (1, 1000), (1, 10_000), (4, 10_000))
DYNAMIC_TASKS = {"make_cpu_multithreading_loop": False, "cpu_block_dim_adaptive": False,
                 "default_cpu_block_dim": 1}


def _threads_worker(shipped: bool, repeats: int) -> dict:
    import taichi as ti

    from bevel_taichi import engine
    from bench_peers import timed

    from peers import taichi_engine
    from peers.common import Problem

    ti.init(arch=ti.cpu, default_fp=ti.f64, default_ip=ti.i32, offline_cache=False,
            **({} if shipped else DYNAMIC_TASKS))
    engine._state["arch"] = "cpu"
    out = []
    for lanes, n in BLOCK_CASES:
        p = Problem.sweep(n, 6, 1)
        c = taichi_engine.Contender(lanes)
        c.compile(p)
        runs = [timed(c.run, p) for _ in range(repeats)]
        out.append({"lanes": lanes, "n": n, "shipped": shipped,
                    "steps_per_s": p.rk_steps / statistics.median(r[1] for r in runs),
                    "cores": statistics.median(r[2] for r in runs),
                    "loadavg": [r[3] for r in runs]})
    x = taichi_engine.Contender(1).run(Problem.at(CHECK, 56, 8)).poincare
    return {"shipped": shipped, "cases": out, "poincare": x.tolist()}


COMBINED_CASES = ((1, 1000), (1, 10_000), (4, 10_000))


def _combined_worker(shipped: bool, repeats: int) -> dict:
    """The shipped kernel and ti.init, or all three changes together: select
    gap, fast_math off, dynamic tasks."""
    import taichi as ti

    from bevel_taichi import engine
    from bevel_taichi.kernels import rhs
    from bench_peers import timed

    from peers import taichi_engine
    from peers.common import Problem

    extra = {} if shipped else dict(DYNAMIC_TASKS, fast_math=False)
    ti.init(arch=ti.cpu, default_fp=ti.f64, default_ip=ti.i32, offline_cache=False, **extra)
    engine._state["arch"] = "cpu"
    if not shipped:
        rhs.gap = _select_gap
    out = []
    for lanes, n in COMBINED_CASES:
        p = Problem.sweep(n, 6, 1)
        c = taichi_engine.Contender(lanes)
        c.compile(p)
        runs = [timed(c.run, p) for _ in range(repeats)]
        out.append({"lanes": lanes, "n": n, "steps_per_s": p.rk_steps / statistics.median(r[1] for r in runs),
                    "cores": statistics.median(r[2] for r in runs), "loadavg": [r[3] for r in runs]})
    x = taichi_engine.Contender(1).run(Problem.at(CHECK, 56, 8)).poincare
    return {"shipped": shipped, "cases": out, "poincare": x.tolist()}


def _asm_worker(lanes: int, folder: str) -> dict:
    import taichi as ti

    from bevel_taichi import engine

    from peers import taichi_engine
    from peers.common import Problem

    os.chdir(folder)
    ti.init(arch=ti.cpu, default_fp=ti.f64, default_ip=ti.i32, offline_cache=False,
            print_kernel_asm=True)
    engine._state["arch"] = "cpu"
    taichi_engine.Contender(lanes).run(Problem.at(CHECK, 1, 1))
    files = sorted(Path(folder).glob("*asm*.s"))
    return asm_mix("\n".join(f.read_text() for f in files))


def asm_mix(asm: str) -> dict:
    ops = collections.Counter(m.group(1) for m in re.finditer(r"^\s+(v[a-z0-9]+)", asm, re.M))
    arith = re.compile(r"^v(f?n?m?(add|sub|mul|div|max|min)\d*)(sd|pd)$")
    scalar = sum(v for k, v in ops.items() if arith.match(k) and k.endswith("sd"))
    packed_lines = [ln for ln in asm.splitlines()
                    if re.match(r"^\s+v\S*pd\s", ln) and re.search(r"%[yz]mm", ln)
                    and arith.match(ln.split()[0])]
    return {"scalar_double_arith": scalar, "packed_ymm_zmm_double_arith": len(packed_lines),
            "vcmpunordsd": ops.get("vcmpunordsd", 0) + ops.get("vcmpunordpd", 0),
            "stack_moves": len(re.findall(r"^\s+vmov\S+\s+[^\n]*\(%rsp\)", asm, re.M)),
            "instructions": len(re.findall(r"^\s+[a-z]", asm, re.M))}


def _sub(args: list[str], timeout: float = 900) -> dict:
    env = dict(os.environ, PYTHONPATH=str(HERE.parent))
    r = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", *args],
                       capture_output=True, text=True, env=env, timeout=timeout)
    if r.returncode:
        raise RuntimeError(r.stderr[-3000:])
    return json.loads([ln for ln in r.stdout.splitlines() if ln.startswith("@@JSON ")][-1][7:])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--alternations", type=int, default=3)
    ap.add_argument("--json", default=str(HERE / "results" / "taichi_experiments.json"))
    ap.add_argument("--worker", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        kind = args.worker[0]
        if kind == "combined":
            out = _combined_worker(args.worker[1] == "1", int(args.worker[2]))
        elif kind == "threads":
            out = _threads_worker(args.worker[1] == "1", int(args.worker[2]))
        elif kind == "fast_math":
            out = _fast_math_worker(args.worker[1] == "1", int(args.worker[2]), int(args.worker[3]))
        else:
            out = _asm_worker(int(args.worker[1]), args.worker[2])
        print("@@JSON " + json.dumps(out))
        return 0
    report = {"loadavg_start": os.getloadavg()[0]}
    asm = {}
    for L in (1, 4):
        with tempfile.TemporaryDirectory() as tmp:
            asm[f"lanes{L}"] = _sub(["asm", str(L), tmp])
        print(f"asm lanes {L}: {asm[f'lanes{L}']}", flush=True)
    report["asm"] = asm
    fm = []
    for _ in range(args.alternations):
        for fast in (1, 0):
            fm.append(_sub(["fast_math", str(fast), str(args.n), str(args.repeats)]))
    on = [x["steps_per_s"] for x in fm if x["fast_math"]]
    off = [x["steps_per_s"] for x in fm if not x["fast_math"]]
    diff = max(float(np.max(np.abs(np.array(a["poincare"]) - np.array(fm[0]["poincare"])))) for a in fm)
    report["fast_math"] = {"runs": fm, "on_steps_per_s": statistics.median(on),
                           "off_steps_per_s": statistics.median(off),
                           "off_over_on": statistics.median(off) / statistics.median(on),
                           "max_abs_diff_poincare": diff}
    print(f"fast_math on {statistics.median(on) / 1e6:.2f}, off {statistics.median(off) / 1e6:.2f} "
          f"M steps/s (off/on {report['fast_math']['off_over_on']:.2f}; max|dx_n| {diff:.1e})", flush=True)
    bd = []
    for _ in range(args.alternations):
        for shipped in (1, 0):
            bd.append(_sub(["threads", str(shipped), str(args.repeats)]))
    table = []
    for i, (lanes, n) in enumerate(BLOCK_CASES):
        on = [x["cases"][i] for x in bd if x["shipped"]]
        off = [x["cases"][i] for x in bd if not x["shipped"]]
        row = {"lanes": lanes, "n": n,
               "shipped_steps_per_s": statistics.median(c["steps_per_s"] for c in on),
               "dynamic_steps_per_s": statistics.median(c["steps_per_s"] for c in off),
               "shipped_cores": statistics.median(c["cores"] for c in on),
               "dynamic_cores": statistics.median(c["cores"] for c in off)}
        row["speedup"] = row["dynamic_steps_per_s"] / row["shipped_steps_per_s"]
        table.append(row)
        print(f"threads lanes {lanes} n {n:>6}: shipped {row['shipped_steps_per_s'] / 1e6:6.2f} M/s "
              f"({row['shipped_cores']:.2f} cores), dynamic tasks {row['dynamic_steps_per_s'] / 1e6:6.2f} M/s "
              f"({row['dynamic_cores']:.2f} cores), x{row['speedup']:.2f}", flush=True)
    dx = max(float(np.max(np.abs(np.array(x["poincare"]) - np.array(bd[0]["poincare"])))) for x in bd)
    print(f"threads: max|dx_n| between the configurations at the check points {dx:.1e}", flush=True)
    report["threads"] = {"dynamic_config": DYNAMIC_TASKS, "runs": bd, "table": table,
                         "max_abs_diff_poincare": dx,
                         "note": "dynamic_* = ti.init with DYNAMIC_TASKS"}
    report["gap"] = gap_experiment(args.n, args.repeats)
    for L in (1, 4):
        g = report["gap"][f"lanes{L}"]
        print(f"gap lanes {L}: shipped {g['shipped_steps_per_s'] / 1e6:.2f}, select "
              f"{g['select_steps_per_s'] / 1e6:.2f} M steps/s, speedup {g['speedup']:.2f}x "
              f"(max|dx_n| {g['max_abs_diff_poincare']:.1e})", flush=True)
    cb = []
    for _ in range(args.alternations):
        for shipped in (1, 0):
            cb.append(_sub(["combined", str(shipped), str(args.repeats)]))
    rows = []
    for i, (lanes, n) in enumerate(COMBINED_CASES):
        on = [x["cases"][i] for x in cb if x["shipped"]]
        off = [x["cases"][i] for x in cb if not x["shipped"]]
        row = {"lanes": lanes, "n": n,
               "shipped_steps_per_s": statistics.median(c["steps_per_s"] for c in on),
               "changed_steps_per_s": statistics.median(c["steps_per_s"] for c in off),
               "shipped_cores": statistics.median(c["cores"] for c in on),
               "changed_cores": statistics.median(c["cores"] for c in off)}
        row["speedup"] = row["changed_steps_per_s"] / row["shipped_steps_per_s"]
        rows.append(row)
        print(f"combined lanes {lanes} n {n:>6}: shipped {row['shipped_steps_per_s'] / 1e6:6.2f} M/s "
              f"({row['shipped_cores']:.2f} cores), select gap + fast_math off + dynamic tasks "
              f"{row['changed_steps_per_s'] / 1e6:6.2f} M/s ({row['changed_cores']:.2f} cores), "
              f"x{row['speedup']:.2f}", flush=True)
    dx = max(float(np.max(np.abs(np.array(x["poincare"]) - np.array(cb[0]["poincare"])))) for x in cb)
    report["combined"] = {"runs": cb, "table": rows, "max_abs_diff_poincare": dx}
    print(f"combined: max|dx_n| at the check points {dx:.1e}", flush=True)
    report["loadavg_end"] = os.getloadavg()[0]
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
