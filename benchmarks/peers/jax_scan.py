"""JAX: one trajectory's RK4 step written on scalars, ``vmap`` over the
trajectories, ``lax.scan`` over the steps of a period (the shared forcing
table is the scanned input) and over the periods (the Poincaré sample is the
scan output), all under one ``jit``; float64 (jax_enable_x64). The observer
work is the Taichi kernel's (window statistics in the recording window,
divergence once per period). Compile time is lower + compile of the jitted
function, measured separately from the run."""

from __future__ import annotations

import time

import numpy as np

from .common import (C_A1, C_A2, C_A3, C_B, C_BJ, C_CPA, C_CPHI, C_CPSI, C_EM, C_EMW, C_FA,
                     C_FG, C_K1X, C_K1Y, C_K1Z, C_K2X, C_K2Y, C_K2Z, C_KM, C_KME, C_M1A1,
                     C_M1A2, C_M1A3, C_M2A1, C_M2A2, C_M2A3, C_OMEGA, C_SPA, C_SPHI, C_SPSI,
                     C_T1X, C_T1Y, C_T1Z, C_T2X, C_T2Y, C_T2Z, C_TXP, TWO_PI, Out, Problem,
                     coefficients, fresh_stats)

NAME = "jax vmap + lax.scan"


def available() -> str:
    try:
        import jax  # noqa: F401
    except Exception as exc:  # ImportError, or a broken jaxlib
        return f"jax not usable ({type(exc).__name__}: {exc})"
    return ""


def _build(transient: int, record: int):
    import jax
    import jax.numpy as jnp
    from jax import lax

    jax.config.update("jax_enable_x64", True)

    def gap(x, b):
        return x - jnp.minimum(jnp.maximum(x, -b), b)

    def forcing(c, C, S):
        return (C * c[C_CPSI] - S * c[C_SPSI], S * c[C_CPSI] + C * c[C_SPSI],
                C * c[C_CPHI] - S * c[C_SPHI], C * c[C_CPA] - S * c[C_SPA])

    def mesh(s, c, f):
        x_n = (c[C_A1] * (s[0] - s[3]) + c[C_A2] * (s[1] - s[4]) - c[C_A3] * (s[2] - s[5])
               + s[6] - c[C_EM] * f[0])
        v_n = (c[C_A1] * (s[7] - s[10]) + c[C_A2] * (s[8] - s[11]) - c[C_A3] * (s[9] - s[12])
               + s[13] + c[C_EMW] * f[1])
        return x_n, c[C_TXP] * v_n + (c[C_KM] + c[C_KME] * f[2]) * gap(x_n, c[C_B])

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

    def axpy(s, d, a):
        return tuple(si + a * di for si, di in zip(s, d))

    def rk4(s, c, h, tab):
        f = [forcing(c, tab[j, 0], tab[j, 1]) for j in range(4)]
        k1 = derivative(s, c, f[0])
        k2 = derivative(axpy(s, k1, 0.5 * h), c, f[1])
        k3 = derivative(axpy(s, k2, 0.5 * h), c, f[2])
        k4 = derivative(axpy(s, k3, h), c, f[3])
        h6, h3 = h / 6.0, h / 3.0
        return tuple(s[i] + h6 * k1[i] + h3 * k2[i] + h3 * k3[i] + h6 * k4[i] for i in range(14))

    def observe(st, s, c, tab, w):
        x_n, F = mesh(s, c, forcing(c, tab[0, 0], tab[0, 1]))
        bj = c[C_BJ]
        return (jnp.minimum(st[0], x_n), jnp.maximum(st[1], x_n), st[2] + w * x_n * x_n,
                jnp.minimum(st[3], F), jnp.maximum(st[4], F), st[5] + w * F * F,
                st[6] + w, st[7] + jnp.where(jnp.abs(x_n) <= c[C_B], w, 0.0),
                *(jnp.minimum(st[8 + i], jnp.abs(s[i]) - bj) for i in range(6)))

    def trajectory(s, c, st, table, bound):
        n_steps = table.shape[0]
        h = TWO_PI / c[C_OMEGA] / n_steps
        w = 1.0 / n_steps

        def check(s, bad):
            ok = sum(jnp.abs(x) for x in s) <= bound
            return tuple(jnp.where(ok, x, 0.0) for x in s), bad | ~ok

        def plain_period(carry, _):
            s, bad = carry
            s = lax.scan(lambda s, tab: (rk4(s, c, h, tab), None), s, table)[0]
            return check(s, bad), None

        def recorded_period(carry, _):
            s, st, bad = carry

            def step(cs, tab):
                s, st = cs
                st = observe(st, s, c, tab, w)
                return (rk4(s, c, h, tab), st), None

            x0 = mesh(s, c, forcing(c, table[0, 0, 0], table[0, 0, 1]))[0]
            s, st = lax.scan(step, (s, st), table)[0]
            s, bad = check(s, bad)
            return (s, st, bad), x0

        s, st = tuple(s), tuple(st)
        bad = jnp.array(False)
        (s, bad), _ = lax.scan(plain_period, (s, bad), None, length=transient)
        (s, st, bad), poincare = lax.scan(recorded_period, (s, st, bad), None, length=record)
        return s, st, bad, poincare

    def batched(s, c, st, table, bound):
        # s, c, st: tuples of (n,) columns, so every state component is its own array
        one = lambda s, c, st: trajectory(s, c, st, table, bound)  # noqa: E731
        return jax.vmap(one)(s, c, st)

    return jax.jit(batched)


class Contender:
    name = NAME

    def __init__(self):
        self._compiled: dict = {}
        self.compile_seconds = 0.0

    def _args(self, p: Problem):
        import jax.numpy as jnp

        cols = lambda a: tuple(jnp.asarray(np.ascontiguousarray(col)) for col in a.T)  # noqa: E731
        return (cols(p.states), cols(coefficients(p.params)), cols(fresh_stats(p.n)),
                jnp.asarray(p.table), float(p.bound))

    def _get(self, p: Problem):
        """The compiled executable for this shape; compile time on a miss."""
        key = (p.n, p.transient, p.record, p.steps_per_period)
        if key not in self._compiled:
            t0 = time.perf_counter()
            self._compiled[key] = _build(p.transient, p.record).lower(*self._args(p)).compile()
            self.compile_seconds = time.perf_counter() - t0
        return self._compiled[key]

    def compile(self, p: Problem) -> float:
        """jit compile for the full problem's shapes (XLA specialises on n)."""
        self._get(p)
        return self.compile_seconds

    def run(self, p: Problem) -> Out:
        fn = self._get(p)
        s, st, bad, poincare = fn(*self._args(p))
        poincare = np.asarray(poincare.block_until_ready())
        return Out(poincare,
                   np.stack([np.asarray(x) for x in st], axis=1), np.asarray(bad).astype(np.int32),
                   p.rk_steps)
