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


def logistic_orbit(r, p, iterations=3000, x0=0.3):
    """The p-cycle (array of its p points) reached from x0 by iterating and
    then Newton-polishing x = f^p(x); None when no cycle of least period p
    is found there."""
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
    pts = [x]
    for _ in range(p):
        pts.append(r * pts[-1] * (1 - pts[-1]))
    pts = np.array(pts)
    if abs(pts[-1] - x) > 1e-10 or (np.abs(pts[1:-1] - x) < 1e-9).any():
        return None  # not a cycle, or a shorter one
    return pts[:-1]


def logistic_cycle(r, p, **kw):
    """Multipliers (1-element complex array: prod f'(x_i) over the cycle) of
    ``logistic_orbit``; None where there is no such cycle."""
    pts = logistic_orbit(r, p, **kw)
    if pts is None:
        return None
    return np.array([np.prod(r * (1 - 2 * pts)) + 0j])


def delayed_logistic_multipliers(a):
    """Eigenvalues at the fixed point x* = 1 - 1/a of (x, y) -> (a x (1 - y), x)."""
    xs = 1 - 1 / a
    jac = np.array([[a * (1 - xs), -a * xs], [1.0, 0.0]])
    return np.linalg.eigvals(jac).astype(complex)
