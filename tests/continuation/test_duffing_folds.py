"""The hardening Duffing oscillator x'' + 2 zeta x' + x + gamma x^3 = F cos(omega t):
both folds of its hysteresis band, the unstable middle branch between them,
checked against a brute-force up/down sweep and a harmonic-balance estimate."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bevel_taichi.continuation import arclength as al, special
from oscillators import duffing

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ZETA, GAMMA, FORCE = 0.05, 0.1, 0.3
SWEEP_STEP = 0.01


@pytest.fixture(scope="module")
def branch():
    problem = duffing()
    settings = al.Settings(p_min=0.9, p_max=1.5, ds=0.05, ds_max=0.3)
    start = al.start(problem, [0.0, 0.0], [ZETA, GAMMA, FORCE, 0.9], settings=settings)
    (b,) = special.follow(problem, [start], settings)
    return b


def folds(b):
    return sorted(p.p for p in b.special if p.kind == "fold")


def test_two_folds_with_multiplier_one(branch):
    assert branch.status == "range"
    assert [p.kind for p in branch.special] == ["fold", "fold"]
    for p in branch.special:
        assert p.converged and p.smooth
        assert abs(p.critical - 1) < 1e-6
        assert abs(p.tangent[-1]) < 1e-6           # the parameter turns
    lo, hi = folds(branch)
    assert 1.1 < lo < hi < 1.3


def test_unstable_middle_branch_is_traced(branch):
    omega, stable = np.array(branch.p), branch.stable
    t_omega = np.array([t[-1] for t in branch.tangents])
    lo, hi = folds(branch)
    # the branch runs up in omega, back down between the folds, then up again
    assert (t_omega < 0).sum() >= 3
    assert np.all(~stable[t_omega < 0]) and np.all(stable[t_omega > 0])
    assert np.all((omega[t_omega < 0] > lo) & (omega[t_omega < 0] < hi))
    biggest = [np.abs(mu).max() for mu, s in zip(branch.multipliers, stable) if not s]
    assert min(biggest) > 1.0


def duffing_scalar(t, y, w):
    return [y[1], FORCE * np.cos(w * t) - 2 * ZETA * y[1] - y[0] - GAMMA * y[0] ** 3]


def sweep(omegas, periods=40):
    """Stroboscopic amplitude after ``periods`` periods at each omega, each
    run starting from the previous run's final state (a lab sweep)."""
    y, amp = np.zeros(2), []
    for w in omegas:
        sol = solve_ivp(duffing_scalar, (0, 2 * np.pi * periods / w), y, args=(w,), method="DOP853",
                        rtol=1e-8, atol=1e-10)
        y = sol.y[:, -1]
        amp.append(np.hypot(y[0], y[1] / w))
    return np.array(amp)


def test_folds_bracket_the_jumps_of_a_brute_force_sweep(branch):
    lo, hi = folds(branch)
    omegas = np.round(np.arange(1.10, 1.26 + 1e-9, SWEEP_STEP), 10)   # one attractor at either end
    up, down = sweep(omegas), sweep(omegas[::-1])[::-1]
    big = 0.5 * (up.max() + up.min())                 # between the two branches' amplitudes
    last_high_up = omegas[np.flatnonzero(up > big).max()]
    last_low_down = omegas[np.flatnonzero(down < big).min()]
    assert up[omegas > last_high_up].max() < big      # one jump down, no return
    assert hi - SWEEP_STEP < last_high_up <= hi
    assert lo <= last_low_down < lo + SWEEP_STEP


def hb_folds():
    """Folds of the one-term harmonic balance x = A cos(omega t - phi):
    ((1 - w^2 + 3/4 gamma A^2)^2 + (2 zeta w)^2) A^2 = F^2, a cubic in A^2
    whose discriminant vanishes where two amplitudes merge."""
    def disc(w):
        c, k = 1 - w * w, 0.75 * GAMMA
        a, b, cc, d = k * k, 2 * c * k, c * c + 4 * ZETA ** 2 * w * w, -FORCE ** 2
        return 18 * a * b * cc * d - 4 * b ** 3 * d + b * b * cc * cc - 4 * a * cc ** 3 - 27 * a * a * d * d
    ws = np.linspace(1.0, 1.4, 401)
    d = disc(ws)
    return [brentq(disc, ws[i], ws[i + 1]) for i in np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))]


def hb_error(a, w):
    """Size of the one-term HB's frequency error: the neglected third harmonic
    has relative size r = gamma A^2 / (4 (9 w^2 - 1)), and shifts the cubic
    term's frequency correction 3 gamma A^2 / (8 w) by about that fraction;
    twice that is the bound."""
    return 2 * (3 * GAMMA * a ** 2 / (8 * w)) * GAMMA * a ** 2 / (4 * (9 * w ** 2 - 1))


def test_folds_agree_with_harmonic_balance(branch):
    hb = hb_folds()
    assert len(hb) == 2
    for p, w_hb in zip(sorted(branch.special, key=lambda q: q.p), hb):
        a = np.hypot(p.state[0], p.state[1] / p.p)
        assert abs(p.p - w_hb) < hb_error(a, p.p)
