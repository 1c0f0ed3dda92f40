"""Period detection at the samples' resolution: small splittings around a
large mean, the absolute floor, transients that still drift, the margin
flag, the logistic P4 and the golden-mean rotation, and decaying flip
transients (the logistic map on either side of its flip at r = 3)."""

from __future__ import annotations

import numpy as np
import pytest
from known_maps import GOLDEN, logistic, rotation

from bevel_taichi.analysis.resolution import resolve_period

N = 64
ATOL = 1e-10


def test_small_p2_splitting_around_mean_one_is_p2():
    rng = np.random.default_rng(1)
    x = 1.0 + np.resize([0.0, 3e-4], N) + 1e-13 * rng.standard_normal(N)
    got = resolve_period(x, atol=ATOL)
    assert got["period"] == 2 and not got["drifting"] and not got["undecided"]
    assert got["miss"] <= 1.0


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


# A flip transient of the logistic map: at r = 2.99 the fixed point's
# multiplier is 2 - r = -0.99, at r = 3.01 it is -1.01 and a P2 is born.
# atol 1e-6 is above the lag-2 returns, s (1 - mu^2) = 0.02 s, and below
# the lag-1 splitting s of 1e-5: the regime where lag 2 alone passes.
FLIP_ATOL = 1e-6
FIXED_301 = 1 - 1 / 3.01


def _quarter_ratio(x):
    """Mean |x_{k+1} - x_k| over the first quarter over the last quarter's."""
    r = np.abs(np.diff(x))
    q = r.size // 4
    return r[:q].mean() / r[-q:].mean()


def test_flip_transient_below_the_flip_is_not_p2():
    x = logistic(2.99, transient=800)   # from 0.3: splitting 1.4e-5 -> 9e-6
    assert _quarter_ratio(x) == pytest.approx(0.99 ** -48, rel=0.02)   # 1.62
    assert np.abs(x[2:] - x[:-2]).max() < FLIP_ATOL < np.abs(np.diff(x)).min()
    got = resolve_period(x, atol=FLIP_ATOL)
    assert got["period"] == 0 and got["drifting"]
    # later windows: the alternation has decayed below the tolerance, P1
    for transient in (1200, 1600, 2000):
        later = resolve_period(logistic(2.99, transient=transient), atol=FLIP_ATOL)
        assert later["period"] == 1 and not later["drifting"]


def test_flip_transient_above_the_flip_stays_p2():
    # from next to the fixed point the splitting grows (1.2e-5 -> 1.9e-5): P2
    growing = logistic(3.01, x0=FIXED_301 + 1e-7, transient=400)
    assert _quarter_ratio(growing) < 1 / 1.5
    assert np.abs(np.diff(growing)).min() > FLIP_ATOL
    got = resolve_period(growing, atol=FLIP_ATOL)
    assert got["period"] == 2 and not got["drifting"]
    # and the settled P2 (splitting 0.0665)
    settled = resolve_period(logistic(3.01), atol=1e-12)
    assert settled["period"] == 2 and not settled["drifting"]


def test_flip_transient_rule_keeps_a_steady_small_p2():
    # a steady splitting of 1e-5 with sample errors up to 0.4 atol, 200 windows
    rng = np.random.default_rng(7)
    x = 0.5 + np.resize([0.0, 1e-5], N) + 0.4 * FLIP_ATOL * rng.uniform(-1, 1, (200, N))
    got = resolve_period(x, atol=FLIP_ATOL)
    assert (got["period"] == 2).all() and not got["drifting"].any()
    # the same splitting decaying by 0.98 a sample is caught
    decaying = 0.5 + 1e-5 * (-0.98) ** np.arange(N) + 0.4 * FLIP_ATOL * rng.uniform(-1, 1, (200, N))
    assert (resolve_period(decaying, atol=FLIP_ATOL)["period"] == 0).all()


def test_flip_transient_towards_p2_is_not_p4():
    # a P2 (splitting 1e-4) with a P4 alternation of 1e-5 decaying by 0.99
    # a sample: lag 4 fits (4e-7), lag 2 (2e-5 falling to 1.2e-5) decays
    k = np.arange(N)
    p4 = 1e-5 * np.resize([1.0, 1.0, -1.0, -1.0], N)
    x = 0.5 + np.resize([0.0, 1e-4], N) + p4 * 0.99 ** k
    got = resolve_period(x, atol=FLIP_ATOL)
    assert got["period"] == 0 and got["drifting"]
    steady = resolve_period(0.5 + np.resize([0.0, 1e-4], N) + p4, atol=FLIP_ATOL)
    assert steady["period"] == 4 and not steady["drifting"]
