"""Small numpy integrators of textbook oscillators for the attractor tests
(independent of the package's kernels): a hardening Duffing oscillator in
its hysteresis band, vectorised over many initial conditions."""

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
