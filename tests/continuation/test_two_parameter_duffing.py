r"""The cusp of the hardening Duffing oscillator's frequency-response folds,
continued in (omega, F), against its harmonic-balance closed form.

x'' + 2 zeta x' + x + gamma x^3 = F cos(omega t). With x = A cos(omega t - phi)
and x^3 ~ (3/4) A^3 cos(omega t - phi), harmonic balance gives, with
y = A^2 and kappa = 3 gamma / 4,

    H(y, omega, F) = y [(1 - omega^2 + kappa y)^2 + 4 zeta^2 omega^2] - F^2 = 0.

A fold of the response in omega (at fixed F) is where H_y = 0, and the two
folds meet at the cusp where also H_yy = 0. With D = 1 - omega^2 + kappa y:

    H_y  = D^2 + 2 kappa y D + 4 zeta^2 omega^2 = 0,
    H_yy = 4 kappa D + 2 kappa^2 y = 0   =>   D = -kappa y / 2,

so (3/4) kappa^2 y^2 = 4 zeta^2 omega^2, kappa y = 4 zeta omega / sqrt(3),
D = -2 zeta omega / sqrt(3) and 1 - omega^2 = D - kappa y = -2 sqrt(3) zeta omega:

    omega_c = sqrt(3) zeta + sqrt(3 zeta^2 + 1),
    F_c^2 = y (D^2 + 4 zeta^2 omega_c^2) = 256 zeta^3 omega_c^3 / (9 sqrt(3) gamma).

Harmonic balance drops the third harmonic, whose relative size is about
gamma A^2 / 32 (A^2 = y_c = 16 zeta omega_c / (3 sqrt(3) gamma), so
gamma A^2 ~ 0.17 here): its error in F_c is of order 1 %, in omega_c of
order 1e-3, and these are the tolerances (the continuation's own error is
far smaller). At zeta = 0.05, gamma = 0.1 the folds of F = 0.3 lie near
1.15 and 1.21; both fold curves, continued down in F, end at the cusp.
"""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import arclength as al, special, two_parameter as tp
from oscillators import F as F_INDEX, duffing

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ZETA, GAMMA, FORCE = 0.05, 0.1, 0.3


def harmonic_balance_cusp(zeta, gamma):
    omega = np.sqrt(3) * zeta + np.sqrt(3 * zeta ** 2 + 1)
    return omega, np.sqrt(256 * zeta ** 3 * omega ** 3 / (9 * np.sqrt(3) * gamma))


@pytest.fixture(scope="module")
def curves():
    problem = duffing(rtol=1e-10, atol=1e-11)
    settings = al.Settings(p_min=0.9, p_max=1.5, ds=0.05, ds_max=0.3)
    start = al.start(problem, [0.0, 0.0], [ZETA, GAMMA, FORCE, 0.9], settings=settings)
    (branch,) = special.follow(problem, [start], settings)
    assert [p.kind for p in branch.special] == ["fold", "fold"]
    cs = tp.CurveSettings(ds=0.02, ds_max=0.1, q_min=0.0, q_max=0.5, p_min=0.5, p_max=2.0, max_points=60)
    found = tp.start(problem, branch.special, F_INDEX, cs, directions=(-1.0,))
    return tp.advance(problem, found, cs)


def test_both_fold_curves_end_at_one_cusp(curves):
    assert [c.status for c in curves] == ["cusp", "cusp"]
    (a,), (b,) = [c.codim2 for c in curves]
    assert a.kind == b.kind == "cusp"
    assert abs(a.omega - b.omega) < 1e-4 and abs(a.q - b.q) < 1e-3


def test_every_curve_point_is_a_fold(curves):
    for c in curves:
        for mu, value in zip(c.multipliers, c.sigma):
            assert np.min(np.abs(mu - 1)) < 1e-6 and abs(value) < 1e-8


def test_the_cusp_matches_harmonic_balance(curves):
    omega_c, force_c = harmonic_balance_cusp(ZETA, GAMMA)
    for c in curves:
        (cusp,) = c.codim2
        assert cusp.omega == pytest.approx(omega_c, abs=1e-3)
        assert cusp.q == pytest.approx(force_c, rel=0.015)
        assert cusp.evidence["projected_secant_cosine"] < 0
