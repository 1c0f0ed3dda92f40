"""Floquet multipliers of periodic orbits, from monodromy matrices.

For a period-n orbit of the T-periodic flow, the monodromy matrix M is the
linearised flow over nT (engine.monodromy integrates it with the same
stepper, exact piecewise Jacobian). Its eigenvalues mu are the Floquet
multipliers: the orbit is stable when all |mu| < 1; a real multiplier
leaving through -1 is a period doubling, one leaving through +1 a fold
(saddle-node: the jump of a hysteresis loop), a complex pair leaving the
unit circle a Neimark–Sacker bifurcation (onset of quasi-periodic motion).
"""

from __future__ import annotations

import numpy as np

__all__ = ["REAL_TOL", "multipliers", "summarize"]

#: A multiplier counts as real when |Im mu| <= this times max(1, |mu|).
REAL_TOL = 1e-8


def multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of (..., 14, 14) matrices; NaN where a matrix is not finite."""
    m = np.asarray(monodromy, dtype=float)
    out = np.full(m.shape[:-1], np.nan + 0j)
    ok = np.isfinite(m).all(axis=(-2, -1))
    if ok.any():
        out[ok] = np.linalg.eigvals(m[ok])
    return out


def summarize(mu: np.ndarray) -> dict[str, np.ndarray]:
    """Per orbit: ``floquet_abs_max`` (largest |mu|: > 1 means unstable),
    ``floquet_neg`` (the real multiplier nearest -1) and ``floquet_pos`` (the
    real multiplier nearest +1); NaN when there is none."""
    mu = np.asarray(mu)
    real = np.abs(mu.imag) <= REAL_TOL * np.maximum(1.0, np.abs(mu))
    re = np.where(real, mu.real, np.nan)

    def nearest(target):
        dist = np.where(np.isfinite(re), np.abs(re - target), np.inf)
        idx = np.argmin(dist, axis=-1)
        val = np.take_along_axis(re, idx[..., None], axis=-1)[..., 0]
        return np.where(np.isfinite(dist).any(axis=-1), val, np.nan)

    with np.errstate(invalid="ignore"):
        abs_max = np.where(np.isfinite(mu).all(axis=-1), np.abs(mu).max(axis=-1), np.nan)
    return {"floquet_abs_max": abs_max, "floquet_neg": nearest(-1.0), "floquet_pos": nearest(1.0)}
