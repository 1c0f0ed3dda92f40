"""The sweep kernels against independent references: scipy DOP853 at tight
tolerance (tests/reference.py, written from the equations without sharing
code with the kernels) and the closed-form periodic response of the linear
time-invariant case."""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
from conftest import run, study_dict

from bevel_taichi import model
from bevel_taichi.model import STATE_NAMES

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

# Points of the default model that settle on a period-1 orbit (checked below
# from the reference itself): below grazing, with impacts, and high omega.
# The lightly damped bearing modes (decay rate xi_2x ~ 0.011 per unit time)
# make the approach slow, so the comparison window still carries a decaying
# transient; chaotic points, where no two integrators agree for long, are avoided.
PERIODIC_OMEGAS = [0.3, 0.55, 1.8, 2.0]
TRANSIENT, RECORD = 150, 6


@pytest.fixture(scope="module")
def references():
    """DOP853 Poincaré states at t = k T, k = 0..TRANSIENT+RECORD, from the
    static equilibrium, for every omega of PERIODIC_OMEGAS."""
    p = model.DEFAULTS
    s0 = model.static_equilibrium(p)
    return {w: ref.poincare(dict(p, omega=w), s0, TRANSIENT + RECORD) for w in PERIODIC_OMEGAS}


def _sweep(method: str, steps: int, **integration):
    spec = study_dict(
        sweep={"omega": PERIODIC_OMEGAS},
        integration=dict(method=method, steps_per_period=steps, transient_periods=TRANSIENT,
                         record_periods=RECORD, rtol=1e-11, atol=1e-13, **integration),
        record=["x_n"] + list(STATE_NAMES),
        analysis={"max_extra_periods": 0},   # the window at t = (TRANSIENT + k) T, never a later one
    )
    return run(spec)


def _samples(ds) -> np.ndarray:
    """(omega, sample, 14) recorded states."""
    return np.stack([ds[f"poincare_{v}"].values for v in STATE_NAMES], axis=-1)


def test_reference_points_are_periodic(references):
    for w, states in references.items():
        tail = states[TRANSIENT:]
        assert np.abs(tail - tail[0]).max() < 1e-3, f"omega={w} is not approaching period-1"


def test_rk45_matches_dop853_to_1e6(references):
    ds = _sweep("rk45", 256)
    got = _samples(ds)
    for i, w in enumerate(PERIODIC_OMEGAS):
        want = references[w][TRANSIENT:TRANSIENT + RECORD]
        assert np.abs(got[i] - want).max() < 1e-6, w
        x_n = [ref.x_n_of(0.0, s, dict(model.DEFAULTS, omega=w)) for s in want]
        np.testing.assert_allclose(ds.poincare_x_n.values[i], x_n, atol=1e-6)


def test_rk4_error_within_richardson_bound(references):
    """RK4 at 256 steps/period against DOP853. The bound is derived, not
    guessed: if the error behaves as C N^-p with p >= 1 (the vector field is
    only piecewise linear, so kink crossings may lower the order below 4),
    then e_256 = (s_256 - s_512)/(1 - 2^-p) <= 2 |s_256 - s_512|."""
    s256, s512 = _samples(_sweep("rk4", 256)), _samples(_sweep("rk4", 512))
    for i, w in enumerate(PERIODIC_OMEGAS):
        want = references[w][TRANSIENT:TRANSIENT + RECORD]
        err = np.abs(s256[i] - want).max()
        bound = 2.0 * np.abs(s256[i] - s512[i]).max() + 1e-10
        assert err <= bound, (w, err, bound)
        assert err < 1e-4, (w, err)  # and the bound itself is small


def _linear_params(omega=0.7):
    return dict(model.DEFAULTS, b=0.0, b_j=0.0, eps=0.0, f_a=0.0, omega=omega, psi1=0.3)


def _linear_run(method: str, steps: int, periods: int = 4, **integration):
    p = _linear_params()
    exact = ref.linear_periodic_response(p)
    overrides = {k: p[k] for k in ("b", "b_j", "eps", "f_a", "psi1")}
    spec = study_dict(
        model=overrides, sweep={"omega": [p["omega"]]},
        integration=dict(method=method, steps_per_period=steps, transient_periods=periods,
                         record_periods=1, initial_state=exact(0.0).tolist(), **integration),
    )
    ds = run(spec)
    # the orbit is T-periodic, so the state after `periods` periods is exact(0)
    return np.abs(ds.final_state.values[0] - exact(0.0)).max()


def test_rk4_converges_with_order_4_on_linear_case():
    steps = [16, 32, 64, 128]
    errors = [_linear_run("rk4", n) for n in steps]
    orders = np.diff(np.log(errors)) / np.diff(np.log(1.0 / np.array(steps)))
    assert np.all((orders > 3.8) & (orders < 4.3)), (errors, orders)


def test_rk45_meets_tolerance_on_linear_case():
    assert _linear_run("rk45", 64, rtol=1e-10, atol=1e-12) < 1e-8


def test_linear_closed_form_matches_dop853():
    """The closed form itself, checked against the reference integrator."""
    p = _linear_params()
    exact = ref.linear_periodic_response(p)
    states = ref.poincare(p, exact(0.0), 2)
    assert np.abs(states[-1] - exact(0.0)).max() < 1e-9


def test_article_form_with_x_n_coordinate_is_equivalent():
    """Integrating the article's form (x_n as 7th coordinate, TE as the
    acceleration e_m w^2 cos) gives the same x_n as the kernels' form."""
    w = 0.55
    p = dict(model.DEFAULTS, omega=w, f_a=0.05, phi_a=0.4, psi1=0.2)
    s0 = model.static_equilibrium(p)
    s0[7] = 0.01  # a non-trivial start
    u0 = s0.copy()
    u0[6] = ref.x_n_of(0.0, s0, p)
    u0[13] = (p["a1"] * (s0[7] - s0[10]) + p["a2"] * (s0[8] - s0[11]) - p["a3"] * (s0[9] - s0[12])
              + s0[13] + p["e_m"] * w * np.sin(p["psi1"]))
    article = ref.poincare(p, u0, 8, rhs=ref.article_rhs)
    engine_form = ref.poincare(p, s0, 8)
    x_n_engine = np.array([ref.x_n_of(0.0, s, p) for s in engine_form])
    np.testing.assert_allclose(article[:, 6], x_n_engine, atol=1e-8)
    np.testing.assert_allclose(article[:, :6], engine_form[:, :6], atol=1e-8)
    spec = study_dict(
        model={"f_a": 0.05, "phi_a": 0.4, "psi1": 0.2}, sweep={"omega": [w]},
        integration=dict(method="rk45", steps_per_period=256, transient_periods=0, record_periods=8,
                         rtol=1e-11, atol=1e-13, initial_state=s0.tolist()),
        analysis={"max_extra_periods": 0},   # the window from t = 0, never a later one
    )
    ds = run(spec)
    np.testing.assert_allclose(ds.poincare_x_n.values[0], article[:8, 6], atol=1e-6)


def test_window_statistics_match_dense_reference():
    """x_n/F min, max, RMS over the recorded window against a dense DOP853
    trajectory of the same window."""
    from scipy.integrate import solve_ivp

    w, steps = 0.55, 256
    p = dict(model.DEFAULTS, omega=w)
    s0 = model.static_equilibrium(p)
    T = 2 * np.pi / w
    spec = study_dict(sweep={"omega": [w]},
                      integration=dict(steps_per_period=steps, transient_periods=2, record_periods=3),
                      analysis={"max_extra_periods": 0})   # the window of periods 2-5, never a later one
    ds = run(spec)
    start = ref.poincare(p, s0, 2)[-1]
    t = 2 * T + np.arange(3 * steps) * (T / steps)
    sol = solve_ivp(ref.model_rhs, (2 * T, 5 * T), start, method="DOP853", rtol=1e-12, atol=1e-13,
                    t_eval=t, args=(p,))
    x_n = np.array([ref.x_n_of(ti, s, p) for ti, s in zip(sol.t, sol.y.T)])
    F = np.array([p["f_g"] - ref.model_rhs(ti, s, p)[13] for ti, s in zip(sol.t, sol.y.T)])
    for name, series in (("x_n", x_n), ("F", F)):
        assert abs(float(ds[f"{name}_min"][0]) - series.min()) < 1e-4
        assert abs(float(ds[f"{name}_max"][0]) - series.max()) < 1e-4
        assert abs(float(ds[f"{name}_rms"][0]) - np.sqrt(np.mean(series ** 2))) < 1e-4


def test_continuation_up_and_down_find_the_two_branches_of_a_hysteresis():
    """Single-DOF gear pair (translations decoupled: a1 = a2 = a3 = 0, eps = 0),
    the Kahraman–Singh backlash oscillator y'' + 2 xi y' + f(y; b) = f_g +
    e_m w^2 cos(w t). Near w = 0.55 a small non-impacting orbit coexists with a
    large impacting one: sweeping up stays on the small one, sweeping down on
    the large one. Each branch is then checked to be a genuine periodic
    attractor with DOP853 started from the engine's final states."""
    overrides = {"a1": 0.0, "a2": 0.0, "a3": 0.0, "eps": 0.0, "xi_p": 0.05, "f_g": 0.1, "e_m": 0.2}
    spec = study_dict(
        model=overrides, sweep={"omega": {"start": 0.45, "stop": 0.6, "num": 7}},
        integration=dict(mode="continuation", direction="both", steps_per_period=256,
                         transient_periods=150, record_periods=4),
    )
    ds = run(spec)
    assert ds.poincare_x_n.dims == ("omega", "direction", "sample")
    at = ds.sel(omega=0.55)
    amp = (at.x_n_max - at.x_n_min).values            # (up, down)
    assert amp[0] < 0.5 < 1.0 < amp[1], amp
    assert float(at.x_n_min.sel(direction="up")) > 1.0          # no contact loss on the up branch
    assert float(at.x_n_min.sel(direction="down")) < 1.0        # impacts on the down branch
    p = dict(model.DEFAULTS, **overrides, omega=0.55)
    for d in ("up", "down"):
        final = at.final_state.sel(direction=d).values
        states = ref.poincare(p, final, 3)
        x_n = np.array([ref.x_n_of(0.0, s, p) for s in states])
        np.testing.assert_allclose(x_n, float(at.poincare_x_n.sel(direction=d)[-1]), atol=1e-5)


def test_diverging_trajectory_is_flagged_and_neighbours_untouched():
    spec = study_dict(sweep={"omega": [0.5, 1.0], "xi_p": [0.08, -1.0]},
                      integration=dict(transient_periods=40, divergence_bound=1e4))
    ds = run(spec)
    assert ds.diverged.sel(xi_p=-1.0).all()
    assert not ds.diverged.sel(xi_p=0.08).any()
    assert np.isfinite(ds.fail_time.sel(xi_p=-1.0)).all()
    assert np.isnan(ds.poincare_x_n.sel(xi_p=-1.0)).all()
    healthy = run(study_dict(sweep={"omega": [0.5, 1.0]}, integration=dict(transient_periods=40)))
    np.testing.assert_array_equal(ds.poincare_x_n.sel(xi_p=0.08).values, healthy.poincare_x_n.values)


def test_rk45_flags_divergence_too():
    spec = study_dict(sweep={"omega": [1.0], "xi_p": [0.08, -1.0]},
                      integration=dict(method="rk45", transient_periods=40, divergence_bound=1e4))
    ds = run(spec)
    assert ds.diverged.sel(xi_p=[0.08, -1.0]).values.tolist() == [[False, True]]


def test_results_do_not_depend_on_chunking():
    base = dict(steps_per_period=64, transient_periods=10, record_periods=6)
    a = run(study_dict(integration=dict(base, periods_per_launch=1)))
    b = run(study_dict(integration=dict(base, periods_per_launch=7)))
    np.testing.assert_array_equal(a.poincare_x_n.values, b.poincare_x_n.values)
    np.testing.assert_array_equal(a.x_n_rms.values, b.x_n_rms.values)


def _dopri5_reference(p, s0, periods, rtol, atol, h0_div, max_fraction):
    """Dormand–Prince 5(4) with scipy's coefficients (scipy.integrate's RK45
    tableau, no code shared with the kernels) and the step control the docs
    describe (docs/model.md, "Numerics"): RMS norm of err_k / (atol + rtol
    |s_k|) with s the step's start state, accept at <= 1, factor
    0.9 (e + 1e-10)^(-1/5) within [0.2, 5] (at most 5 after an accepted
    step, at least 0.2 after a rejected one), steps clipped to each period's
    end and at most ``max_fraction`` of a period, the first one T / h0_div.
    Returns the attempted steps of each period and the final state."""
    from scipy.integrate._ivp.rk import RK45

    A, B, C, E = RK45.A, RK45.B, RK45.C, RK45.E
    T = 2 * np.pi / p["omega"]
    h_max = T * max_fraction
    s, h = np.asarray(s0, float), min(T / h0_div, h_max)
    attempts = []
    for q in range(periods):
        tau, n = 0.0, 0
        while tau < T:
            hh = min(h, T - tau)
            t0 = q * T + tau
            K = np.zeros((7, 14))
            K[0] = ref.model_rhs(t0, s, p)
            for i in range(1, 6):
                K[i] = ref.model_rhs(t0 + C[i] * hh, s + hh * (A[i, :i] @ K[:i]), p)
            s_new = s + hh * (B @ K[:6])
            K[6] = ref.model_rhs(t0 + hh, s_new, p)
            e = np.sqrt(np.mean((hh * (E @ K) / (atol + rtol * np.abs(s))) ** 2))
            n += 1
            factor = 0.9 * (e + 1e-10) ** -0.2
            if e <= 1.0:
                s, tau = s_new, (T if hh >= T - tau else tau + hh)
                h = min(hh * min(5.0, factor), h_max)
            else:
                h = min(hh * max(0.2, factor), h_max)
        attempts.append(n)
    return attempts, s


def test_rk45_step_control_matches_a_numpy_dopri5():
    """The adaptive kernel takes exactly the steps of the reference
    controller above, period by period (attempted steps, rejections
    included), and ends where it ends. Hairer's max(|s|, |s_new|) scale
    takes 69 steps in the first period where these weights take 75, so this
    pins the start-state weights as well as the accept/reject and step-size
    rules. Without backlash (b = b_j = 0) the field is smooth: with the gap
    functions' kinks, last-bit differences (FMA contraction, which differs
    even between the kernel's 1- and 8-lane builds) flip accept decisions
    within a period and no two implementations keep the same steps."""
    import bevel_taichi as bt
    from bevel_taichi import engine
    from bevel_taichi.kernels.tableaus import STEP_CONTROL

    omega, periods, rtol, atol = 0.9, 3, 1e-7, 1e-10
    p = dict(model.DEFAULTS, omega=omega, b=0.0, b_j=0.0)
    s0 = model.static_equilibrium(p)
    study = bt.load_study(study_dict(
        model={"b": 0.0, "b_j": 0.0}, sweep={"omega": [omega]},
        integration=dict(method="rk45", steps_per_period=64, transient_periods=periods,
                         record_periods=1, rtol=rtol, atol=atol)))
    runner = engine.Runner(study)
    b = runner.batch(np.array([[p[k] for k in model.PARAM_NAMES]]), s0[None])
    counts = []
    for q in range(periods):
        before = b.steps[0]
        runner.advance(b, q, 1, 10**6)
        counts.append(int(b.steps[0] - before))
    expected, s_ref = _dopri5_reference(p, s0, periods, rtol, atol, 64.0, STEP_CONTROL.max_step_fraction)
    assert counts == expected
    np.testing.assert_allclose(b.state[0], s_ref, rtol=0, atol=1e-13)
