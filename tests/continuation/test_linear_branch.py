"""The linear oscillator x'' + 2 zeta x' + x = F cos(omega t): its P1 branch
against the closed-form steady response, with no special points."""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import arclength as al, shooting, special
from oscillators import OMEGA, duffing

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ZETA, FORCE = 0.1, 0.5


def closed_form(omega):
    """State (x, x') at t = 0 of the periodic response F Re(H e^{i omega t})."""
    h = FORCE / (1 - omega ** 2 + 2j * ZETA * omega)
    return np.stack([h.real, (1j * omega * h).real], axis=-1)


@pytest.fixture(scope="module")
def branch():
    problem = duffing()
    settings = al.Settings(p_min=0.5, p_max=2.0, ds=0.05, ds_max=0.3)
    start = al.start(problem, [0.0, 0.0], [ZETA, 0.0, FORCE, 0.5], settings=settings)
    return special.follow(problem, [start], settings)


def test_branch_is_the_closed_form_response(branch):
    (b,) = branch
    omega, states = np.array(b.p), np.array(b.states)
    assert b.status == "range" and omega[0] == 0.5 and omega[-1] > 1.7
    assert np.all(np.diff(omega) > 0)
    exact = closed_form(omega)
    np.testing.assert_allclose(states, exact, rtol=0, atol=1e-8)
    amplitude = np.hypot(states[:, 0], states[:, 1] / omega)
    exact_amplitude = np.abs(FORCE / (1 - omega ** 2 + 2j * ZETA * omega))
    np.testing.assert_allclose(amplitude, exact_amplitude, rtol=0, atol=1e-8)


def test_no_special_points_and_all_stable(branch):
    (b,) = branch
    assert b.special == []
    assert b.stable.all()
    # the multipliers of a linear damped oscillator: |mu| = exp(-zeta T)
    expected = np.exp(-ZETA * 2 * np.pi / np.array(b.p))
    np.testing.assert_allclose([np.abs(mu).max() for mu in b.multipliers], expected, rtol=1e-8)


def test_shooting_an_affine_map_takes_one_newton_step():
    problem = duffing()
    omegas = np.array([0.6, 1.0, 1.4])
    rows = np.array([[ZETA, 0.0, FORCE, w] for w in omegas])
    res = shooting.shoot(problem, np.zeros((3, 2)), rows)
    assert list(res.status) == ["converged"] * 3
    assert list(res.iterations) == [1, 1, 1]
    np.testing.assert_allclose(res.states, closed_form(omegas), atol=1e-9)
    assert problem.parameter_index == OMEGA
