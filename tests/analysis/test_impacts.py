"""Kahraman & Singh impact classes from the window minimum of x_n: the
class boundaries, broadcasting, NaN and the margins' signs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bevel_taichi.analysis import (
    DOUBLE_SIDED, IMPACT_REGIMES, NO_IMPACT, SINGLE_SIDED, double_sided_margin, grazing_margin,
    impact_regime,
)

UP = np.nextafter(1.0, 2.0)  # the float just above 1
DOWN = np.nextafter(-1.0, -2.0)  # just below -1


@pytest.mark.parametrize("x, want", [
    (2.5, "no_impact"), (UP, "no_impact"), (1.0, "single_sided"), (0.0, "single_sided"),
    (-1.0, "single_sided"), (DOWN, "double_sided"), (-7.0, "double_sided"),
])
def test_classes_at_the_boundaries(x, want):
    got = impact_regime(x, 1.0)
    assert got.shape == () and got == want


def test_zero_backlash():
    np.testing.assert_array_equal(impact_regime([1e-300, 0.0, -1e-300], 0.0),
                                  [NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED])


def test_broadcasting_with_b_as_array():
    x = np.array([[1.5], [0.5], [-0.5], [-1.5]])  # (4, 1)
    b = np.array([0.25, 1.0, 2.0])  # (3,)
    want = np.array([
        [NO_IMPACT, NO_IMPACT, SINGLE_SIDED],
        [NO_IMPACT, SINGLE_SIDED, SINGLE_SIDED],
        [DOUBLE_SIDED, SINGLE_SIDED, SINGLE_SIDED],
        [DOUBLE_SIDED, DOUBLE_SIDED, SINGLE_SIDED],
    ])
    got = impact_regime(x, b)
    assert got.shape == (4, 3)
    np.testing.assert_array_equal(got, want)
    np.testing.assert_allclose(grazing_margin(x, b), x - b)
    np.testing.assert_allclose(double_sided_margin(x, b), x + b)
    with pytest.raises(ValueError):
        impact_regime(np.zeros(4), np.ones(3))  # not broadcastable


def test_nan_is_diverged():
    got = impact_regime([np.nan, 2.0, 0.0], [1.0, np.nan, 1.0])
    np.testing.assert_array_equal(got, ["", "", SINGLE_SIDED])
    assert np.isnan(grazing_margin(np.nan, 1.0)) and np.isnan(double_sided_margin(np.nan, 1.0))


def test_negative_backlash_is_rejected():
    for f in (impact_regime, grazing_margin, double_sided_margin):
        with pytest.raises(ValueError):
            f(0.0, -1.0)


def test_margins_bracket_the_onsets_by_sign_change():
    # a sweep whose minimum deflection falls through both boundaries
    b = 1.0
    x = np.linspace(2.0, -2.0, 9)  # 2, 1.5, ..., -2 (exact in binary)
    g, d = grazing_margin(x, b), double_sided_margin(x, b)
    assert list(np.flatnonzero(np.diff(g > 0))) == [1]  # between 1.5 and 1.0
    assert list(np.flatnonzero(np.diff(d < 0))) == [6]  # between -1.0 and -1.5
    assert g[2] == 0.0 and d[6] == 0.0  # exactly at grazing / at double-sided onset
    np.testing.assert_array_equal(
        impact_regime(x, b), [NO_IMPACT] * 2 + [SINGLE_SIDED] * 5 + [DOUBLE_SIDED] * 2)


@given(x=st.floats(-1e6, 1e6), b=st.floats(0, 1e6))
def test_margins_signs_agree_with_the_classes(x, b):
    label = impact_regime(x, b)
    assert label in IMPACT_REGIMES
    assert (label == NO_IMPACT) == (grazing_margin(x, b) > 0)
    assert (label == DOUBLE_SIDED) == (double_sided_margin(x, b) < 0)
    assert (label == SINGLE_SIDED) == (grazing_margin(x, b) <= 0 <= double_sided_margin(x, b))
