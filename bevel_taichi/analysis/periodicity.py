"""Motion classification from Poincaré (stroboscopic) samples.

A sweep records, per grid point, samples x_k of one or more variables at
t = (transient + k) T. A period-p orbit of the flow is a p-cycle of the
stroboscopic map, so the sample sequence repeats with period p; a
quasi-periodic orbit (torus) gives points on a closed invariant curve that
never repeat; a chaotic one gives points on a strange attractor, with a
positive largest Lyapunov exponent (Benettin, Galgani, Giorgilli & Strelcyn
1980, Meccanica 15, 9-20 and 21-30).

Labels: ``"P1"``, ``"P2"``, ..., ``"QP"``, ``"CH"``, ``"DIV"`` (diverged).
Pure numpy (no taichi): usable on stored results anywhere.

Period test (``detect_period``): the smallest p in 1..max_period with
``max_k |x_{k+p} - x_k| <= atol + rtol * scale`` over the whole window,
for every recorded variable, where ``scale = max(ptp(x), |mean(x)|,
scale_floor)``: relative to the attractor's size (ptp), to the variable's
magnitude (integration and round-off error scale with it, as in
``numpy.isclose``), and never below ``scale_floor`` (default 1, the model's
length unit b_c: the half backlash is 1), so a fixed point with numerical
scatter is P1 and splittings below ``rtol`` length units are not resolved.
Only periods with n_samples >= 2p (two full repetitions) are tested.

Resolution limit: a rotation with rotation number rho returns within
about ``pi |q rho - m| ptp`` after q samples, so a quasi-periodic orbit
whose rho lies within ``rtol / (pi q)`` of a rational m/q with q <=
max_period is reported as period q: a finite window cannot tell it from a
period-q orbit. The golden-mean rotation is far from that (its closest
return, q = 21, misses by 0.067 ptp); the exponent can tell the two apart
(a stable periodic orbit has lle < 0, a torus lle = 0).

Non-periodic points (``classify``): "CH" if lle > chaos_threshold (lle per
unit of dimensionless time), else "QP". Where lle is None (or NaN at a
point) the fallback ``sample_lyapunov`` estimates the exponent per sample
from the samples themselves by nearest-neighbour divergence in a delay
embedding (Rosenstein, Collins & De Luca 1993, Physica D 65, 117-134;
Sugihara & May 1990, Nature 344, 734-741): on an invariant circle the
dynamics is a rotation, an isometry, and neighbours stay neighbours
(estimate ~0); on a chaotic attractor they separate like exp(lambda k).
Embedding dimension 5, horizon 3 samples: Takens' 2d + 1 = 3 generically
embeds a curve, but measured on 2000 random rotations (cos, with a second
harmonic, |cos|, exp(2 cos)) dimension 3 leaves near-folds (rho ~ 1/2)
that read as chaos for 2-14 % of them, dimension 5 for none. "CH" when the
estimate exceeds ``SAMPLE_CHAOS_THRESHOLD`` = 0.1 per sample (per forcing
period). Median estimates on 64 samples: rotations 0.00; logistic map
r = 3.6 / 3.7 / 3.9 / 4: 0.20 / 0.34 / 0.44 / 0.56 (exact 0.18 / 0.35 /
0.49 / 0.69: saturation makes it low for strong chaos); Hénon 0.30 (0.42).
Weaker chaos (< 0.1 per period), 2-tori in the section, periods above
max_period and noise (reads as chaos) are beyond it: prefer the exponent.
"""

from __future__ import annotations

import numpy as np

from ..vocabulary import is_periodic, period_of

MOTION_ORDER = ("P", "QP", "CH", "DIV")  # label families in report order
SAMPLE_EMBED_DIM = 5
SAMPLE_HORIZON = 3
SAMPLE_CHAOS_THRESHOLD = 0.1
_EPS = 1e-9  # distance floor (units of the variable's std) in the log ratios


def as_points(samples, var_axis):
    """samples -> float array (..., n_vars, n_samples)."""
    x = np.asarray(samples, dtype=float)
    if x.ndim == 0:
        raise ValueError("samples must have a sample axis (the last one)")
    if var_axis is None:
        return x[..., None, :]
    ax = var_axis + x.ndim if var_axis < 0 else var_axis
    if not 0 <= ax < x.ndim - 1:
        raise ValueError(f"var_axis {var_axis} must name an axis other than the last "
                         f"(sample) axis of a {x.ndim}-d array")
    return np.moveaxis(x, ax, -2)


def attractor_size(samples) -> np.ndarray:
    """Peak-to-peak of the samples along the last axis (NaN where any is NaN)."""
    x = np.asarray(samples, dtype=float)
    if x.shape[-1] == 0:
        return np.full(x.shape[:-1], np.nan)
    return np.ptp(x, axis=-1)


def detect_period(samples: np.ndarray, *, max_period: int = 32, rtol: float = 1e-3,
                  atol: float = 1e-9, var_axis: int | None = None,
                  scale_floor: float = 1.0) -> np.ndarray:
    """Smallest period p (1..max_period) of the sample sequence; 0 if none.

    ``samples``: shape (..., n_samples); with ``var_axis`` (an axis other
    than the last) that axis holds several recorded variables and a period
    must fit all of them (each with its own scale); it is dropped from the
    result. Returns int array of the leading shape. p is accepted when
    ``max_k |x_{k+p} - x_k| <= atol + rtol * max(ptp, |mean|, scale_floor)``
    over the whole window; only p <= n_samples // 2 is tested (two full
    repetitions). Points with any non-finite sample (diverged) give 0.
    Vectorised over points; the loop is over p.
    """
    if max_period < 1:
        raise ValueError("max_period must be >= 1")
    x = as_points(samples, var_axis)
    lead, n = x.shape[:-2], x.shape[-1]
    period = np.zeros(lead, dtype=np.int64)
    top = min(int(max_period), n // 2)
    if top < 1:
        return period
    finite = np.isfinite(x).all(axis=(-2, -1))
    xs = np.where(finite[..., None, None], x, 0.0)
    scale = np.maximum(np.maximum(np.ptp(xs, axis=-1), np.abs(xs.mean(axis=-1))), scale_floor)
    tol = atol + rtol * scale
    undecided = finite.copy()
    for p in range(1, top + 1):
        if not undecided.any():
            break
        err = np.abs(xs[..., p:] - xs[..., :-p]).max(axis=-1)
        fits = undecided & (err <= tol).all(axis=-1)
        period[fits] = p
        undecided &= ~fits
    return period


def sample_lyapunov(samples: np.ndarray, *, var_axis: int | None = None,
                    dim: int = SAMPLE_EMBED_DIM, horizon: int = SAMPLE_HORIZON) -> np.ndarray:
    """Largest-exponent estimate per sample from the samples alone.

    Delay vectors v_k = (x_k, ..., x_{k+dim-1}) of the variables, each
    standardised; for each v_k its nearest neighbour v_j (j != k); L_h = mean
    over k of ln(|v_{k+h} - v_{j+h}| / |v_k - v_j|) for h = 1..horizon; the
    estimate is the least-squares slope of L_h through the origin (Rosenstein
    et al. 1993). Units: per sample (per forcing period for stroboscopic
    samples; divide by T for per unit time). NaN for non-finite points or
    fewer than dim + horizon + 1 samples. Exact repeats give 0.
    """
    x = as_points(samples, var_axis)
    lead, (n_vars, n) = x.shape[:-2], x.shape[-2:]
    out = np.full(lead, np.nan)
    k_all = n - dim + 1
    k_ref = k_all - horizon
    if dim < 1 or horizon < 1 or k_ref < 2:
        return out
    flat = x.reshape(-1, n_vars, n)
    ok = np.isfinite(flat).all(axis=(1, 2))
    pts = flat[ok]
    sd = pts.std(axis=-1, keepdims=True)
    pts = (pts - pts.mean(axis=-1, keepdims=True)) / np.where(sd > 0, sd, 1.0)
    emb = np.concatenate([pts[:, :, i:i + k_all] for i in range(dim)], axis=1)
    emb = emb.transpose(0, 2, 1)  # (points, k_all, dim * n_vars)
    hs = np.arange(1, horizon + 1)
    rates = np.empty(len(pts))
    chunk = max(1, 4_000_000 // (k_ref * k_ref))
    idx = np.arange(k_ref)
    for s in range(0, len(pts), chunk):
        e = emb[s:s + chunk]
        r = e[:, :k_ref]
        sq = (r * r).sum(-1)
        d2 = sq[:, :, None] + sq[:, None, :] - 2.0 * r @ r.transpose(0, 2, 1)
        d2[:, idx, idx] = np.inf
        nn = d2.argmin(axis=-1)  # (points, k_ref)

        def dist(h, e=e, nn=nn):
            near = np.take_along_axis(e, (nn + h)[..., None], axis=1)
            return np.sqrt(((e[:, h:h + k_ref] - near) ** 2).sum(-1))

        d0 = dist(0)
        logs = np.stack([np.log((dist(h) + _EPS) / (d0 + _EPS)).mean(-1) for h in hs], -1)
        rates[s:s + chunk] = (logs * hs).sum(-1) / (hs * hs).sum()
    res = out.reshape(-1)
    res[ok] = rates
    return res.reshape(lead)


def diverged_mask(points: np.ndarray, diverged=None) -> np.ndarray:
    """Points (``(..., n_vars, n_samples)``) whose samples are not all finite,
    or that ``diverged`` (bool, broadcastable, or None) flags."""
    div = ~np.isfinite(points).all(axis=(-2, -1))
    if diverged is not None:
        div = div | np.broadcast_to(np.asarray(diverged, dtype=bool), div.shape)
    return div


def classify(samples, lle, diverged, *, max_period: int = 32, rtol: float = 1e-3,
             atol: float = 1e-9, chaos_threshold: float = 1e-3, var_axis: int | None = None,
             scale_floor: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(motion, period): str labels and int periods of the leading shape.

    Rule: diverged (the flag, or any non-finite sample) -> "DIV", period 0;
    a period p from ``detect_period`` -> "P{p}"; otherwise "CH" if lle >
    chaos_threshold else "QP" (period 0). ``lle``: largest Lyapunov exponent
    per unit of dimensionless time, broadcastable to the leading shape, or
    None; where it is None or NaN the ``sample_lyapunov`` estimate (per
    sample) is compared with ``SAMPLE_CHAOS_THRESHOLD`` instead.
    ``diverged``: bool, broadcastable, or None (then only non-finite samples
    mark divergence).
    """
    x = as_points(samples, var_axis)
    lead = x.shape[:-2]
    period = detect_period(x, max_period=max_period, rtol=rtol, atol=atol, var_axis=-2,
                           scale_floor=scale_floor)
    div = diverged_mask(x, diverged)
    period[div] = 0
    rest = ~div & (period == 0)
    chaotic = np.zeros(lead, dtype=bool)
    fallback = rest.copy()
    if lle is not None:
        lam = np.broadcast_to(np.asarray(lle, dtype=float), lead)
        known = np.isfinite(lam)
        chaotic[known] = lam[known] > chaos_threshold
        fallback &= ~known
    if fallback.any():
        if x.shape[-1] < SAMPLE_EMBED_DIM + SAMPLE_HORIZON + 1:
            raise ValueError("too few samples for the sample-based chaos test; pass lle")
        chaotic[fallback] = sample_lyapunov(x[fallback], var_axis=-2) > SAMPLE_CHAOS_THRESHOLD
    width = max(3, len(str(max_period)) + 1)
    table = np.array([""] + [f"P{p}" for p in range(1, max_period + 1)], dtype=f"<U{width}")
    motion = table[period.reshape(-1)].reshape(lead)
    motion[rest & chaotic] = "CH"
    motion[rest & ~chaotic] = "QP"
    motion[div] = "DIV"
    return motion, period


def motion_sort_key(label: str) -> tuple[int, int, str]:
    """Sort key for labels in report order: P1, P2, ..., QP, CH, DIV, others."""
    label = str(label)
    if is_periodic(label):
        return (0, period_of(label), label)
    if label in MOTION_ORDER:
        return (MOTION_ORDER.index(label), 0, label)
    return (len(MOTION_ORDER), 0, label)


def sort_motions(labels) -> list[str]:
    """The distinct labels of ``labels`` (any iterable or array) in report order."""
    return sorted({str(v) for v in np.asarray(labels).ravel()}, key=motion_sort_key)
