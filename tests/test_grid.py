"""Grid flattening and continuation line order."""

from __future__ import annotations

import numpy as np

from bevel_taichi import model
from bevel_taichi.grid import Grid

AXES = {"omega": np.array([0.5, 1.0, 1.5]), "xi_p": np.array([0.08, 1.0])}


def test_parameters_follow_c_order_of_the_axes():
    g = Grid(AXES, dict(model.DEFAULTS))
    assert g.shape == (3, 2) and g.size == 6 and g.dims == ("omega", "xi_p")
    table = g.parameters().reshape(3, 2, -1)
    w, x = model.PARAM_INDEX["omega"], model.PARAM_INDEX["xi_p"]
    np.testing.assert_array_equal(table[:, :, w], [[0.5, 0.5], [1.0, 1.0], [1.5, 1.5]])
    np.testing.assert_array_equal(table[:, :, x], [[0.08, 1.0]] * 3)
    assert (table[:, :, model.PARAM_INDEX["b"]] == model.DEFAULTS["b"]).all()


def test_line_order_up_down_both():
    up = Grid(AXES, dict(model.DEFAULTS), ("up",)).line_order()
    np.testing.assert_array_equal(up, [[0, 1], [2, 3], [4, 5]])
    down = Grid(AXES, dict(model.DEFAULTS), ("down",)).line_order()
    np.testing.assert_array_equal(down, [[4, 5], [2, 3], [0, 1]])
    both = Grid(AXES, dict(model.DEFAULTS), ("up", "down"))
    assert both.shape == (3, 2, 2) and both.dims == ("omega", "xi_p", "direction")
    order = both.line_order()
    omega = both.parameters()[:, model.PARAM_INDEX["omega"]]
    direction = both.direction_of()
    assert order.shape == (3, 4)
    for line in order.T:  # each line runs over one direction, monotone in omega
        assert len(set(direction[line])) == 1
        steps = np.diff(omega[line])
        assert (steps > 0).all() if direction[line[0]] == "up" else (steps < 0).all()
    assert sorted(order.ravel()) == list(range(12))


def test_line_order_with_omega_not_first():
    g = Grid({"xi_p": AXES["xi_p"], "omega": AXES["omega"]}, dict(model.DEFAULTS), ("up",))
    omega = g.parameters()[:, model.PARAM_INDEX["omega"]]
    for line in g.line_order().T:
        np.testing.assert_array_equal(omega[line], AXES["omega"])


def test_lines_name_the_other_axes_and_only_a_continuation_direction():
    independent = Grid(AXES, dict(model.DEFAULTS)).lines()
    assert [line.key for line in independent] == [{"xi_p": 0.08}, {"xi_p": 1.0}]
    omega = Grid(AXES, dict(model.DEFAULTS)).parameters()[:, model.PARAM_INDEX["omega"]]
    for line in independent:
        np.testing.assert_array_equal(omega[line.rows], AXES["omega"])
    both = Grid(AXES, dict(model.DEFAULTS), ("up", "down"))
    keys = [line.key for line in both.lines()]
    assert keys == [{"xi_p": 0.08, "direction": "up"}, {"xi_p": 1.0, "direction": "up"},
                    {"xi_p": 0.08, "direction": "down"}, {"xi_p": 1.0, "direction": "down"}]
    assert both.line_keys == ["xi_p", "direction"]
    assert Grid(AXES, dict(model.DEFAULTS), ("up",)).line_keys == ["xi_p"]
    assert [line.index for line in both.lines()] == [0, 1, 2, 3]
    assert Grid({"xi_p": AXES["xi_p"]}, dict(model.DEFAULTS)).lines() == []
