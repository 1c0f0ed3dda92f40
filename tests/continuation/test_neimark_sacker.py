"""A Neimark-Sacker point of the forced van der Pol oscillator (mu = 0.2,
omega = 1.2) continued down in F: the entrained P1 orbit loses stability
through a complex pair on the unit circle, and a brute-force run settles on a
P1 orbit just above the point and keeps moving (no P1 attractor) just below."""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.continuation import Settings, follow, start
from oscillators import van_der_pol

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ROW = np.array([0.2, 1.0, 1.2])         # mu, F, omega


@pytest.fixture(scope="module")
def branch():
    problem = van_der_pol()
    x = van_der_pol(rtol=1e-8).flow_states(np.array([[1.0, 0.0]]), ROW[None], 100)
    settings = Settings(p_min=0.3, p_max=1.0, ds=0.05, ds_max=0.2, max_period=1)
    (b,) = follow(problem, [start(problem, x[0], ROW, direction=-1, settings=settings)], settings)
    return b


def test_neimark_sacker_located(branch):
    assert branch.status == "range" and branch.p[-1] < branch.p[0]
    assert [p.kind for p in branch.special] == ["neimark_sacker"]
    ns = branch.special[0]
    assert ns.converged and ns.smooth
    assert abs(abs(ns.critical) - 1) < 1e-6 and abs(ns.critical.imag) > 0.1
    k = ns.index
    assert branch.stable[k] and not branch.stable[k + 1]


def samples(force, periods=200, record=20):
    """Stroboscopic samples after a transient, by plain integration."""
    problem = van_der_pol(rtol=1e-9)
    row = ROW.copy()
    row[1] = force
    x = problem.flow_states(np.array([[1.0, 0.0]]), row[None], periods)
    out = [x[0]]
    for _ in range(record - 1):
        x = problem.flow_states(x, row[None], 1)
        out.append(x[0])
    return np.array(out)


def test_brute_force_settles_above_and_not_below(branch):
    f_ns = branch.special[0].p
    above, below = samples(f_ns + 0.05), samples(f_ns - 0.05)
    assert np.ptp(above, axis=0).max() < 1e-6
    assert np.ptp(below, axis=0).max() > 1e-2
