"""What each part of the adaptive (rk45) kernel costs: kernel variants timed
side by side in one process, each as the ratio of its attempted-step cost to
the RK4 step measured right before it.

    python benchmarks/rk45_ablation.py [--trajectories 3000] [--rounds 11]
                                       [--threads 2] [--variants shipped ...]
                                       [--lanes 4] [--advanced-optimization on|off]

A variant is the shipped kernel with one or more of its building blocks in
``bevel_taichi.kernels.sweep`` replaced while that variant's kernel compiles
(Taichi reads the module's functions at compile time); the replacements are
the forms the kernel had before NOTES section 11 and the alternatives tried
there and in section 18 (``accumulated``), or another lane count or Taichi
optimisation setting (section 12).
Section 11's error-norm variants (sqrt magnitudes, pairs, a tree sum) went
with section 17: the kernel's norm no longer takes the two states.
``--lanes`` and ``--advanced-optimization`` change the base all variants
start from: section 11's kernel is ``--lanes 4 --advanced-optimization on``. Pairs (RK4 launch, rk45 launch) alternate over the variants in every
round, so load that comes and goes hits all variants alike; the median of a
variant's pair ratios is its figure. 4 periods of RK4 at 256 steps and 1
period of rk45 at the spec's default rtol 1e-9, atol 1e-12, omega 0.1..2.5.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_engine as be  # noqa: E402
import bevel_taichi as bt  # noqa: E402
from bevel_taichi import engine  # noqa: E402
from bevel_taichi.kernels import rhs, sweep  # noqa: E402
from bevel_taichi.model import N_STATE  # noqa: E402

_SERIES = sweep._cos_sin_small


def _pow_root(x, p):
    """Before section 11: a libm pow per lane."""
    return rhs.lanewise(lambda v: v ** (-1.0 / p), x)


def _full_series(x, x_max=0.0):
    """Before section 11: the series to x^14 at every node."""
    return _SERIES(x)


def _h_outside(s, ks, weights, h):
    """Tried: s + h (sum_j w_j k_j) instead of s + sum_j (w_j h) k_j."""
    out = []
    for comp in range(N_STATE):
        terms = [w * ks[j][comp] for j, w in enumerate(weights) if w != 0.0]
        acc = terms[0]
        for t in terms[1:]:
            acc = acc + t
        out.append(h * acc if isinstance(s[comp], float) else s[comp] + h * acc)
    return out


_COEFFICIENTS = rhs.coefficients


def _constant_coefficients(p):
    """Probe, not a method: every parameter but omega a compile-time constant
    (the default model's value), as a kernel specialised per study would have
    them; an upper bound on what such a specialisation could gain. Since the
    engine builds fixed parameters in (NOTES section 13) this differs from
    ``shipped`` only with ``BEVEL_TAICHI_CONSTANTS=0``."""
    from bevel_taichi import model
    return _COEFFICIENTS({k: (v if k == "omega" else float(model.DEFAULTS[k])) for k, v in p.items()})


def _unaligned_frame(x):
    """Before section 15: no runtime-indexed variable, so the kernel's stack
    frame keeps the 16-byte alignment it is entered with."""
    return x


def _accumulated_step(tableau, s, k1, c, C, S, h, wd):
    """Tried: each stage derivative added to every later stage input and to
    the error estimate as soon as it is computed (the same sums in the same
    order), so that k_j dies at once instead of living to the last stage."""
    n = tableau.stages
    partial = {i: list(s) for i in range(1, n)}
    err = [0.0] * N_STATE

    def absorb(j, k):
        nonlocal err
        for i in range(j + 1, n):
            w = tableau.a[i][j]
            if w != 0.0:
                partial[i] = [rhs.bind(partial[i][m] + (h * w) * k[m]) for m in range(N_STATE)]
        w = tableau.b_error[j]
        if w != 0.0:
            err = [rhs.bind(err[m] + (h * w) * k[m]) for m in range(N_STATE)]

    ks, CS, ys, angles = [k1], [(C, S)], [s], {0.0: (C, S)}
    absorb(0, k1)
    for st in range(1, n):
        y = partial[st]
        ys.append(y)
        Cs, Ss = sweep._stage_angle(angles, tableau.c[st], wd)
        CS.append((Cs, Ss))
        k = rhs.derivative(y, c, Cs, Ss)
        ks.append(k)
        absorb(st, k)
    return ys, ks, CS, err


VARIANTS = {
    "shipped": {},
    "unaligned_frame": {"_aligned_frame": _unaligned_frame},
    "pow": {"_inverse_root": _pow_root},
    "full_series": {"_cos_sin_small": _full_series},
    "newton_3": {"_ROOT_NEWTON_STEPS": 3},
    "h_outside": {"_stage_state": _h_outside},
    "accumulated": {"_embedded_step": _accumulated_step},
    "constants": {"@coefficients": _constant_coefficients},
    # not patches: the lanes, and Taichi's advanced optimisation while compiling
    "lanes_4": {"@lanes": 4},
    "lanes_8": {"@lanes": 8},
    "advanced_opt": {"@advanced_optimization": True},
    "no_advanced_opt": {"@advanced_optimization": False},
    "section_11": {"@lanes": 4, "@advanced_optimization": True},
    "opt_level_0": {"@compile": {"advanced_optimization": True, "opt_level": 0}},
}
#: advanced_opt at 8 lanes compiles for ~45 s: asked for by name only.
DEFAULT_VARIANTS = [name for name in VARIANTS if name != "advanced_opt"]


def build(patch: dict, params, states, base: dict, tangent: bool = False):
    """An rk45 Runner whose kernel compiled with ``patch`` applied on top of
    the ``base`` configuration (``@lanes``, ``@advanced_optimization``)."""
    patch = dict(base, **patch)
    lanes = patch.pop("@lanes", None)
    coefficients = patch.pop("@coefficients", None)
    advanced = patch.pop("@advanced_optimization", None)
    options = patch.pop("@compile", None)
    compile_options = engine._CPU_COMPILE
    saved = {k: getattr(sweep, k) for k in patch}
    try:
        for k, v in patch.items():
            setattr(sweep, k, v)
        sweep.adaptive_kernel.cache_clear()
        if lanes:
            os.environ["BEVEL_TAICHI_LANES"] = str(lanes)
        if coefficients:
            rhs.coefficients = coefficients
        if advanced is not None:   # read by the Runner, set while its kernels compile
            engine._CPU_COMPILE = {"advanced_optimization": advanced}
        if options is not None:
            engine._CPU_COMPILE = options
        runner = be.make_runner("rk45", 256, 2)
        t0 = time.perf_counter()
        runner.advance(runner.batch(params[:8], states[:8]), 0, 1, 0, tangent=tangent, lyap_from=0)
        return runner, time.perf_counter() - t0
    finally:
        os.environ.pop("BEVEL_TAICHI_LANES", None)
        rhs.coefficients = _COEFFICIENTS
        engine._CPU_COMPILE = compile_options
        for k, v in saved.items():
            setattr(sweep, k, v)
        sweep.adaptive_kernel.cache_clear()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trajectories", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=11)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--variants", nargs="+", default=DEFAULT_VARIANTS, choices=list(VARIANTS))
    ap.add_argument("--lanes", type=int, help="base lanes (default: engine.LANES)")
    ap.add_argument("--advanced-optimization", choices=["on", "off"],
                    help="base: Taichi's advanced optimisation while compiling (default: the engine's)")
    ap.add_argument("--tangent", action="store_true",
                    help="time the tangent (Lyapunov) variants of both kernels instead")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    base = {}
    if args.lanes:
        base["@lanes"] = args.lanes
    if args.advanced_optimization:
        base["@advanced_optimization"] = args.advanced_optimization == "on"
    bt.init("cpu", threads=args.threads)
    params, states = be.rows_for(args.trajectories)
    rk4 = be.make_runner("rk4", 256, 8)
    rk4.advance(rk4.batch(params[:8], states[:8]), 0, 1, 0, tangent=args.tangent, lyap_from=0)
    runners, compile_s = {}, {}
    for name in args.variants:
        runners[name], compile_s[name] = build(VARIANTS[name], params, states, base, args.tangent)
        print(f"compiled {name} ({compile_s[name]:.1f} s)", flush=True)

    def seconds_per_step(runner, periods):
        runner.kernel_seconds, runner.rk_steps = 0.0, 0.0
        transient = 0 if args.tangent else 10**6   # the tangent runs in the recorded window
        runner.advance(runner.batch(params, states), 0, periods, transient, tangent=args.tangent,
                       lyap_from=0)
        return runner.kernel_seconds / runner.rk_steps

    ratios = {name: [] for name in runners}
    rates = {name: [] for name in runners}
    for _ in range(args.rounds):
        for name, runner in runners.items():
            rk4_step = seconds_per_step(rk4, 4)
            rk45_step = seconds_per_step(runner, 1)
            ratios[name].append(rk45_step / rk4_step)
            rates[name].append(1e-6 / rk45_step)
    print(f"base {base or 'shipped'}{', tangent variants' if args.tangent else ''}; threads={args.threads}, {args.trajectories} trajectories, {args.rounds} rounds, "
          f"loadavg {os.getloadavg()[0]:.2f}")
    print(f"{'variant':18} {'per step / RK4':>14} {'range':>12} {'M steps/s':>10} {'compile s':>9}")
    rows = []
    for name in runners:
        r = ratios[name]
        rows.append({"variant": name, "ratio_median": statistics.median(r), "ratios": r,
                     "rate_median": statistics.median(rates[name]), "compile_s": compile_s[name]})
        print(f"{name:18} {statistics.median(r):>14.2f} {min(r):>5.2f}-{max(r):<6.2f} "
              f"{statistics.median(rates[name]):>10.2f} {compile_s[name]:>9.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"threads": args.threads, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
