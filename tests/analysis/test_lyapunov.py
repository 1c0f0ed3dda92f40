"""Lyapunov exponents and Floquet multipliers from the tangent kernels,
against known answers: the linear time-invariant case (exponents = real parts
of the system matrix's eigenvalues, monodromy = expm(A T)), the Floquet
exponent of a periodic orbit of the exact flow (DOP853), and convergence
with the integration length."""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
from conftest import study_dict
from scipy.linalg import expm

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.analysis import floquet
from bevel_taichi.analysis.lyapunov import kaplan_yorke

LINEAR = {"b": 0.0, "b_j": 0.0, "eps": 0.0, "f_a": 0.0}


def _study(model_over=None, **integration):
    base = dict(steps_per_period=128, transient_periods=20, record_periods=40)
    base.update(integration)
    return bt.load_study(study_dict(model=model_over or {}, sweep={"omega": [0.7]}, integration=base))


def _row(study, **values):
    p = {**study.base_parameters, **values}
    return np.array([p[n] for n in model.PARAM_NAMES]), p


@pytest.mark.slow
def test_linear_spectrum_is_real_parts_of_eigenvalues():
    study = _study(LINEAR)
    row, p = _row(study, omega=0.7)
    exps = engine.lyapunov_spectrum(study, row, model.static_equilibrium(p), periods=400, align=10)
    A = ref.linear_system_matrix(p)
    want = np.sort(np.linalg.eigvals(A).real)[::-1]
    # pairs of equal real part converge as 1/(periods T) with an oscillation
    # between the two members; their sum (and the total) converge exactly
    np.testing.assert_allclose(exps, want, atol=1.5e-3)
    assert exps.sum() == pytest.approx(np.trace(A), rel=1e-5)  # RK4 at 128 steps/period


def test_linear_lle_from_sweep_is_the_largest_real_part():
    ds = bt.run_study(_study(LINEAR, record_periods=200), analysis=False)
    p = dict(model.DEFAULTS, **LINEAR, omega=0.7)
    want = np.linalg.eigvals(ref.linear_system_matrix(p)).real.max()
    assert float(ds.lle[0]) == pytest.approx(want, abs=1e-3)


def test_linear_monodromy_is_the_matrix_exponential():
    study = _study(LINEAR, steps_per_period=512)
    row, p = _row(study, omega=0.7)
    M = engine.monodromy(study, row[None], model.static_equilibrium(p)[None], periods=1)[0]
    want = expm(ref.linear_system_matrix(p) * 2 * np.pi / 0.7)
    np.testing.assert_allclose(M, want, atol=1e-7)
    mu = floquet.multipliers(M)
    np.testing.assert_allclose(np.sort(np.abs(mu)), np.sort(np.abs(np.linalg.eigvals(want))), atol=1e-7)


@pytest.mark.slow
def test_lle_at_a_periodic_point_is_its_floquet_exponent():
    """omega = 0.2 settles on a period-1 orbit of the nonlinear (impacting)
    model; its largest exponent is log |mu_max| / T of the orbit's Floquet
    multipliers, here from the monodromy matrix of the exact flow (central
    differences of DOP853 flows, tests/reference.py). The kernel's lle is a
    finite-time estimate: the tangent's growth over the recorded time n T,
    which differs from the exponent by the log of a bounded factor (the
    tangent's alignment with the leading direction and, for a complex pair,
    its phase in the pair's plane) over n T. The bound allows a factor of 10,
    ln 10 / (n T); the rest of the error, the fixed-step map's own
    multipliers, is far below it. A test of the same estimate against a
    second finite-time estimate would compare two such factors, and these
    depend on the last bits of the tangent's start. The reference settles
    onto its own orbit by 70 DOP853 periods from the kernel's final state (a
    point at the period's phase 0, near the orbit; from the static state it
    takes 300), and its residual says it got there."""
    w, record = 0.2, 200
    ds = bt.run_study(bt.load_study(study_dict(
        sweep={"omega": [w]}, integration=dict(steps_per_period=256, transient_periods=300,
                                              record_periods=record))), analysis=False)
    p = dict(model.DEFAULTS, omega=w)
    mu, residual = ref.floquet_multipliers(p, np.asarray(ds.final_state[0]), settle=70)
    assert residual < 1e-9      # the reference sits on the orbit
    T = 2 * np.pi / w
    want = np.log(np.abs(mu).max()) / T
    assert want < -1e-3         # a stable orbit, well inside the periodic side of the chaos threshold
    assert float(ds.lle[0]) == pytest.approx(want, abs=np.log(10) / (record * T))


def test_lle_converges_with_integration_length():
    estimates = []
    for record in (25, 50, 100, 200):
        ds = bt.run_study(_study(LINEAR, record_periods=record, transient_periods=record), analysis=False)
        estimates.append(float(ds.lle[0]))
    errors = np.abs(np.diff(estimates))
    assert errors[-1] < errors[0]
    assert errors[-1] < 1e-3


def test_kaplan_yorke():
    assert kaplan_yorke([-0.1, -0.5]) == 0.0
    assert kaplan_yorke([0.0, -1.0]) == pytest.approx(1.0)
    assert kaplan_yorke([0.5, 0.0, -1.0]) == pytest.approx(2.5)   # Lorenz-like
    assert kaplan_yorke([0.1, 0.2]) == 2.0
    assert np.isnan(kaplan_yorke([np.nan, 0.0]))


def test_floquet_summary_picks_real_multipliers():
    mu = np.array([[-0.99, 0.5 + 0.5j, 0.5 - 0.5j, 0.98, 0.1]])
    s = floquet.summarize(mu)
    assert s["floquet_neg"][0] == pytest.approx(-0.99)
    assert s["floquet_pos"][0] == pytest.approx(0.98)
    assert s["floquet_abs_max"][0] == pytest.approx(0.99)
    none_real = floquet.summarize(np.array([[0.5 + 0.5j, 0.5 - 0.5j]]))
    assert np.isnan(none_real["floquet_neg"][0]) and np.isnan(none_real["floquet_pos"][0])
