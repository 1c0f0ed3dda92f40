"""Flop count of one RK4 step of the model, and the machine's float64 ceiling.

    python benchmarks/flops.py [--n 4096] [--repeats 3]

Counting: the right-hand side is written again in plain Python, term for
term as bevel_taichi/kernels/rhs.py builds it (per-trajectory constants
hoisted as in ``rhs.coefficients``: 2 xi, mu a, k_m eps, e_m omega, cos/sin
of the phases; forcing (C, S) from the table, phases by angle addition), and
evaluated on :class:`Counted` floats that tally every operation. One RK4
step is the kernel's ``_stage_state``: stage inputs s + (a h) k, solution
s + sum (b_j h) k_j, with the scalar products a h, b_j h formed once per step
(the kernel's LLVM hoists them; they are per-step, not per-component, work).

Counted as flops: add, sub, mul, div. Reported separately: min/max (the
gap functions' clamps), abs, compares, negations (folded into a subtraction
by any compiler). Hand count of one right-hand side, to check the tally:

    forcing by angle addition   cos_psi, sin_psi, cos_phi, cos_pa: 4 x (2 mul + 1 add)     = 12
    x_n = a1(x1-x2) + a2(y1-y2) - a3(z1-z2) + th - e_m cos_psi:  3 sub + 4 mul + 4 add    = 11
    v_n (same form, + e_m omega sin_psi)                                                   = 11
    F = 2xi_p v_n + (k_m + k_m eps cos_phi) f(x_n; b):  3 mul + 2 add + gap(1 sub)         = 6
    6 bearing rows  -2xi v - k f(q; b_j) -/+ mu a F:  3 mul + 2 add + gap(1 sub), each     = 36
    torsion  f_g - f_a cos_pa - F:  1 mul + 2 sub                                          = 3
    total per right-hand side                                                              = 79
    (+ 14 min/max: each gap function is x - min(max(x, -b), b))

RK4 step = 4 right-hand sides (316) + 3 stage inputs of 14 (mul + add: 84)
+ the solution, 4 terms of 14 (mul + add: 112) = 512 flops, + 4 per-step
scalar products (h/2, h, h/6, h/3; counted below as hoisted) -> 516.
Per trajectory: each counted value also knows whether it differs between
the trajectories of one lane group (the state, the step, a swept parameter)
or is shared by them (a parameter the study fixes, which the engine builds
into the kernel as a number, NOTES section 13; the fixed-step kernel's
forcing table, the same (cos, sin) omega t for every trajectory because all
of them sit at the same fraction of their period). An operation on shared
values only is done once per lane group, not per trajectory; it is tallied
as ``shared_<kind>``, and ``per_trajectory_flops`` leaves it out. In the
adaptive kernel every lane takes its own steps, so its forcing angle is per
trajectory. Swept here: omega (bench_peers' grid). Hand count: of a
right-hand side in the fixed-step kernel, the four angle additions (12),
e_m cos_psi (1), k_m + k_m eps cos_phi (2) and f_g - f_a cos_pa (2) are
shared, 17 flops, leaving 62; the RK4 step is 4 x 62 + 84 + 112 + 4 = 448
per trajectory.

Ceiling: float64 matrix product ``a @ b`` of two n x n random matrices
through numpy's BLAS (all cores), 2 n^3 / t, best of ``repeats``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bevel_taichi import model  # noqa: E402

FLOP_KINDS = ("add", "sub", "mul", "div")


def _flops(tally: dict, per_trajectory: bool = False) -> int:
    """Flops in ``tally``: all of them (the model count), or only those done
    per trajectory (the ``shared_`` ones left out)."""
    kinds = FLOP_KINDS if per_trajectory else FLOP_KINDS + tuple("shared_" + k for k in FLOP_KINDS)
    return sum(tally.get(k, 0) for k in kinds)


#: The parameters that differ between trajectories (bench_peers sweeps omega);
#: every other one is a compile-time number of the kernel (NOTES section 13).
SWEPT = ("omega",)


class Counted:
    """A float that counts the arithmetic done on it (in ``Counted.tally``)."""

    tally: Counter = Counter()
    __slots__ = ("v", "lane")

    def __init__(self, v, lane: bool = True):
        self.v = float(v.v if isinstance(v, Counted) else v)
        self.lane = lane   # differs between the trajectories of a lane group

    @staticmethod
    def _val(x):
        return x.v if isinstance(x, Counted) else float(x)

    def _op(self, kind, value, other=None):
        lane = self.lane or (isinstance(other, Counted) and other.lane)
        Counted.tally[kind if lane else "shared_" + kind] += 1
        return Counted(value, lane)

    def __add__(self, o): return self._op("add", self.v + self._val(o), o)
    def __radd__(self, o): return self._op("add", self._val(o) + self.v, o)
    def __sub__(self, o): return self._op("sub", self.v - self._val(o), o)
    def __rsub__(self, o): return self._op("sub", self._val(o) - self.v, o)
    def __mul__(self, o): return self._op("mul", self.v * self._val(o), o)
    def __rmul__(self, o): return self._op("mul", self._val(o) * self.v, o)
    def __truediv__(self, o): return self._op("div", self.v / self._val(o), o)
    def __rtruediv__(self, o): return self._op("div", self._val(o) / self.v, o)
    def __neg__(self): return self._op("neg", -self.v)
    def __abs__(self): return self._op("abs", abs(self.v))
    def __gt__(self, o): Counted.tally["cmp"] += 1; return self.v > self._val(o)  # noqa: E702
    def __le__(self, o): Counted.tally["cmp"] += 1; return self.v <= self._val(o)  # noqa: E702
    def __float__(self): return self.v


def _lane(*xs) -> bool:
    return any(isinstance(x, Counted) and x.lane for x in xs)


def cmin(a, b):
    Counted.tally["minmax" if _lane(a, b) else "shared_minmax"] += 1
    return Counted(min(Counted._val(a), Counted._val(b)), _lane(a, b))


def cmax(a, b):
    Counted.tally["minmax" if _lane(a, b) else "shared_minmax"] += 1
    return Counted(max(Counted._val(a), Counted._val(b)), _lane(a, b))


def gap(x, b):
    # -b is the negation of a per-trajectory constant: hoisted, not counted per use
    return x - cmin(cmax(x, Counted(-b.v, b.lane)), b)


def coefficients(p: dict, swept=SWEPT) -> dict:
    """rhs.coefficients, evaluated once per launch (not counted per step);
    a coefficient is per trajectory when a parameter it comes from is swept."""
    def lane(*names):
        return any(n in swept for n in names)

    c = {k: Counted(v, lane(k)) for k, v in p.items()}
    for name in ("psi1", "phi", "phi_a"):
        c["cos_" + name] = Counted(math.cos(p[name]), lane(name))
        c["sin_" + name] = Counted(math.sin(p[name]), lane(name))
    for name in ("xi1x", "xi1y", "xi1z", "xi2x", "xi2y", "xi2z", "xi_p"):
        c["two_" + name] = Counted(2 * p[name], lane(name))
    c["e_m_omega"] = Counted(p["e_m"] * p["omega"], lane("e_m", "omega"))
    c["k_m_eps"] = Counted(p["k_m"] * p["eps"], lane("k_m", "eps"))
    for i, a in ((1, "a1"), (2, "a2"), (3, "a3")):
        c[f"mu1a{i}"] = Counted(p["mu1"] * p[a], lane("mu1", a))
        c[f"mu2a{i}"] = Counted(p["mu2"] * p[a], lane("mu2", a))
    return c


def mesh(s, c, C, S):
    """rhs.mesh, term for term."""
    cos_psi = C * c["cos_psi1"] - S * c["sin_psi1"]
    sin_psi = S * c["cos_psi1"] + C * c["sin_psi1"]
    cos_phi = C * c["cos_phi"] - S * c["sin_phi"]
    x_n = (c["a1"] * (s[0] - s[3]) + c["a2"] * (s[1] - s[4]) - c["a3"] * (s[2] - s[5])
           + s[6] - c["e_m"] * cos_psi)
    v_n = (c["a1"] * (s[7] - s[10]) + c["a2"] * (s[8] - s[11]) - c["a3"] * (s[9] - s[12])
           + s[13] + c["e_m_omega"] * sin_psi)
    force = c["two_xi_p"] * v_n + (c["k_m"] + c["k_m_eps"] * cos_phi) * gap(x_n, c["b"])
    return x_n, v_n, force


def derivative(s, c, C, S):
    """rhs.derivative, term for term (a leading minus is a negation, which
    the compiled code folds into the following subtraction: not a flop)."""
    _, _, force = mesh(s, c, C, S)
    bj = c["b_j"]
    cos_pa = C * c["cos_phi_a"] - S * c["sin_phi_a"]
    return [
        s[7], s[8], s[9], s[10], s[11], s[12], s[13],
        -c["two_xi1x"] * s[7] - c["k1x"] * gap(s[0], bj) - c["mu1a1"] * force,
        -c["two_xi1y"] * s[8] - c["k1y"] * gap(s[1], bj) - c["mu1a2"] * force,
        -c["two_xi1z"] * s[9] - c["k1z"] * gap(s[2], bj) + c["mu1a3"] * force,
        -c["two_xi2x"] * s[10] - c["k2x"] * gap(s[3], bj) + c["mu2a1"] * force,
        -c["two_xi2y"] * s[11] - c["k2y"] * gap(s[4], bj) + c["mu2a2"] * force,
        -c["two_xi2z"] * s[12] - c["k2z"] * gap(s[5], bj) - c["mu2a3"] * force,
        c["f_g"] - c["f_a"] * cos_pa - force,
    ]


def contact(x, b):
    Counted.tally["abs"] += 1
    Counted.tally["cmp"] += 1
    return Counted(1.0 if abs(x.v) > b.v else 0.0, _lane(x, b))


def tangent(s, d, c, C, S):
    """rhs.tangent, term for term (J(s, t) d)."""
    x_n, _, _ = mesh(s, c, C, S)
    cos_phi = C * c["cos_phi"] - S * c["sin_phi"]
    dx_n = c["a1"] * (d[0] - d[3]) + c["a2"] * (d[1] - d[4]) - c["a3"] * (d[2] - d[5]) + d[6]
    dv_n = c["a1"] * (d[7] - d[10]) + c["a2"] * (d[8] - d[11]) - c["a3"] * (d[9] - d[12]) + d[13]
    dforce = c["two_xi_p"] * dv_n + (c["k_m"] + c["k_m_eps"] * cos_phi) * contact(x_n, c["b"]) * dx_n
    bj = c["b_j"]
    ks = ("k1x", "k1y", "k1z", "k2x", "k2y", "k2z")
    xs = ("two_xi1x", "two_xi1y", "two_xi1z", "two_xi2x", "two_xi2y", "two_xi2z")
    mus = ("mu1a1", "mu1a2", "mu1a3", "mu2a1", "mu2a2", "mu2a3")
    sign = (-1, -1, 1, 1, 1, -1)
    rows = []
    for i in range(6):
        base = -c[xs[i]] * d[7 + i] - c[ks[i]] * contact(s[i], bj) * d[i]
        rows.append(base - c[mus[i]] * dforce if sign[i] < 0 else base + c[mus[i]] * dforce)
    return list(d[7:14]) + rows + [-dforce]


RK4_A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
RK4_B = (1 / 6, 1 / 3, 1 / 3, 1 / 6)


def _combine(s, ks, weights, hw):
    """stages.stage_state with the products (w h) precomputed in ``hw``."""
    out = []
    for comp in range(len(s)):
        acc = s[comp]
        for j, w in enumerate(weights):
            if w != 0.0:
                acc = acc + hw[w] * ks[j][comp]
        out.append(acc)
    return out


def count_step(tangent_too: bool = False, observers: bool = False, swept=SWEPT) -> dict:
    """Operation tally of one RK4 step (optionally with the tangent vector,
    or the recording window's observers) for the default model, ``swept``
    the parameters that differ between trajectories."""
    p = dict(model.DEFAULTS)
    c = coefficients(p, swept)
    s0 = model.static_equilibrium(p)
    s = [Counted(v) for v in s0]
    d = [Counted(1.0 / math.sqrt(14))] * 14
    h = Counted(2 * math.pi / p["omega"] / 256, "omega" in swept)
    table = [(math.cos(x), math.sin(x)) for x in (0.0, 0.5, 0.5, 1.0)]
    Counted.tally = Counter()
    hw = {w: h * w for w in sorted({*RK4_B, 0.5, 1.0})}   # per-step scalars
    per_step_scalars = _flops(Counted.tally)
    if observers:   # lanes.observe: x_n and F at the step start, 14 accumulators
        x_n, _, force = mesh(s, c, Counted(table[0][0], False), Counted(table[0][1], False))
        w = Counted(1 / 256, False)
        for q in (x_n, force):
            cmin(q, 0.0), cmax(q, 0.0), w * q * q + 0.0
        w + 0.0
        _ = abs(x_n) <= c["b"]
        _ = [cmin(abs(s[i]) - c["b_j"], 0.0) for i in range(6)]
    ks, kds = [], []
    for st in range(4):
        y = _combine(s, ks, RK4_A[st], hw)
        C, S = Counted(table[st][0], False), Counted(table[st][1], False)   # shared table
        ks.append(derivative(y, c, C, S))
        if tangent_too:
            yd = _combine(d, kds, RK4_A[st], hw)
            kds.append(tangent(y, yd, c, C, S))
    _combine(s, ks, RK4_B, hw)
    if tangent_too:
        _combine(d, kds, RK4_B, hw)
    tally = dict(Counted.tally)
    return {"tally": tally, "flops": _flops(tally), "per_trajectory_flops": _flops(tally, True),
            "per_step_scalar_flops": per_step_scalars, "minmax": tally.get("minmax", 0)}


def count_dopri5_step() -> dict:
    """Operation tally of one attempted step of the adaptive kernel
    (``adaptive.adaptive_kernel``, DOPRI5, FSAL: 6 new right-hand sides), with
    its extra arithmetic: the forcing angle at the 5 distinct nodes by the
    Taylor series (cut per node, ``adaptive.series_terms``) and a rotation
    (``_stage_angle``), the error estimate, the error weights of the new
    state and the error norm (abs counted apart) and the step-size factor
    0.9 e^(-1/5) by Newton's method (``adaptive.inverse_root``; its bit-pattern
    first guess is integer work, not counted). The solution is the last
    stage's input (FSAL), not summed again. Per-step scalars (c h, a h, b h)
    count once, as in the RK4 count."""
    from bevel_taichi.kernels import adaptive
    from bevel_taichi.kernels.tableaus import STEP_CONTROL
    from bevel_taichi.kernels.tableaus import DOPRI5 as tab

    p = dict(model.DEFAULTS)
    c = coefficients(p)
    s = [Counted(v) for v in model.static_equilibrium(p)]
    h = Counted(2 * math.pi / p["omega"] / 184)
    C, S = Counted(1.0), Counted(0.0)
    ks = [derivative(s, c, C, S)]          # FSAL: the last stage of the step before, not counted
    Counted.tally = Counter()
    weights = {w for row in tab.a for w in row} | set(tab.b) | set(tab.b_error) | set(tab.c)
    hw = {w: h * w for w in sorted(weights - {0.0})}
    wd = Counted(p["omega"]) * h
    per_step_scalars = _flops(Counted.tally)
    Counted.tally = Counter()
    angles = {0.0: (C, S)}
    for node in tab.c[1:]:
        if node not in angles:    # adaptive.cos_sin_small + adaptive._rotate
            x = wd * node
            x2 = x * x
            cos, sin = 1.0, 1.0
            for k in range(adaptive.series_terms(node * 2 * math.pi * STEP_CONTROL.max_step_fraction), 0, -1):
                cos = 1.0 - x2 * (1.0 / ((2 * k - 1) * (2 * k))) * cos
                sin = 1.0 - x2 * (1.0 / ((2 * k) * (2 * k + 1))) * sin
            sin = x * sin
            angles[node] = (C * cos - S * sin, S * cos + C * sin)
    angle_flops = _flops(Counted.tally)
    ys = [s]
    for st in range(1, tab.stages):
        ys.append(_combine(s, ks, tab.a[st], hw))
        ks.append(derivative(ys[-1], c, *angles[tab.c[st]]))
    s_new = ys[-1]                           # FSAL: b = a[last]
    err = _combine([0.0] * len(s), ks, tab.b_error, hw)
    weights = [1.0 / (1e-12 + 1e-9 * abs(v)) for v in s_new]   # adaptive.error_weights, for the next step
    acc = 0.0
    for comp in range(len(s)):               # adaptive.error_norm (this step's weights: the same count)
        ratio = err[comp] * weights[comp]
        acc = acc + ratio * ratio
    e = acc * (1.0 / 14)
    Counted.tally["sqrt"] += 1
    e = Counted(math.sqrt(e.v))
    y = Counted((e.v + 1e-10) ** -0.2)       # adaptive.inverse_root: first guess, then Newton
    x = e + 1e-10
    for _ in range(adaptive.ROOT_NEWTON_STEPS):
        y_p = y
        for _ in range(tab.order - 1):
            y_p = y_p * y
        y = y * (float(tab.order + 1) - x * y_p) * (1.0 / tab.order)
    0.9 * y
    tally = dict(Counted.tally)
    rhs_flops = (tab.stages - 1) * count_rhs()["flops"]
    return {"tally": tally, "flops": _flops(tally) + per_step_scalars,
            "per_trajectory_flops": _flops(tally, True) + per_step_scalars,
            "per_step_scalar_flops": per_step_scalars,
            "right_hand_side_flops": rhs_flops, "angle_flops": angle_flops,
            "minmax": tally.get("minmax", 0),
            "sqrt": tally.get("sqrt", 0)}


def count_rhs() -> dict:
    p = dict(model.DEFAULTS)
    c = coefficients(p)
    s = [Counted(v) for v in model.static_equilibrium(p)]
    Counted.tally = Counter()
    derivative(s, c, Counted(1.0), Counted(0.0))
    tally = dict(Counted.tally)
    return {"tally": tally, "flops": _flops(tally), "minmax": tally.get("minmax", 0)}


def summary() -> dict:
    step = count_step()
    return {
        "rhs": count_rhs(),
        "rk4_step": step,
        "rk4_step_with_tangent": count_step(tangent_too=True),
        "rk4_step_with_observers": count_step(observers=True),
        "dopri5_step": count_dopri5_step(),
        "flops_per_rk4_step": step["flops"],
    }


def ceiling(n: int = 4096, repeats: int = 3) -> dict:
    """float64 GEMM rate of numpy's BLAS on all cores: 2 n^3 / t, best of
    ``repeats`` (after one warm-up product)."""
    rng = np.random.default_rng(0)
    a, b = rng.random((n, n)), rng.random((n, n))
    a @ b
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        a @ b
        times.append(time.perf_counter() - t0)
    best = min(times)
    return {"n": n, "seconds": times, "gflops_best": 2 * n ** 3 / best / 1e9,
            "gflops_median": 2 * n ** 3 / sorted(times)[len(times) // 2] / 1e9,
            "loadavg": os.getloadavg()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4096)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    out = summary()
    out["ceiling"] = ceiling(args.n, args.repeats)
    print(f"right-hand side: {out['rhs']['flops']} flops + {out['rhs']['minmax']} min/max "
          f"({out['rhs']['tally']})")
    for key in ("rk4_step", "rk4_step_with_tangent", "rk4_step_with_observers"):
        r = out[key]
        print(f"{key}: {r['flops']} flops, {r['per_trajectory_flops']} per trajectory "
              f"({r['per_step_scalar_flops']} per-step scalars) + {r['minmax']} min/max; {r['tally']}")
    r, r4 = out["dopri5_step"], out["rk4_step"]
    print(f"dopri5_step (adaptive kernel, attempted step): {r['flops']} flops, of them "
          f"{r['right_hand_side_flops']} in 6 right-hand sides, {r['angle_flops']} for the forcing angle "
          f"({r['flops'] / r4['flops']:.2f}x an RK4 step); {r['per_trajectory_flops']} per trajectory "
          f"({r['per_trajectory_flops'] / r4['per_trajectory_flops']:.2f}x an RK4 step's); "
          f"+ {r['minmax']} min/max, {r['sqrt']} sqrt; {r['tally']}")
    c = out["ceiling"]
    print(f"float64 ceiling: {c['gflops_best']:.1f} GFLOP/s best, {c['gflops_median']:.1f} median "
          f"({c['n']}x{c['n']} @, {', '.join(f'{t:.2f}' for t in c['seconds'])} s; "
          f"loadavg {c['loadavg'][0]:.2f})")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
