"""Pseudo-arclength continuation of periodic orbits in one parameter.

The unknown is ``u = (x, p)``: a state at a period start and the parameter.
A point of a Pn branch solves ``G(u) = Phi(n T; x, p) - x = 0``. From a point
``u_k`` with unit tangent ``t_k`` (the null vector of ``[M - I, dPhi/dp]``,
oriented along the branch) the predictor is ``u_k + ds t_k`` and the
corrector is Newton on the extended system

    G(u) = 0,    t_k . (u - u_k) - ds = 0,

whose Jacobian ``[[M - I, dPhi/dp], [t_k]]`` stays regular at folds: the
parameter turns and the unstable part is traced. The step grows by ``grow``
when the corrector needed at most ``fast_iter`` iterations, halves when it
fails (or the tangent turned by more than ``acos(min_cos)``), and stays in
``[ds_min, ds_max]``. Every branch of a batch advances in the same flow calls
(grouped by period). A branch stops with a status: ``max_points``, ``range``
(the next point left ``[p_min, p_max]``), or, when the step fell below
``ds_min``, the corrector's last failure (``max_iter``, ``singular``,
``diverged``, or ``turned`` when the tangent kept turning too fast); the
other branches go on. The Floquet multipliers (the
eigenvalues of the monodromy) are kept at every point; a point is stable when
they all lie inside the unit circle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .shooting import multipliers, shoot, solve_batch

__all__ = ["Branch", "Settings", "advance", "bordered", "correct", "evaluate", "param_rows", "start", "tangents"]


@dataclass
class Settings:
    """Step bounds, tolerances and stopping rules of a continuation."""

    ds: float = 0.02
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_points: int = 400
    p_min: float = -np.inf
    p_max: float = np.inf
    tol: float = 1e-10             # Newton: |G|_inf <= tol (1 + |x|_inf)
    max_iter: int = 8
    fast_iter: int = 3
    grow: float = 1.5
    min_cos: float = 0.9
    divergence_bound: float = 1e6
    max_period: int = 8            # branch switching stops beyond this period
    locate_tol: float = 1e-10      # special points: final bracket in arclength
    locate_iter: int = 60


@dataclass
class Branch:
    """One branch: its period (in forcing periods), its base parameter row,
    and per point the state, parameter, tangent, monodromy, multipliers,
    corrector iterations (and event value when the problem has one)."""

    period: int
    params: np.ndarray
    ds: float
    states: list = field(default_factory=list)
    p: list = field(default_factory=list)
    tangents: list = field(default_factory=list)
    monodromy: list = field(default_factory=list)
    multipliers: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    events: list = field(default_factory=list)
    status: str = "active"
    origin: object = None          # the special point this branch was switched from
    special: list = field(default_factory=list)

    def append(self, x, p, t, mono, it, event=np.nan):
        self.states.append(np.array(x))
        self.p.append(float(p))
        self.tangents.append(np.array(t))
        self.monodromy.append(np.array(mono))
        self.multipliers.append(multipliers(np.asarray(mono)[None])[0])
        self.iterations.append(int(it))
        self.events.append(float(event))

    def u(self, k: int) -> np.ndarray:
        return np.append(self.states[k], self.p[k])

    @property
    def stable(self) -> np.ndarray:
        return np.array([np.abs(mu).max() < 1 for mu in self.multipliers])

    def __len__(self) -> int:
        return len(self.p)


def param_rows(base: np.ndarray, index: int, p: np.ndarray) -> np.ndarray:
    """Copies of the base rows with column ``index`` set to ``p``."""
    rows = np.array(base, dtype=float)
    rows[:, index] = p
    return rows


def evaluate(problem, x, rows, periods):
    """Flow, monodromy and dPhi/dp of every row: per period, one flow call
    for all its rows and one (states only, twice the rows) for dPhi/dp."""
    m, n = x.shape
    end, mono, dp = np.empty((m, n)), np.empty((m, n, n)), np.empty((m, n))
    periods = np.asarray(periods)
    for q in np.unique(periods):
        sel = periods == q
        end[sel], mono[sel] = problem.flow(x[sel], rows[sel], int(q))
        dp[sel] = problem.dflow_dp(x[sel], rows[sel], int(q))
    return end, mono, dp


def bordered(mono, dp, last_row):
    """The (m, n+1, n+1) matrices ``[[M - I, dPhi/dp], [last_row]]``."""
    m, n = dp.shape
    a = np.zeros((m, n + 1, n + 1))
    a[:, :n, :n] = mono - np.eye(n)
    a[:, :n, n] = dp
    a[:, n] = last_row
    return a


def tangents(mono, dp, previous):
    """Unit null vectors of ``[M - I, dPhi/dp]`` oriented along ``previous``
    (bordered solve ``[[M - I, dPhi/dp], [previous]] t = e_last``)."""
    m, n = dp.shape
    a = bordered(mono, dp, previous)
    rhs = np.zeros((m, n + 1))
    rhs[:, n] = 1.0
    t, _ = solve_batch(a, rhs)
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def correct(problem, guess, anchor, tangent, s, base, index, periods, settings):
    """Newton on ``G(u) = 0, tangent . (u - anchor) = s`` for every row.
    Returns ``(u, status, iterations, monodromy, dPhi/dp)`` at the last iterate."""
    u = np.array(guess, dtype=float)
    m, n1 = u.shape
    n = n1 - 1
    status = np.full(m, "max_iter", dtype=object)
    iters = np.zeros(m, int)
    mono, dp = np.full((m, n, n), np.nan), np.full((m, n), np.nan)
    active = np.arange(m)
    for it in range(settings.max_iter + 1):
        if active.size == 0:
            break
        x = u[active, :n]
        end, mono[active], dp[active] = evaluate(problem, x, param_rows(base[active], index, u[active, n]),
                                                 periods[active])
        g = end - x
        c = np.einsum("ij,ij->i", tangent[active], u[active] - anchor[active]) - s[active]
        bad = ~np.isfinite(g).all(axis=1) | (np.abs(end).max(axis=1) > settings.divergence_bound)
        small = np.abs(g).max(axis=1) <= settings.tol * (1 + np.abs(x).max(axis=1))
        done = ~bad & small & (np.abs(c) <= settings.tol * (1 + np.abs(s[active])))
        status[active[bad]], status[active[done]] = "diverged", "converged"
        keep = ~bad & ~done
        if it == settings.max_iter or not keep.any():
            break
        a = bordered(mono[active[keep]], dp[active[keep]], tangent[active[keep]])
        step, singular = solve_batch(a, -np.concatenate([g[keep], c[keep, None]], axis=1))
        status[active[keep][singular]] = "singular"
        go = active[keep][~singular]
        u[go] += step[~singular]
        iters[go] += 1
        active = go
    return u, status.astype(str), iters, mono, dp


def start(problem, state, params_row, periods: int = 1, *, direction: float = 1.0,
          settings: Settings | None = None) -> Branch:
    """A branch from a guess of a Pn orbit at the row's parameter value:
    shooting converges it, the tangent points towards increasing parameter
    (``direction`` +1) or decreasing (-1). A start that does not converge
    returns a branch without points and the shooting status."""
    settings = settings or Settings()
    row = np.asarray(params_row, dtype=float)
    res = shoot(problem, np.atleast_2d(state), row[None], periods, tol=settings.tol,
                max_iter=settings.max_iter, divergence_bound=settings.divergence_bound)
    branch = Branch(periods, row.copy(), settings.ds)
    if not res.converged[0]:
        branch.status = str(res.status[0])
        return branch
    j = problem.parameter_index
    x = res.states[:1]
    dp = problem.dflow_dp(x, row[None], periods)
    previous = np.zeros((1, x.shape[1] + 1))
    previous[0, -1] = direction
    t = tangents(res.monodromy[:1], dp, previous)[0]
    event = problem.event(x, row[None], periods)[0] if problem.event is not None else np.nan
    branch.append(x[0], row[j], t, res.monodromy[0], res.iterations[0], event)
    return branch


def _step(problem, branches: list[Branch], settings: Settings) -> None:
    """One predictor-corrector attempt for every branch in ``branches``:
    accept (append a point, maybe grow ds), or halve ds (ending the branch
    below ds_min)."""
    j, n = problem.parameter_index, len(branches[0].states[-1])
    anchor = np.array([b.u(-1) for b in branches])
    t0 = np.array([b.tangents[-1] for b in branches])
    ds = np.array([b.ds for b in branches])
    base = np.array([b.params for b in branches])
    periods = np.array([b.period for b in branches])
    u, status, iters, mono, dp = correct(problem, anchor + ds[:, None] * t0, anchor, t0, ds,
                                         base, j, periods, settings)
    ok = status == "converged"
    t = np.full_like(t0, np.nan)
    if ok.any():
        t[ok] = tangents(mono[ok], dp[ok], t0[ok])
    turned = ok & ~(np.einsum("ij,ij->i", t, t0) >= settings.min_cos)
    events = np.full(len(branches), np.nan)
    accept = ok & ~turned
    if problem.event is not None and accept.any():
        for q in np.unique(periods[accept]):
            sel = accept & (periods == q)
            events[sel] = problem.event(u[sel, :n], param_rows(base[sel], j, u[sel, n]), int(q))
    for i, b in enumerate(branches):
        if not accept[i]:
            b.ds /= 2
            if b.ds < settings.ds_min:
                b.status = "turned" if turned[i] else str(status[i])
            continue
        if not settings.p_min <= u[i, n] <= settings.p_max:
            b.status = "range"
            continue
        b.append(u[i, :n], u[i, n], t[i], mono[i], iters[i], events[i])
        if iters[i] <= settings.fast_iter:
            b.ds = min(b.ds * settings.grow, settings.ds_max)
        if len(b) >= settings.max_points:
            b.status = "max_points"


def advance(problem, branches: list[Branch], settings: Settings) -> list[Branch]:
    """Continue every active branch until each has stopped (see module docs)."""
    while True:
        active = [b for b in branches if b.status == "active"]
        if not active:
            return branches
        _step(problem, active, settings)
