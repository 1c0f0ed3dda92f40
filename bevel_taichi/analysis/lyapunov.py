"""Quantities derived from Lyapunov spectra.

The exponents themselves are computed in the kernels (engine.integrate with
``lyapunov`` for the largest, engine.lyapunov_spectrum for all 14), per unit
of dimensionless time.
"""

from __future__ import annotations

import numpy as np

__all__ = ["kaplan_yorke", "with_error"]


def kaplan_yorke(exponents) -> float:
    """Kaplan–Yorke (Lyapunov) dimension D = j + (l_1 + ... + l_j)/|l_{j+1}|,
    j the largest index with a non-negative partial sum (Kaplan & Yorke 1979;
    Frederickson et al. 1983). 0 when l_1 < 0, the full dimension when every
    partial sum is non-negative; NaN for non-finite input."""
    lam = np.sort(np.asarray(exponents, dtype=float))[::-1]
    if not np.isfinite(lam).all():
        return float("nan")
    sums = np.cumsum(lam)
    if sums[0] < 0:
        return 0.0
    nonneg = np.nonzero(sums >= 0)[0]
    j = int(nonneg[-1]) + 1            # number of exponents in the partial sum
    if j == len(lam):
        return float(j)
    return j + sums[j - 1] / abs(lam[j])


def with_error(block_sums, block_periods, period) -> tuple[np.ndarray, np.ndarray]:
    """Largest exponent and its standard error from per-block log growth.

    The recorded window is cut into n_b >= 2 blocks; block i contributes the
    sum s_i of the tangent vector's log growth (the Benettin renormalisation
    logs, as the kernels sum them over the whole window) over n_i forcing
    periods of length ``period``. Block estimates l_i = s_i / (n_i T); the
    exponent is the time-weighted mean l = sum s_i / sum(n_i T), the same
    number as one sum over the window; its standard error is the weighted
    batch-means error se = sqrt(n_b / (n_b - 1) * sum w_i^2 (l_i - l)^2),
    w_i = n_i / sum n_i, which for equal blocks is std(l_i, ddof=1) /
    sqrt(n_b) (Bessel's correction; batch means, e.g. Flyvbjerg & Petersen
    1989, J. Chem. Phys. 91, 461).

    ``block_sums``: (..., n_b); ``block_periods``: int or (n_b,) periods per
    block (> 0); ``period``: the forcing period T, broadcastable to the
    leading shape. Returns (lle, se) per unit time, of the leading shape;
    NaN where any block sum is not finite.

    Limits: blocks must be longer than the correlation time of the local
    growth rates, else se is too small (a periodic orbit's growth repeats
    each period, so any block of whole periods is fine; for chaos use
    blocks of tens of periods). With few blocks se itself is uncertain
    (relative error about 1 / sqrt(2 (n_b - 1))): use n_b >= 8.
    """
    s = np.asarray(block_sums, dtype=float)
    if s.ndim == 0 or s.shape[-1] < 2:
        raise ValueError("block_sums needs at least 2 blocks along its last axis")
    n_i = np.broadcast_to(np.asarray(block_periods, dtype=float), s.shape[-1:])
    if np.any(n_i <= 0):
        raise ValueError("block_periods must be > 0")
    t = np.asarray(period, dtype=float)
    if np.any(t <= 0):
        raise ValueError("period must be > 0")
    n_b = s.shape[-1]
    w = n_i / n_i.sum()
    with np.errstate(invalid="ignore"):
        lle = s.sum(axis=-1) / (n_i.sum() * t)
        blocks = s / (n_i * np.asarray(t)[..., None])
        var = n_b / (n_b - 1) * (w * w * (blocks - lle[..., None]) ** 2).sum(axis=-1)
    return lle, np.sqrt(var)
