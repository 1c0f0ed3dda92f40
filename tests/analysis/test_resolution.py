"""Period detection at the samples' resolution: small splittings around a
large mean, the absolute floor, transients that still drift, the margin
flag, the logistic P4 and the golden-mean rotation."""

from __future__ import annotations

import numpy as np
import pytest
from known_maps import GOLDEN, logistic, rotation

from bevel_taichi.analysis import detect_period
from bevel_taichi.analysis.resolution import resolve_period

N = 64
ATOL = 1e-10


def test_small_p2_splitting_around_mean_one_is_p2():
    rng = np.random.default_rng(1)
    x = 1.0 + np.resize([0.0, 3e-4], N) + 1e-13 * rng.standard_normal(N)
    got = resolve_period(x, atol=ATOL)
    assert got["period"] == 2 and not got["drifting"] and not got["undecided"]
    assert got["miss"] <= 1.0
    # the reason for the new test: |mean| = 1 sets the old tolerance to 1e-3
    assert detect_period(x) == 1


def test_fixed_point_with_noise_at_the_floor_is_p1():
    rng = np.random.default_rng(2)
    x = 0.7 + 0.5 * ATOL * rng.uniform(-1, 1, N)   # |x_{k+1} - x_k| <= atol
    got = resolve_period(x, atol=ATOL)
    assert got["period"] == 1
    # the same noise with a floor ten times too fine fails, by a small margin
    tight = resolve_period(x, atol=ATOL / 10, rtol=0.0)
    assert tight["period"] == 0 and tight["undecided"] and not tight["drifting"]


def test_exponential_transient_is_drifting_not_periodic():
    k = np.arange(N)
    x = 0.4 + 0.2 * np.exp(-k / 50)
    got = resolve_period(x, atol=ATOL)
    assert got["period"] == 0 and got["drifting"] and not got["undecided"]
    # an oscillating approach to a P2 (returns alternate in sign, shrink)
    y = 1.0 + np.resize([0.0, 0.3], N) + 0.05 * (-0.93) ** k
    got = resolve_period(y, atol=ATOL)
    assert got["period"] == 0 and got["drifting"] and got["lag"] == 2
    # a slow linear creep under a P2: returns of one sign
    z = np.resize([0.0, 0.3], N) + 1e-3 * k
    assert resolve_period(z, atol=ATOL)["drifting"]


def test_logistic_p4_and_golden_rotation():
    x = np.stack([logistic(3.5), rotation(GOLDEN), logistic(3.9)])
    got = resolve_period(x, atol=1e-12)
    np.testing.assert_array_equal(got["period"], [4, 0, 0])
    np.testing.assert_array_equal(got["drifting"], [False, False, False])
    np.testing.assert_array_equal(got["undecided"], [False, False, False])
    assert got["miss"][1] > 50  # the golden rotation's closest return: 0.067 ptp
    assert got["lag"][1] == 21


def test_chaos_and_tori_do_not_read_as_drift():
    x = logistic(np.linspace(3.6, 4.0, 41))  # 3.82, 3.87: intermittency
    got = resolve_period(x, atol=1e-12)
    chaotic = got["period"] == 0
    assert chaotic.sum() > 25
    assert not got["drifting"][chaotic].any()
    rhos = np.random.default_rng(5).uniform(0.05, 0.45, 200)
    tori = np.stack([rotation(r, phase=r * 7) for r in rhos])
    assert not resolve_period(tori, atol=1e-12)["drifting"].any()


def test_several_variables_shape_nan_and_bad_input():
    x = np.stack([np.resize([1.0, 1.0 + 3e-4], N), np.resize([5.0, 5.0, 5.1, 5.1], N)])
    got = resolve_period(np.stack([x, x]), atol=[1e-10, 1e-10], var_axis=1)
    assert got["period"].shape == (2,) and (got["period"] == 4).all()
    bad = x.copy()
    bad[0, 3] = np.nan
    nan = resolve_period(bad, atol=ATOL, var_axis=0)
    assert nan["period"] == 0 and np.isnan(nan["miss"]) and not nan["undecided"]
    with pytest.raises(ValueError, match="atol"):
        resolve_period(x[0], atol=-1.0)
    with pytest.raises(ValueError, match="max_period"):
        resolve_period(x[0], atol=ATOL, max_period=0)
