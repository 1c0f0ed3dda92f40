"""Known-answer maps for the analysis tests: the logistic map (samples,
per-step log-derivatives, cycles and their multipliers), the delayed
logistic map and circle rotations."""

from __future__ import annotations

import numpy as np

GOLDEN = (1 + np.sqrt(5)) / 2


def logistic(r, n=64, x0=0.3, transient=4000):
    """Samples of x_{k+1} = r x_k (1 - x_k) after a transient; r may be an array."""
    r = np.asarray(r, dtype=float)
    x = np.full(r.shape, x0)
    for _ in range(transient):
        x = r * x * (1 - x)
    out = np.empty(r.shape + (n,))
    for k in range(n):
        x = r * x * (1 - x)
        out[..., k] = x
    return out


def logistic_log_growth(r, samples):
    """ln |f'(x_k)| = ln |r (1 - 2 x_k)| per sample: the exponent's summands."""
    r = np.asarray(r, dtype=float)[..., None]
    return np.log(np.abs(r * (1 - 2 * samples)))


def rotation(rho, n=64, phase=0.0):
    return np.cos(2 * np.pi * rho * np.arange(n) + phase)


def logistic_cycle(r, p, iterations=3000, x0=0.3):
    """Multipliers (1-element complex array) of the p-cycle reached from x0
    by iterating and then Newton-polishing x = f^p(x); None when no cycle of
    least period p is found there."""
    x = x0
    for _ in range(iterations):
        x = r * x * (1 - x)
    for _ in range(60):
        y, d = x, 1.0
        for _ in range(p):
            d *= r * (1 - 2 * y)
            y = r * y * (1 - y)
        if d == 1.0:
            return None
        step = (y - x) / (1.0 - d)
        x += step
        if not np.isfinite(x) or abs(x) > 2:
            return None
        if abs(step) < 1e-15:
            break
    y, mult = x, 1.0
    for j in range(1, p + 1):
        mult *= r * (1 - 2 * y)
        y = r * y * (1 - y)
        if j < p and abs(y - x) < 1e-9:
            return None  # a shorter cycle: not least period p
    if abs(y - x) > 1e-10:
        return None
    return np.array([mult + 0j])


def delayed_logistic_multipliers(a):
    """Eigenvalues at the fixed point x* = 1 - 1/a of (x, y) -> (a x (1 - y), x)."""
    xs = 1 - 1 / a
    jac = np.array([[a * (1 - xs), -a * xs], [1.0, 0.0]])
    return np.linalg.eigvals(jac).astype(complex)
