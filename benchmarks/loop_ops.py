"""Floating-point work in the machine code of one RK step, rk4 against rk45:
a check on flops.py's counts that needs no hardware counters (this machine
has none for user code).

    python benchmarks/loop_ops.py [--json F]

For each method a fresh process builds the sweep kernel (8 lanes, bench
study: omega swept, every other parameter a compile-time number) with
Taichi's ``print_kernel_asm``; the window statistics and the Poincaré
recorder are replaced by no-ops while it compiles, so that the step loop
holds only what a step outside the recorded window executes (plus the
adaptive kernel's per-lane status stores, which hold no vector arithmetic).
The step loop is the innermost loop of the kernel's machine code with the
most fused multiply-adds. Its packed-double arithmetic is counted per lane:
add, sub, mul, div 1 flop, fused multiply-add 2; min/max, compares,
and/xor and blends apart (not flops in flops.py either); scalar (``sd``)
arithmetic apart, since a scalar op serves all 8 lanes of a group.
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {root!r})
    sys.path.insert(0, {bench!r})
    import bench_engine as be
    import bevel_taichi as bt
    from bevel_taichi import engine
    from bevel_taichi.kernels import sweep
    sweep._observe = lambda acc, *args, **kw: list(acc)
    sweep._record = lambda *args: None
    engine._CPU_TUNING.update(print_kernel_asm=True, offline_cache=False)
    bt.init("cpu", threads=1)
    be.time_case({method!r}, 8, 2, 1, recording=False, tangent=False)
""")

_LABEL = re.compile(r"^(\.?\w+):")
_JUMP = re.compile(r"^\s+j\w+\s+(\.?\w+)\s*$")
_NON_FLOP = ("vmin", "vmax", "vcmp", "vand", "vxor", "vor", "vblend")


def _instructions(lines):
    return [x.strip() for x in lines if re.match(r"\s+[a-z]", x) and not x.strip().startswith(".")]


def _is_fma(op: str) -> bool:
    return op.startswith(("vfmadd", "vfmsub", "vfnmadd", "vfnmsub"))


def step_loop(asm: str) -> list[str]:
    """The innermost loop (a backward jump's range holding no other loop)
    with the most fused multiply-adds: the RK step."""
    lines = asm.splitlines()
    labels = {m.group(1): i for i, line in enumerate(lines) if (m := _LABEL.match(line))}
    loops = [(labels[m.group(1)], i) for i, line in enumerate(lines)
             if (m := _JUMP.match(line)) and labels.get(m.group(1), i) < i]
    innermost = [(a, b) for a, b in loops
                 if not any(a <= a2 and b2 <= b and (a2, b2) != (a, b) for a2, b2 in loops)]
    best = max(innermost, key=lambda r: sum(_is_fma(x.split()[0]) for x in _instructions(lines[r[0]:r[1] + 1])))
    return _instructions(lines[best[0]:best[1] + 1])


def count(body: list[str]) -> dict:
    ops = collections.Counter(x.split()[0] for x in body)
    packed = {k: v for k, v in ops.items() if k.startswith("v") and k.endswith("pd")
              and not k.startswith(("vmov", "vbroadcast", "vpermil", "vextract", "vinsert", "vcvt"))}
    fma = sum(v for k, v in packed.items() if _is_fma(k))
    other = sum(v for k, v in packed.items() if k.startswith(_NON_FLOP))
    sqrt = sum(v for k, v in packed.items() if k.startswith("vsqrt"))
    plain = sum(packed.values()) - fma - other - sqrt
    scalar = sum(v for k, v in ops.items() if k.startswith("v") and k.endswith("sd")
                 and not k.startswith(("vmov", "vbroadcast", "vucomi", "vcvt")))
    stack = sum(1 for x in body if "(%rsp)" in x and x.startswith("vmov"))
    return {"instructions": len(body), "flops_per_lane": plain + 2 * fma, "fma": fma,
            "min_max_compare_logic": other, "sqrt": sqrt, "scalar_arithmetic": scalar,
            "stack_moves": stack}


def kernel_asm(method: str) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        script = SCRIPT.format(root=str(ROOT), bench=str(ROOT / "benchmarks"), method=method)
        subprocess.run([sys.executable, "-c", script], cwd=tmp, check=True, capture_output=True,
                       timeout=600)
        texts = [p.read_text() for p in sorted(Path(tmp).glob("*.s"))]
    body = [t for t in texts if "function_body:" in t]
    if len(body) != 1:
        raise RuntimeError(f"expected one kernel's machine code, got {len(texts)} files")
    return body[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    out = {method: count(step_loop(kernel_asm(method))) for method in ("rk4", "rk45")}
    for method, c in out.items():
        print(f"{method}: " + ", ".join(f"{k} {v}" for k, v in c.items()))
    ratio = out["rk45"]["flops_per_lane"] / out["rk4"]["flops_per_lane"]
    out["rk45_over_rk4_flops"] = ratio
    print(f"rk45 step / rk4 step in flops per lane: {ratio:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
