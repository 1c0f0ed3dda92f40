"""Known answers for the Poincaré-sample motion classifier: synthetic cycles,
a quasi-periodic rotation, logistic-map chaos and its period-doubling route
(Feigenbaum), vectorised shapes, divergence and the window-length limit."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from known_maps import logistic

from bevel_taichi.analysis import (
    MOTION_ORDER, attractor_size, classify, detect_period, motion_sort_key, sample_lyapunov,
    sort_motions,
)

N = 64
K = np.arange(N)
GOLDEN = (1 + math.sqrt(5)) / 2


def cycle(values, n=N):
    """The cycle ``values`` repeated to n samples."""
    return np.resize(np.asarray(values, dtype=float), n)


def rotation(rho, n=N, phase=0.0):
    return np.cos(2 * np.pi * rho * np.arange(n) + phase)


@pytest.mark.parametrize("values, p", [
    ([0.37], 1), ([1e4], 1), ([0.0], 1), ([1.0, 2.0], 2), ([0.1, 0.9, 0.5], 3),
    ([0.0, 1.0, 0.5, -1.0], 4), ([3.0, 1.0, 3.0, 2.0], 4),
])
def test_synthetic_cycles(values, p):
    got = detect_period(cycle(values))
    assert got.shape == () and got == p
    motion, period = classify(cycle(values), lle=-0.1, diverged=False)
    assert motion == f"P{p}" and period == p


def test_tolerance_noise_below_stays_p1_and_above_is_not():
    rng = np.random.default_rng(7)
    tol = 1e-9 + 1e-3 * 1.0  # scale = max(ptp, |mean| = 0.5, floor 1) = 1
    u = rng.uniform(-1, 1, N)
    assert detect_period(0.5 + 0.4 * tol * u) == 1  # |x_{k+1} - x_k| <= 0.8 tol
    assert detect_period(0.5 + 10 * tol * u) == 0
    assert detect_period(0.5 + 10 * tol * u, rtol=1e-1) == 1  # rtol sets the tolerance
    # the |mean| term: a large offset loosens the test in proportion
    assert detect_period(1e3 + 0.4 * 1e3 * tol * u) == 1
    # a P2 whose split is below the floor-scaled tolerance reads P1, above it P2
    assert detect_period(cycle([1.0, 1.0 + 5e-4])) == 1
    assert detect_period(cycle([1.0, 1.0 + 5e-3])) == 2
    assert detect_period(cycle([1.0, 1.0 + 5e-4]), scale_floor=0.0, rtol=1e-6) == 2


def test_golden_rotation_is_quasi_periodic():
    x = rotation(GOLDEN)
    assert detect_period(x, max_period=32) == 0
    assert classify(x, 0.0, False)[0] == "QP"
    assert classify(x, None, False)[0] == "QP"  # sample-based fallback
    assert abs(sample_lyapunov(x)) < 0.05
    # the exponent is the primary criterion: a positive one makes it CH
    assert classify(x, 0.5, False)[0] == "CH"


def test_rotation_near_a_rational_is_that_period_within_tolerance():
    # rho = 1/7 + eps returns within ~2 pi 7 eps after 7 samples: below
    # the tolerance (2e-3) for eps = 1e-6, above it for eps = 1e-3
    assert detect_period(rotation(1 / 7 + 1e-6)) == 7
    assert detect_period(rotation(1 / 7 + 1e-3)) == 0
    assert detect_period(rotation(1 / 7 + 1e-6), rtol=1e-7) == 0


def test_logistic_chaos_is_ch():
    x = logistic(4.0)
    assert detect_period(x) == 0
    assert classify(x, math.log(2), False) == ("CH", 0)
    assert classify(x, None, False)[0] == "CH"
    assert 0.4 < sample_lyapunov(x) < 0.9  # exact ln 2 = 0.69, estimate saturates low
    assert classify(x, 0.0, False)[0] == "QP"  # rule: lle <= threshold -> QP


# Logistic map route to chaos (Feigenbaum): P2 at r = 3, P4 at 3.449, P8 at
# 3.544, chaos beyond 3.5699; the period-3 window opens at 1 + sqrt(8) = 3.828.
ROUTE = [(2.9, "P1", 1), (3.2, "P2", 2), (3.5, "P4", 4), (3.56, "P8", 8),
         (3.83, "P3", 3), (3.9, "CH", 0)]


def test_logistic_period_doubling_route():
    rs = np.array([r for r, _, _ in ROUTE])
    x = logistic(rs)
    np.testing.assert_array_equal(detect_period(x), [p for _, _, p in ROUTE])
    motion, period = classify(x, None, None)
    np.testing.assert_array_equal(motion, [m for _, m, _ in ROUTE])
    assert 1 + math.sqrt(8) < 3.83 < 3.8415  # inside the stable P3 window
    # the P8 orbit at 3.56 is not mistaken for P4: its lag-4 return misses
    assert np.abs(x[3, 4:] - x[3, :-4]).max() > 10 * 1e-3
    assert detect_period(x[3], max_period=7) == 0


def test_vectorised_shape_nan_and_diverged():
    rng = np.random.default_rng(3)
    kinds = rng.integers(0, 5, size=(5, 3))
    x = np.empty((5, 3, N))
    lib = {0: (cycle([0.2]), "P1", 1), 1: (cycle([0.2, 0.8, 0.4]), "P3", 3),
           2: (rotation(GOLDEN), "QP", 0), 3: (logistic(4.0), "CH", 0),
           4: (np.full(N, np.nan), "DIV", 0)}
    kinds[0, 0], kinds[4, 2] = 4, 3
    for idx in np.ndindex(5, 3):
        x[idx] = lib[kinds[idx]][0]
    x[1, 1, 17] = np.nan  # one NaN sample marks the point diverged
    want_m = np.array([[lib[k][1] for k in row] for row in kinds])
    want_p = np.array([[lib[k][2] for k in row] for row in kinds])
    want_m[1, 1], want_p[1, 1] = "DIV", 0
    assert detect_period(x).shape == (5, 3)
    np.testing.assert_array_equal(detect_period(x), want_p)
    for lle in (None, np.where(kinds == 3, 0.7, 0.0)):
        motion, period = classify(x, lle, np.zeros((5, 3), bool))
        assert motion.shape == period.shape == (5, 3)
        np.testing.assert_array_equal(motion, want_m)
        np.testing.assert_array_equal(period, want_p)
    # the flag alone marks divergence too, and broadcasts
    flag = np.zeros(3, bool)
    flag[2] = True
    motion, period = classify(x, None, flag)
    assert (motion[:, 2] == "DIV").all() and (period[:, 2] == 0).all()


def test_lle_nan_at_a_point_uses_the_fallback():
    x = np.stack([logistic(4.0), rotation(GOLDEN)])
    motion, _ = classify(x, np.array([np.nan, np.nan]), None)
    np.testing.assert_array_equal(motion, ["CH", "QP"])
    motion, _ = classify(x, np.array([0.0, np.nan]), None)
    np.testing.assert_array_equal(motion, ["QP", "QP"])


def test_window_must_hold_two_repetitions():
    p4 = [0.0, 1.0, 0.5, -1.0]
    assert detect_period(cycle(p4, 7)) == 0
    assert detect_period(cycle(p4, 8)) == 4
    assert detect_period(cycle([0.1, 0.9, 0.5], 5)) == 0
    assert detect_period(cycle([0.1, 0.9, 0.5], 6)) == 3
    assert detect_period(cycle([0.3], 1)) == 0 and detect_period(cycle([0.3], 2)) == 1
    assert detect_period(cycle(p4), max_period=3) == 0  # beyond max_period
    with pytest.raises(ValueError):
        detect_period(cycle(p4), max_period=0)


def test_var_axis_needs_every_variable_periodic():
    two = np.stack([cycle([0.5]), cycle([0.0, 2.0])])  # (n_vars=2, n_samples)
    assert detect_period(two, var_axis=0) == 2
    grid = np.stack([two, two[::-1], np.stack([cycle([0.5]), logistic(4.0)])])  # (3, 2, N)
    np.testing.assert_array_equal(detect_period(grid, var_axis=1), [2, 2, 0])
    np.testing.assert_array_equal(detect_period(np.moveaxis(grid, 1, 0), var_axis=0), [2, 2, 0])
    grid[1, 0, 5] = np.nan
    np.testing.assert_array_equal(detect_period(grid, var_axis=-2), [2, 0, 0])
    motion, _ = classify(grid, None, None, var_axis=1)
    np.testing.assert_array_equal(motion, ["P2", "DIV", "CH"])
    with pytest.raises(ValueError):
        detect_period(grid, var_axis=2)  # the sample axis


@settings(max_examples=200, deadline=None)
@given(data=st.data(), p=st.integers(1, 8), offset=st.floats(-100, 100),
       rel=st.floats(0.01, 10), shift=st.integers(0, 7))
def test_random_cycles_are_found(data, p, offset, rel, shift):
    # distinct values, separated by >= spacing > 4 x the tolerance
    # 1e-3 max(ptp, |mean|, 1) <= 1e-3 (|offset| + 40 spacing + 1): the cycle
    # is primitive, so its smallest period is exactly p
    spacing = rel * max(1.0, abs(offset))
    levels = data.draw(st.lists(st.integers(0, 40), min_size=p, max_size=p, unique=True))
    values = offset + spacing * np.array(levels, dtype=float)
    x = cycle(np.roll(values, shift))  # any starting phase
    assert detect_period(x) == p
    assert classify(x, None, None) == (f"P{p}", p)


@settings(max_examples=200, deadline=None)
@given(cyc=st.lists(st.integers(0, 3), min_size=1, max_size=8))
def test_cycles_with_repeated_values_give_their_primitive_period(cyc):
    primitive = next(d for d in range(1, len(cyc) + 1)
                     if len(cyc) % d == 0 and cyc == cyc[:d] * (len(cyc) // d))
    assert detect_period(cycle(cyc)) == primitive


def test_attractor_size_and_label_order():
    np.testing.assert_allclose(attractor_size(np.stack([cycle([1.0, 3.0]), cycle([2.0])])),
                               [2.0, 0.0])
    assert np.isnan(attractor_size(np.array([1.0, np.nan])))
    labels = np.array([["CH", "P10", "P2"], ["DIV", "QP", "P1"], ["P2", "CH", "P1"]])
    assert sort_motions(labels) == ["P1", "P2", "P10", "QP", "CH", "DIV"]
    assert motion_sort_key("P3") < motion_sort_key("P12") < motion_sort_key("QP")
    assert MOTION_ORDER == ("P", "QP", "CH", "DIV")


def test_modules_do_not_import_taichi():
    code = (
        "import sys\n"
        "import bevel_taichi.analysis.periodicity, bevel_taichi.analysis.impacts\n"
        "assert 'taichi' not in sys.modules, 'taichi imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_fallback_calls_random_smooth_rotations_qp():
    # invariant circles seen through nonlinear observables; a 3-d delay
    # embedding folds some of them (rho near 1/2) and reads chaos there
    rng = np.random.default_rng(11)
    rho = rng.uniform(0, 1, (300, 1))
    theta = 2 * np.pi * rho * K + rng.uniform(0, 2 * np.pi, (300, 1))
    for x in (np.exp(2 * np.cos(theta)), np.cos(theta) + 0.4 * np.cos(2 * theta + 1)):
        motion, period = classify(x, None, None)
        assert set(motion[period == 0]) == {"QP"}
        assert (period > 0).sum() < 10  # few rho within resolution of a rational
