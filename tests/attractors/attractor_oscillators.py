"""Small numpy integrators of textbook oscillators for the attractor tests
(independent of the package's kernels), vectorised over many initial
conditions: a hardening Duffing oscillator in its hysteresis band, with
its largest Lyapunov exponent where asked, and a forced oscillator with a
dead zone (the bearings' clearance) whose orbits form a neutral family."""

from __future__ import annotations

import numpy as np

#: x'' + DELTA x' + x + BETA x^3 = GAMMA cos(w t): bistable (two P1 orbits) at w = 1.8, monostable at w = 0.5.
DELTA, BETA, GAMMA = 0.1, 0.2, 1.0


def duffing_samples(x0, v0, w: float, *, transient: int = 150, record: int = 32, steps: int = 64):
    """Poincaré samples ``(n, 2, record)`` (x, v at t = k 2 pi / w after
    ``transient`` periods) of the Duffing oscillator from each (x0, v0),
    classical RK4 with ``steps`` steps per forcing period."""
    x, v = np.array(x0, dtype=float), np.array(v0, dtype=float)
    h = 2 * np.pi / w / steps

    def f(t, x, v):
        return v, GAMMA * np.cos(w * t) - DELTA * v - x - BETA * x ** 3

    out = np.empty(x.shape + (2, record))
    t = 0.0
    for period in range(transient + record):
        if period >= transient:
            out[..., 0, period - transient], out[..., 1, period - transient] = x, v
        for _ in range(steps):
            k1 = f(t, x, v)
            k2 = f(t + h / 2, x + h / 2 * k1[0], v + h / 2 * k1[1])
            k3 = f(t + h / 2, x + h / 2 * k2[0], v + h / 2 * k2[1])
            k4 = f(t + h, x + h * k3[0], v + h * k3[1])
            x = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            t += h
        t = (period + 1) * 2 * np.pi / w   # no drift of the phase
    return out


def _rk4_periods(f, jac, x, v, w: float, periods: int, steps: int, record_from: int):
    """RK4 of x'' = f(t, x, v) with its tangent (dx, dv)' = (dv, J (dx, dv)),
    the tangent renormalised every period (Benettin et al. 1980): samples
    ``(n, 2, periods - record_from)`` of the periods from ``record_from`` on
    and the largest exponent per unit time over them, with its standard
    error from per-period log growths (batch means of 8 blocks)."""
    h = 2 * np.pi / w / steps
    dx, dv = np.ones_like(x) / np.sqrt(2), np.ones_like(x) / np.sqrt(2)
    out = np.empty(x.shape + (2, periods - record_from))
    growth = np.zeros(x.shape + (periods - record_from,))

    def rhs(t, s):
        x, v, dx, dv = s
        jx, jv = jac(t, x, v)
        return v, f(t, x, v), dv, jx * dx + jv * dv

    for period in range(periods):
        if period >= record_from:
            out[..., 0, period - record_from], out[..., 1, period - record_from] = x, v
        t = period * 2 * np.pi / w
        s = (x, v, dx, dv)
        for _ in range(steps):
            k1 = rhs(t, s)
            k2 = rhs(t + h / 2, tuple(a + h / 2 * b for a, b in zip(s, k1)))
            k3 = rhs(t + h / 2, tuple(a + h / 2 * b for a, b in zip(s, k2)))
            k4 = rhs(t + h, tuple(a + h * b for a, b in zip(s, k3)))
            s = tuple(a + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4))
            t += h
        x, v, dx, dv = s
        norm = np.hypot(dx, dv)
        if period >= record_from:
            growth[..., period - record_from] = np.log(norm)
        dx, dv = dx / norm, dv / norm
    T = 2 * np.pi / w
    lle = growth.mean(axis=-1) / T
    blocks = growth.reshape(x.shape + (8, -1)).mean(axis=-1) / T
    se = blocks.std(axis=-1, ddof=1) / np.sqrt(8)
    return out, lle, se


def duffing_with_lle(x0, v0, w: float, *, transient: int = 100, record: int = 32, steps: int = 32):
    """The Duffing oscillator above with its largest exponent: (samples
    ``(n, 2, record)``, lle, lle_se), the tangent aligned over the
    transient's second half."""
    def f(t, x, v):
        return GAMMA * np.cos(w * t) - DELTA * v - x - BETA * x ** 3

    def jac(t, x, v):
        return -1.0 - 3 * BETA * x ** 2, -DELTA + 0 * x

    return _rk4_periods(f, jac, np.array(x0, float), np.array(v0, float), w, transient + record, steps, transient)


#: x'' + C x' + K f(x; B) = G cos(W t), f the dead zone of the bearings
#: (0 for |x| <= B): a forced orbit that stays inside the clearance can be
#: shifted along it and stays an orbit, so the P1 orbits form a family
#: x(t) = x0 + X cos(W t - phase), |x0| < B - X, each with a multiplier 1.
C, K, B, G, W = 0.3, 1.0, 1.0, 0.1, 1.0


def dead_zone_samples(x0, v0, *, transient: int = 60, record: int = 32, steps: int = 32):
    """(samples ``(n, 2, record)``, lle, lle_se) of the dead-zone oscillator."""
    def f(t, x, v):
        return G * np.cos(W * t) - C * v - K * np.where(x > B, x - B, np.where(x < -B, x + B, 0.0))

    def jac(t, x, v):
        return -K * (np.abs(x) > B), -C + 0 * x

    return _rk4_periods(f, jac, np.array(x0, float), np.array(v0, float), W, transient + record, steps, transient)


def logistic(r, x0, n, skip=500):
    """n samples of x -> r x (1 - x) from each start ``x0`` (array-like)
    after ``skip`` iterations; ``r`` broadcasts against the starts."""
    x = np.array(x0, dtype=float)
    for _ in range(skip):
        x = r * x * (1 - x)
    out = np.empty(x.shape + (n,))
    for k in range(n):
        out[..., k] = x
        x = r * x * (1 - x)
    return out
