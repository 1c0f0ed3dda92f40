"""Quantities derived from Lyapunov spectra.

The exponents themselves are computed in the kernels (engine.integrate with
``lyapunov`` for the largest, engine.lyapunov_spectrum for all 14), per unit
of dimensionless time.
"""

from __future__ import annotations

import numpy as np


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
