"""The states a measurement integrated are handed back, not integrated
again: the located points' multipliers and the switch test start from
them (:meth:`bevel_taichi.measure.Measurement.settled`)."""

from __future__ import annotations

import numpy as np
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.measure import Measurement


def _rows(study, omegas) -> np.ndarray:
    return np.array([[{**study.base_parameters, "omega": w}[n] for n in model.PARAM_NAMES] for w in omegas])


def test_remembered_states_are_the_window_integrated_again_bit_for_bit():
    """The measurement integrates with the exponent (the tangent variant
    for the last periods); the states it keeps are those of the plain
    window from the initial state, to the last bit, so handing them back
    changes no result."""
    study = bt.load_study(study_dict(integration={"steps_per_period": 64, "transient_periods": 30}))
    rows = _rows(study, (0.6, 1.1, 1.35))
    m = Measurement(study)
    m.integrate(rows)                                  # remembered before the extension moves them on
    kept, ok = m.settled(rows, [None] * 3)
    again, ok_again = Measurement(study).settled(rows, [None] * 3)
    assert np.array_equal(kept, again) and ok.all() and ok_again.all()
    assert np.array_equal(kept, engine.integrate_rows(study, rows)["final_state"])


def test_a_start_other_than_the_initial_state_is_integrated():
    study = bt.load_study(study_dict(integration={"steps_per_period": 64, "transient_periods": 30}))
    rows = _rows(study, (0.6, 1.1))
    m = Measurement(study)
    m.integrate(rows)
    start = engine.initial_states(study, rows) + 0.01
    got, _ = m.settled(rows, list(start))
    assert np.array_equal(got, engine.integrate_rows(study, rows, start)["final_state"])
    assert not np.array_equal(got, m.settled(rows, [None, None])[0])
