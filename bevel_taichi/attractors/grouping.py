"""Which starts of one grid point settled on the same attractor (pure numpy).

Each start is described by its Poincaré samples (``(n_vars, n_samples)``,
the recorded variables at the window's period starts) and whether it
completed its window. Two starts are on the same attractor when each one's
samples lie on the other's set (:func:`same_attractor`), in a metric scaled
by the accuracy of the samples: per variable the period test's tolerance,
``period_atol + period_rtol * ptp``, times :data:`SCALE`.

* A periodic orbit's set (a start classified ``Pn``) is a few points
  repeated: every sample of the other start must lie within one scaled
  tolerance of one of them, widened by how far each periodic start may
  still be from its limit orbit (:func:`settling`: near a flip or a fold
  orbits converge slowly).
* A non-periodic set (quasi-periodic, chaotic) is covered by balls around
  its samples whose radius is :data:`COVER` times the set's own
  nearest-neighbour spacing (never below one tolerance); the other start's
  samples must fall inside that cover for at least :data:`COVER_FRACTION`
  of them.

The test runs both ways (a P1 orbit sitting inside a chaotic cloud is
covered by the cloud, but the cloud is not covered by the orbit), so the
relation is symmetric; attractors are its connected components, which do
not depend on the order of the starts. Attractors are then numbered
canonically (:func:`canonical_order`): largest basin fraction first, ties
broken by the smallest x_n minimum, then the largest maximum. Starts that
failed (diverged, step budget) are never merged with anything: their
attractor index is :data:`FAILED`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BLOCK", "COVER", "COVER_FRACTION", "COVER_QUANTILE", "FAILED", "MAX_CONTRACTION", "SCALE",
           "canonical_order", "components", "cover_radius", "group_cells", "group_grid", "group_starts", "lies_on",
           "n_attractors", "same_as_many", "same_attractor", "settling", "tolerance"]

#: Attractor index of a start that diverged or failed.
FAILED = -1
#: Tolerance scale: samples this many period tolerances apart are on one orbit
#: (the period test's own margin, see analysis.resolution.MARGIN).
SCALE = 10.0
#: Cover radius of a non-periodic set, in its nearest-neighbour spacing (the
#: :data:`COVER_QUANTILE` quantile of the distances of its samples to their nearest other sample).
COVER = 2.0
COVER_QUANTILE = 0.9
#: Share of one start's samples that must lie in the other's cover.
COVER_FRACTION = 0.9


#: Largest per-lag contraction a settling allowance is extrapolated with.
MAX_CONTRACTION = 0.999


def settling(x: np.ndarray, period: int) -> np.ndarray:
    """Per variable, how far a periodic start's samples ``x`` ``(n_vars, K)``
    may still be from their limit orbit: the window's largest
    lag-``period`` return r extrapolated geometrically, r / (1 - q) (the
    distance of the window's first samples to the limit), q the returns'
    contraction per lag measured between the window's two halves (capped at
    :data:`MAX_CONTRACTION`; a return that does not shrink is noise, and
    its largest value is the allowance). Near a flip or a fold the orbit
    converges slowly, and two starts still approaching one orbit differ by
    about this much."""
    if period <= 0:
        return np.zeros(x.shape[0])
    return _settling_block(x[None], period)[0]


def _settling_block(x: np.ndarray, period: int) -> np.ndarray:
    """:func:`settling` of starts ``x`` (C, n_vars, K) of one period: (C, n_vars)."""
    if x.shape[-1] < period + 4:
        return np.zeros(x.shape[:2])
    r = np.abs(x[..., period:] - x[..., :-period])
    half = r.shape[-1] // 2
    first, second = r[..., :half].mean(axis=-1), r[..., -half:].mean(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(first > 0, second / first, 1.0)
        lags = (r.shape[-1] - half) / period
        q = np.minimum(np.where(ratio < 1.0, ratio ** (1.0 / max(lags, 1.0)), 1.0), MAX_CONTRACTION)
    return np.where(ratio < 1.0, r.max(axis=-1) / (1.0 - q), r.max(axis=-1))


def _settling_many(x: np.ndarray, period: np.ndarray) -> np.ndarray:
    """:func:`settling` of many starts: ``x`` (C, n_vars, K), ``period`` (C,)."""
    out = np.zeros(x.shape[:2])
    for p in np.unique(period[period > 0]):
        idx = np.nonzero(period == p)[0]
        out[idx] = _settling_block(x[idx], int(p))
    return out


def tolerance(a: np.ndarray, b: np.ndarray, atol: float, rtol: float,
              period: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Per-variable tolerance of the pair (a, b), each ``(n_vars, K)``:
    ``SCALE * (atol + rtol * ptp)``, ptp the larger of the two sets', plus
    the settling allowance of each periodic one (:func:`settling`)."""
    ptp = np.maximum(np.ptp(a, axis=-1), np.ptp(b, axis=-1))
    return SCALE * (atol + rtol * ptp) + settling(a, period[0]) + settling(b, period[1])


def _distances(a: np.ndarray, b: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """(K_a, K_b) max-norm distances between the samples of a and b in units of tol."""
    return (np.abs(a[:, :, None] - b[:, None, :]) / tol[:, None, None]).max(axis=0)


def cover_radius(b: np.ndarray, tol: np.ndarray, periodic: bool) -> float:
    """Radius (in tolerance units) of the cover of set ``b``: 1 for a
    periodic orbit (its points repeat), else :data:`COVER` times the set's
    nearest-neighbour spacing (its :data:`COVER_QUANTILE` quantile: the
    sparse parts of a chaotic set count), at least 1."""
    if periodic or b.shape[-1] < 2:
        return 1.0
    d = _distances(b, b, tol)
    np.fill_diagonal(d, np.inf)
    return max(1.0, COVER * float(np.quantile(d.min(axis=1), COVER_QUANTILE)))


def lies_on(a: np.ndarray, b: np.ndarray, tol: np.ndarray, radius_b: float) -> bool:
    """Whether the samples of ``a`` lie on the set of ``b`` (module docs)."""
    near = _distances(a, b, tol).min(axis=1) <= radius_b
    need = 1.0 if radius_b <= 1.0 else COVER_FRACTION
    return bool(near.mean() >= need)


def same_attractor(a: np.ndarray, b: np.ndarray, *, atol: float, rtol: float,
                   period: tuple[int, int] = (0, 0)) -> bool:
    """Whether two starts' samples ``(n_vars, K)`` are on one attractor: each
    lies on the other's set (symmetric). ``period``: the periods a and b
    were classified with (0: not periodic); a periodic set is covered at one
    tolerance, with its settling allowance."""
    tol = tolerance(a, b, atol, rtol, period)
    return (lies_on(a, b, tol, cover_radius(b, tol, period[1] > 0))
            and lies_on(b, a, tol, cover_radius(a, tol, period[0] > 0)))


def components(n: int, linked) -> np.ndarray:
    """Connected-component label per item 0..n-1 of the symmetric relation
    ``linked(i, j)`` (union-find; labels are the smallest member's index)."""
    parent = list(range(n))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if root(i) != root(j) and linked(i, j):
                parent[max(root(i), root(j))] = min(root(i), root(j))
    return np.array([root(i) for i in range(n)])


def canonical_order(labels: np.ndarray, x_min: np.ndarray, x_max: np.ndarray) -> dict[int, int]:
    """{component label: attractor index}: by basin size (descending), then
    the component's smallest x_n minimum, then its largest maximum."""
    keys = []
    for lab in np.unique(labels):
        members = labels == lab
        keys.append((-int(members.sum()), float(np.min(x_min[members])), -float(np.max(x_max[members])),
                     int(lab)))
    return {key[-1]: i for i, key in enumerate(sorted(keys))}


def group_starts(samples: np.ndarray, ok: np.ndarray, x_min: np.ndarray, x_max: np.ndarray,
                 period: np.ndarray | None = None, *, atol: float, rtol: float) -> np.ndarray:
    """Attractor index per start of one grid point.

    ``samples``: ``(S, n_vars, K)`` Poincaré samples per start; ``ok``:
    ``(S,)`` True where the start completed its window with finite samples;
    ``x_min``/``x_max``: the window's x_n extremes per start (canonical
    order's tie-breaks); ``period``: ``(S,)`` the period each start was
    classified with, 0 where not periodic (default: none periodic). Returns ``(S,)`` int: 0.. in canonical order,
    :data:`FAILED` where not ``ok``."""
    samples = np.asarray(samples, dtype=float)
    ok = np.asarray(ok, dtype=bool) & np.isfinite(samples).all(axis=(1, 2))
    out = np.full(samples.shape[0], FAILED, dtype=np.int64)
    idx = np.nonzero(ok)[0]
    if idx.size == 0:
        return out
    per = np.zeros(samples.shape[0], int) if period is None else np.asarray(period, int)
    labels = components(idx.size, lambda i, j: same_attractor(
        samples[idx[i]], samples[idx[j]], atol=atol, rtol=rtol, period=(per[idx[i]], per[idx[j]])))
    order = canonical_order(labels, np.asarray(x_min)[idx], np.asarray(x_max)[idx])
    out[idx] = [order[lab] for lab in labels]
    return out


def group_grid(samples: np.ndarray, ok: np.ndarray, x_min: np.ndarray, x_max: np.ndarray,
               period: np.ndarray, *, atol: float, rtol: float) -> np.ndarray:
    """:func:`group_starts` for every grid point: arrays with a leading
    ``(n_points, S)``; returns ``(n_points, S)`` attractor indices."""
    return np.stack([group_starts(samples[p], ok[p], x_min[p], x_max[p], period[p], atol=atol, rtol=rtol)
                     for p in range(samples.shape[0])]) if samples.shape[0] else \
        np.zeros((0, samples.shape[1]), dtype=np.int64)


def n_attractors(attractor: np.ndarray) -> np.ndarray:
    """Distinct attractors (failed starts not counted) per row of ``(n, S)`` indices."""
    return np.array([len(set(row[row >= 0].tolist())) for row in np.atleast_2d(attractor)], dtype=np.int64)


def _radius_many(x: np.ndarray, tol: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """:func:`cover_radius` of sets ``x`` (C, n_vars, K) in units of ``tol`` (C, n_vars)."""
    radius = np.ones(x.shape[0])
    idx = np.nonzero(~periodic)[0]
    if idx.size and x.shape[-1] >= 2:
        d = (np.abs(x[idx, :, :, None] - x[idx, :, None, :]) / tol[idx, :, None, None]).max(axis=1)
        d[:, np.arange(x.shape[-1]), np.arange(x.shape[-1])] = np.inf
        radius[idx] = np.maximum(1.0, COVER * np.quantile(d.min(axis=2), COVER_QUANTILE, axis=1))
    return radius


def same_as_many(rep: np.ndarray, cells: np.ndarray, *, atol: float, rtol: float, rep_period: int,
                 periods: np.ndarray) -> np.ndarray:
    """:func:`same_attractor` of one set ``rep`` (n_vars, K) against each of
    ``cells`` (C, n_vars, K) with their ``periods`` (C,), vectorised: the
    same decision for every cell, at a fraction of the loop's cost."""
    periods = np.asarray(periods, dtype=int)
    ptp = np.maximum(np.ptp(cells, axis=-1), np.ptp(rep, axis=-1)[None])
    tol = SCALE * (atol + rtol * ptp) + _settling_many(cells, periods) + settling(rep, rep_period)[None]
    d = (np.abs(cells[:, :, :, None] - rep[None, :, None, :]) / tol[:, :, None, None]).max(axis=1)
    reps = np.broadcast_to(rep, cells.shape)
    r_rep = _radius_many(reps, tol, np.full(len(cells), rep_period > 0))
    r_cell = _radius_many(cells, tol, periods > 0)
    need_rep = np.where(r_rep <= 1.0, 1.0, COVER_FRACTION)
    need_cell = np.where(r_cell <= 1.0, 1.0, COVER_FRACTION)
    cell_on_rep = (d.min(axis=2) <= r_rep[:, None]).mean(axis=1) >= need_rep
    rep_on_cell = (d.min(axis=1) <= r_cell[:, None]).mean(axis=1) >= need_cell
    return cell_on_rep & rep_on_cell


#: Cells compared with a representative per vectorised block (memory: block x K^2 x n_vars floats).
BLOCK = 2048


def group_cells(samples: np.ndarray, ok: np.ndarray, x_min: np.ndarray, x_max: np.ndarray,
                period: np.ndarray, *, atol: float, rtol: float) -> np.ndarray:
    """Attractor index per cell of a basin plane (many starts of one point):
    each cell, in order, joins the first attractor whose representative (its
    first cell) it shares an attractor with (:func:`same_attractor`), else
    founds a new one; attractors are then numbered canonically. Done a
    representative at a time over all cells left (:func:`same_as_many`):
    linear in the cells times the attractors, where :func:`group_starts`
    compares every pair."""
    samples = np.asarray(samples, dtype=float)
    period = np.asarray(period, dtype=int)
    ok = np.asarray(ok, dtype=bool) & np.isfinite(samples).all(axis=(1, 2))
    label = np.full(samples.shape[0], FAILED, dtype=np.int64)
    left = np.nonzero(ok)[0]
    k = 0
    while left.size:
        rep = left[0]
        same = np.concatenate([same_as_many(samples[rep], samples[left[i:i + BLOCK]], atol=atol, rtol=rtol,
                                            rep_period=int(period[rep]), periods=period[left[i:i + BLOCK]])
                               for i in range(0, left.size, BLOCK)])
        same[0] = True
        label[left[same]] = k
        left, k = left[~same], k + 1
    good = label >= 0
    if not good.any():
        return label
    order = canonical_order(label[good], np.asarray(x_min)[good], np.asarray(x_max)[good])
    label[good] = [order[k] for k in label[good]]
    return label
