"""Motion class from the period test, the drift flags and the exponent with
its uncertainty; "UN" (unresolved) with a reason where the evidence does
not decide.

:func:`decide`, per point, in this order:

1. "DIV": the diverged flag, or a non-finite sample;
2. "P<p>": :func:`resolution.resolve_period` finds period p;
3. "UN" ``drifting``: the window is still a transient (integrate longer);
4. "UN" ``period_margin``: no period, but the best lag missed its tolerance
   by less than the margin (tighten the integration or lengthen the window);
5. "CH": lle > z se and lle > ``floor`` (a positive exponent, resolved);
6. "UN" ``negative_nonperiodic``: lle < -z se and lle < -``floor``: an
   attracting orbit that is not periodic within max_period (a long period,
   or a transient slower than the drift test sees), not a torus;
7. "UN" ``exponent_uncertain``: lle NaN, or its error bar z se wider than
   ``se_limit`` (default 1e-2): a zero exponent is not resolved;
8. "QP": lle is zero within max(z se, floor) and the samples lie on closed
   invariant curves (:func:`invariant_curves`);
9. "UN" ``exponent_uncertain`` again: no closed curve, and the error bar
   z se still wider than ``floor``: a narrower one may yet show a positive
   or a negative exponent (integrate longer);
10. "UN" ``no_invariant_curve``: an exponent zero to within ``floor``, but
   no closed curve (a torus whose section folds in the projection, or weak
   chaos: the samples alone cannot tell).

The exponent is per unit time; ``lle`` and ``se`` as from
``lyapunov.with_error``. z = 3 by default: a Gaussian error exceeds 3 se in
0.3 % of points.

Closed invariant curve (:func:`closed_curve`): the samples, each variable
standardised, are delay-embedded in dimension 8 and projected onto their
first two principal components (on a torus section these are the
fundamental harmonic of the rotation, an ellipse, when it dominates), then
ordered by angle around their centroid. A circle homeomorphism preserves
cyclic order, so on an invariant curve that is star-shaped about the
centroid the map k -> k + 1 sends the angular order to a rotation of
itself: listing, in angular order, the angular rank of each point's
successor gives a sequence with one cyclic descent (for one orientation).
Chaos scrambles the order. Accepted when the descents of one orientation
are at most ``max(2, order_tol * n)`` (default 5 %), to allow for round-off
at near-coincident angles. Measured on 64 samples (``python
tests/analysis/test_decision.py``) of 500 rotations with rho uniform in
(0.03, 0.47): cos 100 %, cos + 0.3 cos(2.) 99.8 %, |cos| 97.8 %,
exp(2 cos) 100 % accepted; none of the 180 non-periodic logistic-map
points at 200 r in [3.57, 4] and none of 22 Hénon windows accepted.
Limits: a curve that folds in the projection, rho within a few hundredths
of 0 or 1/2 (under one turn in the window, or nearly period 2) and fewer
than 16 samples fail (UN, ``no_invariant_curve``: the safe side).

A torus born from a period-q orbit (a Neimark–Sacker bifurcation of a P2,
as in the gear model's cascade) cuts the section in q closed curves visited
in turn: each is invariant under the q-th iterate, and the samples taken
every q-th period lie on one of them. :func:`invariant_curves` accepts
samples whose q interleaved subsequences each pass :func:`closed_curve`,
for q = 1 or any q that leaves each subsequence at least
:data:`ITERATE_MIN_SAMPLES` samples (32: on 32 samples per subsequence, 1 of
361 non-periodic logistic-map points at r in [3.57, 4] and none of 290
Hénon windows pass for q = 2; on 16, 73 and 20 did).
"""

from __future__ import annotations

import numpy as np

from .. import vocabulary
from .periodicity import as_points, diverged_mask
from .resolution import MARGIN, resolve_period

__all__ = ["CURVE_EMBED_DIM", "CURVE_MIN_SAMPLES", "ITERATE_MIN_SAMPLES", "REASONS", "SE_LIMIT", "Z", "closed_curve",
           "decide", "invariant_curves"]

REASONS = tuple(vocabulary.REASONS)
CURVE_MIN_SAMPLES = 16
CURVE_EMBED_DIM = 8
#: Error bars in standard errors (a Gaussian error exceeds 3 se in 0.3 % of points).
Z = 3.0
#: Widest error bar z se that still tells a zero exponent from a non-zero one.
SE_LIMIT = 1e-2
#: Fewest samples per subsequence when the curves of a q-th iterate are tested.
ITERATE_MIN_SAMPLES = 32


def _plane(x: np.ndarray) -> np.ndarray:
    """(n_vars, n) samples of one point -> (2, m) plane coordinates: the
    first two principal components of the delay embedding."""
    sd = x.std(axis=-1, keepdims=True)
    z = (x - x.mean(axis=-1, keepdims=True)) / np.where(sd > 0, sd, 1.0)
    m = z.shape[-1] - CURVE_EMBED_DIM + 1
    e = np.concatenate([z[:, i:i + m] for i in range(CURVE_EMBED_DIM)], axis=0)
    e = e - e.mean(axis=-1, keepdims=True)
    u, _, _ = np.linalg.svd(e, full_matrices=False)
    return u[:, :2].T @ e


def _descents(xy: np.ndarray) -> int:
    """Cyclic descents, fewer of the two orientations, of the successor ranks."""
    c = xy - xy.mean(axis=-1, keepdims=True)
    order = np.argsort(np.arctan2(c[1], c[0]), kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    succ = rank[order[order < order.size - 1] + 1]  # successor ranks, angular order
    down = int((np.diff(succ) < 0).sum() + (succ[0] < succ[-1]))
    up = int((np.diff(succ) > 0).sum() + (succ[0] > succ[-1]))
    return min(down, up)


def closed_curve(samples, *, var_axis: int | None = None, order_tol: float = 0.05) -> np.ndarray:
    """True where the samples lie on a closed invariant curve (module docs).

    ``samples`` as for ``resolve_period``; bool array of the leading shape,
    False for non-finite points, constant ones and fewer than 16 samples.
    """
    x = as_points(samples, var_axis)
    lead, n = x.shape[:-2], x.shape[-1]
    out = np.zeros(lead, dtype=bool)
    if n < CURVE_MIN_SAMPLES:
        return out
    flat, res = x.reshape(-1, *x.shape[-2:]), out.reshape(-1)
    for i, pt in enumerate(flat):
        if not np.isfinite(pt).all() or not (np.ptp(pt, axis=-1) > 0).any():
            continue
        xy = _plane(pt)
        res[i] = _descents(xy) <= max(2, int(order_tol * xy.shape[-1]))
    return res.reshape(lead)


def invariant_curves(samples, *, var_axis: int | None = None) -> np.ndarray:
    """True where, for q = 1 or some q > 1 with at least
    :data:`ITERATE_MIN_SAMPLES` samples per subsequence, each of the q
    interleaved subsequences ``x[..., r::q]`` lies on a closed invariant
    curve (module docs: the section of a torus around a period-q orbit)."""
    x = as_points(samples, var_axis)
    out = closed_curve(x, var_axis=-2)
    for q in range(2, x.shape[-1] // ITERATE_MIN_SAMPLES + 1):
        rest = ~out
        if not rest.any():
            break
        out[rest] = np.all([closed_curve(x[rest][..., r::q], var_axis=-2) for r in range(q)], axis=0)
    return out


def decide(samples, lle, se, *, atol, rtol: float = 1e-3, max_period: int = 32,
           z: float = Z, floor: float = 1e-3, se_limit: float = SE_LIMIT, diverged=None,
           var_axis: int | None = None, margin: float = MARGIN) -> dict[str, np.ndarray]:
    """(motion, period, reason) per point by the rules of the module docs.

    ``samples``: (..., n_samples) or with ``var_axis``; ``lle``, ``se``:
    exponent and its standard error per unit time, broadcastable to the
    leading shape (NaN: unknown); ``atol``, ``rtol``, ``max_period``,
    ``margin``: the period test's (``resolve_period``); ``floor``: smallest
    exponent magnitude taken as non-zero; ``se_limit``: widest error bar
    (z se) that still tells zero from non-zero; ``diverged``: bool flags or None.
    Returns a dict of arrays of the leading shape: ``motion`` (str),
    ``period`` (int), ``reason`` (str, "" unless motion is "UN").
    """
    x = as_points(samples, var_axis)
    lead = x.shape[:-2]
    res = resolve_period(x, atol=atol, rtol=rtol, max_period=max_period, var_axis=-2,
                         margin=margin)
    div = diverged_mask(x, diverged)
    lam = np.broadcast_to(np.asarray(lle, dtype=float), lead)
    err = np.broadcast_to(np.asarray(se, dtype=float), lead)
    period = np.where(div, 0, res["period"])
    motion = np.full(lead, "UN", dtype=f"<U{max(4, len(str(max_period)) + 1)}")
    reason = np.full(lead, "", dtype=f"<U{max(map(len, REASONS))}")
    open_ = ~div & (period == 0)
    with np.errstate(invalid="ignore"):
        band = np.maximum(z * err, floor)
        steps = [("drifting", res["drifting"]), ("period_margin", res["undecided"]),
                 ("CH", lam > band), ("negative_nonperiodic", lam < -band),
                 ("exponent_uncertain", ~(np.isfinite(lam) & (z * err <= se_limit)))]
    for name, test in steps:
        hit = open_ & test
        (motion if name == "CH" else reason)[hit] = name
        open_ &= ~hit
    if open_.any():  # |lle| <= band with a narrow error bar: zero
        curve = np.zeros(lead, dtype=bool)
        curve[open_] = invariant_curves(x[open_], var_axis=-2)
        motion[open_ & curve] = "QP"
        with np.errstate(invalid="ignore"):
            wide = z * err > floor
        reason[open_ & ~curve & wide] = "exponent_uncertain"
        reason[open_ & ~curve & ~wide] = "no_invariant_curve"
    periodic = ~div & (period > 0)
    motion[periodic] = np.char.add("P", period[periodic].astype(str))
    motion[div] = "DIV"
    return {"motion": motion, "period": period, "reason": reason}
