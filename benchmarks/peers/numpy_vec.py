"""numpy RK4 vectorised across trajectories: the state is a (14, n) array,
every term of the right-hand side one whole-array operation. The forcing
(cos, sin) of each stage comes from the shared per-step table (scalars
broadcast over trajectories), phases by angle addition; the observer work
is the Taichi kernel's (Poincaré x_n, the 14 window statistics, divergence
once per period). Single-threaded (numpy elementwise ufuncs are)."""

from __future__ import annotations

import numpy as np

from .common import (C_A1, C_A3, C_B, C_BJ, C_CPA, C_CPHI, C_CPSI, C_EM, C_EMW, C_FA,
                     C_FG, C_K1X, C_K2X, C_KM, C_KME, C_M1A1, C_M2A1, C_OMEGA, C_SPA, C_SPHI,
                     C_SPSI, C_T1X, C_T2X, C_TXP, N_STATE, TWO_PI, Out, Problem, coefficients,
                     fresh_stats)

NAME = "numpy (14, n) arrays"


def available() -> str:
    return ""


def gap(x, b):
    return x - np.minimum(np.maximum(x, -b), b)


class Model:
    """Per-run constants as (k, n) blocks so each term is one array op."""

    def __init__(self, coef: np.ndarray):            # coef (N_COEF, n)
        self.c = coef
        self.a = coef[C_A1:C_A3 + 1]                  # (3, n): a1, a2, -a3 applied below
        self.sign_a = np.array([1.0, 1.0, -1.0])[:, None] * self.a
        self.two_xi = np.concatenate([coef[C_T1X:C_T1X + 3], coef[C_T2X:C_T2X + 3]])
        self.k = np.concatenate([coef[C_K1X:C_K1X + 3], coef[C_K2X:C_K2X + 3]])
        # the F term of the 6 bearing equations: -mu1 a1, -mu1 a2, +mu1 a3, +mu2 a1, +mu2 a2, -mu2 a3
        sgn = np.array([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])[:, None]
        self.muF = sgn * np.concatenate([coef[C_M1A1:C_M1A1 + 3], coef[C_M2A1:C_M2A1 + 3]])

    def forcing(self, C, S):
        c = self.c
        return (C * c[C_CPSI] - S * c[C_SPSI], S * c[C_CPSI] + C * c[C_SPSI],
                C * c[C_CPHI] - S * c[C_SPHI], C * c[C_CPA] - S * c[C_SPA])

    def mesh(self, y, f):
        c = self.c
        x_n = (self.sign_a * (y[0:3] - y[3:6])).sum(axis=0) + y[6] - c[C_EM] * f[0]
        v_n = (self.sign_a * (y[7:10] - y[10:13])).sum(axis=0) + y[13] + c[C_EMW] * f[1]
        F = c[C_TXP] * v_n + (c[C_KM] + c[C_KME] * f[2]) * gap(x_n, c[C_B])
        return x_n, F

    def derivative(self, y, f):
        c = self.c
        _, F = self.mesh(y, f)
        d = np.empty_like(y)
        d[:7] = y[7:]
        d[7:13] = -self.two_xi * y[7:13] - self.k * gap(y[:6], c[C_BJ]) + self.muF * F
        d[13] = c[C_FG] - c[C_FA] * f[3] - F
        return d


def integrate(p: Problem) -> Out:
    coef = np.ascontiguousarray(coefficients(p.params).T)
    m = Model(coef)
    s = np.ascontiguousarray(p.states.T).copy()
    n_steps = p.steps_per_period
    h = TWO_PI / coef[C_OMEGA] / n_steps
    hh, h6, h3 = 0.5 * h, h / 6.0, h / 3.0
    w = 1.0 / n_steps
    poincare = np.full((p.n, p.record), np.nan)
    st = fresh_stats(p.n).T.copy()
    status = np.zeros(p.n, np.int32)
    b, bj = coef[C_B], coef[C_BJ]
    forcing = [[m.forcing(*p.table[k, j]) for j in range(4)] for k in range(n_steps)]
    for q in range(p.periods):
        recording = q >= p.transient
        for k in range(n_steps):
            f1, f2, f3, f4 = forcing[k]
            if recording:
                x_n, F = m.mesh(s, f1)
                np.minimum(st[0], x_n, out=st[0])
                np.maximum(st[1], x_n, out=st[1])
                st[2] += w * x_n * x_n
                np.minimum(st[3], F, out=st[3])
                np.maximum(st[4], F, out=st[4])
                st[5] += w * F * F
                st[6] += w
                st[7] += np.where(np.abs(x_n) <= b, w, 0.0)
                np.minimum(st[8:], np.abs(s[:6]) - bj, out=st[8:])
                if k == 0:
                    poincare[:, q - p.transient] = x_n
            k1 = m.derivative(s, f1)
            k2 = m.derivative(s + hh * k1, f2)
            k3 = m.derivative(s + hh * k2, f3)
            k4 = m.derivative(s + h * k3, f4)
            s = s + h6 * k1 + h3 * k2 + h3 * k3 + h6 * k4
        bad = ~(np.abs(s).sum(axis=0) <= p.bound)
        if bad.any():
            status[bad & (status == 0)] = 1
            s[:, bad] = 0.0
    return Out(poincare, np.ascontiguousarray(st.T), status, p.rk_steps)


class Contender:
    name = NAME

    def compile(self, p: Problem) -> float:
        return 0.0

    def run(self, p: Problem) -> Out:
        return integrate(p)


assert N_STATE == 14
