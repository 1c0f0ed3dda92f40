"""The model's right-hand side for numba, on scalars (one trajectory).

State and constants are tuples of float64 (``s`` 14 entries, ``c`` the
common.N_COEF per-trajectory constants), so numba keeps them in registers.
The forcing enters as (cos_psi, sin_psi, cos_phi, cos_pa) =
(cos(wt+psi1), sin(wt+psi1), cos(wt+phi), cos(wt+phi_a)); a caller gets
them either by math.cos/sin of the stage time (:func:`forcing_trig`) or by
angle addition from the shared table (:func:`forcing_table`), as the Taichi
kernel does. Equations: docs/model.md.
"""

from __future__ import annotations

import math

from numba import njit

from .common import (C_A1, C_A2, C_A3, C_B, C_BJ, C_CPA, C_CPHI, C_CPSI, C_EM, C_EMW, C_FA,
                     C_FG, C_K1X, C_K1Y, C_K1Z, C_K2X, C_K2Y, C_K2Z, C_KM, C_KME, C_M1A1,
                     C_M1A2, C_M1A3, C_M2A1, C_M2A2, C_M2A3, C_OMEGA, C_PHI, C_PHIA, C_PSI1,
                     C_SPA, C_SPHI, C_SPSI, C_T1X, C_T1Y, C_T1Z, C_T2X, C_T2Y, C_T2Z, C_TXP,
                     N_COEF, N_STATE)

inline = njit(inline="always", fastmath=False, cache=False)


def _tuple_of(n: int):
    """An inlined function r -> (r[0], ..., r[n-1]) (array row to tuple)."""
    src = f"def as_tuple(r):\n    return ({', '.join(f'r[{j}]' for j in range(n))},)\n"
    scope: dict = {}
    exec(src, scope)
    return inline(scope["as_tuple"])


coef_tuple = _tuple_of(N_COEF)
state_tuple = _tuple_of(N_STATE)


@inline
def gap(x, b):
    return x - min(max(x, -b), b)


@inline
def forcing_trig(c, t):
    wt = c[C_OMEGA] * t
    return (math.cos(wt + c[C_PSI1]), math.sin(wt + c[C_PSI1]),
            math.cos(wt + c[C_PHI]), math.cos(wt + c[C_PHIA]))


@inline
def forcing_table(c, C, S):
    return (C * c[C_CPSI] - S * c[C_SPSI], S * c[C_CPSI] + C * c[C_SPSI],
            C * c[C_CPHI] - S * c[C_SPHI], C * c[C_CPA] - S * c[C_SPA])


@inline
def mesh(s, c, f):
    """(x_n, F) at state s, forcing f."""
    x_n = (c[C_A1] * (s[0] - s[3]) + c[C_A2] * (s[1] - s[4]) - c[C_A3] * (s[2] - s[5])
           + s[6] - c[C_EM] * f[0])
    v_n = (c[C_A1] * (s[7] - s[10]) + c[C_A2] * (s[8] - s[11]) - c[C_A3] * (s[9] - s[12])
           + s[13] + c[C_EMW] * f[1])
    force = c[C_TXP] * v_n + (c[C_KM] + c[C_KME] * f[2]) * gap(x_n, c[C_B])
    return x_n, force


@inline
def derivative(s, c, f):
    _, F = mesh(s, c, f)
    bj = c[C_BJ]
    return (s[7], s[8], s[9], s[10], s[11], s[12], s[13],
            -c[C_T1X] * s[7] - c[C_K1X] * gap(s[0], bj) - c[C_M1A1] * F,
            -c[C_T1Y] * s[8] - c[C_K1Y] * gap(s[1], bj) - c[C_M1A2] * F,
            -c[C_T1Z] * s[9] - c[C_K1Z] * gap(s[2], bj) + c[C_M1A3] * F,
            -c[C_T2X] * s[10] - c[C_K2X] * gap(s[3], bj) + c[C_M2A1] * F,
            -c[C_T2Y] * s[11] - c[C_K2Y] * gap(s[4], bj) + c[C_M2A2] * F,
            -c[C_T2Z] * s[12] - c[C_K2Z] * gap(s[5], bj) - c[C_M2A3] * F,
            c[C_FG] - c[C_FA] * f[3] - F)


def _axpy_src():
    terms = ", ".join(f"s[{k}] + h * d[{k}]" for k in range(N_STATE))
    comb = ", ".join(f"s[{k}] + h6 * k1[{k}] + h3 * k2[{k}] + h3 * k3[{k}] + h6 * k4[{k}]"
                     for k in range(N_STATE))
    absum = " + ".join(f"abs(s[{k}])" for k in range(N_STATE))
    return (f"def axpy(s, d, h):\n    return ({terms},)\n"
            f"def rk4_combine(s, k1, k2, k3, k4, h6, h3):\n    return ({comb},)\n"
            f"def norm1(s):\n    return {absum}\n")


_scope: dict = {}
exec(_axpy_src(), _scope)
axpy = inline(_scope["axpy"])                 # s + h d
rk4_combine = inline(_scope["rk4_combine"])   # s + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4 (kernel's order)
norm1 = inline(_scope["norm1"])
ZERO_STATE = (0.0,) * N_STATE
