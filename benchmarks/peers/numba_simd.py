"""numba RK4 with trajectories as SIMD lanes.

State arrays are (14, n); ``prange`` runs over blocks of ``BLOCK``
trajectories and every RK stage is one inner loop over the block's lanes
whose body is the whole (branch-free) right-hand side, so LLVM's loop
vectoriser turns it into packed float64 arithmetic (fastmath off: no FMA
contraction, no reassociation). The forcing comes from the shared per-step
table, as in the Taichi kernel, and the observer work is the same
(Poincaré x_n, the 14 window statistics, divergence once per period).

The stage update is the two-register form: for stage j, d = f(y_j),
acc += b_j d, y_{j+1} = s + a_{j+1} h d, then s += h acc; it equals the
Butcher form up to rounding.

``vectorised(kernel)`` greps the kernel's assembly for packed double
arithmetic on ymm/zmm registers (the check the benchmark reports).
"""

from __future__ import annotations

import re
import time

import numpy as np

from .common import (C_A1, C_A2, C_A3, C_B, C_BJ, C_CPA, C_CPHI, C_CPSI, C_EM, C_EMW, C_FA,  # noqa: F401
                     C_FG, C_K1X, C_K1Y, C_K1Z, C_K2X, C_K2Y, C_K2Z, C_KM, C_KME, C_M1A1,
                     C_M1A2, C_M1A3, C_M2A1, C_M2A2, C_M2A3, C_OMEGA, C_SPA, C_SPHI, C_SPSI,
                     C_T1X, C_T1Y, C_T1Z, C_T2X, C_T2Y, C_T2Z, C_TXP, N_COEF, N_STATE, N_STATS,
                     TWO_PI, Out, Problem, coefficients, fresh_stats)

NAME = "numba SIMD lanes"
#: trajectories per block (a multiple of the 4 (ymm) / 8 (zmm) f64 lanes)
BLOCK = 16


def available() -> str:
    try:
        import numba  # noqa: F401
    except ImportError as exc:
        return f"numba not installed ({exc})"
    return ""


# Rows of the per-block work array (rows x BLOCK): one allocation with
# compile-time strides, so LLVM proves the lane loops free of aliasing
# without runtime checks (with separate arrays it gave up: no packed code).
R_S, R_YA, R_YB, R_ACC = 0, 14, 28, 42
R_CF = 56
R_H = R_CF + N_COEF
R_ST = R_H + 1
N_ROWS = R_ST + N_STATS


def _stage_source() -> str:
    """Source of ``stage(work, yr, nr, C, S, a_next, w, first)``: for every
    lane j, d = f(y) with y = work[yr:yr+14, j]; acc (+)= w d;
    work[nr:nr+14, j] = s + a_next h d."""
    acc_first = "\n".join(f"            work[R_ACC + {k}, j] = w * d{k}" for k in range(N_STATE))
    acc_add = "\n".join(f"            work[R_ACC + {k}, j] += w * d{k}" for k in range(N_STATE))
    nxt = "\n".join(f"        work[nr + {k}, j] = work[R_S + {k}, j] + ah * d{k}" for k in range(N_STATE))
    loads = "\n".join(f"        d{k} = work[yr + {k + 7}, j]" for k in range(7))
    return f"""
def stage(work, yr, nr, C, S, a_next, w, first):
    for j in range(B):
        cps = C * work[R_CF + C_CPSI, j] - S * work[R_CF + C_SPSI, j]
        sps = S * work[R_CF + C_CPSI, j] + C * work[R_CF + C_SPSI, j]
        cph = C * work[R_CF + C_CPHI, j] - S * work[R_CF + C_SPHI, j]
        cpa = C * work[R_CF + C_CPA, j] - S * work[R_CF + C_SPA, j]
        y0, y1, y2 = work[yr + 0, j], work[yr + 1, j], work[yr + 2, j]
        y3, y4, y5, y6 = work[yr + 3, j], work[yr + 4, j], work[yr + 5, j], work[yr + 6, j]
{loads}
        a1, a2, a3 = work[R_CF + C_A1, j], work[R_CF + C_A2, j], work[R_CF + C_A3, j]
        x_n = a1 * (y0 - y3) + a2 * (y1 - y4) - a3 * (y2 - y5) + y6 - work[R_CF + C_EM, j] * cps
        v_n = a1 * (d0 - d3) + a2 * (d1 - d4) - a3 * (d2 - d5) + d6 + work[R_CF + C_EMW, j] * sps
        F = (work[R_CF + C_TXP, j] * v_n
             + (work[R_CF + C_KM, j] + work[R_CF + C_KME, j] * cph) * gap(x_n, work[R_CF + C_B, j]))
        bj = work[R_CF + C_BJ, j]
        d7 = -work[R_CF + C_T1X, j] * d0 - work[R_CF + C_K1X, j] * gap(y0, bj) - work[R_CF + C_M1A1, j] * F
        d8 = -work[R_CF + C_T1Y, j] * d1 - work[R_CF + C_K1Y, j] * gap(y1, bj) - work[R_CF + C_M1A2, j] * F
        d9 = -work[R_CF + C_T1Z, j] * d2 - work[R_CF + C_K1Z, j] * gap(y2, bj) + work[R_CF + C_M1A3, j] * F
        d10 = -work[R_CF + C_T2X, j] * d3 - work[R_CF + C_K2X, j] * gap(y3, bj) + work[R_CF + C_M2A1, j] * F
        d11 = -work[R_CF + C_T2Y, j] * d4 - work[R_CF + C_K2Y, j] * gap(y4, bj) + work[R_CF + C_M2A2, j] * F
        d12 = -work[R_CF + C_T2Z, j] * d5 - work[R_CF + C_K2Z, j] * gap(y5, bj) - work[R_CF + C_M2A3, j] * F
        d13 = work[R_CF + C_FG, j] - work[R_CF + C_FA, j] * cpa - F
        ah = a_next * work[R_H, j]
        if first:
{acc_first}
        else:
{acc_add}
{nxt}
"""


def _build(block: int, fastmath: bool = False):
    from numba import njit, prange

    B = block
    # stage j reads rows Y[j], writes the next stage's input to rows Y[j+1]
    # (s + A[j+1] h k_j), and adds W[j] k_j to acc
    A = (0.5, 0.5, 1.0, 0.0)
    W = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)

    @njit(inline="always", fastmath=fastmath)
    def gap(x, b):
        return x - min(max(x, -b), b)

    scope = dict(globals(), B=B, gap=gap)
    exec(_stage_source(), scope)
    stage = njit(inline="always", fastmath=fastmath)(scope["stage"])

    @njit(parallel=True, fastmath=fastmath, cache=False)
    def sweep(coef, states, table, transient, record, bound, poincare, stats, status):
        # coef (N_COEF, n), states (14, n), stats (14, n), n a multiple of B; poincare (n, record)
        n = states.shape[1]
        n_steps = table.shape[0]
        w = 1.0 / n_steps
        for g in prange(n // B):
            base = g * B
            work = np.empty((N_ROWS, B))
            for j in range(B):
                for k in range(N_COEF):
                    work[R_CF + k, j] = coef[k, base + j]
                for k in range(N_STATE):
                    work[R_S + k, j] = states[k, base + j]
                work[R_H, j] = TWO_PI / work[R_CF + C_OMEGA, j] / n_steps
                for k in range(N_STATS):
                    work[R_ST + k, j] = stats[k, base + j]
            for q in range(transient + record):
                recording = q >= transient
                for m in range(n_steps):
                    if recording:
                        C0, S0 = table[m, 0, 0], table[m, 0, 1]
                        for j in range(B):
                            cps = C0 * work[R_CF + C_CPSI, j] - S0 * work[R_CF + C_SPSI, j]
                            sps = S0 * work[R_CF + C_CPSI, j] + C0 * work[R_CF + C_SPSI, j]
                            cph = C0 * work[R_CF + C_CPHI, j] - S0 * work[R_CF + C_SPHI, j]
                            a1, a2, a3 = work[R_CF + C_A1, j], work[R_CF + C_A2, j], work[R_CF + C_A3, j]
                            x_n = (a1 * (work[0, j] - work[3, j]) + a2 * (work[1, j] - work[4, j])
                                   - a3 * (work[2, j] - work[5, j]) + work[6, j]
                                   - work[R_CF + C_EM, j] * cps)
                            v_n = (a1 * (work[7, j] - work[10, j]) + a2 * (work[8, j] - work[11, j])
                                   - a3 * (work[9, j] - work[12, j]) + work[13, j]
                                   + work[R_CF + C_EMW, j] * sps)
                            b = work[R_CF + C_B, j]
                            F = (work[R_CF + C_TXP, j] * v_n
                                 + (work[R_CF + C_KM, j] + work[R_CF + C_KME, j] * cph) * gap(x_n, b))
                            work[R_ST + 0, j] = min(work[R_ST + 0, j], x_n)
                            work[R_ST + 1, j] = max(work[R_ST + 1, j], x_n)
                            work[R_ST + 2, j] += w * x_n * x_n
                            work[R_ST + 3, j] = min(work[R_ST + 3, j], F)
                            work[R_ST + 4, j] = max(work[R_ST + 4, j], F)
                            work[R_ST + 5, j] += w * F * F
                            work[R_ST + 6, j] += w
                            work[R_ST + 7, j] += w if abs(x_n) <= b else 0.0
                            bj = work[R_CF + C_BJ, j]
                            for k in range(6):
                                work[R_ST + 8 + k, j] = min(work[R_ST + 8 + k, j], abs(work[k, j]) - bj)
                            if m == 0:
                                poincare[base + j, q - transient] = x_n
                    stage(work, R_S, R_YA, table[m, 0, 0], table[m, 0, 1], A[0], W[0], True)
                    stage(work, R_YA, R_YB, table[m, 1, 0], table[m, 1, 1], A[1], W[1], False)
                    stage(work, R_YB, R_YA, table[m, 2, 0], table[m, 2, 1], A[2], W[2], False)
                    stage(work, R_YA, R_YB, table[m, 3, 0], table[m, 3, 1], A[3], W[3], False)
                    for k in range(N_STATE):
                        for j in range(B):
                            work[R_S + k, j] += work[R_H, j] * work[R_ACC + k, j]
                for j in range(B):
                    norm = 0.0
                    for k in range(N_STATE):
                        norm += abs(work[k, j])
                    if not norm <= bound:
                        if status[base + j] == 0:
                            status[base + j] = 1
                        for k in range(N_STATE):
                            work[k, j] = 0.0
            for j in range(B):
                for k in range(N_STATE):
                    states[k, base + j] = work[R_S + k, j]
                for k in range(N_STATS):
                    stats[k, base + j] = work[R_ST + k, j]

    return sweep


_PACKED = re.compile(r"\bv(add|sub|mul|max|min)pd\s+%?([yz]mm)")


def packed_ops(asm: str) -> dict:
    """Count packed-double add/sub/mul/min/max instructions by register width."""
    out = {"ymm": 0, "zmm": 0}
    for m in _PACKED.finditer(asm):
        out[m.group(2)] += 1
    return out


class Contender:
    def __init__(self, block: int = BLOCK, fastmath: bool = False):
        self.block = block
        self.name = f"{NAME} (block {block}{', fastmath' if fastmath else ''})"
        self.kernel = _build(block, fastmath)

    def _call(self, p: Problem) -> Out:
        B = self.block
        n = -(-p.n // B) * B
        pad = np.concatenate([np.arange(p.n), np.full(n - p.n, p.n - 1)]).astype(np.intp)
        coef = np.ascontiguousarray(coefficients(p.params)[pad].T)
        states = np.ascontiguousarray(p.states[pad].T)
        stats = np.ascontiguousarray(fresh_stats(n).T)
        poincare = np.full((n, p.record), np.nan)
        status = np.zeros(n, np.int32)
        self.kernel(coef, states, p.table, p.transient, p.record, p.bound, poincare, stats, status)
        return Out(poincare[: p.n], np.ascontiguousarray(stats.T[: p.n]), status[: p.n], p.rk_steps)

    def compile(self, p: Problem) -> float:
        t0 = time.perf_counter()
        self._call(p.subset(slice(0, 2)))
        return time.perf_counter() - t0

    def run(self, p: Problem) -> Out:
        return self._call(p)

    def asm_check(self) -> dict:
        """Packed-double instruction counts in the compiled kernel."""
        asm = "\n".join(self.kernel.inspect_asm().values())
        return packed_ops(asm)
