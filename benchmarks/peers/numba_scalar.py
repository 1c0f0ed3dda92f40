"""numba ``prange`` RK4, one trajectory per iteration, the 14 states as local
scalars (tuples). Two variants:

* ``trig``  -- the right-hand side is f(t, s) and evaluates cos/sin of
  omega t + phase with math.cos/sin at every stage (4 calls per stage, 16 per
  step): what a user would write;
* ``table`` -- the forcing (cos, sin) of each stage comes from the per-step
  table shared by all trajectories, phases by angle addition: exactly the
  Taichi kernel's arithmetic.

Both do the Taichi kernel's observer work (Poincaré x_n and the 14 window
statistics in the recording window, divergence check once per period).
"""

from __future__ import annotations

import time

import numpy as np

from .common import C_B, C_BJ, C_OMEGA, N_STATE, N_STATS, TWO_PI, Out, Problem, fresh_stats

NAME = "numba prange scalar"


def available() -> str:
    try:
        import numba  # noqa: F401
    except ImportError as exc:
        return f"numba not installed ({exc})"
    return ""


def _build(trig: bool, fastmath: bool = False):
    from numba import njit, prange

    from . import numba_rhs as r

    @njit(parallel=True, fastmath=fastmath, cache=False)
    def sweep(coef, states, table, transient, record, bound, poincare, stats, status):
        n = states.shape[0]
        n_steps = table.shape[0]
        for i in prange(n):
            c = r.coef_tuple(coef[i])
            s = r.state_tuple(states[i])
            h = TWO_PI / c[C_OMEGA] / n_steps
            hh, h6, h3 = 0.5 * h, h / 6.0, h / 3.0
            w = 1.0 / n_steps
            b, bj = c[C_B], c[C_BJ]
            xmin, xmax, xsq = np.inf, -np.inf, 0.0
            fmin, fmax, fsq = np.inf, -np.inf, 0.0
            wsum, sep = 0.0, 0.0
            g0 = g1 = g2 = g3 = g4 = g5 = np.inf
            st = 0
            for q in range(transient + record):
                recording = q >= transient
                for m in range(n_steps):
                    if trig:
                        t = (q * n_steps + m) * h
                        f1 = r.forcing_trig(c, t)
                        f2 = r.forcing_trig(c, t + hh)
                        f4 = r.forcing_trig(c, t + h)
                        f3 = r.forcing_trig(c, t + hh)
                    else:
                        f1 = r.forcing_table(c, table[m, 0, 0], table[m, 0, 1])
                        f2 = r.forcing_table(c, table[m, 1, 0], table[m, 1, 1])
                        f3 = r.forcing_table(c, table[m, 2, 0], table[m, 2, 1])
                        f4 = r.forcing_table(c, table[m, 3, 0], table[m, 3, 1])
                    if recording:
                        x_n, F = r.mesh(s, c, f1)
                        xmin, xmax, xsq = min(xmin, x_n), max(xmax, x_n), xsq + w * x_n * x_n
                        fmin, fmax, fsq = min(fmin, F), max(fmax, F), fsq + w * F * F
                        wsum += w
                        if abs(x_n) <= b:
                            sep += w
                        g0, g1, g2 = min(g0, abs(s[0]) - bj), min(g1, abs(s[1]) - bj), min(g2, abs(s[2]) - bj)
                        g3, g4, g5 = min(g3, abs(s[3]) - bj), min(g4, abs(s[4]) - bj), min(g5, abs(s[5]) - bj)
                        if m == 0:
                            poincare[i, q - transient] = x_n
                    k1 = r.derivative(s, c, f1)
                    k2 = r.derivative(r.axpy(s, k1, hh), c, f2)
                    k3 = r.derivative(r.axpy(s, k2, hh), c, f3)
                    k4 = r.derivative(r.axpy(s, k3, h), c, f4)
                    s = r.rk4_combine(s, k1, k2, k3, k4, h6, h3)
                if not r.norm1(s) <= bound:
                    if st == 0:
                        st = 1
                    s = r.ZERO_STATE
            out = (xmin, xmax, xsq, fmin, fmax, fsq, wsum, sep, g0, g1, g2, g3, g4, g5)
            for k in range(N_STATS):
                stats[i, k] = out[k]
            for k in range(N_STATE):
                states[i, k] = s[k]
            status[i] = st

    return sweep


class Contender:
    def __init__(self, trig: bool, fastmath: bool = False):
        self.trig = trig
        self.name = f"{NAME} ({'math.cos/sin' if trig else 'table'}{', fastmath' if fastmath else ''})"
        self.kernel = _build(trig, fastmath)

    def _call(self, p: Problem) -> Out:
        from .common import coefficients

        states = p.states.copy()
        poincare = np.full((p.n, p.record), np.nan)
        stats = fresh_stats(p.n)
        status = np.zeros(p.n, np.int32)
        self.kernel(coefficients(p.params), states, p.table, p.transient, p.record, p.bound,
                    poincare, stats, status)
        return Out(poincare, stats, status, p.rk_steps)

    def compile(self, p: Problem) -> float:
        t0 = time.perf_counter()
        self._call(p.subset(slice(0, 2)))
        return time.perf_counter() - t0

    def run(self, p: Problem) -> Out:
        return self._call(p)
