"""Special points of branches, and switching onto period-doubled branches.

Test functions of a point with n-period monodromy ``M`` (multipliers mu):

* fold: ``det(M - I)``, a real multiplier through +1. A sign change where
  the parameter component of the tangent also changes sign is a ``fold``;
  without the turn it is a ``branch_point`` (branches cross);
* period doubling: ``det(M + I)``, a real multiplier through -1;
* Neimark-Sacker: the product of ``|mu|^2 - 1`` over complex pairs, tested
  only between points with as many complex pairs (the product also changes
  sign where a pair turns real) and kept where the located point has a
  complex pair on the unit circle;
* grazing: the problem's event function of the orbit (for the gear, its
  contact minimum ``min x_n - b``). The vector field stays continuous while
  its Jacobian jumps, so this is a special point even where no multiplier
  crosses.

A sign change between consecutive points brackets a point, located on the
arclength ``s`` from the first: the corrector of :mod:`.arclength` solves at
``t_k . (u - u_k) = s`` and the Illinois variant of regula falsi (with
bisection steps where it stalls) drives the test function to zero until the
bracket in ``s`` is below ``locate_tol`` (all brackets in the same flow
calls). The first interval of a switched branch starts at the doubling point
itself, where the doubled map has a multiplier exactly +1, and is not tested.

:func:`switch` starts the 2n-period branch at a period doubling: from the
located orbit perturbed by ``ds`` along the eigenvector ``v`` of the
multiplier -1, the corrector solves with the constraint
``v . (x - x*) = ds`` (parameter free), so it lands on the new branch rather
than back on the old orbit. One side suffices: the orbit reached from
``x* - ds v`` is the same one, a period later. A non-smooth doubling
(``smooth`` False: the multiplier jumped over -1) is switched at the same way,
along the eigenvector of the multiplier nearest -1. :func:`follow`
continues, locates and switches in turn up to ``max_period``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.kinds import grazes, typing
from .arclength import Branch, Settings, advance, correct, tangents
from .shooting import multipliers

__all__ = [
    "SMOOTH_TOL",
    "SQRT_LAW_OFFSETS",
    "SpecialPoint",
    "follow",
    "indicators",
    "locate",
    "switch",
]

#: A located fold, doubling or Neimark-Sacker point is a smooth crossing when
#: its critical multiplier is within this of +1, -1 or the unit circle
#: (``smooth`` True). On the located RK4 map (the gear problem's flow) the
#: calibrated baseline's folds miss +1 by 1e-13 or less; the stepped map's
#: kinks made them miss by up to 8e-2 (docs/analysis.md, "Which folds are
#: smooth").
SMOOTH_TOL = 1e-3
#: Arclength offsets from a fold of the orbits its square-root law is fitted
#: to, on each side. They are fixed, not a fraction of the continuation's ds:
#: the parameter moves by about the square of the offset, and below about
#: 1e-4 that is within the corrector's tolerance, so the predictor would be
#: accepted uncorrected and every orbit would sit at the fold's parameter.
SQRT_LAW_OFFSETS = (1.5625e-4, 3.125e-4, 6.25e-4)

@dataclass
class SpecialPoint:
    """A located point: kind, branch, the interval [index, index + 1] it lies
    in, parameter value, orbit state, multipliers, tangent, the critical
    multiplier and (period doubling) its eigenvector, the test function's
    value there, whether the location converged, the event value, and
    whether the critical multiplier reached its target (:data:`SMOOTH_TOL`)."""

    kind: str
    branch: Branch
    index: int
    p: float
    state: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    tangent: np.ndarray
    critical: complex
    eigenvector: np.ndarray | None
    value: float
    converged: bool
    event: float = np.nan
    smooth: bool = True
    evidence: dict = field(default_factory=dict)


def indicators(mono: np.ndarray) -> dict[str, np.ndarray]:
    """Fold, period-doubling and Neimark-Sacker test functions of (m, n, n) matrices."""
    n = mono.shape[-1]
    mu = multipliers(mono)
    pairs = np.where(mu.imag > 1e-9, np.abs(mu) ** 2 - 1, 1.0)
    return {"fold": np.linalg.det(mono - np.eye(n)), "period_doubling": np.linalg.det(mono + np.eye(n)),
            "neimark_sacker": pairs.prod(axis=1).real}


def _brackets(branch: Branch, skip_first: bool) -> list[tuple[str, int]]:
    """(test, k) for every sign change of a test function between k and k+1."""
    if len(branch.monodromy) < 2:                    # no interval to test
        return []
    mono = np.array(branch.monodromy)
    values = indicators(mono)
    values["grazing"] = np.array(branch.events)
    mu = multipliers(mono)
    pairs = (mu.imag > 1e-9).sum(axis=1)           # complex pairs; NS only where their number holds
    out = []
    for name, v in values.items():
        change = np.sign(v[:-1]) * np.sign(v[1:]) < 0
        if name == "neimark_sacker":
            change &= pairs[:-1] == pairs[1:]
        change = np.flatnonzero(change)
        out += [(name, int(k)) for k in change if not (skip_first and k == 0)]
    return sorted(out, key=lambda item: item[1])


def _values_at(problem, u, mono, items) -> np.ndarray:
    """Each bracket's own test function at the corrected points ``u``."""
    values = indicators(mono)
    f = np.array([np.nan if name == "grazing" else values[name][i] for i, (_, _, name) in enumerate(items)])
    graze = np.flatnonzero([name == "grazing" for _, _, name in items])
    if graze.size:
        f[graze] = _events(problem, u[graze], [items[i] for i in graze])
    return f


def _solve_at(problem, items, s, settings):
    """Correct every bracket's point at arclength s from its left end."""
    branches = [b for b, _, _ in items]
    anchor = np.array([b.u(k) for b, k, _ in items])
    right = np.array([b.u(k + 1) for b, k, _ in items])
    t = np.array([b.tangents[k] for b, k, _ in items])
    s1 = np.einsum("ij,ij->i", t, right - anchor)
    guess = anchor + (s / s1)[:, None] * (right - anchor)
    base = np.array([b.params for b in branches])
    periods = np.array([b.period for b in branches])
    u, status, _, mono, dp = correct(problem, guess, anchor, t, s, base, problem.parameter_index,
                                     periods, settings)
    return u, status, mono, dp


def _events(problem, u, items, function=None):
    """The problem's event function (or ``function``) at points ``u`` of the
    items' branches (NaN without one), one call per period."""
    out = np.full(len(items), np.nan)
    function = problem.event if function is None else function
    if function is None:
        return out
    n, j = u.shape[1] - 1, problem.parameter_index
    rows = np.array([b.params for b, _, _ in items])
    rows[:, j] = u[:, n]
    periods = np.array([b.period for b, _, _ in items])
    for q in np.unique(periods):
        sel = periods == q
        out[sel] = function(u[sel, :n], rows[sel], int(q))
    return out


def _bracket_search(problem, items, settings):
    """Illinois regula falsi on every bracket's test function over the
    arclength, with a bisection step whenever the previous step did not halve
    the bracket (test functions of piecewise-smooth systems may jump). A
    bracket stops when narrower than ``locate_tol`` or at an exact zero; the
    others go on in the same calls. Returns per bracket the last corrected
    point, status, monodromy, dPhi/dp, test value and final width."""
    m, n1 = len(items), len(items[0][0].u(0))
    lo = np.zeros(m)
    hi = np.array([np.dot(b.tangents[k], b.u(k + 1) - b.u(k)) for b, k, _ in items])
    f_lo = np.array([_value(b, k, name) for b, k, name in items])
    f_hi = np.array([_value(b, k + 1, name) for b, k, name in items])
    side, slow = np.zeros(m, int), np.zeros(m, bool)
    u, status = np.full((m, n1), np.nan), np.full(m, "max_iter", dtype=object)
    mono, dp, f = np.full((m, n1 - 1, n1 - 1), np.nan), np.full((m, n1 - 1), np.nan), np.full(m, np.nan)
    active = np.ones(m, bool)
    for _ in range(settings.locate_iter):
        i = np.flatnonzero(active)
        if i.size == 0:
            break
        sub = [items[j] for j in i]
        secant = (lo[i] * f_hi[i] - hi[i] * f_lo[i]) / (f_hi[i] - f_lo[i])
        s = np.where(slow[i], 0.5 * (lo[i] + hi[i]), secant)
        u[i], status[i], mono[i], dp[i] = _solve_at(problem, sub, s, settings)
        f[i] = _values_at(problem, u[i], mono[i], sub)
        width = hi[i] - lo[i]
        left = np.sign(f[i]) == np.sign(f_lo[i])
        lo[i], hi[i] = np.where(left, s, lo[i]), np.where(left, hi[i], s)
        f_lo[i], f_hi[i] = np.where(left, f[i], f_lo[i]), np.where(left, f_hi[i], f[i])
        f_hi[i] = np.where(left & (side[i] == 1), f_hi[i] / 2, f_hi[i])   # Illinois: halve the stale end
        f_lo[i] = np.where(~left & (side[i] == -1), f_lo[i] / 2, f_lo[i])
        side[i] = np.where(left, 1, -1)
        slow[i] = ~slow[i] & (hi[i] - lo[i] > 0.5 * width)
        active[i] = (hi[i] - lo[i] > settings.locate_tol) & (f[i] != 0) & (status[i] == "converged")
    return u, status.astype(str), mono, dp, f, hi - lo


def locate(problem, branches: list[Branch], settings: Settings) -> list[SpecialPoint]:
    """Find and locate the special points of every branch (module docs); each
    is also appended to its branch's ``special`` list."""
    items = [(b, k, name) for b in branches for name, k in _brackets(b, b.origin is not None)]
    if not items:
        return []
    u, status, mono, dp, f, width = _bracket_search(problem, items, settings)
    t = tangents(mono, dp, np.array([b.tangents[k] for b, k, _ in items]))
    done = (status == "converged") & ((width <= settings.locate_tol) | (f == 0))
    events = _events(problem, u, items)
    distances = _events(problem, u, items, getattr(problem, "switching_distance", None))
    points = [_point(items[i], u[i], mono[i], t[i], f[i], done[i], events[i]) for i in range(len(items))]
    kept = [(p, d) for p, d in zip(points, distances) if p is not None]
    folds = [p for p, _ in kept if p.kind == "fold" and p.converged]
    laws = dict(zip(map(id, folds), sqrt_law(problem, folds, settings)))
    for p, d in kept:
        p.evidence = evidence(p, d, laws.get(id(p)))
    points = [p for p, _ in kept]
    for p in points:
        p.branch.special.append(p)
    return points


def _value(branch: Branch, k: int, name: str) -> float:
    if name == "grazing":
        return branch.events[k]
    return indicators(np.asarray(branch.monodromy[k])[None])[name][0]


def _point(item, u, mono, t, value, converged, event) -> SpecialPoint | None:
    branch, k, name = item
    mu = multipliers(mono[None])[0]
    target = {"fold": 1.0, "period_doubling": -1.0}.get(name)
    vec = None
    if target is not None:
        critical = mu[np.argmin(np.abs(mu - target))]
    else:
        critical = mu[np.argmin(np.abs(np.abs(mu) - 1))]
    if name == "fold" and np.sign(branch.tangents[k][-1]) == np.sign(branch.tangents[k + 1][-1]):
        name = "branch_point"
    if name == "neimark_sacker" and not (abs(critical.imag) > 1e-6 and abs(abs(critical) - 1) < 1e-4):
        return None
    miss = 0.0                                     # grazing: no multiplier target
    if name == "neimark_sacker":
        miss = abs(abs(critical) - 1)
    elif target is not None:
        miss = abs(critical - target)
    if name == "period_doubling":
        w, v = np.linalg.eig(mono)
        vec = np.real(v[:, np.argmin(np.abs(w + 1))])
        vec /= np.linalg.norm(vec)
    return SpecialPoint(name, branch, k, float(u[-1]), u[:-1].copy(), mu, mono.copy(), t,
                        complex(critical), vec, float(value), bool(converged), float(event),
                        bool(miss <= SMOOTH_TOL))


def sqrt_law(problem, folds: list[SpecialPoint], settings: Settings) -> list[dict]:
    """The square-root law of each located fold: orbits corrected at
    arclength +-s from the fold along its tangent (s in
    :data:`SQRT_LAW_OFFSETS`, both sides) have a real multiplier with
    1 - mu = +-c sqrt|p - p_fold|, so (1 - mu)^2 is linear in |p - p_fold|
    with no intercept. Per fold: the [distance, (1 - mu)^2] pairs, the
    least-squares slope and intercept and r^2 (one corrector call for all)."""
    if not folds:
        return []
    steps = np.concatenate([-np.array(SQRT_LAW_OFFSETS), SQRT_LAW_OFFSETS])
    m = len(steps)
    anchor = np.repeat([np.append(f.state, f.p) for f in folds], m, axis=0)
    t = np.repeat([f.tangent for f in folds], m, axis=0)
    s = np.tile(steps, len(folds))
    base = np.repeat([f.branch.params for f in folds], m, axis=0)
    periods = np.repeat([f.branch.period for f in folds], m)
    u, status, _, mono, _ = correct(problem, anchor + s[:, None] * t, anchor, t, s, base,
                                    problem.parameter_index, periods, settings)
    mu = multipliers(mono)
    out = []
    for i, f in enumerate(folds):
        pairs = []
        for j in range(i * m, (i + 1) * m):
            if status[j] != "converged" or not (np.isfinite(u[j]).all() and np.isfinite(mu[j]).all()):
                continue
            real = mu[j][np.abs(mu[j].imag) <= 1e-8 * np.maximum(1.0, np.abs(mu[j]))].real
            if real.size:
                pairs.append((abs(u[j, -1] - f.p), float((1 - real[np.argmin(np.abs(real - 1))]) ** 2)))
        out.append(_linear_fit(pairs))
    return out


def _linear_fit(pairs) -> dict:
    """Least-squares line through (x, y) pairs: slope, intercept, r^2; no
    line where fewer than three distinct x are given."""
    out = {"points": [[float(a), float(b)] for a, b in pairs]}
    if len({a for a, _ in pairs}) < 3:
        return out
    x, y = np.array(pairs).T
    slope, icept = np.polyfit(x, y, 1)
    resid = y - (slope * x + icept)
    r2 = 1 - float(resid @ resid) / max(float(((y - y.mean()) ** 2).sum()), 1e-300)
    return {**out, "slope": float(slope), "intercept": float(icept), "r2": float(r2)}


def evidence(point: SpecialPoint, distance: float, law: dict | None = None) -> dict:
    """Why a located point is typed as it is: the critical multiplier's miss
    of its target, the orbit's distance to a switching surface and, for a
    fold, the square-root law; ``reading`` smooth (miss within
    :data:`SMOOTH_TOL`), non-smooth (a larger miss with a grazing witness:
    distance below :data:`bevel_taichi.analysis.kinds.GRAZING_TOL`) or unresolved (a larger miss
    without one). ``law``: the fold's :func:`sqrt_law`."""
    target = {"fold": 1.0, "branch_point": 1.0, "period_doubling": -1.0}.get(point.kind)
    miss = (abs(point.critical - target) if target is not None
            else abs(abs(point.critical) - 1) if point.kind == "neimark_sacker" else 0.0)
    reading = typing(miss <= SMOOTH_TOL, distance)
    out = {"reading": reading, "miss": float(miss), "switching_distance": float(distance),
           "grazing": grazes(distance)}
    if law is not None:
        out["sqrt_law"] = law
    return out


def switch(problem, points: list[SpecialPoint], settings: Settings) -> list[Branch]:
    """A 2n-period branch from each period doubling in ``points`` (module
    docs). Its first point is the doubling point itself (tangent along the
    eigenvector), its second the corrected perturbed orbit; a correction that
    fails gives a branch of one point with the corrector's status."""
    pds = [p for p in points if p.kind == "period_doubling" and p.converged]
    if not pds:
        return []
    n = len(pds[0].state)
    anchor = np.array([np.append(p.state, p.p) for p in pds])
    t = np.array([np.append(p.eigenvector, 0.0) for p in pds])
    ds = np.full(len(pds), settings.ds)
    base = np.array([p.branch.params for p in pds])
    periods = np.array([2 * p.branch.period for p in pds])
    u, status, iters, mono, dp = correct(problem, anchor + ds[:, None] * t, anchor, t, ds, base,
                                         problem.parameter_index, periods, settings)
    ok = status == "converged"
    tan = np.full_like(t, np.nan)
    if ok.any():
        tan[ok] = tangents(mono[ok], dp[ok], t[ok])
    out = []
    for i, p in enumerate(pds):
        b = Branch(int(periods[i]), p.branch.params.copy(), settings.ds, origin=p)
        b.append(p.state, p.p, t[i], p.monodromy @ p.monodromy, 0, p.event)
        if ok[i]:
            b.append(u[i, :n], u[i, n], tan[i], mono[i], iters[i],
                     _events(problem, u[i:i + 1], [(b, 0, "")])[0])
        else:
            b.status = str(status[i])
        out.append(b)
    return out


def follow(problem, branches: list[Branch], settings: Settings) -> list[Branch]:
    """Continue ``branches``, locate their special points, switch at every
    period doubling whose doubled period is at most ``max_period`` and treat
    the new branches the same way. Returns every branch, the new ones after
    the ones they came from."""
    done: list[Branch] = []
    queue = list(branches)
    while queue:
        advance(problem, queue, settings)
        points = locate(problem, queue, settings)
        done += queue
        queue = switch(problem, [p for p in points if 2 * p.branch.period <= settings.max_period], settings)
    return done
