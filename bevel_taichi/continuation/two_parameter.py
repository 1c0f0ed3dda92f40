"""Fold and period-doubling curves of periodic orbits in two parameters.

A fold (period doubling) of a Pn orbit is a fixed point ``x`` of the n-period
stroboscopic map with a multiplier +1 (-1). Its curve in the plane of the
forcing frequency omega and a second parameter q solves the minimally
augmented system (Govaerts, Numerical Methods for Bifurcations of Dynamical
Equilibria, ch. 4; Kuznetsov, Elements of Applied Bifurcation Theory, 10.2;
BifurcationKit's fold and period-doubling curves of periodic orbits)

    G(x, omega, q) = Phi(n T; x, omega, q) - x = 0,    sigma(x, omega, q) = 0,

in the unknowns ``u = (x, omega, q)``, where ``sigma`` is the last component
of the bordered solve

    [[A, b], [c^T, 0]] [v; sigma] = [0; 1],    A = M - I (fold) or M + I (doubling),

with ``M`` the monodromy and ``b``, ``c`` the adjoint and direct null vectors
of ``A`` at the previous point of the curve (they keep the bordered matrix
regular, and ``sigma`` vanishes exactly where ``A`` is singular). That is
the doubling curves' test function. For folds the test function is
:func:`turning`, the omega component of the fixed-q branch's tangent oriented
by ``c``: ``det(M - I)`` over a positive factor, so with the same zeros as
``sigma`` on a smooth map, and on a kinked one changing sign only where the
branch turns (below). Call either one "the test function".

Pseudo-arclength: from point ``u_k`` with unit secant ``t_k`` the predictor
is ``u_k + ds t_k`` and the corrector solves the system on the hyperplane
``t_k . (u - u_k) = ds``. There the solutions of ``G = 0`` form a curve
``C`` through the predictor; ``C`` crosses the fold curve transversally (also
at a cusp, where the fold curve's tangent lies along the null vector). The
corrector is Newton on ``G = 0`` with the hyperplane and the constraint
``r . (u - u_pred) = z`` (``r`` the unit tangent of ``C``), and a scalar root
search on the test function of ``z`` (:class:`RootSearch`): secant steps, a
scan when they aim far, and once a sign change is found the Illinois variant
of regula falsi with bisection where it stalls. No derivative of the test
function is needed: the gear model's fixed-step map has small kinks where a
Runge-Kutta stage crosses the backlash (its monodromy, hence the test
function, jumps there), so a fold may lie at a kink where the test function
jumps over zero; the root search then converges to that sign change (to
within ``locate_tol`` in ``z``) where Newton would not converge. A kink
where a multiplier jumps over +1 without the branch turning changes the sign
of ``sigma`` of ``M - I`` but not of :func:`turning`: so fold curves follow
turns, not kinks. The
parameter derivatives of the flow are central differences (one flow call of
4 rows per row). Every curve of a batch advances in the same flow calls.

A step whose projection on the (omega, q) plane reverses the previous one
(a cusp's turn) is retried at half the step until ``turn_ds``, so the turn is
resolved on that scale for :mod:`.codim2` to locate the cusp.
A curve stops at ``max_points``, when it leaves the omega or q range
(``range``), at a cusp (``cusp``: :mod:`.codim2`), where its orbit grazes
(``grazing``: the problem's event function changes sign), or when the step
fell below ``ds_min`` (the corrector's last failure: ``max_iter``,
``singular``, ``diverged``, ``no_zero`` when the test function changed sign
nowhere within ``reach * ds`` of the predictor, ``turned`` when the secant
kept turning by more than ``acos(min_cos)``).
Neimark-Sacker curves are not continued.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .codim2 import plane_scale, stop_reason
from .curve import TARGETS, Curve, critical_matrix, null_vectors
from .shooting import solve_batch

__all__ = [
    "CurveSettings", "RootSearch", "advance", "correct", "directions_in_plane", "evaluate", "events_at", "jacobian",
    "newton", "parameter_derivatives", "rows_of", "sigma", "start", "test_value", "turning",
]


@dataclass
class CurveSettings:
    """Steps, ranges (omega ``p_*``, the second parameter ``q_*``) and tolerances."""

    ds: float = 0.01
    ds_min: float = 1e-5
    ds_max: float = 0.05
    max_points: int = 200
    p_min: float = -np.inf
    p_max: float = np.inf
    q_min: float = -np.inf
    q_max: float = np.inf
    tol: float = 1e-10           # Newton on G: |G|_inf <= tol (1 + |x|_inf)
    max_iter: int = 8
    locate_tol: float = 1e-9     # root search on sigma: step or bracket in z below this
    locate_iter: int = 40
    grow: float = 1.5
    fast: int = 8                # grow ds when the root search took at most this many evaluations
    min_cos: float = 0.0         # reject a step whose secant turned more than acos(min_cos): kinked folds zigzag
    reach: float = 10.0          # the root search looks for sigma's zero within reach * ds of the predictor
    divergence_bound: float = 1e6
    cusp_retreat: float = 0.05   # a cusp is confirmed this far behind its turn (fraction of the ranges' widths)
    turn_ds: float = 1e-3        # a step over a turn of the (omega, q) projection is retried until ds is below this


def sigma(mono: np.ndarray, kind, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The minimally augmented test function of each row (module docs); NaN where the bordered matrix is singular."""
    m, n = b.shape
    a = np.zeros((m, n + 1, n + 1))
    a[:, :n, :n] = critical_matrix(mono, kind)
    a[:, :n, n], a[:, n, :n] = b, c
    rhs = np.zeros((m, n + 1))
    rhs[:, n] = 1.0
    sol, _ = solve_batch(a, rhs)
    return sol[:, n]


def turning(mono: np.ndarray, dpar: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The fold test of each row: the omega component of the unit tangent
    ``t`` of the one-parameter branch at fixed q, the solution of
    ``[[M - I, dPhi/domega], [c^T, 0]] t = e_last`` (so oriented by
    ``c . t_x > 0``). By Cramer's rule it is ``det(M - I)`` over a positive
    factor, so its zeros are sigma's; where the fixed-step map's monodromy
    jumps at a kink it changes sign only if the branch turns there (a
    non-smooth fold), not where a multiplier merely jumps over +1 on a
    branch that goes on (which would change sigma's sign)."""
    m, n = c.shape
    a = np.zeros((m, n + 1, n + 1))
    a[:, :n, :n] = mono - np.eye(n)
    a[:, :n, n], a[:, n, :n] = dpar[:, :, 0], c
    rhs = np.zeros((m, n + 1))
    rhs[:, n] = 1.0
    t, _ = solve_batch(a, rhs)
    return t[:, n] / np.linalg.norm(t, axis=1)


def test_value(kind, mono, dpar, b, c) -> np.ndarray:
    """Per row the test function whose zero is continued: :func:`turning`
    for a fold, :func:`sigma` of ``M + I`` for a period doubling."""
    kinds = np.atleast_1d(kind)
    out = sigma(mono, kinds, b, c)
    fold = kinds == "fold"
    if fold.any():
        out[fold] = turning(mono[fold], dpar[fold], c[fold])
    return out


def parameter_derivatives(problem, x, rows, periods: int, columns) -> np.ndarray:
    """(m, n, 2) central differences of the final state in the two parameter
    columns (step ``fd_step * max(1, |p|)``), all in one states-only flow call."""
    m = len(x)
    shifted, steps = [], []
    for j in columns:
        h = problem.fd_step * np.maximum(1.0, np.abs(rows[:, j]))
        for sign in (1.0, -1.0):
            r = rows.copy()
            r[:, j] += sign * h
            shifted.append(r)
        steps.append(h)
    ends = problem.flow_states(np.tile(x, (4, 1)), np.concatenate(shifted), periods).reshape(4, m, -1)
    return np.stack([(ends[0] - ends[1]) / (2 * steps[0])[:, None],
                     (ends[2] - ends[3]) / (2 * steps[1])[:, None]], axis=2)


def rows_of(base: np.ndarray, columns, u: np.ndarray) -> np.ndarray:
    """Parameter rows: ``base`` with the two columns set from the last two components of ``u``."""
    rows = np.array(base, dtype=float)
    rows[:, columns[0]], rows[:, columns[1]] = u[:, -2], u[:, -1]
    return rows


def evaluate(problem, u, base, periods, columns):
    """Flow end, monodromy and the (n, 2) parameter derivatives at every
    ``u``: one flow call and one states-only call per period."""
    m, n = len(u), u.shape[1] - 2
    end, mono, dpar = np.empty((m, n)), np.empty((m, n, n)), np.empty((m, n, 2))
    rows = rows_of(base, columns, u)
    for q in np.unique(periods):
        sel = periods == q
        end[sel], mono[sel] = problem.flow(u[sel, :n], rows[sel], int(q))
        dpar[sel] = parameter_derivatives(problem, u[sel, :n], rows[sel], int(q), columns)
    return end, mono, dpar


def jacobian(mono, dpar):
    """(m, n, n + 2) derivative of G in (x, omega, q)."""
    n = mono.shape[-1]
    return np.concatenate([mono - np.eye(n), dpar], axis=2)


def newton(problem, guess, constraints, targets, base, periods, columns, settings):
    """Newton on ``G(u) = 0`` with two linear constraints ``constraints[i] @
    u = targets[i]`` (rows (m, 2, n + 2)) for every row. Returns ``(u,
    status, monodromy, dpar)`` at the last iterate."""
    u = np.array(guess, dtype=float)
    m, n2 = u.shape
    n = n2 - 2
    status = np.full(m, "max_iter", dtype=object)
    mono, dpar = np.full((m, n, n), np.nan), np.full((m, n, 2), np.nan)
    active = np.arange(m)
    for it in range(settings.max_iter + 1):
        if active.size == 0:
            break
        end, mono[active], dpar[active] = evaluate(problem, u[active], base[active], periods[active], columns)
        x = u[active, :n]
        g = end - x
        c = np.einsum("ijk,ik->ij", constraints[active], u[active]) - targets[active]
        bad = ~np.isfinite(g).all(axis=1) | (np.abs(end).max(axis=1) > settings.divergence_bound)
        small = np.abs(g).max(axis=1) <= settings.tol * (1 + np.abs(x).max(axis=1))
        done = ~bad & small & (np.abs(c).max(axis=1) <= settings.tol * (1 + np.abs(u[active]).max(axis=1)))
        status[active[bad]], status[active[done]] = "diverged", "converged"
        keep = ~bad & ~done
        if it == settings.max_iter or not keep.any():
            break
        a = np.concatenate([jacobian(mono[active[keep]], dpar[active[keep]]), constraints[active[keep]]], axis=1)
        step, singular = solve_batch(a, -np.concatenate([g[keep], c[keep]], axis=1))
        status[active[keep][singular]] = "singular"
        go = active[keep][~singular]
        u[go] += step[~singular]
        active = go
    return u, status.astype(str), mono, dpar


def directions_in_plane(mono, dpar, t):
    """Unit tangent ``r`` of the solution curve of ``G = 0`` inside the
    hyperplane normal to ``t``: the null vector of ``[[G_u], [t]]`` (SVD)."""
    a = np.concatenate([jacobian(mono, dpar), t[:, None, :]], axis=1)
    return np.linalg.svd(a)[2][:, -1, :]


class RootSearch:
    """The scalar search for a zero of sigma(z) of one curve's corrector.

    Secant steps from z = 0 and z = ``probe`` (ten to a corrector step
    ``ds``) while they stay within ``2 ds`` of 0 (at most
    ``SECANT_STEPS``); otherwise (a kinked sigma: nearly flat, with a jump
    over zero) a scan on both sides, ``+-2^k probe`` up to ``reach``. Once
    two values differ in sign, Illinois regula falsi on the bracket,
    bisecting when a step did not halve it. Done when a secant step or the
    bracket is below ``tol`` or sigma is exactly 0; ``no_zero`` when the
    scan found no sign change."""

    SECANT_STEPS = 6

    def __init__(self, probe: float, reach: float, tol: float):
        self.probe, self.reach, self.tol = probe, reach, tol
        self.points: list[tuple[float, float]] = []
        self.bracket = None                 # [lo, f_lo, hi, f_hi]
        self.side, self.slow = 0, False
        self.scan: list[float] | None = None
        self.status = "active"

    def next(self) -> float:
        if not self.points:
            return 0.0
        if len(self.points) == 1:
            return self.probe
        if self.bracket is not None:
            lo, f_lo, hi, f_hi = self.bracket
            return 0.5 * (lo + hi) if self.slow else (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if self.scan is None and len(self.points) <= self.SECANT_STEPS:
            (za, fa), (zb, fb) = self.points[-2:]
            z = zb - fb * (zb - za) / (fb - fa) if fb != fa else np.inf
            if abs(z) <= 20 * self.probe:
                return z
        if self.scan is None:
            k = np.arange(1, int(np.ceil(np.log2(self.reach / self.probe))) + 1)
            self.scan = [float(v) for d in self.probe * 2.0 ** k for v in (d, -d)]
        if not self.scan:
            self.status = "no_zero"
            return np.nan
        return self.scan.pop(0)

    def add(self, z: float, f: float) -> None:
        if not np.isfinite(f):
            self.status = "singular"
            return
        last = self.points[-1][0] if self.points else None
        self.points.append((z, f))
        if f == 0.0:
            self.status = "converged"
        elif self.bracket is not None:
            self._shrink(z, f)
        else:
            other = [p for p in self.points[:-1] if np.sign(p[1]) != np.sign(f)]
            if other:
                zo, fo = min(other, key=lambda p: abs(p[0] - z))
                self.bracket = [min(z, zo), f if z < zo else fo, max(z, zo), fo if z < zo else f]
            elif self.scan is None and len(self.points) > 2 and abs(z - last) <= self.tol:
                self.status = "converged"
        if self.bracket is not None and self.bracket[2] - self.bracket[0] <= self.tol:
            self.status = "converged"

    @property
    def width(self) -> float:
        """How closely the zero is located in z: the bracket's width, else the last secant step (0 at an exact zero)."""
        if self.points and self.points[-1][1] == 0.0:
            return 0.0
        if self.bracket is not None:
            return self.bracket[2] - self.bracket[0]
        return abs(self.points[-1][0] - self.points[-2][0]) if len(self.points) > 1 else np.inf

    def _shrink(self, z, f):
        lo, f_lo, hi, f_hi = self.bracket
        width = hi - lo
        if np.sign(f) == np.sign(f_lo):
            lo, f_lo = z, f
            f_hi = f_hi / 2 if self.side == 1 else f_hi    # Illinois: halve the stale end
            self.side = 1
        else:
            hi, f_hi = z, f
            f_lo = f_lo / 2 if self.side == -1 else f_lo
            self.side = -1
        self.slow = not self.slow and hi - lo > 0.5 * width
        self.bracket = [lo, f_lo, hi, f_hi]


def correct(problem, curves: list[Curve], anchor, t, ds, settings, columns):
    """The corrector of every curve (module docs). Returns per curve the
    point ``u``, its status, monodromy, dpar, the test function's value, the
    number of its evaluations and how closely its zero is located in z
    (:attr:`RootSearch.width`)."""
    m, n2 = anchor.shape
    n = n2 - 2
    base = np.array([c.params for c in curves])
    periods = np.array([c.period for c in curves])
    kinds = [c.kind for c in curves]
    b = np.array([c.bordering[0][0] for c in curves])
    cvec = np.array([c.bordering[1][0] for c in curves])
    pred = anchor + ds[:, None] * t
    r = directions_in_plane(np.array([c.monodromy[-1] for c in curves]), np.array([c.dpar for c in curves]), t)
    constraints = np.stack([t, r], axis=1)
    offsets = np.stack([np.einsum("ij,ij->i", t, anchor) + ds, np.einsum("ij,ij->i", r, pred)], axis=1)
    searches = [RootSearch(0.1 * d, settings.reach * d, settings.locate_tol) for d in ds]
    u, z_now = pred.copy(), np.zeros(m)
    mono, dpar, sig = np.full((m, n, n), np.nan), np.full((m, n, 2), np.nan), np.full(m, np.nan)
    status = np.full(m, "max_iter", dtype=object)
    for _ in range(settings.locate_iter):
        go = [i for i, s in enumerate(searches) if s.status == "active"]
        z = np.array([searches[i].next() for i in go])
        go, z = [i for i, zi in zip(go, z) if np.isfinite(zi)], z[np.isfinite(z)]
        if not go:
            break
        guess = u[go] + (z - z_now[go])[:, None] * r[go]
        targets = offsets[go] + np.stack([np.zeros(len(go)), z], axis=1)
        ui, st, mo, dp = newton(problem, guess, constraints[go], targets, base[go], periods[go], columns, settings)
        si = test_value(np.array([kinds[i] for i in go]), mo, dp, b[go], cvec[go])
        for j, i in enumerate(go):
            if st[j] != "converged":
                searches[i].status = str(st[j])
                continue
            u[i], mono[i], dpar[i], sig[i], z_now[i] = ui[j], mo[j], dp[j], si[j], z[j]
            searches[i].add(float(z[j]), float(si[j]))
    for i, s in enumerate(searches):
        status[i] = s.status if s.status != "active" else "max_iter"
    return (u, status.astype(str), mono, dpar, sig, np.array([len(s.points) for s in searches]),
            np.array([s.width for s in searches]))


def events_at(problem, u, base, periods, columns) -> np.ndarray:
    """The problem's event function at every ``u`` (NaN without one), one call per period."""
    out = np.full(len(u), np.nan)
    if problem.event is None:
        return out
    rows, n = rows_of(base, columns, u), u.shape[1] - 2
    for q in np.unique(periods):
        sel = periods == q
        out[sel] = problem.event(u[sel, :n], rows[sel], int(q))
    return out


def start(problem, points, q_index: int, settings: CurveSettings, directions=(1.0, -1.0)) -> list[Curve]:
    """Curves from the converged folds and period doublings among the
    one-parameter special ``points`` (their continuation parameter is
    omega), one per direction of q: the first point is the special point
    itself, its first step a step in q alone."""
    columns = (problem.omega_index, q_index)
    chosen = [p for p in points if p.kind in TARGETS and p.converged]
    curves = []
    for p in chosen:
        row = np.array(p.branch.params, dtype=float)
        row[problem.omega_index] = p.p
        for d in directions:
            curves.append(Curve(p.kind, p.branch.period, row, q_index, settings.ds, direction=d, origin=p))
    if not curves:
        return []
    u = np.array([np.concatenate([c.origin.state, c.params[list(columns)]]) for c in curves])
    base = np.array([c.params for c in curves])
    periods = np.array([c.period for c in curves])
    _, mono, dpar = evaluate(problem, u, base, periods, columns)
    events = events_at(problem, u, base, periods, columns)
    for i, c in enumerate(curves):
        c.bordering = null_vectors(mono[i:i + 1], c.kind)
        value = test_value(c.kind, mono[i:i + 1], dpar[i:i + 1], *c.bordering)[0]
        c.append(u[i], mono[i], dpar[i], value, 0, events[i], np.nan)   # located by the omega continuation
        c.tangent = np.zeros(len(u[i]))
        c.tangent[-1] = c.direction
    return curves


def _step(problem, curves: list[Curve], settings: CurveSettings, columns) -> None:
    """One predictor-corrector attempt for every curve: accept the point
    (maybe growing ds) or halve ds (ending the curve below ds_min)."""
    anchor = np.array([c.u(-1) for c in curves])
    t = np.array([c.tangent for c in curves])
    ds = np.array([c.ds for c in curves])
    u, status, mono, dpar, sig, evals, widths = correct(problem, curves, anchor, t, ds, settings, columns)
    secant = u - anchor
    secant /= np.linalg.norm(secant, axis=1, keepdims=True)
    turned = np.array([len(c) > 1 and not np.dot(secant[i], t[i]) >= settings.min_cos
                       for i, c in enumerate(curves)])
    coarse = np.array([c.ds > settings.turn_ds and _reverses(c, u[i], settings) for i, c in enumerate(curves)])
    accept = (status == "converged") & ~turned & ~coarse
    events = np.full(len(curves), np.nan)
    if accept.any():
        events[accept] = events_at(problem, u[accept], np.array([c.params for c in curves])[accept],
                                   np.array([c.period for c in curves])[accept], columns)
    for i, c in enumerate(curves):
        if not accept[i]:
            c.ds /= 2
            if c.ds < settings.ds_min and not coarse[i]:
                c.status = "turned" if turned[i] else str(status[i])
            continue
        if not (settings.p_min <= u[i, -2] <= settings.p_max and settings.q_min <= u[i, -1] <= settings.q_max):
            c.status = "range"
            continue
        c.append(u[i], mono[i], dpar[i], sig[i], evals[i], events[i], widths[i])
        c.tangent = secant[i]
        if evals[i] <= settings.fast:
            c.ds = min(c.ds * settings.grow, settings.ds_max)
        c.status = stop_reason(c, settings) or ("max_points" if len(c) >= settings.max_points else "active")


def _reverses(curve: Curve, u: np.ndarray, settings: CurveSettings) -> bool:
    """Whether the step to ``u`` reverses the curve's projection on the
    (omega, q) plane (scaled by the ranges' widths, as :mod:`.codim2` does):
    a cusp's turn. Such a step is retried at half the step until ``turn_ds``,
    so that the turn's neighbours, which locate the cusp, lie close to it."""
    if len(curve) < 2:
        return False
    scale = plane_scale(settings)
    last = np.array([curve.omega[-1], curve.q[-1]])
    before = np.array([curve.omega[-2], curve.q[-2]])
    return float(np.dot((last - before) / scale, (u[-2:] - last) / scale)) < 0


def advance(problem, curves: list[Curve], settings: CurveSettings) -> list[Curve]:
    """Continue every active curve until each has stopped (module docs)."""
    if not curves:
        return curves
    columns = (problem.omega_index, curves[0].q_index)
    while True:
        active = [c for c in curves if c.status == "active"]
        if not active:
            return curves
        _step(problem, active, settings, columns)
