"""Bisection evaluated ahead: while a bracket's midpoint is integrated, the
midpoints the next rounds may ask for are integrated beside it.

Near a chaos threshold a bracket's points are each extended for thousands
of periods before their exponent decides them, and its bisection rounds
run one after the other in a lane group of 8 with one lane busy: the last
brackets of a refinement are a chain no packing shortens. With few brackets
left, the points of the next :data:`DEPTH` rounds of such a bracket (both
halves' midpoints, and theirs) run in the idle lanes of the same launches
(:class:`.scheduling.Concurrent` tasks); when the bisection then asks for
one of them it waits for that point instead of starting it, and the points
of the half it did not take are cancelled. A point's result is its own
integration's (:mod:`bevel_taichi.engine.packed`), so the bisection asks
for, gets and locates exactly what it does without looking ahead: only the
omegas it asks for reach its bracket, and the points it never asked for are
neither kept nor reported.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..analysis import bifurcations as bif
from .scheduling import Concurrent

__all__ = ["DEPTH", "Ahead"]

#: Rounds looked ahead: 2 + 4 points beside the one asked for, a lane group.
DEPTH = 2
_HALF = (np.arange(1, 2) / 2)[0]       # the fraction bifurcations.refine bisects at


def _midpoint(a: float, b: float) -> float:
    """The omega :func:`bifurcations.refine` asks for inside (a, b), bit for bit."""
    return a + _HALF * (b - a)


class Ahead:
    """The ``evaluate`` callback of one bracket's bisection (module docs).
    ``measured`` gives (points, splittings, extra periods) of requests,
    ``record`` keeps the points the bisection asked for, ``tol`` is the
    refinement's width. It looks ahead once a point of the bracket needed
    an extension: then its neighbours, as near the same threshold, are likely
    to need one too, and the bracket is a long chain."""

    def __init__(self, concurrent: Concurrent, measured: Callable, record: Callable, br: bif.Bracket,
                 tol: float):
        self.concurrent, self.measured, self.record = concurrent, measured, record
        self.ends: tuple[float, float] | None = (br.a.omega, br.b.omega)
        self.asked: float | None = None
        self.tol = tol
        self.line = br.line
        self.slow = False                          # a point of this bracket was extended
        self.ahead: dict[float, object] = {}       # omega -> the task integrating it

    def __call__(self, requests: list) -> list[bif.Point]:
        if len(requests) != 1 or requests[0][2] is not None:
            self.ends = None                      # several points per round, or a continued branch
        else:
            self._follow(requests[0][1])
        if self.ends is not None and self.slow:
            self._look_ahead(*self.ends, DEPTH)
        if self.ends is None or requests[0][1] not in self.ahead:
            points, split, extra = self.measured(requests)
        else:
            points, split, extra = self.concurrent.join(self.ahead.pop(requests[0][1]))
        self.slow = self.slow or bool(np.any(extra >= 1024))
        self.record(requests, points, split)
        return points

    def _follow(self, omega: float) -> None:
        """Which half the bisection took (the new request is its midpoint),
        the other half's points cancelled; ``ends`` None when neither."""
        if self.ends is None:
            return
        if self.asked is not None:
            a, b, x = *self.ends, self.asked
            half = (a, x) if omega == _midpoint(a, x) else (x, b) if omega == _midpoint(x, b) else None
            self.ends = half
        self.asked = omega
        lo, hi = sorted(self.ends) if self.ends is not None else (np.inf, -np.inf)
        for w in [w for w in self.ahead if not lo < w < hi]:
            self.concurrent.cancel(self.ahead.pop(w))
        if self.ends is not None and omega != _midpoint(*self.ends):
            self.ends = None

    def _look_ahead(self, a: float, b: float, depth: int) -> None:
        """Start the points of ``depth`` rounds below the midpoint of (a, b)
        that are not started yet and that a bracket wider than ``tol`` asks for."""
        x = _midpoint(a, b)
        for lo, hi in ((a, x), (x, b)):
            if depth == 0 or abs(hi - lo) < self.tol:
                continue
            w = _midpoint(lo, hi)
            if w not in self.ahead:
                request = [(self.line, w, None)]
                self.ahead[w] = self.concurrent.spawn(lambda request=request: self.measured(request))
            self._look_ahead(lo, hi, depth - 1)
