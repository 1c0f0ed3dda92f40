"""Locating a local bifurcation by bisection on the stability of an orbit,
then typing it by the multiplier that crossed.

:func:`locate_bifurcation` shrinks a bracket [lo, hi] of a parameter at
one end of which the tracked orbit is stable (every |mu| < 1) and at the
other not (unstable, or absent: ``evaluate`` returns None). Each round
evaluates ``points`` interior parameters in one call (so the caller can
integrate them in one batch) and keeps the sub-bracket where stability
first changes, walking from the stable end; it stops when the bracket is
narrower than ``tol``, so its middle is within tol / 2 of the stability
boundary. The stable-side evaluations approach the boundary monotonically:
they are the ``before`` sequence of ``kinds.type_bifurcation``, the nearest
unstable-side ones its ``after``.

Limits: the bracket must hold one stability change (with several, the one
nearest the stable end is found); ``evaluate`` must follow one orbit (for a
flow: restart from the stable end's state, as ``bifurcations.refine``
does); an orbit whose multipliers jump (grazing) is located all the same,
and typed with ``smooth: False``.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .kinds import TOL, type_bifurcation

__all__ = ["Evaluate", "locate_bifurcation", "stable"]

Evaluate = Callable[[np.ndarray], Sequence[object]]


def stable(mu) -> bool:
    """True for an orbit (multipliers given, all finite) with every |mu| < 1."""
    if mu is None:
        return False
    m = np.asarray(mu, dtype=complex)
    return bool(m.size and np.isfinite(m).all() and (np.abs(m) < 1).all())


def _start(evaluate: Evaluate, lo: float, hi: float):
    """Evaluate the ends; orient so that ``a`` is the stable end."""
    mu_lo, mu_hi = evaluate(np.array([lo, hi]))
    s_lo, s_hi = stable(mu_lo), stable(mu_hi)
    if s_lo == s_hi:
        raise ValueError(f"no stability change between {lo!r} and {hi!r}: the orbit is "
                         f"{'stable' if s_lo else 'unstable or absent'} at both ends")
    if s_lo:
        return (lo, mu_lo), (hi, mu_hi)
    return (hi, mu_hi), (lo, mu_lo)


def locate_bifurcation(evaluate: Evaluate, lo: float, hi: float, *, tol: float = 1e-4,
                       points: int = 1, type_tol: float = TOL, period: int | None = None,
                       max_rounds: int = 200) -> dict:
    """The stability boundary of an orbit in [lo, hi] and its kind.

    ``evaluate``: parameters (1-d array) -> one multiplier array (or None:
    no orbit) each, in order. Returns ``type_bifurcation``'s dict plus
    "param" (the final bracket's middle), "param_lo", "param_hi",
    "period" (as given) and "rounds". ValueError when both ends are
    stable, or both are not.
    """
    if not tol > 0 or points < 1:
        raise ValueError("tol must be > 0 and points >= 1")
    (a, mu_a), (b, mu_b) = _start(evaluate, float(lo), float(hi))
    before, after = [mu_a], [(b, mu_b)]
    rounds = 0
    while abs(b - a) >= tol and rounds < max_rounds:
        rounds += 1
        inner = a + (b - a) * np.arange(1, points + 1) / (points + 1)
        results = list(evaluate(inner))
        for p, mu in zip(inner, results):
            if not stable(mu):
                b, mu_b = float(p), mu
                after.append((b, mu_b))
                break
            a, mu_a = float(p), mu
            before.append(mu_a)
    beyond = min(after, key=lambda pm: abs(pm[0] - a))[1]  # None: no orbit there
    out = type_bifurcation(before, beyond, tol=type_tol)
    lo_, hi_ = sorted((a, b))
    out.update({"param": 0.5 * (lo_ + hi_), "param_lo": lo_, "param_hi": hi_,
                "period": period, "rounds": rounds})
    return out
