"""A row's result does not depend on the rows beside it: the 8-lane kernels
give a row the same bits alone as in a batch (so a refinement or ``point``
reproduces a grid point whatever shares its lane group), kernels of any lane
count give it the same bits (IEEE arithmetic, no fast math), and with stepped
switching the tangent variant integrates the state bit for bit as the plain
kernel does (so a plain segment may run in a tangent batch)."""

from __future__ import annotations

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import engine, model


def small_study(switching: str = "stepped"):
    return bt.load_study({
        "name": "packed", "sweep": {"omega": [1.0]},
        "integration": {"steps_per_period": 64, "transient_periods": 45, "record_periods": 24,
                        "switching": switching},
        "analysis": {"lyapunov": True}})


def rows_at(study, omegas) -> np.ndarray:
    rows = np.tile([study.base_parameters[n] for n in model.PARAM_NAMES], (len(omegas), 1))
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    return rows


def differing(a: dict, b: dict, fields) -> list[str]:
    """Fields of two results that differ in any bit."""
    return [k for k in fields if not np.array_equal(a[k], b[k], equal_nan=True)]


@pytest.mark.parametrize("switching", ["stepped", pytest.param("located", marks=pytest.mark.slow)])
def test_a_row_gets_the_same_bits_alone_as_in_a_batch(switching):
    study = small_study(switching)
    rows = rows_at(study, np.linspace(0.3, 2.4, 13))        # two lane groups, the second padded
    packed = engine.integrate_rows(study, rows, lyapunov=True)
    fields = ("final_state", "poincare", "stats", "lle", "lyap_blocks", "final_tangent")
    for k in (0, 6, 12):
        alone = engine.integrate_rows(study, rows[k:k + 1], lyapunov=True)
        assert differing({f: alone[f][0] for f in fields}, {f: packed[f][k] for f in fields}, fields) == []


@pytest.mark.parametrize("switching", ["stepped", pytest.param("located", marks=pytest.mark.slow)])
def test_a_row_gets_the_same_bits_at_any_lane_count(switching, monkeypatch):
    study = small_study(switching)
    rows = rows_at(study, np.linspace(0.3, 2.4, 5))
    fields = ("final_state", "poincare", "stats", "lle", "lyap_blocks", "final_tangent")
    eight = engine.integrate_rows(study, rows, lyapunov=True)
    monkeypatch.setenv("BEVEL_TAICHI_LANES", "1")
    one = engine.integrate_rows(study, rows, lyapunov=True)
    assert differing(one, eight, fields) == []


def test_the_tangent_kernel_integrates_the_state_as_the_plain_one_with_stepped_steps():
    study = small_study()
    rows = rows_at(study, np.linspace(0.3, 2.4, 5))
    a = engine.integrate_rows(study, rows, lyapunov=True)
    b = engine.integrate_rows(study, rows, lyapunov=False)
    assert differing(a, b, ("final_state", "poincare", "stats")) == []
