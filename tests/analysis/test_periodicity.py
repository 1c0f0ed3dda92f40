"""The Poincaré-sample helpers: the attractor's size, the report order of
motion labels, the shape the period test reads, and no Taichi."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from bevel_taichi.analysis import MOTION_ORDER, attractor_size, motion_sort_key, sort_motions
from bevel_taichi.analysis.periodicity import as_points, diverged_mask


def cycle(values, n=64):
    """The cycle ``values`` repeated to n samples."""
    return np.resize(np.asarray(values, dtype=float), n)


def test_attractor_size_and_label_order():
    np.testing.assert_allclose(attractor_size(np.stack([cycle([1.0, 3.0]), cycle([2.0])])),
                               [2.0, 0.0])
    assert np.isnan(attractor_size(np.array([1.0, np.nan])))
    labels = np.array([["CH", "P10", "P2"], ["DIV", "QP", "P1"], ["P2", "CH", "P1"]])
    assert sort_motions(labels) == ["P1", "P2", "P10", "QP", "CH", "DIV"]
    assert motion_sort_key("P3") < motion_sort_key("P12") < motion_sort_key("QP")
    assert MOTION_ORDER == ("P", "QP", "CH", "DIV")


def test_as_points_moves_the_variable_axis_beside_the_samples():
    x = np.zeros((5, 2, 7, 64))                         # (omega, xi, variable, sample)
    assert as_points(x, 2).shape == (5, 2, 7, 64)
    assert as_points(x[:, :, 0], None).shape == (5, 2, 1, 64)
    assert as_points(np.zeros((3, 4, 64)), 0).shape == (4, 3, 64)
    with pytest.raises(ValueError, match="other than the last"):
        as_points(x, -1)


def test_diverged_points_are_non_finite_or_flagged():
    points = np.ones((3, 1, 8))
    points[1, 0, 4] = np.nan
    np.testing.assert_array_equal(diverged_mask(points), [False, True, False])
    np.testing.assert_array_equal(diverged_mask(points, np.array([False, False, True])), [False, True, True])


def test_modules_do_not_import_taichi():
    code = (
        "import sys\n"
        "import bevel_taichi.analysis.periodicity, bevel_taichi.analysis.impacts\n"
        "assert 'taichi' not in sys.modules, 'taichi imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
