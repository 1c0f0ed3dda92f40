"""Periodic orbits by shooting, many at once.

A Pn orbit is a fixed point of the n-th iterate of the stroboscopic map:
``G(x) = Phi(n T; x) - x = 0``. Newton's step solves ``(M - I) dx = -G``
with the monodromy matrix ``M`` of the n periods. Every orbit of a batch
advances in the same flow call (one per iteration); each ends with its own
status:

* ``converged``: ``|G|_inf <= tol (1 + |x|_inf)``, checked at the iterate, so
  the monodromy (and the Floquet multipliers) belong to the solution itself;
* ``max_iter``: still not converged after ``max_iter`` iterations;
* ``singular``: ``M - I`` is singular to working precision (a fold, or a
  multiplier at +1);
* ``diverged``: the flow failed or left ``divergence_bound``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RCOND_MIN", "STATUSES", "ShootingResult", "multipliers", "shoot", "solve_batch"]

STATUSES = ("converged", "max_iter", "singular", "diverged")
#: Reciprocal condition number below which a Newton matrix counts as singular.
RCOND_MIN = 1e-13


@dataclass
class ShootingResult:
    """Per orbit: state at a period start, status, iterations, the n-period
    monodromy matrix at that state and its eigenvalues (Floquet multipliers)."""

    states: np.ndarray        # (m, n)
    status: np.ndarray        # (m,) str, one of STATUSES
    iterations: np.ndarray    # (m,) int
    monodromy: np.ndarray     # (m, n, n)
    multipliers: np.ndarray   # (m, n) complex, by descending modulus
    residual: np.ndarray      # (m,) |G|_inf at the returned state

    @property
    def converged(self) -> np.ndarray:
        return self.status == "converged"


def multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of each matrix, sorted by descending modulus (NaN rows stay NaN)."""
    out = np.full(monodromy.shape[:2], np.nan + 0j)
    ok = np.isfinite(monodromy).all(axis=(1, 2))
    if ok.any():
        mu = np.linalg.eigvals(monodromy[ok])
        out[ok] = np.take_along_axis(mu, np.argsort(-np.abs(mu), axis=1), axis=1)
    return out


def solve_batch(a: np.ndarray, rhs: np.ndarray):
    """Solve ``a[i] x[i] = rhs[i]`` for every row; rows whose matrix is
    singular (or not finite) come back NaN and flagged. Returns (x, singular)."""
    m, n = rhs.shape
    x = np.full((m, n), np.nan)
    finite = np.isfinite(a).all(axis=(1, 2)) & np.isfinite(rhs).all(axis=1)
    singular = ~finite
    if finite.any():
        cond = np.linalg.cond(a[finite])
        ok = np.isfinite(cond) & (1.0 / cond > RCOND_MIN)
        idx = np.flatnonzero(finite)
        singular[idx[~ok]] = True
        if ok.any():
            x[idx[ok]] = np.linalg.solve(a[idx[ok]], rhs[idx[ok], :, None])[..., 0]
    return x, singular


def shoot(problem, states, params, periods: int = 1, *, tol: float = 1e-10,
          max_iter: int = 20, divergence_bound: float = 1e6) -> ShootingResult:
    """Newton on ``Phi(periods T; x) - x`` for every row, parameters fixed."""
    x = np.array(states, dtype=float)
    params = np.asarray(params, dtype=float)
    m, n = x.shape
    status = np.full(m, "max_iter", dtype=object)
    iters = np.zeros(m, int)
    mono = np.full((m, n, n), np.nan)
    resid = np.full(m, np.nan)
    active = np.arange(m)
    for it in range(max_iter + 1):
        if active.size == 0:
            break
        end, mat = problem.flow(x[active], params[active], periods)
        g = end - x[active]
        mono[active], resid[active] = mat, np.abs(g).max(axis=1)
        bad = ~np.isfinite(g).all(axis=1) | (np.abs(end).max(axis=1) > divergence_bound)
        done = ~bad & (resid[active] <= tol * (1 + np.abs(x[active]).max(axis=1)))
        status[active[bad]], status[active[done]] = "diverged", "converged"
        keep = ~bad & ~done
        if it == max_iter:
            break
        step, singular = solve_batch(mat[keep] - np.eye(n), -g[keep])
        status[active[keep][singular]] = "singular"
        go = active[keep][~singular]
        x[go] += step[~singular]
        iters[go] += 1
        active = go
    return ShootingResult(x, status.astype(str), iters, mono, multipliers(mono), resid)
