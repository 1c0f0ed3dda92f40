"""The GPU check of issue #7, as one prepared run: does ``--arch cuda`` work,
does it compute what the CPU computes, and how fast is it.

    python benchmarks/gpu/check.py [--arch cuda] [--out DIR] [--quick]

On the device machine it runs through ``benchmarks/gpu/run_on_device.sh``
(wheels prepared here by ``benchmarks/gpu/prepare_wheels.sh``). Here,
``--arch cpu`` runs every step on the CPU, which is how the script itself is
tested (tests/test_gpu_check.py). Steps, each timed, results to
``DIR/gpu_check.json`` and a summary to stdout:

1. agreement: rk4 and rk45 on period-1 points of the default model, with the
   Lyapunov exponent, on ``--arch`` and then on the CPU in the same process
   (``bt.init`` switches); Poincaré samples, final states and exponents are
   compared (the GPU runs one trajectory per thread with scalarised
   matrices, the CPU 8 SIMD lanes: rounding-level differences for rk4,
   tolerance-level for rk45, as tests/kernels/test_lanes.py bounds them);
2. throughput on ``--arch``: bench_engine's cases (rk4 plain, observers,
   tangent; rk45) at grid sizes up to 1e6 trajectories, compile time apart;
3. the CLI end to end: ``bevel-taichi run studies/quickstart.yaml --arch
   ARCH`` twice (cold and warm kernel cache), exit codes and wall times.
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

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_engine as be  # noqa: E402
import bevel_taichi as bt  # noqa: E402
from bevel_taichi import engine, model  # noqa: E402

#: Period-1 points of the default model (tests/kernels/test_sweep.py).
OMEGAS = [0.3, 0.55, 0.9, 1.3, 1.8, 2.0]
#: Largest allowed difference to the CPU, per method and quantity.
TOLERANCE = {"rk4": 1e-9, "rk45": 1e-6, "lle_rk4": 1e-6, "lle_rk45": 1e-3}


def _integrate(method: str) -> dict:
    study = bt.load_study({"name": "gpu-check", "sweep": {"omega": [1.0]},
                           "integration": {"method": method, "steps_per_period": 64,
                                           "transient_periods": 20, "record_periods": 8,
                                           "rtol": 1e-11, "atol": 1e-14}})
    rows = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (len(OMEGAS), 1))
    rows[:, model.PARAM_INDEX["omega"]] = OMEGAS
    out = engine.integrate_rows(study, rows, lyapunov=True)
    return {k: np.asarray(out[k]) for k in ("poincare", "final_state", "lle", "status")}


def agreement(arch: str) -> dict:
    """Step 1: the same rows on ``arch`` and on the CPU."""
    results = {}
    for where in (arch, "cpu"):
        bt.init(where)
        results[where] = {m: _integrate(m) for m in ("rk4", "rk45")}
    report = {}
    for m in ("rk4", "rk45"):
        a, c = results[arch][m], results["cpu"][m]
        diff = {k: float(np.max(np.abs(a[k] - c[k]))) for k in ("poincare", "final_state", "lle")}
        ok = (bool((a["status"] == 0).all() and (c["status"] == 0).all())
              and max(diff["poincare"], diff["final_state"]) <= TOLERANCE[m]
              and diff["lle"] <= TOLERANCE["lle_" + m])
        report[m] = {"max_abs_diff": diff, "status_arch": a["status"].tolist(), "ok": ok}
    return report


def throughput(arch: str, sizes: list[int], repeats: int) -> list[dict]:
    """Step 2: bench_engine's cases on ``arch``."""
    bt.init(arch)
    rows = []
    for n in sizes:
        for recording, tangent in ((False, False), (True, False), (True, True)):
            rows.append(be.time_case("rk4", n, 8, repeats, recording=recording, tangent=tangent))
            print(f"  rk4  n={n:>8} rec={recording!s:5} tan={tangent!s:5} "
                  f"{rows[-1]['steps_per_s'] / 1e6:10.1f} M steps/s", flush=True)
    for tangent in (False, True):
        rows.append(be.time_case("rk45", sizes[-1], 2, repeats, recording=True, tangent=tangent))
        print(f"  rk45 n={sizes[-1]:>8} tan={tangent!s:5} {rows[-1]['steps_per_s'] / 1e6:10.1f} "
              f"M attempted steps/s", flush=True)
    return rows


def cli_runs(arch: str) -> list[dict]:
    """Step 3: the quickstart through the CLI, cold then warm kernel cache."""
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, TI_OFFLINE_CACHE_FILE_PATH=str(Path(tmp) / "ticache"),
                   PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
        for label in ("cold", "warm"):
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "bevel_taichi.cli", "run",
                                   str(ROOT / "studies" / "quickstart.yaml"), "-o", str(Path(tmp) / label),
                                   "--arch", arch, "--quiet"], env=env, capture_output=True, text=True)
            runs.append({"cache": label, "rc": proc.returncode, "wall_s": time.perf_counter() - t0,
                         "report": (Path(tmp) / label / "report.html").is_file(),
                         "stderr_tail": proc.stderr[-2000:]})
            print(f"  cli {label}: rc {proc.returncode}, {runs[-1]['wall_s']:.1f} s, "
                  f"report {'written' if runs[-1]['report'] else 'missing'}", flush=True)
    return runs


def device_name(arch: str) -> str:
    if arch == "cuda":
        try:
            return subprocess.run(["nvidia-smi", "--query-gpu=name,memory.total,driver_version",
                                   "--format=csv,noheader"], capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError) as exc:
            return f"nvidia-smi failed: {exc}"
    return platform.processor() or platform.machine()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arch", default="cuda", choices=["cuda", "vulkan", "cpu"])
    ap.add_argument("--out", default=os.environ.get("OUT", "gpu_check_out"))
    ap.add_argument("--quick", action="store_true", help="small grids (the CPU self-test)")
    args = ap.parse_args(argv)
    sizes = [1000, 4000] if args.quick else [10_000, 100_000, 1_000_000]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = {"arch": args.arch, "device": device_name(args.arch), "cpu_count": os.cpu_count(),
              "python": sys.version.split()[0], "steps": {}}
    failed = False
    for name, step in (("agreement", lambda: agreement(args.arch)),
                       ("throughput", lambda: throughput(args.arch, sizes, 2 if args.quick else 3)),
                       ("cli", lambda: cli_runs(args.arch))):
        print(f"{name}:", flush=True)
        t0 = time.perf_counter()
        try:
            report["steps"][name] = {"result": step()}
        except Exception:   # a failed step is data: the next steps still run
            failed = True
            report["steps"][name] = {"error": traceback.format_exc()}
            print(report["steps"][name]["error"], flush=True)
        report["steps"][name]["seconds"] = time.perf_counter() - t0
        (out / "gpu_check.json").write_text(json.dumps(report, indent=2, default=str))
    agree = report["steps"].get("agreement", {}).get("result", {})
    cli = report["steps"].get("cli", {}).get("result", [])
    ok = (not failed and all(v["ok"] for v in agree.values())
          and all(r["rc"] == 0 and r["report"] for r in cli))
    print(f"device: {report['device']}; agreement "
          f"{ {m: v['ok'] for m, v in agree.items()} }; cli rc {[r['rc'] for r in cli]}: "
          f"{'OK' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
