"""The 0-1 test for chaos on a sample sequence (Gottwald & Melbourne).

For samples phi_j (j = 1..N) and a frequency c the translation variables

    p_c(n) = sum_{j<=n} phi_j cos(j c),   q_c(n) = sum_{j<=n} phi_j sin(j c)

stay bounded for regular (periodic or quasi-periodic) dynamics and behave
like a Brownian motion, mean-square displacement growing linearly in n, for
chaotic dynamics (Gottwald & Melbourne 2004, Proc. R. Soc. A 460, 603-611).
The correlation method (Gottwald & Melbourne 2009, SIAM J. Appl. Dyn. Syst.
8, 129-145): M_c(n) = mean_j |z_c(j + n) - z_c(j)|^2 (z = p + i q, the mean
over the N - n available j) for n = 1..n_cut = N // 10; K_c the correlation
coefficient of M_c(n) with n; K the median of K_c over ``n_c`` random c in
(pi/5, 4 pi/5), which discards the c resonant with the dynamics (where
K_c is near 1 for a periodic orbit). K is near 0 for regular and near 1 for
chaotic dynamics. The sample mean is subtracted from phi first: that
removes the mean's bounded oscillatory term exactly (the V_osc correction of
the 2009 paper does it asymptotically). The c are drawn from a seeded
generator: the same seed gives the same K to the last bit.

Sample-count needs, measured with :func:`k01` (seed 0, 100 c; logistic
map after a 4000-step transient; periodic: its P2, P4, P8, P8, P3 orbits at
r = 3.2, 3.5, 3.55, 3.56, 3.83; rotations: cos(2 pi rho k + rho) for 50 rho
uniform in (0.05, 0.45); chaotic: r = 3.7, 3.9, 4.0; printed by running
``python tests/analysis/test_zero_one.py``):

    N       periodic K (max)   rotations K (max)   chaotic K (min)
    64      0.98               0.98                0.80
    128     0.60               0.60                0.97
    256     0.11               0.04                0.99
    512     0.013              0.008               0.994
    1024    0.001              0.004               0.997

So 64 samples (n_cut = 6 lags) do not separate anything, 128 not reliably
(the P3 orbit, whose frequency 2 pi / 3 lies inside the c range, reads
0.60); from N = 256 regular points stay below 0.2 and chaotic ones above
0.9. Near-onset chaos (r just above 3.5699: banded attractors with tiny
exponents) needs more. Limits: noise reads as chaos (white noise gives
K ~ 1: a fixed point with round-off scatter too), so apply it to points
the period test has not found periodic; strongly oversampled flows need the samples decimated to
about one per correlation time (stroboscopic samples are fine).
"""

from __future__ import annotations

import numpy as np

__all__ = ["N_C", "SEED", "frequencies", "k01"]

#: Number of random frequencies c and the default seed.
N_C = 100
SEED = 0
_CHUNK = 1 << 22  # complex elements per FFT batch


def frequencies(n_c: int = N_C, seed: int = SEED) -> np.ndarray:
    """The ``n_c`` frequencies c, uniform in (pi/5, 4 pi/5), from ``seed``."""
    rng = np.random.default_rng(seed)
    return rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c)


def _msd(phi: np.ndarray, c: np.ndarray, n_cut: int) -> np.ndarray:
    """M_c(n), n = 1..n_cut: (points, n_c, n_cut) for phi (points, N)."""
    n = phi.shape[-1]
    j = np.arange(1, n + 1)
    z = np.cumsum(phi[:, None, :] * np.exp(1j * c[:, None] * j), axis=-1)
    sq = np.abs(z) ** 2
    s2 = np.concatenate([np.zeros(sq.shape[:-1] + (1,)), np.cumsum(sq, axis=-1)], axis=-1)
    f = np.fft.fft(z, 2 * n, axis=-1)
    corr = np.fft.ifft(np.conj(f) * f, axis=-1)[..., 1:n_cut + 1].real
    lag = np.arange(1, n_cut + 1)
    tail = s2[..., n:n + 1] - s2[..., lag]          # sum_{j >= lag} |z_j|^2
    head = s2[..., n - lag]                          # sum_{j < N - lag} |z_j|^2
    return (tail + head - 2 * corr) / (n - lag)


def _corr_with_n(m: np.ndarray) -> np.ndarray:
    """Correlation coefficient of the last axis with 1..n_cut (0 where M is flat)."""
    lag = np.arange(1, m.shape[-1] + 1, dtype=float)
    dl = lag - lag.mean()
    dm = m - m.mean(axis=-1, keepdims=True)
    den = np.sqrt((dm * dm).sum(-1) * (dl * dl).sum())
    scale = np.abs(m).max(axis=-1)
    flat = den <= 1e-12 * np.maximum(scale, np.finfo(float).tiny) * m.shape[-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        k = (dm * dl).sum(-1) / den
    return np.where(flat, 0.0, k)


def k01(samples, *, n_c: int = N_C, seed: int = SEED, n_cut: int | None = None) -> np.ndarray:
    """K of the 0-1 test per point (module docs): float array of the leading
    shape of ``samples`` (..., N); NaN where a sample is not finite. Needs
    N >= 20 (n_cut = N // 10 >= 2). A constant sequence gives 0."""
    x = np.asarray(samples, dtype=float)
    if x.ndim == 0:
        raise ValueError("samples must have a sample axis (the last one)")
    n = x.shape[-1]
    cut = n // 10 if n_cut is None else int(n_cut)
    if cut < 2 or cut >= n:
        raise ValueError(f"the 0-1 test needs n_cut = N // 10 >= 2 lags (N = {n})")
    if n_c < 1:
        raise ValueError("n_c must be >= 1")
    c = frequencies(n_c, seed)
    flat = x.reshape(-1, n)
    out = np.full(flat.shape[0], np.nan)
    ok = np.isfinite(flat).all(axis=-1)
    phi = flat[ok] - flat[ok].mean(axis=-1, keepdims=True)
    step = max(1, _CHUNK // (n_c * 2 * n))
    res = np.empty(phi.shape[0])
    for s in range(0, phi.shape[0], step):
        kc = _corr_with_n(_msd(phi[s:s + step], c, cut))
        res[s:s + step] = np.median(kc, axis=-1)
    res[np.ptp(flat[ok], axis=-1) == 0] = 0.0  # constant: mean-removal round-off only
    out[ok] = res
    return out.reshape(x.shape[:-1])
