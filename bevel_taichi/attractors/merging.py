"""The second pass of the grouping (pure numpy): groups of one grid point
that are one set become one attractor, a continuum of neutrally stable
orbits becomes one family, and a basin too small to be met again by other
starts is named rare.

The first pass (:mod:`.grouping`) links two starts when each one's whole
window lies on the other's set. It splits one set in three ways, each
undone here:

* **One periodic orbit** read by starts with a transient sample left in
  their windows: two groups of the same period are merged when some member
  of each has the same settled orbit (:func:`same_orbit`): the last ``p``
  samples of each, compared as sets of points up to a cyclic shift, agree
  within the period test's own tolerance, ``period_atol + period_rtol *
  ptp`` per variable (:func:`bevel_taichi.analysis.detect_period`), plus
  each start's settling allowance (:func:`.grouping.settling`).
* **A continuum of neutrally stable orbits.** Inside the bearings'
  clearance (``|x| < b_j``) the restoring force is zero, so an orbit that
  never leaves it can be shifted along the clearance (a bearing coordinate
  with the rotation ``th``, keeping the mesh deflection) and stays an
  orbit: a one-parameter family, each member with a Floquet multiplier 1,
  none attracting its neighbours. Two groups of the same class and period
  whose members are all neutral (:func:`neutral`) and whose orbits are
  neighbours on such a family (x_n ranges that overlap, or settled orbits
  that are translates of each other, :func:`translates`) become one
  attractor flagged ``family``, with the spread of its members
  (:func:`spread`); links chain, so a family sampled by a few starts is
  joined through its members. An isolated stable orbit has all multipliers
  inside the unit circle, so its largest exponent is clearly negative; two
  isolated orbits are never a family.
* **One chaotic set** whose starts' windows sample different parts of it:
  candidate pairs (:func:`cloud_candidates`: the same non-periodic class,
  overlapping x_n ranges, exponents that agree within their errors) are
  integrated further by the caller, and merged when their longer sample
  clouds are as close to each other, in the distribution of their samples,
  as each cloud is to itself (:func:`same_cloud`).

An attractor is ``rare`` (:func:`is_rare`) when another draw of as many
starts would miss a basin of its observed size with a probability above
:data:`MISS_PROBABILITY` (5 %): m of S starts estimate the fraction m / S,
and S starts all miss it with probability (1 - m / S)^S. With 16 starts
that is 36 % for one start and 12 % for two (rare), 3.6 % for three (not);
with 64 starts, one or two are rare. So a basin one seed finds and another
misses is, as a rule, named rare by the seed that finds it, and the count
of attractors that are not rare is what two seeds should agree on.
"""

from __future__ import annotations

import numpy as np

from .grouping import canonical_order, settling

__all__ = ["CLOUD_FACTOR", "CLOUD_MOTIONS", "CLOUD_OVERLAP", "CLOUD_SAMPLES", "KS_CRITICAL", "LLE_SE",
           "MISS_PROBABILITY", "NEUTRAL_LOG", "NEUTRAL_SE", "Merge", "cloud_candidates", "cloud_distance",
           "first_stage", "group_point", "is_rare", "ks_distance", "last_stage", "merge_orbits", "neutral",
           "orbit_points", "representatives", "same_cloud", "same_orbit", "spread", "translates"]

#: Largest |log multiplier| per forcing period (|lle| T) of a neutral orbit:
#: a multiplier within 0.1 % of 1 in modulus.
NEUTRAL_LOG = 1e-3
#: An exponent within this many standard errors of zero is neutral too.
NEUTRAL_SE = 3.0
#: Non-periodic classes whose groups may be one set.
CLOUD_MOTIONS = ("CH", "QP")
#: Least overlap of two groups' x_n ranges (share of the narrower range) for the cloud test.
CLOUD_OVERLAP = 0.5
#: Exponents agree when they differ by at most this many combined standard errors.
LLE_SE = 3.0
#: Two clouds are one set when their distance is at most this many times
#: the larger of their distances to themselves (halves of one cloud) and
#: the independent samples' 5 % critical value (:func:`same_cloud`). On
#: 1024 samples of x_n (the calibrated baseline's chaotic band, omega 1.325,
#: 1.4 and 1.475, 16 starts: every pair of starts the first pass joined)
#: the ratio stays at or below 1.01; between the logistic map's chaotic sets
#: at r = 3.9 and 3.6, 3.7, 3.8 or 4.0 it is 1.63 or more.
CLOUD_FACTOR = 1.25
#: Samples per cloud of the cloud test (the window's and the further ones).
CLOUD_SAMPLES = 1024
#: Two-sample Kolmogorov-Smirnov 5 % critical value, times sqrt(2 / k) for two samples of k.
KS_CRITICAL = 1.36
#: Probability above which another draw of as many starts misses a basin: rare.
MISS_PROBABILITY = 0.05


def orbit_points(x: np.ndarray, period: int) -> np.ndarray:
    """The settled orbit of a periodic start: its last ``period`` samples
    ``(n_vars, period)`` (the window's end is the nearest to the limit)."""
    return x[:, -period:]


def same_orbit(a: np.ndarray, b: np.ndarray, period: int, *, atol: float, rtol: float) -> bool:
    """Whether two period-``period`` starts ``(n_vars, K)`` have one orbit:
    their settled points agree up to a cyclic shift within the period
    test's tolerance (``atol + rtol * ptp`` of the two orbits' points) plus
    each start's settling allowance."""
    oa, ob = orbit_points(a, period), orbit_points(b, period)
    ptp = np.ptp(np.concatenate([oa, ob], axis=-1), axis=-1)
    tol = atol + rtol * ptp + settling(a, period) + settling(b, period)
    return any(bool((np.abs(oa - np.roll(ob, s, axis=-1)) <= tol[:, None]).all()) for s in range(period))


def translates(a: np.ndarray, b: np.ndarray, period: int, *, atol: float, rtol: float) -> bool:
    """Whether two period-``period`` starts' settled orbits are translates
    of each other: :func:`same_orbit` of the orbits less their means (the
    shape of the orbit, not its offset)."""
    centre_a = orbit_points(a, period).mean(axis=-1, keepdims=True)
    centre_b = orbit_points(b, period).mean(axis=-1, keepdims=True)
    return same_orbit(a - centre_a, b - centre_b, period, atol=atol, rtol=rtol)


def neutral(lle: np.ndarray, lle_se: np.ndarray | None, forcing_period: np.ndarray) -> np.ndarray:
    """Per start, whether its orbit has a multiplier of modulus ~1: the
    largest exponent times the forcing period within :data:`NEUTRAL_LOG` of
    zero, or the exponent within :data:`NEUTRAL_SE` standard errors of
    zero. False where the exponent is unknown (no Lyapunov run: a family
    cannot be told from separate orbits, and none is formed)."""
    lle = np.asarray(lle, dtype=float)
    out = np.abs(lle) * np.asarray(forcing_period, dtype=float) <= NEUTRAL_LOG
    if lle_se is not None:
        se = np.asarray(lle_se, dtype=float)
        out |= np.isfinite(se) & (np.abs(lle) <= NEUTRAL_SE * se)
    return out & np.isfinite(lle)


def ks_distance(x: np.ndarray, y: np.ndarray) -> float:
    """The two-sample Kolmogorov-Smirnov distance of two sample sets
    ``(K,)``: the largest gap between their empirical distribution
    functions."""
    x, y = np.sort(x), np.sort(y)
    both = np.concatenate([x, y])
    return float(np.abs(np.searchsorted(x, both, side="right") / x.size
                        - np.searchsorted(y, both, side="right") / y.size).max())


def cloud_distance(x: np.ndarray, y: np.ndarray) -> float:
    """Distance of two sample clouds ``(n_vars, K)``: the largest
    :func:`ks_distance` over the recorded variables."""
    return max(ks_distance(a, b) for a, b in zip(x, y))


def same_cloud(a: np.ndarray, b: np.ndarray) -> tuple[bool, float]:
    """(whether, ratio): two non-periodic starts' long sample clouds
    ``(n_vars, K)`` are one set.

    A long window of a chaotic attractor samples its natural measure (the
    attractor is ergodic), so two starts on one set give the same
    distribution of samples, and two sets that differ anywhere of weight
    give different ones: the clouds are compared by their distribution
    functions (:func:`cloud_distance`), not by a cover of balls whose radius
    shrinks as the samples grow denser. Successive samples are correlated,
    so the scale is measured, not assumed: each cloud is split into halves,
    the distance between one cloud's halves is how far two samplings of one
    set lie apart at this length, and the clouds are one set when the
    distances across them (first half of one against the second half of
    the other, both ways) are at most :data:`CLOUD_FACTOR` times the larger
    of the two clouds' own and of the critical value for independent
    samples, ``KS_CRITICAL * sqrt(2 / k)`` (Massey 1951; a floor for two
    halves that happen to agree closely)."""
    k = min(a.shape[-1], b.shape[-1]) // 2
    a1, a2, b1, b2 = a[:, :k], a[:, -k:], b[:, :k], b[:, -k:]
    own = max(cloud_distance(a1, a2), cloud_distance(b1, b2), KS_CRITICAL * np.sqrt(2.0 / k))
    ratio = max(cloud_distance(a1, b2), cloud_distance(b1, a2)) / own
    return ratio <= CLOUD_FACTOR, ratio


def is_rare(members: int, starts: int) -> bool:
    """Whether an attractor of ``members`` of ``starts`` starts is rare:
    ``starts`` new starts would all miss a basin of fraction members /
    starts with probability above :data:`MISS_PROBABILITY` (module docs)."""
    return (1.0 - members / starts) ** starts > MISS_PROBABILITY


class Merge:
    """The merges of one grid point's first-pass groups (union-find over
    their labels), with how each attractor came to be: ``family`` when a
    neutral-family link joined it, and how many first-pass groups it holds."""

    def __init__(self, label: np.ndarray):
        self.first = np.asarray(label, dtype=np.int64)
        self.parent = {int(k): int(k) for k in np.unique(self.first[self.first >= 0])}
        self.family_roots: set[int] = set()
        self.links: list[tuple[int, int, str]] = []

    def root(self, k: int) -> int:
        while self.parent[k] != k:
            self.parent[k] = self.parent[self.parent[k]]
            k = self.parent[k]
        return k

    def union(self, a: int, b: int, kind: str) -> None:
        """Join the groups of labels a and b (``kind``: orbit, family, cloud)."""
        ra, rb = self.root(a), self.root(b)
        family = kind == "family" or ra in self.family_roots or rb in self.family_roots
        if ra != rb:
            lo, hi = min(ra, rb), max(ra, rb)
            self.parent[hi] = lo
            self.family_roots.discard(hi)
            self.links.append((a, b, kind))
        if family:
            self.family_roots.add(self.root(a))

    def groups(self) -> dict[int, np.ndarray]:
        """{root: member start indices} of the current attractors."""
        roots = np.array([self.root(int(k)) if k >= 0 else -1 for k in self.first])
        return {int(r): np.nonzero(roots == r)[0] for r in np.unique(roots[roots >= 0])}

    def result(self, x_min: np.ndarray, x_max: np.ndarray) -> tuple[np.ndarray, list[dict]]:
        """(attractor index per start in canonical order, -1 failed; per
        attractor {family, merged_from}: whether a family, how many
        first-pass groups it holds)."""
        roots = np.array([self.root(int(k)) if k >= 0 else -1 for k in self.first], dtype=np.int64)
        out = np.full(roots.shape, -1, dtype=np.int64)
        good = roots >= 0
        if not good.any():
            return out, []
        order = canonical_order(roots[good], np.asarray(x_min)[good], np.asarray(x_max)[good])
        out[good] = [order[int(r)] for r in roots[good]]
        info = [None] * len(order)
        for r, k in order.items():
            info[k] = {"family": r in self.family_roots,
                       "merged_from": int(len(np.unique(self.first[roots == r])))}
        return out, info


def _commonest(values) -> str:
    vals, counts = np.unique(np.asarray(values).astype(str), return_counts=True)
    return str(vals[np.lexsort((vals, -counts))[0]])


def merge_orbits(m: Merge, samples: np.ndarray, period: np.ndarray, motion: np.ndarray,
                 is_neutral: np.ndarray, x_min: np.ndarray, x_max: np.ndarray, *,
                 atol: float, rtol: float) -> None:
    """The periodic merges of one point (module docs), in place on ``m``:
    one settled orbit (:func:`same_orbit`) links two groups of one period;
    groups of one class and period, every member neutral, whose x_n ranges
    overlap are one family."""
    groups = m.groups()
    keys = sorted(groups)
    period = np.asarray(period, dtype=int)
    for i, ka in enumerate(keys):
        for kb in keys[i + 1:]:
            ga, gb = groups[ka], groups[kb]
            pa, pb = np.unique(period[ga]), np.unique(period[gb])
            if m.root(ka) == m.root(kb) or len(pa) != 1 or len(pb) != 1 or pa[0] != pb[0] or pa[0] <= 0:
                continue
            p = int(pa[0])
            if any(same_orbit(samples[s], samples[t], p, atol=atol, rtol=rtol) for s in ga for t in gb):
                m.union(ka, kb, "orbit")
                continue
            if not (_commonest(motion[ga]) == _commonest(motion[gb]) and is_neutral[ga].all()
                    and is_neutral[gb].all()):
                continue
            overlap = min(x_max[ga].max(), x_max[gb].max()) >= max(x_min[ga].min(), x_min[gb].min())
            if overlap or translates(samples[ga[0]], samples[gb[0]], p, atol=atol, rtol=rtol):
                m.union(ka, kb, "family")


def cloud_candidates(m: Merge, motion: np.ndarray, period: np.ndarray, x_min: np.ndarray,
                     x_max: np.ndarray, lle: np.ndarray | None, lle_se: np.ndarray | None
                     ) -> list[tuple[int, int]]:
    """Pairs of groups (their keys in ``m.groups()``) that may be one
    non-periodic set: the same class among :data:`CLOUD_MOTIONS`, no member
    periodic, x_n ranges overlapping by at least :data:`CLOUD_OVERLAP` of
    the narrower one, and median exponents that differ by at most
    :data:`LLE_SE` combined standard errors (medians of the members'; not
    checked where unknown)."""
    groups = m.groups()
    keys = sorted(groups)
    out = []
    for i, ka in enumerate(keys):
        for kb in keys[i + 1:]:
            ga, gb = groups[ka], groups[kb]
            mot = _commonest(motion[ga])
            if mot not in CLOUD_MOTIONS or _commonest(motion[gb]) != mot or (period[ga] > 0).any() \
                    or (period[gb] > 0).any():
                continue
            lo, hi = max(x_min[ga].min(), x_min[gb].min()), min(x_max[ga].max(), x_max[gb].max())
            narrow = min(np.ptp([x_min[ga].min(), x_max[ga].max()]), np.ptp([x_min[gb].min(), x_max[gb].max()]))
            if hi - lo < CLOUD_OVERLAP * narrow:
                continue
            if lle is not None and lle_se is not None:
                la, lb = np.nanmedian(lle[ga]), np.nanmedian(lle[gb])
                sa, sb = np.nanmedian(lle_se[ga]), np.nanmedian(lle_se[gb])
                se = np.hypot(sa, sb)
                if np.isfinite(la) and np.isfinite(lb) and np.isfinite(se) and abs(la - lb) > LLE_SE * se:
                    continue
            out.append((ka, kb))
    return out


def spread(members: np.ndarray, x_min: np.ndarray, x_max: np.ndarray, final_state: np.ndarray | None,
           names: tuple[str, ...] | None = None) -> dict:
    """The spread of a family across its ``members``: the [lowest, highest]
    of their x_n minima and of their maxima, and per state coordinate the
    range of their final states (omitted without them; for a period-n
    family, n > 1, the members' phases along the orbit add to it)."""
    out = {"x_n_min": [float(x_min[members].min()), float(x_min[members].max())],
           "x_n_max": [float(x_max[members].min()), float(x_max[members].max())]}
    if final_state is not None:
        ptp = np.ptp(np.asarray(final_state)[members], axis=0)
        names = names or tuple(f"s{i}" for i in range(ptp.size))
        out["state"] = {n: float(v) for n, v in zip(names, ptp)}
    return out


def first_stage(first: np.ndarray, samples: np.ndarray, period: np.ndarray, motion: np.ndarray,
                x_min: np.ndarray, x_max: np.ndarray, is_neutral: np.ndarray, lle: np.ndarray | None,
                lle_se: np.ndarray | None, *, atol: float, rtol: float) -> tuple[Merge, list[tuple[int, int]]]:
    """The second pass up to its further integration, for one point whose
    first-pass labels are ``first``: (the merges so far, the candidate
    pairs of groups for the cloud test). Each pair's groups are integrated
    further from their first members (:func:`representatives`) and decided
    by :func:`last_stage`."""
    m = Merge(first)
    merge_orbits(m, samples, period, motion, is_neutral, x_min, x_max, atol=atol, rtol=rtol)
    return m, cloud_candidates(m, motion, period, x_min, x_max, lle, lle_se)


def representatives(m: Merge, pairs: list[tuple[int, int]]) -> list[int]:
    """The starts whose longer clouds :func:`last_stage` compares: the
    first member of each group of a candidate pair."""
    groups = m.groups()
    return sorted({int(groups[k][0]) for pair in pairs for k in pair})


def last_stage(m: Merge, pairs: list[tuple[int, int]], clouds: dict) -> None:
    """Merge the candidate pairs whose representatives' longer clouds
    (``clouds``: {start: (n_vars, K)}) are one set (:func:`same_cloud`);
    a cloud with a failed (non-finite) part decides nothing."""
    groups = m.groups()
    for ka, kb in pairs:
        ca, cb = clouds[int(groups[ka][0])], clouds[int(groups[kb][0])]
        if np.isfinite(ca).all() and np.isfinite(cb).all() and same_cloud(ca, cb)[0]:
            m.union(ka, kb, "cloud")


def group_point(samples, ok, x_min, x_max, period, motion, lle=None, lle_se=None, forcing_period=1.0, *,
                atol: float, rtol: float, longer=None) -> tuple[np.ndarray, list[dict]]:
    """Both passes for the starts of one point (module docs): (attractor
    index per start in canonical order, -1 failed; per attractor {family,
    merged_from}). ``longer(starts)`` returns {start: longer cloud} for the
    cloud test (without it, no chaotic groups are merged); ``lle``/``lle_se``
    per start (per unit time) and the forcing period decide neutrality (no
    family without them)."""
    from .grouping import group_starts

    samples, x_min, x_max = (np.asarray(v, dtype=float) for v in (samples, x_min, x_max))
    period, motion = np.asarray(period, dtype=int), np.asarray(motion).astype(str)
    first = group_starts(samples, ok, x_min, x_max, period, atol=atol, rtol=rtol)
    is_neutral = (neutral(lle, lle_se, forcing_period) if lle is not None
                  else np.zeros(len(first), dtype=bool))
    m, pairs = first_stage(first, samples, period, motion, x_min, x_max, is_neutral,
                           None if lle is None else np.asarray(lle, dtype=float),
                           None if lle_se is None else np.asarray(lle_se, dtype=float), atol=atol, rtol=rtol)
    if pairs and longer is not None:
        last_stage(m, pairs, longer(representatives(m, pairs)))
    return m.result(x_min, x_max)
