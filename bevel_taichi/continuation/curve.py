"""One fold or period-doubling curve in two parameters (the record that
:mod:`.two_parameter` fills and :mod:`.codim2` inspects), and the critical
matrices ``M - I`` (fold) and ``M + I`` (period doubling) with their null
vectors."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .shooting import multipliers

__all__ = ["Curve", "TARGETS", "critical_matrix", "null_vectors"]

TARGETS = {"fold": 1.0, "period_doubling": -1.0}


@dataclass
class Curve:
    """A fold or period-doubling curve of a ``period``-period orbit: its base
    parameter row, the column of the second parameter, and per point the
    state, omega, q, monodromy, multipliers, sigma, evaluations of the root
    search, how closely it located the zero, and event value; its status, the special point it started from,
    the direction it left it (+1: increasing q) and its codimension-2 points."""

    kind: str
    period: int
    params: np.ndarray
    q_index: int
    ds: float
    direction: float = 1.0
    origin: object = None
    states: list = field(default_factory=list)
    omega: list = field(default_factory=list)
    q: list = field(default_factory=list)
    monodromy: list = field(default_factory=list)
    multipliers: list = field(default_factory=list)
    sigma: list = field(default_factory=list)          # the test function's value (two_parameter.test_value)
    evaluations: list = field(default_factory=list)
    events: list = field(default_factory=list)
    located: list = field(default_factory=list)        # the root search's final width in z (NaN at the start)
    status: str = "active"
    codim2: list = field(default_factory=list)
    bordering: tuple = (None, None)
    tangent: np.ndarray | None = None   # unit secant of the last step (at the start: along q)
    dpar: np.ndarray | None = None      # (n, 2) parameter derivatives of the flow at the last point
    turn: int | None = None             # a candidate cusp: the point where the projection turned

    def append(self, u, mono, dpar, sigma, evaluations, event, located=np.nan):
        n = len(u) - 2
        self.states.append(np.array(u[:n]))
        self.omega.append(float(u[n]))
        self.q.append(float(u[n + 1]))
        self.monodromy.append(np.array(mono))
        self.multipliers.append(multipliers(np.asarray(mono)[None])[0])
        self.sigma.append(float(sigma))
        self.evaluations.append(int(evaluations))
        self.events.append(float(event))
        self.located.append(float(located))
        self.bordering = null_vectors(np.asarray(mono)[None], self.kind)
        self.dpar = np.array(dpar)

    def u(self, k: int) -> np.ndarray:
        return np.concatenate([self.states[k], [self.omega[k], self.q[k]]])

    def __len__(self) -> int:
        return len(self.q)


def critical_matrix(mono: np.ndarray, kind) -> np.ndarray:
    """``M - I`` for a fold, ``M + I`` for a period doubling (batched;
    ``kind`` one name or one per row)."""
    target = np.array([TARGETS[k] for k in np.atleast_1d(kind)])
    return mono - target[:, None, None] * np.eye(mono.shape[-1])


def null_vectors(mono: np.ndarray, kind) -> tuple[np.ndarray, np.ndarray]:
    """(b, c) of each row: the left and right singular vectors of the
    critical matrix's smallest singular value (its adjoint and direct null
    vectors at a fold or doubling)."""
    u, _, vt = np.linalg.svd(critical_matrix(mono, kind))
    return u[:, :, -1], vt[:, -1, :]
