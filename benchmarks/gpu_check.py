"""GPU check: does ``--arch cuda`` work, does it compute what the CPU
computes, and how fast is it.

    python benchmarks/gpu_check.py [--arch cuda] [--out DIR] [--quick]

Run it from a checkout on any machine with an NVIDIA GPU and the
package's dependencies installed (``pip install .``); ``--arch cpu
--quick`` runs every step on the CPU, which is how the script itself is
tested (benchmarks/tests/). It uses the public API only. Steps, each timed, results to ``DIR/gpu_check.json`` and a
summary to stdout; the exit code is 0 when every step passed:

1. agreement: rk4 and rk45 on period-1 points of the default model, with the
   Lyapunov exponent, through ``bt.run_study`` on ``--arch``, and the same
   rows through ``bevel_taichi.engine.integrate_rows`` on the CPU (``bt.init``
   switches backends in one process). Poincaré samples, final states and
   exponents are compared: a GPU runs one trajectory per thread, the CPU
   8 SIMD lanes, so rk4 differs by rounding, rk45 (whose step sequence
   follows the last bit) within its tolerance;
2. throughput on ``--arch``: ``bt.run_study`` without analysis on omega
   grids of up to 1e6 trajectories, rk4 plain and with the Lyapunov tangent,
   and rk45; trajectory RK steps per second of kernel time, compile time
   apart;
3. the CLI end to end: ``python -m bevel_taichi run studies/quickstart.yaml
   --arch ARCH`` twice (empty, then warm kernel cache): exit codes, wall
   times, report written.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))   # the checkout's package, as the other benchmarks use it

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import engine  # noqa: E402

#: Period-1 points of the default model (tests/kernels/test_sweep.py).
OMEGAS = [0.3, 0.55, 0.9, 1.3, 1.8, 2.0]
#: Largest allowed difference to the CPU, per method and quantity.
TOLERANCE = {"rk4": 1e-9, "rk45": 1e-6, "lle_rk4": 1e-6, "lle_rk45": 1e-3}


def agreement_study(method: str):
    """The agreement study: the default model at OMEGAS, Lyapunov on."""
    return bt.load_study({
        "name": f"gpu-check-{method}", "sweep": {"omega": OMEGAS},
        "integration": {"method": method, "steps_per_period": 64, "transient_periods": 20,
                        "record_periods": 8, "rtol": 1e-11, "atol": 1e-14},
        "analysis": {"lyapunov": True}})


def _cpu_rows(study) -> dict:
    """The study's grid points, integrated on the CPU row by row."""
    bt.init("cpu")
    rows = np.tile([bt.DEFAULTS[k] for k in bt.PARAM_NAMES], (len(OMEGAS), 1))
    rows[:, bt.PARAM_NAMES.index("omega")] = OMEGAS
    out = engine.integrate_rows(study, rows, lyapunov=True)
    return {"poincare": np.asarray(out["poincare"])[:, 0, :], "final_state": out["final_state"],
            "lle": out["lle"], "status": out["status"]}


def agreement(arch: str) -> dict:
    """Step 1: the same points on ``arch`` (run_study) and on the CPU."""
    report = {}
    for method in ("rk4", "rk45"):
        study = agreement_study(method)
        ds = bt.run_study(study, arch=arch, analysis=False)
        a = {"poincare": ds.poincare_x_n.values, "final_state": ds.final_state.values,
             "lle": ds.lle.values, "status": ds.status.values}
        c = _cpu_rows(study)
        diff = {k: float(np.max(np.abs(a[k] - c[k]))) for k in ("poincare", "final_state", "lle")}
        ok = (bool((a["status"] == 0).all() and (c["status"] == 0).all())
              and max(diff["poincare"], diff["final_state"]) <= TOLERANCE[method]
              and diff["lle"] <= TOLERANCE["lle_" + method])
        report[method] = {"max_abs_diff": diff, "status_arch": a["status"].tolist(), "ok": ok}
        print(f"  {method}: max |diff| {diff}: {'ok' if ok else 'FAILED'}", flush=True)
    return report


def time_case(arch: str, method: str, n: int, periods: int, lyapunov: bool) -> dict:
    """One throughput case: n omegas in 0.1..2.5, one recorded period."""
    study = bt.load_study({
        "name": "gpu-check-throughput", "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": n}},
        "integration": {"method": method, "steps_per_period": 256,
                        "transient_periods": periods - 1, "record_periods": 1},
        "analysis": {"lyapunov": lyapunov}})
    t0 = time.perf_counter()
    ds = bt.run_study(study, arch=arch, analysis=False)
    wall = time.perf_counter() - t0
    steps, kernel = float(ds.attrs["rk_steps"]), float(ds.attrs["kernel_seconds"])
    row = {"method": method, "trajectories": n, "periods": periods, "lyapunov": lyapunov,
           "rk_steps": steps, "kernel_seconds": kernel, "wall_seconds": wall,
           "compile_seconds": float(ds.attrs["compile_seconds"]),
           "steps_per_s": steps / kernel if kernel > 0 else None,
           "failed": int(ds.failed.sum()), "diverged": int(ds.diverged.sum())}
    print(f"  {method:4} n={n:>8} lyapunov={lyapunov!s:5} "
          f"{(row['steps_per_s'] or 0) / 1e6:10.1f} M steps/s, compile {row['compile_seconds']:.1f} s",
          flush=True)
    return row


def throughput(arch: str, sizes: list[int]) -> list[dict]:
    """Step 2: rk4 plain and tangent at every size, rk45 at the largest."""
    rows = [time_case(arch, "rk4", n, 8, lyapunov) for n in sizes for lyapunov in (False, True)]
    rows += [time_case(arch, "rk45", sizes[-1], 2, lyapunov) for lyapunov in (False, True)]
    return rows


def cli_runs(arch: str) -> list[dict]:
    """Step 3: the quickstart through the CLI, empty then warm kernel cache."""
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, TI_OFFLINE_CACHE_FILE_PATH=str(Path(tmp) / "ticache"),
                   PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
        for label in ("cold", "warm"):
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "bevel_taichi", "run",
                                   str(ROOT / "studies" / "quickstart.yaml"), "-o", str(Path(tmp) / label),
                                   "--arch", arch, "--quiet"], env=env, capture_output=True, text=True)
            runs.append({"cache": label, "rc": proc.returncode, "wall_s": time.perf_counter() - t0,
                         "report": (Path(tmp) / label / "report.html").is_file(),
                         "stderr_tail": proc.stderr[-2000:]})
            print(f"  cli {label}: rc {proc.returncode}, {runs[-1]['wall_s']:.1f} s, "
                  f"report {'written' if runs[-1]['report'] else 'missing'}", flush=True)
    return runs


def device_name(arch: str) -> str:
    """The GPU's name, memory and driver (nvidia-smi), or the CPU's name."""
    if arch == "cuda":
        try:
            return subprocess.run(["nvidia-smi", "--query-gpu=name,memory.total,driver_version",
                                   "--format=csv,noheader"], capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError) as exc:
            return f"nvidia-smi failed: {exc}"
    return platform.processor() or platform.machine()


def run_steps(args, sizes: list[int], out: Path) -> dict:
    """Every step in turn; a failed step is recorded and the next still runs."""
    report = {"arch": args.arch, "device": device_name(args.arch), "cpu_count": os.cpu_count(),
              "python": sys.version.split()[0], "bevel_taichi": bt.__version__, "steps": {}}
    for name, step in (("agreement", lambda: agreement(args.arch)),
                       ("throughput", lambda: throughput(args.arch, sizes)),
                       ("cli", lambda: cli_runs(args.arch))):
        print(f"{name}:", flush=True)
        t0 = time.perf_counter()
        try:
            report["steps"][name] = {"result": step()}
        except Exception:   # a failed step is data: the next steps still run
            report["steps"][name] = {"error": traceback.format_exc()}
            print(report["steps"][name]["error"], flush=True)
        report["steps"][name]["seconds"] = time.perf_counter() - t0
        (out / "gpu_check.json").write_text(json.dumps(report, indent=2, default=str))
    return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="cuda", choices=["cuda", "vulkan", "cpu"])
    ap.add_argument("--out", default="gpu_check_out", help="folder for gpu_check.json")
    ap.add_argument("--quick", action="store_true", help="small grids (the CPU self-test)")
    args = ap.parse_args(argv)
    sizes = [1000, 4000] if args.quick else [10_000, 100_000, 1_000_000]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = run_steps(args, sizes, out)
    steps = report["steps"]
    agree = steps["agreement"].get("result", {})
    cli = steps["cli"].get("result", [])
    ok = (all("error" not in s for s in steps.values()) and all(v["ok"] for v in agree.values())
          and all(r["rc"] == 0 and r["report"] for r in cli))
    print(f"device: {report['device']}; agreement {({m: v['ok'] for m, v in agree.items()})}; "
          f"cli rc {[r['rc'] for r in cli]}: {'OK' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
