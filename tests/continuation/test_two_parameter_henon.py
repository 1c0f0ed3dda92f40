r"""Fold and period-doubling curves of the Hénon map's fixed point against
their closed forms, with the codimension-2 points on them.

The map (x, y) -> (1 - a x^2 + y, b x) has the fixed points
a x^2 + (1 - b) x - 1 = 0, y = b x, with Jacobian [[-2 a x, 1], [b, 0]]:
trace -2 a x, determinant -b, so the two multipliers multiply to -b.

* Fold (a multiplier +1): the double root, a = -(1 - b)^2 / 4 at
  x = 2 / (1 - b). The other multiplier is -b: +1 at b = -1 (a = -1: 1:1
  resonance).
* Period doubling (a multiplier -1): a = 3 (1 - b)^2 / 4 at
  x = 2 / (3 (1 - b)). The other multiplier is b: -1 at b = -1 (a = 3: 1:2
  resonance).

Both curves meet at b = 1, a = 0, but there the fixed point has gone to
infinity; the fold-flip is checked on the product map
(x, y) -> (x + a - x^2, b y) instead: fixed points (+-sqrt(a), 0) with
multipliers 1 - 2x and b, so its fold curve is a = 0 (other multiplier b:
fold-flip at b = -1, 1:1 at b = 1) and its doubling curve a = 1 (x = 1;
fold-flip at b = 1, 1:2 at b = -1).

The first parameter is a (the maps' "omega" column), the second b.
"""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import codim2, two_parameter as tp
from bevel_taichi.continuation.problem import Problem


class Henon(Problem):
    """The Hénon map as a batched problem: rows (a, b); ``periods`` iterates."""

    n, parameter_index, omega_index, fd_step = 2, 0, 0, 1e-7

    def flow(self, states, params, periods):
        x = np.array(states, float)
        a, b = params[:, 0], params[:, 1]
        mono = np.tile(np.eye(2), (len(x), 1, 1))
        for _ in range(periods):
            jac = np.zeros_like(mono)
            jac[:, 0, 0], jac[:, 0, 1], jac[:, 1, 0] = -2 * a * x[:, 0], 1.0, b
            mono = jac @ mono
            x = np.stack([1 - a * x[:, 0] ** 2 + x[:, 1], b * x[:, 0]], axis=1)
        return x, mono

    def flow_states(self, states, params, periods):
        return self.flow(states, params, periods)[0]


class Product(Henon):
    """(x, y) -> (x + a - x^2, b y): a fold and a flip in separate directions."""

    def flow(self, states, params, periods):
        x = np.array(states, float)
        a, b = params[:, 0], params[:, 1]
        mono = np.tile(np.eye(2), (len(x), 1, 1))
        for _ in range(periods):
            jac = np.zeros_like(mono)
            jac[:, 0, 0], jac[:, 1, 1] = 1 - 2 * x[:, 0], b
            mono = jac @ mono
            x = np.stack([x[:, 0] + a - x[:, 0] ** 2, b * x[:, 1]], axis=1)
        return x, mono


class Start:
    """A located special point as the one-parameter continuation hands it over."""

    def __init__(self, kind, x, a, b, y=None):
        y = b * x if y is None else y
        self.kind, self.converged, self.state, self.p = kind, True, np.array([x, y]), a
        self.branch = type("B", (), {"params": np.array([a, b]), "period": 1})()


def fold_a(b):
    return -(1 - b) ** 2 / 4


def doubling_a(b):
    return 3 * (1 - b) ** 2 / 4


@pytest.fixture(scope="module")
def curves():
    b0 = 0.3
    starts = [Start("fold", 2 / (1 - b0), fold_a(b0), b0),
              Start("period_doubling", 2 / (3 * (1 - b0)), doubling_a(b0), b0)]
    return follow(Henon(), starts, q_max=0.8)


def follow(problem, starts, q_max=1.5):
    settings = tp.CurveSettings(ds=0.05, ds_max=0.1, q_min=-1.5, q_max=q_max, p_min=-10, p_max=10, max_points=200)
    found = tp.start(problem, starts, 1, settings)
    tp.advance(problem, found, settings)
    for c in found:
        codim2.detect(c)
    return {(c.kind, c.direction): c for c in found}


def test_curves_follow_the_closed_forms(curves):
    for (kind, _), c in curves.items():
        a, b = np.array(c.omega), np.array(c.q)
        exact = fold_a(b) if kind == "fold" else doubling_a(b)
        assert np.allclose(a, exact, atol=1e-8), kind
        target = tp.TARGETS[kind]
        assert all(np.min(np.abs(mu - target)) < 1e-7 for mu in c.multipliers)
        assert c.status == "range" and len(c) > 10


def point(c, kind):
    (p,) = [p for p in c.codim2 if p.kind == kind]
    return p


def test_fold_flip_and_resonances_of_the_product_map():
    found = follow(Product(), [Start("fold", 0.0, 0.0, 0.0, 0.0), Start("period_doubling", 1.0, 1.0, 0.0, 0.0)])
    assert np.allclose(found[("fold", 1.0)].omega, 0.0, atol=1e-9)
    assert np.allclose(found[("period_doubling", -1.0)].omega, 1.0, atol=1e-9)
    expected = {("fold", -1.0): ("fold_flip", -1.0), ("fold", 1.0): ("resonance_1_1", 1.0),
                ("period_doubling", 1.0): ("fold_flip", 1.0), ("period_doubling", -1.0): ("resonance_1_2", -1.0)}
    for key, (kind, b) in expected.items():
        p = point(found[key], kind)
        assert p.q == pytest.approx(b, abs=1e-9), key         # the test functions are linear in b here
        f0, f1 = p.evidence["test_function"]
        assert f0 * f1 < 0 and len(p.evidence["multipliers"]) == 2


def test_resonances_where_the_second_multiplier_reaches_the_target(curves):
    one_one = point(curves[("fold", -1.0)], "resonance_1_1")
    assert one_one.q == pytest.approx(-1.0, abs=1e-2) and one_one.omega == pytest.approx(-1.0, abs=2e-2)
    one_two = point(curves[("period_doubling", -1.0)], "resonance_1_2")
    assert one_two.q == pytest.approx(-1.0, abs=1e-2) and one_two.omega == pytest.approx(3.0, abs=3e-2)
