"""Block estimates of the largest exponent with a standard error: the
logistic map's known exponents, the equal-block formula and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from known_maps import logistic, logistic_log_growth

from bevel_taichi.analysis.lyapunov import with_error


def blocks_of(values, n_blocks):
    """Per-block sums of per-step log growth (..., K) -> (..., n_blocks)."""
    k = values.shape[-1] // n_blocks
    return values[..., :k * n_blocks].reshape(*values.shape[:-1], n_blocks, k).sum(-1), k


def test_logistic_r4_is_ln2_within_its_error():
    x = logistic(4.0, n=20000, x0=0.123)
    sums, k = blocks_of(logistic_log_growth(4.0, x), 20)
    lle, se = with_error(sums, k, 1.0)
    assert 0 < se < 0.02
    assert abs(lle - math.log(2)) < 4 * se
    # the mean is the window's exponent, whatever the blocking
    np.testing.assert_allclose(lle, logistic_log_growth(4.0, x).mean(), rtol=1e-12)


def test_periodic_orbit_has_negative_exponent_and_tiny_error():
    x = logistic(3.2, n=640)           # P2: ln |f'(x+) f'(x-)| / 2 per step
    sums, k = blocks_of(logistic_log_growth(3.2, x), 16)
    lle, se = with_error(sums, k, 2.0)  # T = 2 time units per sample
    r = 3.2
    exact = math.log(abs(-r * r + 2 * r + 4)) / 2 / 2.0
    assert abs(lle - exact) < 1e-9 and se < 1e-9


def test_equal_blocks_give_std_over_sqrt_n_and_unequal_are_weighted():
    rng = np.random.default_rng(4)
    sums = rng.normal(0.3, 0.1, size=(3, 10)) * 5
    lle, se = with_error(sums, 5, 0.5)
    blocks = sums / (5 * 0.5)
    np.testing.assert_allclose(lle, blocks.mean(-1))
    np.testing.assert_allclose(se, blocks.std(-1, ddof=1) / np.sqrt(10))
    n_i = np.array([1, 1, 2])
    lle, se = with_error(np.array([1.0, 3.0, 2.0]), n_i, 1.0)
    assert lle == pytest.approx(6.0 / 4)
    w, l_i = n_i / 4, np.array([1.0, 3.0, 1.0])
    assert se == pytest.approx(math.sqrt(1.5 * (w * w * (l_i - 1.5) ** 2).sum()))


def test_bad_input_and_nan():
    with pytest.raises(ValueError, match="2 blocks"):
        with_error([1.0], 1, 1.0)
    with pytest.raises(ValueError, match="block_periods"):
        with_error([1.0, 2.0], 0, 1.0)
    with pytest.raises(ValueError, match="period"):
        with_error([1.0, 2.0], 1, -1.0)
    lle, se = with_error([[1.0, np.nan], [1.0, 1.0]], 1, 1.0)
    assert np.isnan(lle[0]) and np.isnan(se[0]) and lle[1] == 1.0 and se[1] == 0.0
