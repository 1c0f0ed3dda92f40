"""The Taichi sweep kernel against its peers: the same model, grid, method and
windows in numba (prange scalar, two forcing variants; SIMD lanes), numpy,
scipy solve_ivp and JAX; plus compile time, memory, scaling, Lyapunov and
rk45 cost, and the fraction of the float64 ceiling.

    python benchmarks/bench_peers.py [--quick | --smoke] [--no-jax] [--skip-cold] [--json OUT.json]

Default: the full comparison (results in benchmarks/results/peers.json);
``--quick`` a shorter one (2000 trajectories, 3 rounds, no lanes 4 /
fastmath / 1e5 extras; results in benchmarks/results/peers_quick.json); ``--smoke`` a few seconds of every
step on 64 trajectories, without numba and jax (the test that the benchmark
runs; its figures mean nothing). Needs numba (``pip install -e
.[bench]``); jax is optional (skipped with a note when it cannot be imported).

Method (benchmarks/README.md has the current figures, benchmarks/NOTES.md
the records):

* Agreement first: every contender integrates the check points (omega in
  0.3, 0.55, 1.8, 2.0 of the default model: period-1 orbits) over
  ``--check-transient`` + ``--check-record`` periods and its Poincaré
  samples are compared with the Taichi kernel's (fixed-step RK4 with the
  same table: max |dx_n| <= 1e-9; scipy's adaptive RK45/DOP853 against the
  project's rk45 kernel at rtol 1e-11: <= 1e-6; scipy's fixed-step RK45
  against the project's fixed-step kernel run with the same tableau:
  <= 1e-9). A contender that disagrees is not timed.
* Throughput: the omega sweep 0.1..2.5 (``--n`` trajectories, static
  equilibrium, RK4, 256 steps per period, ``--transient`` + ``--record``
  periods with the observers on in the recorded ones), ``--repeats`` rounds;
  every round times every contender once, in a rotated order, and the
  Taichi/peer ratio is taken inside each round (median over rounds). scipy is
  timed on one grid point per round (rotating over ``--scipy-points``
  points) and scaled by n. Every measurement records os.getloadavg() and
  the process CPU time (cores actually used).
* Flops: benchmarks/flops.py counts one RK4 step; the ceiling is a float64
  matrix product (2 n^3 / t, best of 3), measured at the start and the end.
* Subprocesses for what needs a fresh process: Taichi cold compile
  (TI_OFFLINE_CACHE=0), peak RSS per grid size, and 1 vs 2 threads.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

from bevel_taichi.engine import LANES  # noqa: E402
from bevel_taichi.layout import IMPACT_FIELDS as IMPACT_COLUMNS  # noqa: E402
from bevel_taichi.layout import STATS_FIELDS as LAYOUT_STATS  # noqa: E402

#: the shipped lanes on the CPU: the row every peer is paired with
SHIPPED = LANES["cpu"]
SHIPPED_KEY = f"taichi_l{SHIPPED}"
#: the shipped kernel as a run uses it: the peers' work plus the impact
#: statistics (layout.IMPACT_FIELDS), paired with SHIPPED_KEY like a peer, so
#: its ratio is what those columns cost
IMPACTS_KEY = f"taichi_l{SHIPPED}_impacts"
#: IMPACTS_KEY with the fixed parameters compiled in as numbers instead of
#: run-time values, paired with SHIPPED_KEY like a peer: against IMPACTS_KEY
#: it is the price of a kernel that an edited value does not recompile
CONSTANTS_KEY = f"taichi_l{SHIPPED}_constants"
CHECK_OMEGAS = (0.3, 0.55, 1.8, 2.0)
TOL_FIXED = 1e-9      # fixed-step RK4 / DOPRI5, same table: rounding only
TOL_ADAPTIVE = 1e-6   # adaptive at rtol 1e-9 vs the project's rk45 at rtol 1e-11
#: The performance targets: ratios to peers, fraction of the ceiling, Lyapunov run
#: over plain run, and an rk45 attempted step over an RK4 step relative to
#: the ratio of their per-trajectory flops ("rk45 costs what its step count
#: says, no more"; flops.py: the fixed-step kernel does its forcing once per
#: lane group, the adaptive one per trajectory). The 5 % allowance is the
#: noise of a median between runs on this machine (NOTES, sections 11 and 17).
TARGETS = {"numba_scalar_trig": 3.0, "numba_simd": 1.5, "ceiling_fraction": 0.25,
           "lyapunov": 2.0, "rk45_per_step_over_flops": 1.05}
#: (rk4 run, rk45 run) pairs for the rk45 figure: ~0.1 s each, and single
#: pairs spread by 10-25 % on this machine
RK45_PAIRS = 15
#: a multi-threaded run that got fewer cores than this shared the machine
CONTENDED_CORES = 1.5
#: contenders that use one core by design (numpy ufuncs, scipy)
SINGLE_THREADED = {"numpy", "scipy_RK45", "scipy_DOP853", "scipy_RK45-fixed"}


def load() -> float:
    return os.getloadavg()[0]


def cpu_seconds() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(fn, *args):
    """(result, wall seconds, CPU seconds / wall = cores used, load average)."""
    c0, t0 = cpu_seconds(), time.perf_counter()
    out = fn(*args)
    wall = time.perf_counter() - t0
    return out, wall, (cpu_seconds() - c0) / wall, load()


def machine() -> dict:
    info = {"python": platform.python_version(), "cpu_count": os.cpu_count()}
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in lscpu.splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("Model name", "CPU(s)", "Core(s) per socket", "Thread(s) per core",
                               "L2 cache", "L3 cache", "Hypervisor vendor"):
                info[key.strip()] = value.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    try:
        flags = set(Path("/proc/cpuinfo").read_text().split())
        info["avx512"] = sorted(f for f in flags if f.startswith("avx512"))
    except OSError:
        info["avx512"] = []
    import numpy
    import taichi
    info["versions"] = {"numpy": numpy.__version__, "taichi": taichi.__version__}
    for mod in ("numba", "scipy", "jax"):
        try:
            info["versions"][mod] = __import__(mod).__version__
        except Exception:  # noqa: BLE001 - optional
            info["versions"][mod] = None
    return info


# --------------------------------------------------------------------------- subprocess workers

def _worker(argv: list[str]) -> dict:
    """Runs in a fresh process (Taichi initialises once per process)."""
    import bevel_taichi as bt
    from bevel_taichi import engine

    from peers import taichi_engine
    from peers.common import Problem

    kind = argv[0]
    if kind == "compile":   # cold compile: run with TI_OFFLINE_CACHE=0
        bt.init("cpu")
        p = Problem.at(CHECK_OMEGAS[:2], 1, 1)
        out = {}
        for lanes in map(int, argv[1].split(",")):
            c = taichi_engine.Contender(lanes)
            out[f"rk4_lanes{lanes}"] = c.compile(p)
            if lanes == SHIPPED:
                out[f"rk4_lanes{lanes}_tangent"] = c.compile_tangent(p)
        out["rk45"] = taichi_engine.Contender(method="rk45").compile(p)
        return out
    if kind == "memory":    # RSS of the Runner path at n trajectories
        n, periods = int(argv[1]), int(argv[2])
        bt.init("cpu")
        rss_init = _rss()["VmRSS"]
        base_p = Problem.sweep(n, 0, 64)
        runner = taichi_engine.Contender(SHIPPED).runner(base_p)
        tiny = base_p.subset(slice(0, 2))
        b = runner.batch(tiny.params, tiny.states)
        runner.advance(b, 0, 1, 0)         # compile (or load from the offline cache)
        del b
        after_compile = _rss()
        reset = _reset_peak()
        # integrate_rows' body (batch, window, finish_batch) with the window cut to
        # ``periods`` periods: the arrays have the record_periods=64 size
        t0 = time.perf_counter()
        b = runner.batch(base_p.params, base_p.states)
        runner.advance(b, 0, periods, 0)
        out = engine.finish_batch(b, n, 64, False)
        wall = time.perf_counter() - t0
        run = _rss()
        arrays = sum(getattr(b, f).nbytes for f in ("state", "params", "poincare", "stats", "status",
                                                    "fail_time", "tangent", "lyap", "step", "steps"))
        del out
        return {"n": n, "periods": periods, "record_periods": 64,
                "rss_after_init_bytes": rss_init,
                "peak_through_compile_bytes": after_compile["VmHWM"],
                "rss_after_compile_bytes": after_compile["VmRSS"],
                "peak_reset": reset,
                "run_peak_bytes": run["VmHWM"] if reset else None,
                "run_increment_bytes": (run["VmHWM"] - after_compile["VmRSS"]) if reset else None,
                "batch_array_bytes": arrays,
                "inputs_bytes": base_p.params.nbytes + base_p.states.nbytes,
                "seconds": wall, "loadavg": load()}
    if kind == "threads":   # Taichi time at 1 or 2 threads
        threads, n, transient, record, repeats = map(int, argv[1:6])
        bt.init("cpu", threads=threads)
        p = Problem.sweep(n, transient, record)
        c = taichi_engine.Contender(SHIPPED)
        c.compile(p)
        rows = []
        for _ in range(repeats):
            _, wall, cores, la = timed(c.run, p)
            rows.append({"seconds": wall, "cores": cores, "loadavg": la,
                         "steps_per_s": p.rk_steps / wall})
        return {"threads": threads, "n": n, "rows": rows,
                "median_steps_per_s": statistics.median(r["steps_per_s"] for r in rows)}
    raise SystemExit(f"unknown worker {kind}")


def _rss() -> dict:
    """VmRSS (current) and VmHWM (peak) of this process, bytes."""
    out = {}
    for line in Path("/proc/self/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            out[key] = int(value.split()[0]) * 1024
    return out


def _reset_peak() -> bool:
    """Reset VmHWM to the current RSS (Linux >= 4.0: write 5 to clear_refs)."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def subprocess_worker(args: list[str], env: dict | None = None, timeout: float = 600) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", *map(str, args)]
    e = dict(os.environ, **(env or {}))
    e["PYTHONPATH"] = os.pathsep.join([str(ROOT), e.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=e, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError(f"worker {args} failed:\n{r.stderr[-3000:]}")
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("@@JSON ")][-1]
    out = json.loads(line[len("@@JSON "):])
    out["process_seconds"] = time.perf_counter() - t0
    return out


# --------------------------------------------------------------------------- contenders

def make_contenders(args) -> dict:
    """key -> (contender, reason it is skipped or "")."""
    from peers import jax_scan, numba_scalar, numba_simd, numpy_vec, scipy_ivp, taichi_engine

    out = {}
    for lanes in args.lanes:
        out[f"taichi_l{lanes}"] = (taichi_engine.Contender(lanes, impacts=False), "")
    out[IMPACTS_KEY] = (taichi_engine.Contender(SHIPPED), "")
    out[CONSTANTS_KEY] = (taichi_engine.Contender(SHIPPED, constants=True), "")
    why = "skipped (--smoke)" if args.smoke else numba_scalar.available()
    out["numba_scalar_trig"] = (None if why else numba_scalar.Contender(True), why)
    out["numba_scalar_table"] = (None if why else numba_scalar.Contender(False), why)
    out["numba_simd"] = (None if why else numba_simd.Contender(numba_simd.BLOCK), why)
    if not args.quick:
        out["numba_simd_fastmath"] = (None if why else numba_simd.Contender(numba_simd.BLOCK, True), why)
    out["numpy"] = (numpy_vec.Contender(), "")
    why = "skipped (--no-jax)" if args.no_jax else jax_scan.available()
    out["jax"] = (None if why else jax_scan.Contender(), why)
    why = scipy_ivp.available()
    for m in scipy_ivp.METHODS:
        out["scipy_" + m] = (None if why else scipy_ivp.Contender(m), why)
    return out


def agreement(contenders: dict, args, report: dict) -> dict:
    """Max |dx_n| of every contender against its reference at the check points."""
    from peers import taichi_engine
    from peers.common import N_STATS, Problem

    p = Problem.at(CHECK_OMEGAS, args.check_transient, args.check_record)
    refs = {"rk4": contenders[SHIPPED_KEY][0].run(p)}
    refs["rk45_tight"] = taichi_engine.reference_rk45(p)
    refs["dopri5_fixed"] = taichi_engine.fixed_dopri5(p)
    out = {}
    for key, (c, _why) in contenders.items():
        if c is None:
            continue
        if key.startswith("scipy_"):
            ref, tol = (("dopri5_fixed", TOL_FIXED) if key.endswith("fixed")
                        else ("rk45_tight", TOL_ADAPTIVE))
        else:
            ref, tol = "rk4", TOL_FIXED
        if key == "jax":
            c.compile(p)
        o, wall, _, _ = timed(c.run, p)
        d = float(np.max(np.abs(o.poincare - refs[ref].poincare)))
        d_stats = (float(np.max(np.abs(o.stats[:, :N_STATS] - refs[ref].stats[:, :N_STATS])))
                   if o.stats is not None and ref == "rk4" else None)
        d_rk4 = float(np.max(np.abs(o.poincare - refs["rk4"].poincare)))
        ok = bool(np.isfinite(d) and d <= tol)
        out[key] = {"reference": ref, "tolerance": tol, "max_abs_diff_poincare": d,
                    "max_abs_diff_stats": d_stats, "max_abs_diff_vs_taichi_rk4": d_rk4,
                    "ok": ok, "seconds": wall}
        print(f"  check {key:22s} vs {ref:12s} max|dx_n| {d:9.2e} (tol {tol:.0e}) "
              f"{'ok' if ok else 'DISAGREES: not timed'}", flush=True)
    # the integrators against each other (information: RK4's error at 256 steps/period)
    out["_taichi_rk4_vs_rk45_tight"] = float(np.max(np.abs(refs["rk4"].poincare - refs["rk45_tight"].poincare)))
    out["_check_points"] = {"omega": list(CHECK_OMEGAS), "transient": p.transient, "record": p.record}
    report["agreement"] = out
    return out


def compile_times(contenders: dict, args, report: dict) -> None:
    from peers.common import Problem

    out = {}
    p = Problem.sweep(args.n, args.transient, args.record)
    for key, (c, _) in contenders.items():
        if c is None or key.startswith("scipy_") or key == "numpy":
            continue
        if key == "jax":
            secs = c.compile(p)             # XLA compiles per shape: the throughput grid's
        else:
            secs = c.compile(p)
            if not key.startswith("taichi"):   # numba: first call = compile + a tiny run
                t_second = c.compile(p)
                secs -= t_second
        out[key] = secs
        print(f"  compile {key:22s} {secs:7.2f} s", flush=True)
        if hasattr(c, "asm_check"):       # numba SIMD: did LLVM vectorise the lane loops?
            report.setdefault("numba_simd_asm", {})[key] = c.asm_check()
            print(f"  {key} packed double add/sub/mul/min/max in its assembly: "
                  f"{report['numba_simd_asm'][key]}", flush=True)
    report["compile_s_in_process"] = out
    if not args.skip_cold:
        lanes = ",".join(map(str, args.lanes))
        cold = subprocess_worker(["compile", lanes], env={"TI_OFFLINE_CACHE": "0"})
        report["taichi_compile_cold_s"] = cold
        print("  taichi cold compile (TI_OFFLINE_CACHE=0): "
              + ", ".join(f"{k} {v:.2f} s" for k, v in cold.items() if k != "process_seconds"),
              flush=True)


def _measure(key, c, p, sub_point):
    """One timed run of contender ``c`` on ``p`` (scipy: on one grid point)."""
    if key.startswith("scipy_"):
        q = p.subset(slice(sub_point, sub_point + 1))
        o, wall, cores, la = timed(c.run, q)
        return {"seconds_per_point": wall, "omega": float(q.omega[0]), "rk_steps": o.rk_steps,
                "nfev": o.extra["nfev"], "grid_seconds": wall * p.n,
                "own_steps_per_s": o.rk_steps / wall,
                "steps_per_s": q.rk_steps / wall,        # RK4-equivalent: n periods 256 / time
                "cpu_s_per_step": wall * cores / q.rk_steps, "cores": cores, "loadavg": la}
    o, wall, cores, la = timed(c.run, p)
    row = {"seconds": wall, "steps_per_s": p.rk_steps / wall, "own_steps_per_s": p.rk_steps / wall,
           "cpu_s_per_step": wall * cores / p.rk_steps, "cores": cores, "loadavg": la}
    if key.startswith("taichi"):
        row["kernel_seconds"] = c.last_kernel_seconds
    return row


def throughput(contenders: dict, ok: dict, args, report: dict, ceiling_samples: list) -> dict:
    """Pairs: in every round each peer is timed right next to a fresh Taichi
    (shipped lanes) run, Taichi first in even rounds and second in odd ones, in a
    rotated peer order; the ratio of each pair is one sample."""
    from peers.common import Problem

    p = Problem.sweep(args.n, args.transient, args.record)
    sub = np.linspace(0, args.n - 1, args.scipy_points).round().astype(int)
    keys = [k for k, (c, _) in contenders.items() if c is not None and ok.get(k, {}).get("ok")]
    base_key = SHIPPED_KEY
    taichi = contenders[base_key][0]
    peers = [k for k in keys if k != base_key]
    rows = {k: [] for k in keys}
    pairs = {k: [] for k in peers}
    for r in range(args.repeats):
        order = peers[r % len(peers):] + peers[: r % len(peers)]
        for key in order:
            c = contenders[key][0]
            point = int(sub[r % len(sub)])
            if r % 2 == 0:
                t = _measure(base_key, taichi, p, point)
                m = _measure(key, c, p, point)
            else:
                m = _measure(key, c, p, point)
                t = _measure(base_key, taichi, p, point)
            rows[base_key].append(t)
            rows[key].append(m)
            multi = [t["cores"]] + ([] if key in SINGLE_THREADED else [m["cores"]])
            pairs[key].append({"taichi": t["steps_per_s"] / m["steps_per_s"],
                               "taichi_cpu": m["cpu_s_per_step"] / t["cpu_s_per_step"],
                               "contended": min(multi) < CONTENDED_CORES,
                               "cores": [t["cores"], m["cores"]],
                               "loadavg": [t["loadavg"], m["loadavg"]]})
        ceiling_samples.append(args.ceiling_fn())
        print(f"  round {r + 1}/{args.repeats} done (loadavg {load():.2f}; dgemm "
              f"{ceiling_samples[-1]['gflops_best']:.1f} GFLOP/s)", flush=True)
    out = {"n": p.n, "transient": p.transient, "record": p.record,
           "steps_per_period": p.steps_per_period, "rk_steps_per_run": p.rk_steps,
           "repeats": args.repeats, "contended_below_cores": CONTENDED_CORES, "contenders": {}}
    for key in keys:
        rs = rows[key]
        rate = statistics.median(x["steps_per_s"] for x in rs)
        entry = {
            "name": contenders[key][0].name, "runs": rs,
            "median_steps_per_s": rate,           # RK4-equivalent (n x periods x 256 / time)
            "best_steps_per_s": max(x["steps_per_s"] for x in rs),
            "median_own_steps_per_s": statistics.median(x["own_steps_per_s"] for x in rs),
            "own_steps_per_period": (sum(x["rk_steps"] for x in rs) / (len(rs) * p.periods)
                                     if key.startswith("scipy_") else float(p.steps_per_period)),
            "median_cores": statistics.median(x["cores"] for x in rs),
            "loadavg": [x["loadavg"] for x in rs],
        }
        if key == base_key:
            entry.update(taichi_over_peer=1.0, taichi_over_peer_quiet=1.0, taichi_over_peer_cpu=1.0,
                         quiet_pairs=sum(x["cores"] >= CONTENDED_CORES for x in rs))
        else:
            pr = pairs[key]
            quiet = [x["taichi"] for x in pr if not x["contended"]]
            entry.update(
                pairs=pr, taichi_over_peer=statistics.median(x["taichi"] for x in pr),
                taichi_over_peer_quiet=statistics.median(quiet) if len(quiet) >= 3 else None,
                quiet_pairs=len(quiet),
                taichi_over_peer_cpu=statistics.median(x["taichi_cpu"] for x in pr))
        out["contenders"][key] = entry
    report["throughput"] = out
    return out


def taichi_variants(args, report: dict) -> None:
    """Tangent (Lyapunov) and rk45 cost, pair by pair against the plain kernel."""
    from peers import taichi_engine
    from peers.common import Problem

    p = Problem.sweep(args.n, 0, args.variant_periods)
    c = taichi_engine.Contender(SHIPPED)
    runner = c.runner(p)
    cases = {"transient": (False, 10**6), "recording": (False, 0), "tangent_recording": (True, 0)}
    for tangent, _ in cases.values():   # compile both variants first
        runner.advance(runner.batch(p.params[:2], p.states[:2]), 0, 1, 0, tangent=tangent, lyap_from=0)

    def advance(tangent, transient):
        b = runner.batch(p.params, p.states)
        runner.advance(b, 0, p.record, transient, tangent=tangent, lyap_from=0)

    rows = {k: [] for k in cases}
    for _ in range(args.repeats):
        for key, (tangent, transient) in cases.items():
            _, wall, cores, la = timed(advance, tangent, transient)
            rows[key].append({"seconds": wall, "steps_per_s": p.n * p.record * p.steps_per_period / wall,
                              "cores": cores, "loadavg": la})
    med = {k: statistics.median(x["steps_per_s"] for x in v) for k, v in rows.items()}
    ratio = statistics.median(rows["tangent_recording"][i]["seconds"] / rows["recording"][i]["seconds"]
                              for i in range(args.repeats))
    obs = statistics.median(rows["recording"][i]["seconds"] / rows["transient"][i]["seconds"]
                            for i in range(args.repeats))
    # the real Lyapunov run: transient + record windows, tangent for the last align + record
    w = Problem.sweep(args.n, args.transient, args.record)
    c.compile_tangent(w)
    lyap = []
    for _ in range(args.repeats):
        _, t_plain, _, la1 = timed(c.run, w)
        _, t_lyap, _, la2 = timed(c.run_lyapunov, w)
        lyap.append({"plain_s": t_plain, "lyapunov_s": t_lyap, "ratio": t_lyap / t_plain,
                     "loadavg": [la1, la2]})
    report["taichi_tangent"] = {
        "n": p.n, "periods": p.record, "runs": rows, "median_steps_per_s": med,
        "tangent_over_plain_per_step": ratio, "observers_over_transient_per_step": obs,
        "lyapunov_window": {"transient": w.transient, "record": w.record,
                            "tangent_periods": min(w.transient, w.record) + w.record,
                            "runs": lyap,
                            "lyapunov_over_plain": statistics.median(x["ratio"] for x in lyap)}}
    # rk45 (spec default rtol 1e-9, atol 1e-12) against rk4, same grid and window
    q = Problem.sweep(args.rk45_n, 1, 1)
    rk4 = taichi_engine.Contender(SHIPPED)
    rk45 = taichi_engine.Contender(method="rk45")
    rk4.compile(q)
    rk45.compile(q)
    rows45 = []
    for _ in range(max(args.repeats, RK45_PAIRS)):
        o4, t4, _, la1 = timed(rk4.run, q)
        o, t45, _, la2 = timed(rk45.run, q)
        k4, k45 = o4.extra["kernel_s"], o.extra["kernel_s"]   # without the runs' Python work
        rows45.append({"rk4_s": t4, "rk45_s": t45, "rk4_kernel_s": k4, "rk45_kernel_s": k45,
                       "rk45_steps": o.rk_steps,
                       "rk45_steps_per_period": o.rk_steps / (q.n * q.periods),
                       "time_ratio": t45 / t4,
                       "per_step_ratio": (k45 / o.rk_steps) / (k4 / q.rk_steps),
                       "rk45_steps_per_s": o.rk_steps / k45, "rk4_steps_per_s": q.rk_steps / k4,
                       "loadavg": [la1, la2]})
    report["taichi_rk45"] = {
        "n": q.n, "periods": q.periods, "rtol": 1e-9, "atol": 1e-12, "runs": rows45,
        "steps_per_period": statistics.median(x["rk45_steps_per_period"] for x in rows45),
        "time_ratio_rk45_over_rk4": statistics.median(x["time_ratio"] for x in rows45),
        "per_step_ratio_rk45_over_rk4": statistics.median(x["per_step_ratio"] for x in rows45),
        "per_step_ratio_quartiles": statistics.quantiles([x["per_step_ratio"] for x in rows45], n=4),
        "rk45_steps_per_s": statistics.median(x["rk45_steps_per_s"] for x in rows45)}


def scaling(args, report: dict) -> None:
    from peers import taichi_engine
    from peers.common import Problem

    c = taichi_engine.Contender(SHIPPED)
    rows = []
    for n in args.sizes:
        p = Problem.sweep(n, args.scaling_transient, args.scaling_record)
        c.compile(p)
        reps = args.repeats if n <= 10_000 else max(3, args.repeats // 2)
        runs = [timed(c.run, p) for _ in range(reps)]
        walls = [r[1] for r in runs]
        med = statistics.median(walls)
        rows.append({"n": n, "periods": p.periods, "median_s": med, "steps_per_s": p.rk_steps / med,
                     "kernel_s_last": c.last_kernel_seconds,
                     "cores": statistics.median(r[2] for r in runs),
                     "loadavg": [r[3] for r in runs], "seconds": walls})
        print(f"  scaling n={n:>6}: {med:8.4f} s  {p.rk_steps / med / 1e6:7.2f} M steps/s", flush=True)
    report["scaling_n"] = rows
    _write_kernel_cache()
    th = []
    for _ in range(args.thread_alternations):
        for t in (1, 2):
            th.append(subprocess_worker(["threads", t, args.n, args.scaling_transient,
                                         args.scaling_record, args.repeats]))
    by = {t: [x["median_steps_per_s"] for x in th if x["threads"] == t] for t in (1, 2)}
    best = {t: max(r["steps_per_s"] for x in th if x["threads"] == t for r in x["rows"]) for t in (1, 2)}
    report["scaling_threads"] = {"runs": th,
                                 "median_steps_per_s": {t: statistics.median(v) for t, v in by.items()},
                                 "best_steps_per_s": best,
                                 "speedup_2_over_1": statistics.median(by[2]) / statistics.median(by[1]),
                                 "speedup_best": best[2] / best[1]}


def _write_kernel_cache() -> None:
    """Write the kernels compiled so far to Taichi's offline cache (Taichi
    writes it when its runtime is reset), so that the fresh worker processes
    that follow load them instead of compiling them again."""
    import bevel_taichi as bt
    from bevel_taichi.engine import backend

    backend.release()
    bt.init("cpu")


def memory(args, report: dict) -> None:
    rows = []
    for n in args.memory_sizes:
        rows.append(subprocess_worker(["memory", n, args.memory_periods]))
        r = rows[-1]
        print(f"  memory n={n:>6}: peak during the run {r['run_peak_bytes'] / 2**20:7.1f} MiB "
              f"(+{r['run_increment_bytes'] / 2**20:.1f} over the post-compile RSS; batch arrays "
              f"{r['batch_array_bytes'] / 2**20:.1f} MiB); peak through compile "
              f"{r['peak_through_compile_bytes'] / 2**20:.1f} MiB", flush=True)
    report["memory"] = rows


# --------------------------------------------------------------------------- report

def fmt_rate(x):
    return f"{x / 1e6:8.2f}"


def quiet_rate(entry: dict, key: str) -> tuple[float, str]:
    """Median steps/s over the runs that had the machine (multi-threaded:
    >= CONTENDED_CORES cores), if there are >= 3 of them; else over all runs."""
    if key in SINGLE_THREADED:
        return entry["median_steps_per_s"], "all runs"
    quiet = [x["steps_per_s"] for x in entry["runs"] if x["cores"] >= CONTENDED_CORES]
    if len(quiet) >= 3:
        return statistics.median(quiet), f"{len(quiet)} quiet runs"
    return entry["median_steps_per_s"], "all runs (too few quiet ones)"


def headline_ratio(entry: dict) -> tuple[float, str]:
    if entry.get("taichi_over_peer_quiet") is not None:
        return entry["taichi_over_peer_quiet"], f"{entry['quiet_pairs']} quiet pairs"
    return entry["taichi_over_peer"], "all pairs (too few quiet ones)"


def print_report(report: dict) -> None:
    t = report["throughput"]
    fl = report["flops"]["flops_per_rk4_step"]
    ceil = report["ceiling_gflops"]
    print()
    print(f"== Throughput: {t['n']} trajectories, {t['transient']}+{t['record']} periods x "
          f"{t['steps_per_period']} steps (RK4, f64), {t['repeats']} rounds of pairs ==")
    print(f"flops per RK4 step: {fl}; float64 ceiling {ceil:.1f} GFLOP/s "
          f"({report['ceiling_note']})")
    print("M steps/s: median of all runs / best run; taichi/peer: median of the pair ratios over "
          "all pairs, over the quiet pairs (every multi-threaded member had >= "
          f"{CONTENDED_CORES} cores; count in brackets), and of CPU seconds per step; "
          "%ceil from the quiet median")
    hdr = (f"{'contender':40} {'median':>7} {'best':>7} {'t/p all':>7} {'t/p quiet':>11} "
           f"{'t/p cpu':>7} {'cores':>5} {'GFLOP/s':>7} {'%ceil':>5} {'compile':>7} {'max|dx_n|':>9}")
    print(hdr)
    print("-" * len(hdr))
    comp = report.get("compile_s_in_process", {})
    agree = report["agreement"]
    for key, r in t["contenders"].items():
        rate, _ = quiet_rate(r, key)
        gf = fl * rate / 1e9
        cs = comp.get(key)
        q = r.get("taichi_over_peer_quiet")
        qs = f"{q:6.2f} ({r['quiet_pairs']})" if q is not None else f"   n/a ({r['quiet_pairs']})"
        print(f"{r['name'][:40]:40} {r['median_steps_per_s'] / 1e6:7.2f} {r['best_steps_per_s'] / 1e6:7.2f} "
              f"{r['taichi_over_peer']:7.2f} {qs:>11} {r['taichi_over_peer_cpu']:7.2f} "
              f"{r['median_cores']:5.2f} {gf:7.2f} {100 * gf / ceil:5.1f} "
              f"{'' if cs is None else f'{cs:7.2f}':>7} {agree[key]['max_abs_diff_poincare']:9.1e}")
    for key, why in report["skipped"].items():
        print(f"{key:40} skipped: {why}")
    if IMPACTS_KEY in t["contenders"]:
        r = t["contenders"][IMPACTS_KEY]
        ratio, how = headline_ratio(r)
        print(f"taichi rows without '+ impact statistics' compute what the peers compute (x_n, the "
              f"first {len(LAYOUT_STATS) - len(IMPACT_COLUMNS)} window statistics); the shipped kernel "
              f"also counts impacts ({', '.join(IMPACT_COLUMNS)}): {100 * (ratio - 1):+.1f} % "
              f"time ({how}, t/p {ratio:.3f})")
    if CONSTANTS_KEY in t["contenders"] and IMPACTS_KEY in t["contenders"]:
        shipped, _ = headline_ratio(t["contenders"][IMPACTS_KEY])
        folded, how = headline_ratio(t["contenders"][CONSTANTS_KEY])
        print(f"the shipped kernel (fixed parameters as run-time values) against the same kernel with "
              f"them compiled in: {100 * (shipped / folded - 1):+.1f} % time (t/p {shipped:.3f} and "
              f"{folded:.3f}, {how})")
    print("scipy rows: RK4-equivalent rate (n x periods x 256 / projected grid time, one core); "
          "own steps/s: " + ", ".join(
              f"{k[6:]} {r['median_own_steps_per_s'] / 1e3:.1f} k ({r['own_steps_per_period']:.0f}/period)"
              for k, r in t["contenders"].items() if k.startswith("scipy_")))
    print()
    print("== Targets ==")
    for line in report["targets_text"]:
        print("  " + line)
    print()
    cold = report.get("taichi_compile_cold_s")
    if cold:
        print("== Taichi cold compile (no offline cache) == " + ", ".join(
            f"{k} {v:.2f} s" for k, v in cold.items() if k != "process_seconds"))
    print("== Memory (Taichi Runner path, record_periods 64, 8 periods of work) ==")
    for r in report["memory"]:
        print(f"  n={r['n']:>6}: RSS after init {r['rss_after_init_bytes'] / 2**20:6.1f} MiB, peak through "
              f"compile {r['peak_through_compile_bytes'] / 2**20:6.1f} MiB, after compile "
              f"{r['rss_after_compile_bytes'] / 2**20:6.1f} MiB, peak in the run "
              f"{r['run_peak_bytes'] / 2**20:6.1f} MiB (+{r['run_increment_bytes'] / 2**20:6.1f} MiB, "
              f"{r['run_increment_bytes'] / r['n']:.0f} B/trajectory; batch arrays "
              f"{r['batch_array_bytes'] / r['n']:.0f} B/trajectory)")
    print(f"== Scaling with grid size (Taichi lanes {SHIPPED}) ==")
    for r in report["scaling_n"]:
        print(f"  n={r['n']:>6}: {r['median_s']:8.4f} s, {r['steps_per_s'] / 1e6:6.2f} M steps/s, "
              f"{r['median_s'] / (r['n'] * r['periods']) * 1e6:8.2f} us per trajectory-period, "
              f"cores {r['cores']:.2f}")
    th = report["scaling_threads"]
    print(f"== Threads == 1: {th['median_steps_per_s'][1] / 1e6:.2f} M steps/s (best "
          f"{th['best_steps_per_s'][1] / 1e6:.2f}), 2: {th['median_steps_per_s'][2] / 1e6:.2f} "
          f"(best {th['best_steps_per_s'][2] / 1e6:.2f}); speedup {th['speedup_2_over_1']:.2f} "
          f"(medians), {th['speedup_best']:.2f} (best runs)")
    tg = report["taichi_tangent"]
    m = tg["median_steps_per_s"]
    print(f"== Lyapunov == per step (n={tg['n']}, {tg['periods']} periods): transient "
          f"{m['transient'] / 1e6:.2f}, recording {m['recording'] / 1e6:.2f}, tangent+recording "
          f"{m['tangent_recording'] / 1e6:.2f} M steps/s; tangent/plain {tg['tangent_over_plain_per_step']:.2f}x "
          f"per step; observers/transient {tg['observers_over_transient_per_step']:.2f}x; "
          f"full Lyapunov window run / plain run {tg['lyapunov_window']['lyapunov_over_plain']:.2f}x")
    rk = report["taichi_rk45"]
    print(f"== rk45 (rtol 1e-9) == {rk['steps_per_period']:.0f} steps/period (rk4: 256); "
          f"time rk45/rk4 {rk['time_ratio_rk45_over_rk4']:.2f}x; per step "
          f"{rk['per_step_ratio_rk45_over_rk4']:.2f}x (quartiles "
          f"{', '.join(f'{v:.2f}' for v in rk['per_step_ratio_quartiles'])}, {len(rk['runs'])} pairs); "
          f"{rk['rk45_steps_per_s'] / 1e6:.2f} M rk45 steps/s")
    print(f"loadavg: start {report['loadavg_start']:.2f}, end {report['loadavg_end']:.2f}; "
          f"wall {report['wall_seconds']:.0f} s")


def targets(report: dict) -> list[str]:
    t = report["throughput"]["contenders"]
    fl = report["flops"]["flops_per_rk4_step"]
    lines, met = [], {}
    for key in ("numba_scalar_trig", "numba_simd"):
        if key in t:
            r, how = headline_ratio(t[key])
            met[key] = r >= TARGETS[key]
            lines.append(f"Taichi / {t[key]['name']}: {r:.2f}x ({how}; all pairs "
                         f"{t[key]['taichi_over_peer']:.2f}x) (target >= {TARGETS[key]}x): "
                         f"{'met' if met[key] else 'NOT met'}")
    if "numba_scalar_table" in t:
        r, how = headline_ratio(t["numba_scalar_table"])
        lines.append(f"(information) Taichi / {t['numba_scalar_table']['name']}: {r:.2f}x ({how})")
    rate, how = quiet_rate(t[SHIPPED_KEY], SHIPPED_KEY)
    frac = fl * rate / 1e9 / report["ceiling_gflops"]
    met["ceiling_fraction"] = frac >= TARGETS["ceiling_fraction"]
    frac_traj = report["flops"]["rk4_step"]["per_trajectory_flops"] * rate / 1e9 / report["ceiling_gflops"]
    lines.append(f"Taichi lanes {SHIPPED}: {100 * frac:.1f}% of the float64 ceiling in model flops "
                 f"({100 * frac_traj:.1f}% in per-trajectory flops; {rate / 1e6:.2f} M steps/s, "
                 f"{how}) (target >= 25%): {'met' if met['ceiling_fraction'] else 'NOT met'}")
    lyap = report["taichi_tangent"]["lyapunov_window"]["lyapunov_over_plain"]
    met["lyapunov"] = lyap <= TARGETS["lyapunov"]
    lines.append(f"Lyapunov run: {lyap:.2f}x the plain run (target <= {TARGETS['lyapunov']}x): "
                 f"{'met' if met['lyapunov'] else 'NOT met'}")
    per_step = report["taichi_rk45"]["per_step_ratio_rk45_over_rk4"]
    f45, f4 = report["flops"]["dopri5_step"], report["flops"]["rk4_step"]
    by_flops = f45["per_trajectory_flops"] / f4["per_trajectory_flops"]
    by_model = f45["flops"] / fl
    met["rk45_per_step_over_flops"] = per_step <= by_flops * TARGETS["rk45_per_step_over_flops"]
    lines.append(f"rk45: an attempted step costs {per_step:.2f}x an RK4 step, its per-trajectory flops "
                 f"say {by_flops:.2f}x ({per_step / by_flops:.2f}x its flops; target: no more, "
                 f"+{100 * (TARGETS['rk45_per_step_over_flops'] - 1):.0f}% noise): "
                 f"{'met' if met['rk45_per_step_over_flops'] else 'NOT met'} "
                 f"(model flops, forcing counted per trajectory in both: {by_model:.2f}x, "
                 f"{per_step / by_model:.2f}x)")
    report["targets"] = {k: {"target": TARGETS[k], "met": v} for k, v in met.items()}
    report["ceiling_fraction_" + SHIPPED_KEY] = frac
    report["ceiling_fraction_per_trajectory_" + SHIPPED_KEY] = frac_traj
    report["rk45_flop_ratio"] = {"per_trajectory": by_flops, "model": by_model}
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="about 2 minutes: smaller grid and extras")
    ap.add_argument("--smoke", action="store_true",
                    help="seconds: every step on a tiny grid, no numba or jax (a test, not a measurement)")
    ap.add_argument("--json", help="default benchmarks/results/peers.json (--quick: peers_quick.json)")
    ap.add_argument("--no-jax", action="store_true")
    ap.add_argument("--skip-cold", action="store_true", help="no cold-compile subprocess")
    ap.add_argument("--worker", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print("@@JSON " + json.dumps(_worker(args.worker)), flush=True)
        return 0
    q = args.quick
    args.n = 2000 if q else 10_000
    args.transient, args.record = 6, 1          # 1/7 of the steps observed, as 400 + 64
    args.check_transient, args.check_record = (24, 4) if q else (56, 8)
    args.repeats = 3 if q else 5
    args.lanes = [1, SHIPPED] if q else sorted({1, 4, 8, SHIPPED})
    args.scipy_points = args.repeats
    args.sizes = [100, 1000, 10_000] if q else [100, 1000, 10_000, 100_000]
    args.scaling_transient, args.scaling_record = 3, 1
    args.memory_sizes = [1000, 10_000] if q else [1000, 10_000, 100_000]
    args.memory_periods = 8
    args.variant_periods = 2 if q else 4
    args.rk45_n = 1000 if q else 5000
    args.thread_alternations = 1 if q else 2
    if args.smoke:
        q = args.quick = args.no_jax = args.skip_cold = True
        args.n, args.repeats, args.scipy_points, args.lanes = 64, 2, 2, [SHIPPED]
        args.check_transient, args.check_record = 4, 2
        args.sizes = args.memory_sizes = [64]
        args.memory_periods, args.variant_periods, args.rk45_n = 2, 1, 64

    import bevel_taichi as bt
    import flops

    t_start = time.perf_counter()
    report: dict = {"command": "python benchmarks/bench_peers.py" + (" --quick" if q else ""),
                    "machine": machine(), "loadavg_start": load(),
                    "settings": {k: v for k, v in vars(args).items() if k not in ("worker", "json")}}
    print(f"machine: {report['machine'].get('Model name')}, {os.cpu_count()} cores, "
          f"AVX-512: {'yes' if report['machine']['avx512'] else 'no'}; loadavg {load():.2f}", flush=True)
    report["flops"] = flops.summary()
    args.ceiling_fn = lambda: flops.ceiling(512 if args.smoke else 2048 if q else 4096, repeats=2)
    samples = [args.ceiling_fn()]
    print(f"ceiling: {samples[0]['gflops_best']:.1f} GFLOP/s (loadavg {samples[0]['loadavg'][0]:.2f})",
          flush=True)
    bt.init("cpu")
    contenders = make_contenders(args)
    report["skipped"] = {k: why for k, (c, why) in contenders.items() if c is None}
    print("compile times:", flush=True)
    compile_times(contenders, args, report)
    print("agreement at the check points:", flush=True)
    ok = agreement(contenders, args, report)
    print("throughput rounds:", flush=True)
    throughput(contenders, ok, args, report, samples)
    print("Taichi variants (tangent, rk45):", flush=True)
    taichi_variants(args, report)
    print("scaling:", flush=True)
    scaling(args, report)
    print("memory:", flush=True)
    memory(args, report)
    samples.append(args.ceiling_fn())
    report["ceiling_runs"] = samples
    best = max(samples, key=lambda c: c["gflops_best"])
    report["ceiling_gflops"] = best["gflops_best"]
    listed = ", ".join(f"{c['gflops_best']:.0f}" for c in samples)
    report["ceiling_note"] = (f"{best['n']}^2 dgemm, best of {len(samples)} samples "
                              f"(start, after every round, end: {listed}); "
                              f"the best had loadavg {best['loadavg'][0]:.2f}")
    report["loadavg_end"] = load()
    report["wall_seconds"] = time.perf_counter() - t_start
    report["targets_text"] = targets(report)
    bad = [k for k, v in ok.items() if isinstance(v, dict) and not v.get("ok", True)]
    report["disagreeing"] = bad
    path = Path(args.json or HERE / "results" / ("peers_quick.json" if q else "peers.json"))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1, default=float))   # before the table: a print bug loses nothing
    print_report(report)
    print(f"wrote {path}")
    if bad:
        print(f"DISAGREEING contenders (not timed): {', '.join(bad)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
