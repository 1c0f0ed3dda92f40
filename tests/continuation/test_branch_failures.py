"""Statuses: shooting rows that converge, run out of iterations or diverge;
a branch whose corrector keeps failing ends with a status while another
branch of the same batch goes on."""

from __future__ import annotations

import pytest
from dataclasses import dataclass

import numpy as np

from bevel_taichi.continuation import arclength as al, shooting
from bevel_taichi.continuation.problem import Problem
from oscillators import F, OMEGA, duffing


def test_shooting_statuses_per_orbit():
    problem = duffing()
    rows = np.array([[0.1, 0.0, 0.5, 1.0],       # linear: one Newton step
                     [0.05, 0.1, 0.3, 1.18],     # Duffing in its hysteresis band, far guess
                     [0.1, 0.0, 0.5, 1.0]])
    guesses = np.array([[0.0, 0.0], [6.0, -4.0], [1e7, 0.0]])
    res = shooting.shoot(problem, guesses, rows, max_iter=2)
    assert list(res.status) == ["converged", "max_iter", "diverged"]
    assert list(res.iterations) == [1, 2, 0]
    assert res.residual[0] < 1e-10 and res.residual[1] > 1e-10


def test_singular_newton_matrices_are_flagged():
    a = np.array([np.eye(2), [[1.0, 2.0], [2.0, 4.0]], np.full((2, 2), np.nan)])
    x, singular = shooting.solve_batch(a, np.ones((3, 2)))
    assert list(singular) == [False, True, True]
    np.testing.assert_array_equal(x[0], [1.0, 1.0])
    assert np.isnan(x[1:]).all()


@dataclass
class FailsAbove(Problem):
    """The linear oscillator whose flow fails (NaN, as a diverged engine
    trajectory returns) for rows with F = ``force`` above ``omega_max``."""

    inner: Problem
    force: float
    omega_max: float

    def __post_init__(self):
        self.n, self.parameter_index, self.omega_index = 2, OMEGA, OMEGA

    def flow(self, states, params, periods):
        end, mono = self.inner.flow(states, params, periods)
        bad = (params[:, F] == self.force) & (params[:, OMEGA] > self.omega_max)
        end[bad], mono[bad] = np.nan, np.nan
        return end, mono

    def flow_states(self, states, params, periods):
        return self.flow(states, params, periods)[0]


@pytest.mark.slow
def test_failing_branch_stops_and_the_other_goes_on():
    problem = FailsAbove(duffing(), force=0.5, omega_max=1.2)
    settings = al.Settings(p_min=0.5, p_max=1.5, ds=0.05, ds_max=0.2, ds_min=1e-4)
    failing = al.start(problem, [0.0, 0.0], [0.1, 0.0, 0.5, 0.8], settings=settings)
    going = al.start(problem, [0.0, 0.0], [0.1, 0.0, 0.2, 0.8], settings=settings)
    al.advance(problem, [failing, going], settings)
    assert failing.status == "diverged"
    assert 1.2 - 1e-3 < failing.p[-1] <= 1.2          # halved down to ds_min against the failure
    assert going.status == "range" and going.p[-1] > 1.5 - 0.2
    assert np.isfinite(np.array(going.states)).all()


def test_start_that_does_not_converge_has_the_status():
    problem = duffing()
    settings = al.Settings(max_iter=1)
    b = al.start(problem, [6.0, -4.0], [0.05, 0.1, 0.3, 1.18], settings=settings)
    assert b.status == "max_iter" and len(b) == 0
    assert al.advance(problem, [b], settings) == [b] and len(b) == 0
