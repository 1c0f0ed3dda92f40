"""Kernels built with the study's fixed parameters as numbers
(engine.Runner.constants) must compute what the generic kernels compute,
and take as numbers exactly the parameters every row has at the study's
value."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model


def _study(method: str):
    tol = dict(rtol=1e-11, atol=1e-14) if method == "rk45" else {}
    return bt.load_study(study_dict(sweep={"omega": [0.5, 1.0], "xi_p": [0.06, 0.08]},
                                    integration=dict(method=method, steps_per_period=64,
                                                     transient_periods=20, record_periods=8, **tol)))


def test_constants_are_the_fixed_parameters_every_row_shares():
    study = _study("rk4")
    runner = engine.Runner(study)
    rows = np.tile([study.base_parameters[k] for k in model.PARAM_NAMES], (3, 1))
    rows[:, model.PARAM_INDEX["omega"]] = [0.5, 0.7, 0.9]
    names = dict(runner.constants(runner.batch(rows, np.zeros((3, model.N_STATE)))))
    assert "omega" not in names and "xi_p" not in names           # sweep axes stay per trajectory
    assert set(names) == set(model.PARAM_NAMES) - {"omega", "xi_p"}
    assert names["k1x"] == study.base_parameters["k1x"]
    rows[1, model.PARAM_INDEX["k1x"]] *= 1.5                      # one row differs: k1x per trajectory
    names = dict(runner.constants(runner.batch(rows, np.zeros((3, model.N_STATE)))))
    assert "k1x" not in names and "b" in names


@pytest.mark.parametrize("method, rtol", [("rk4", 1e-12), ("rk45", 1e-7)])
@pytest.mark.slow
def test_specialised_kernels_match_the_generic_ones(method, rtol, monkeypatch):
    """The same trajectories through kernels with 27 parameters built in and
    through the generic kernels: rk4 to rounding, rk45 (rtol 1e-11) as two
    valid integrations agree (a last-bit difference changes its step
    sequence, as in test_lanes; its exponent to 1e-3 or 1e-5: measured
    1.5e-6 on an exponent of -7e-4)."""
    study = _study(method)
    outputs = {}
    for variant in ("generic", "constants"):
        if variant == "generic":
            monkeypatch.setenv("BEVEL_TAICHI_CONSTANTS", "0")
        else:
            monkeypatch.delenv("BEVEL_TAICHI_CONSTANTS", raising=False)
        runner = engine.Runner(study)
        rows = bt.grid.Grid.from_study(study).parameters()
        b = runner.batch(rows, model.static_equilibrium(model.DEFAULTS)[None].repeat(len(rows), 0))
        assert bool(runner.constants(b)) == (variant == "constants")
        outputs[variant] = engine.integrate_rows(study, rows, lyapunov=True, runner=runner)
    for key in ("poincare", "final_state"):
        np.testing.assert_allclose(outputs["constants"][key], outputs["generic"][key],
                                   rtol=rtol, atol=rtol, err_msg=key)
    lle_tol = dict(rtol=rtol, atol=rtol) if method == "rk4" else dict(rtol=1e-3, atol=1e-5)
    np.testing.assert_allclose(outputs["constants"]["lle"], outputs["generic"]["lle"], **lle_tol)
