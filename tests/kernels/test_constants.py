"""How a study's fixed parameters reach the kernels (engine.Runner.shared,
.constants, .structure): run-time scalars shared by the batch, keyed by
which parameters are shared and never by their values, computing what the
generic kernels (every parameter per trajectory) and the constant-folded
ones compute."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.kernels import lanes


def _study(method: str, **model_values):
    tol = dict(rtol=1e-11, atol=1e-14) if method == "rk45" else {}
    return bt.load_study(study_dict(sweep={"omega": [0.5, 1.0], "xi_p": [0.06, 0.08]},
                                    model=model_values,
                                    integration=dict(method=method, steps_per_period=64,
                                                     transient_periods=20, record_periods=8, **tol)))


def _rows(study, n=3):
    rows = np.tile([study.base_parameters[k] for k in model.PARAM_NAMES], (n, 1))
    rows[:, model.PARAM_INDEX["omega"]] = np.linspace(0.5, 0.9, n)
    return rows


def test_shared_are_the_fixed_batch_scalars_every_row_has():
    study = _study("rk4")
    runner = engine.Runner(study)
    rows = _rows(study)
    b = runner.batch(rows, np.zeros((3, model.N_STATE)))
    assert set(runner.shared(b)) == set(lanes.BATCH_SCALARS)     # xi_p is an axis, omega never
    assert runner.constants(b) == ()                             # no value is compiled in
    rows[1, model.PARAM_INDEX["b"]] *= 1.5                       # one row differs: b per trajectory
    b = runner.batch(rows, np.zeros((3, model.N_STATE)))
    assert "b" not in runner.shared(b) and "b_j" in runner.shared(b)
    rows[:, model.PARAM_INDEX["b_j"]] = 0.7                      # all rows agree on another value
    assert "b_j" in runner.shared(runner.batch(rows, np.zeros((3, model.N_STATE))))


def test_every_fixed_parameter_is_a_number_with_constants_all(monkeypatch):
    monkeypatch.setenv("BEVEL_TAICHI_CONSTANTS", "all")
    study = _study("rk4")
    runner = engine.Runner(study)
    names = dict(runner.constants(runner.batch(_rows(study), np.zeros((3, model.N_STATE)))))
    assert set(names) == set(model.PARAM_NAMES) - {"omega", "xi_p"}
    assert names["k1x"] == study.base_parameters["k1x"]
    assert runner.structure(runner.batch(_rows(study), np.zeros((3, model.N_STATE))))[0] == ()


def test_a_runner_with_compiled_values_takes_every_fixed_parameter_as_a_number(monkeypatch):
    monkeypatch.delenv("BEVEL_TAICHI_CONSTANTS", raising=False)
    study = _study("rk4")
    b = engine.Runner(study).batch(_rows(study), np.zeros((3, model.N_STATE)))
    assert engine.Runner(study).constants(b) == ()
    names = dict(engine.Runner(study, compiled_values=True).constants(b))
    assert set(names) == set(model.PARAM_NAMES) - {"omega", "xi_p"}


@pytest.mark.slow
@pytest.mark.parametrize("switching, lyapunov", [("stepped", True), ("located", False)])
def test_compiled_values_give_the_run_time_values_bits(switching, lyapunov, monkeypatch):
    """A long sweep compiles its fixed values in (estimate.compiles_values);
    with IEEE arithmetic that changes no bit of any result, so ``point`` and
    a refinement (run-time values) reproduce such a sweep's grid points.
    The located kernel runs without its tangent (the largest kernel to
    compile); the tangent's parameter terms are the stepped case's."""
    monkeypatch.delenv("BEVEL_TAICHI_CONSTANTS", raising=False)
    study = bt.load_study(study_dict(sweep={"omega": [0.5, 1.0]}, integration=dict(
        steps_per_period=64, transient_periods=20, record_periods=8, switching=switching)))
    rows = _rows(study, 5)
    out = [engine.integrate_rows(study, rows, lyapunov=lyapunov, runner=engine.Runner(study, compiled_values=c))
           for c in (False, True)]
    for key in ("final_state", "poincare", "stats") + (("lle", "final_tangent") if lyapunov else ()):
        assert np.array_equal(out[0][key], out[1][key], equal_nan=True), key


def test_an_edited_value_reuses_the_kernel_and_is_read_at_run_time():
    """Two studies that differ in the values of fixed parameters (b, k1x)
    build the same kernel (one structure), and that kernel computes each
    study's own trajectories: the same as the generic kernel at that value."""
    base, edited = _study("rk4"), _study("rk4", b=1.2, k1x=0.9)
    outputs = {}
    for name, study in (("base", base), ("edited", edited)):
        runner = engine.Runner(study)
        rows = _rows(study)
        b = runner.batch(rows, np.zeros((3, model.N_STATE)))
        outputs[name] = (runner.structure(b),
                         runner._factory(runner.tableau, runner.lanes, False, *runner.structure(b)[::-1]),
                         engine.integrate_rows(study, rows, runner=runner))
    assert outputs["base"][0] == outputs["edited"][0]
    assert outputs["base"][1] is outputs["edited"][1]
    assert not np.array_equal(outputs["base"][2]["final_state"], outputs["edited"][2]["final_state"])
    runner = engine.Runner(edited)
    rows = _rows(edited)
    rows[0, model.PARAM_INDEX["b"]] = np.nextafter(1.2, 2.0)     # b per trajectory (generic)
    generic = engine.integrate_rows(edited, rows, runner=runner)
    np.testing.assert_allclose(generic["final_state"][1:], outputs["edited"][2]["final_state"][1:],
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("method, lyapunov", [("rk4", True), ("rk45", False)])
@pytest.mark.slow
@pytest.mark.parametrize("variant", ["shared", "all"])
def test_kernels_with_shared_or_folded_values_match_the_generic_ones(method, lyapunov, variant, monkeypatch):
    """The same trajectories through kernels with the fixed parameters as
    shared run-time scalars or as compile-time numbers, and through the
    generic kernels (every parameter per trajectory): the same bits, rk4
    with its tangent and the adaptive rk45 (whose step sequence a last-bit
    difference would change). IEEE arithmetic makes it so: constant folding
    rounds as the run-time operation does, and nothing is fused. rk45 runs
    without the tangent, whose parameter terms the rk4 case covers: its
    tangent kernels are the suite's slowest to compile."""
    study = _study(method)
    outputs = {}
    for mode in ("generic", variant):
        monkeypatch.setenv("BEVEL_TAICHI_CONSTANTS", {"generic": "0", "shared": "", "all": "all"}[mode])
        runner = engine.Runner(study)
        rows = bt.grid.Grid.from_study(study).parameters()
        b = runner.batch(rows, model.static_equilibrium(model.DEFAULTS)[None].repeat(len(rows), 0))
        assert (runner.structure(b) == ((), ())) == (mode == "generic")
        outputs[mode] = engine.integrate_rows(study, rows, lyapunov=lyapunov, runner=runner)
    for key in ("poincare", "final_state", "stats") + (("lle", "final_tangent") if lyapunov else ()):
        assert np.array_equal(outputs[variant][key], outputs["generic"][key], equal_nan=True), key
