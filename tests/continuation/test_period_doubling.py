"""A period doubling of the twin-well oscillator x'' + delta x' - x + x^3 =
F cos(omega t) (delta = 0.25, omega = 1), continued in F: the multiplier -1 at
the located point and the switch onto the P2 branch."""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import arclength as al, shooting, special
from oscillators import twin_well

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ROW = np.array([0.25, 1.0, 0.175, 1.0])      # delta, alpha, F, omega


@pytest.fixture(scope="module")
def result():
    problem = twin_well()
    # the attractor reached from (0.5, 0.5) after 60 periods at F = 0.175
    x = twin_well(rtol=1e-8).flow_states(np.array([[0.5, 0.5]]), ROW[None], 60)
    settings = al.Settings(p_min=0.17, p_max=0.2, ds=0.005, ds_max=0.02, max_period=2, max_points=10)
    start = al.start(problem, x[0], ROW, settings=settings)
    return problem, special.follow(problem, [start], settings)


def test_doubling_located_with_multiplier_minus_one(result):
    _, branches = result
    p1 = branches[0]
    assert p1.period == 1 and p1.stable[0]
    pds = [p for p in p1.special if p.kind == "period_doubling"]
    assert len(pds) == 1
    pd = pds[0]
    assert pd.converged and pd.smooth
    assert abs(pd.critical + 1) < 1e-6
    k = pd.index
    assert p1.p[k] < pd.p < p1.p[k + 1]
    assert p1.stable[k] and not p1.stable[k + 1]       # stability lost through -1


def test_switch_onto_the_p2_branch(result):
    problem, branches = result
    pd = branches[0].special[0]
    assert [b.period for b in branches] == [1, 2]
    p2 = branches[1]
    assert p2.origin is pd and p2.status == "max_points" and len(p2) == 10
    # the P2 branch shares the doubling point
    np.testing.assert_array_equal(p2.states[0], pd.state)
    assert p2.p[0] == pd.p
    # its orbits have period 2: one period moves the state, two bring it back
    x, row = np.array(p2.states[1:]), np.tile(ROW, (len(p2) - 1, 1))
    row[:, 2] = p2.p[1:]
    once, twice = problem.flow_states(x, row, 1), problem.flow_states(x, row, 2)
    np.testing.assert_allclose(twice, x, atol=1e-8)
    gap = np.abs(once - x).max(axis=1)
    assert np.all(gap > 1e-3) and np.all(np.diff(gap) > 0)   # the samples alternate, more and more apart
    # and the branch is a fixed point of the doubled map only: shooting it as P1 goes elsewhere
    res = shooting.shoot(problem, x[-1:], row[-1:], 1)
    assert np.abs(res.states - x[-1]).max() > 1e-3
