"""Solvers as data: the methods a spec accepts and the kernel family that
runs each come from the tableau registry (tableaus.METHODS). A tableau
registered here, with no kernel code of its own, runs through the
fixed-step kernel and converges at its order."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.errors import SpecError
from bevel_taichi.kernels import sweep, tableaus

#: Heun's method (explicit trapezoidal rule), order 2.
HEUN = tableaus.ButcherTableau(name="heun", order=2, c=(0.0, 1.0), a=((), (1.0,)), b=(0.5, 0.5))
#: Kutta's 3/8 rule, order 4.
KUTTA38 = tableaus.ButcherTableau(name="kutta38", order=4, c=(0.0, 1 / 3, 2 / 3, 1.0),
                                  a=((), (1 / 3,), (-1 / 3, 1.0), (1.0, -1.0, 1.0)),
                                  b=(1 / 8, 3 / 8, 3 / 8, 1 / 8))


@pytest.fixture
def registered(monkeypatch):
    for tab in (HEUN, KUTTA38):
        monkeypatch.setitem(tableaus.METHODS, tab.name, tab)


def _final_state(method: str, steps: int) -> np.ndarray:
    """Final state after 3 periods of the smooth (no backlash, no bearing
    clearance: linear with periodic stiffness) model at omega = 0.9."""
    study = bt.load_study(study_dict(model={"b": 0.0, "b_j": 0.0}, sweep={"omega": [0.9]},
                                     integration=dict(method=method, steps_per_period=steps,
                                                      transient_periods=2, record_periods=1)))
    runner = engine.Runner(study)
    assert runner._factory is sweep.kernel_family(tableaus.METHODS[method])
    rows = np.array([[model.DEFAULTS[k] for k in model.PARAM_NAMES]])
    rows[:, model.PARAM_INDEX["omega"]] = 0.9
    rows[:, model.PARAM_INDEX["b"]] = rows[:, model.PARAM_INDEX["b_j"]] = 0.0
    return engine.integrate_rows(study, rows, runner=runner)["final_state"][0]


@pytest.mark.parametrize("tableau", [HEUN, KUTTA38], ids=lambda t: t.name)
@pytest.mark.slow
def test_registered_fixed_step_tableau_converges_at_its_order(registered, tableau):
    reference = _final_state("rk4", 1024)
    coarse, fine = 32, 64
    errors = [np.abs(_final_state(tableau.name, n) - reference).max() for n in (coarse, fine)]
    observed = np.log2(errors[0] / errors[1])
    assert abs(observed - tableau.order) < 0.3, (errors, observed)


def test_kernel_family_follows_the_error_estimate():
    assert sweep.kernel_family(tableaus.RK4) is sweep.fixed_step_kernel
    assert sweep.kernel_family(HEUN) is sweep.fixed_step_kernel
    assert sweep.kernel_family(tableaus.DOPRI5) is sweep.adaptive_kernel


def test_unknown_method_lists_the_registered_ones(registered):
    with pytest.raises(SpecError) as info:
        bt.load_study(study_dict(integration={"method": "euler"}))
    message = str(info.value)
    assert "integration.method" in message
    assert "must be 'rk4', 'rk45', 'heun' or 'kutta38' (got 'euler')" in message


def test_spec_accepts_a_registered_method_only_while_registered(monkeypatch):
    with pytest.raises(SpecError, match=r"must be 'rk4' or 'rk45' \(got 'heun'\)"):
        bt.load_study(study_dict(integration={"method": "heun"}))
    monkeypatch.setitem(tableaus.METHODS, "heun", HEUN)
    assert bt.load_study(study_dict(integration={"method": "heun"})).integration.method == "heun"


def test_step_control_is_frozen_data():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        tableaus.STEP_CONTROL.safety = 1.0
    assert tableaus.STEP_CONTROL.max_step_fraction == 1.0 / 16.0
