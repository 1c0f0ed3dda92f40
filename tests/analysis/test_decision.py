"""The class decision from period, drift and exponent +- error: logistic
chaos and periodicity, a quasi-periodic rotation, a negative-exponent
non-periodic sequence, drift, the period margin and the closed-curve test."""

from __future__ import annotations

import numpy as np
from known_maps import GOLDEN, logistic, logistic_log_growth, rotation

from bevel_taichi.analysis.decision import closed_curve, decide, invariant_curves
from bevel_taichi.analysis.lyapunov import with_error

N = 256


def logistic_point(r):
    """Samples and (lle, se) from 16 blocks of the same window (T = 1)."""
    x = logistic(r, n=N)
    sums = logistic_log_growth(r, x).reshape(16, N // 16).sum(-1)
    lle, se = with_error(sums, N // 16, 1.0)
    return x, lle, se


def one(samples, lle, se, **kw):
    got = decide(samples, lle, se, atol=1e-12, **kw)
    return str(got["motion"]), int(got["period"]), str(got["reason"])


def test_logistic_chaos_is_ch_and_periodic_is_p2():
    x, lle, se = logistic_point(3.9)
    assert lle > 3 * se > 0
    assert one(x, lle, se) == ("CH", 0, "")
    x, lle, se = logistic_point(3.2)
    assert lle < 0
    assert one(x, lle, se) == ("P2", 2, "")


def test_quasi_periodic_rotation_is_qp():
    x = rotation(GOLDEN, n=N)
    assert one(x, 0.0, 1e-4) == ("QP", 0, "")
    # zero within its error bar, but the bar too wide to resolve zero
    assert one(x, 0.0, 0.05) == ("UN", 0, "exponent_uncertain")
    assert one(x, np.nan, 1e-4) == ("UN", 0, "exponent_uncertain")


def test_negative_exponent_nonperiodic_is_unresolved():
    # a stable period-40 orbit seen through max_period 32: no period, lle < 0
    x = np.resize(np.cos(2 * np.pi * np.arange(40) / 40 * 9), N)
    assert one(x, -0.05, 1e-3) == ("UN", 0, "negative_nonperiodic")
    assert one(x, -0.05, 1e-3, max_period=40) == ("P40", 40, "")


def test_drift_margin_and_curve_reasons():
    k = np.arange(N)
    assert one(0.4 + 0.2 * np.exp(-k / 50), -0.02, 1e-3) == ("UN", 0, "drifting")
    rng = np.random.default_rng(8)
    noisy = 0.7 + 5e-12 * rng.uniform(-1, 1, N)  # misses atol 1e-12 by < 10x
    assert one(noisy, -0.1, 1e-3, rtol=0.0) == ("UN", 0, "period_margin")
    # logistic chaos given a zero exponent: no invariant curve, so not QP
    x, _, _ = logistic_point(3.9)
    assert one(x, 0.0, 1e-4) == ("UN", 0, "no_invariant_curve")


def torus_of_a_p2(rho, n=64):
    """Samples of a torus around a period-2 orbit: two closed curves visited
    in turn, the pair's rotation number ``rho`` per two periods."""
    k = np.arange(n)
    theta = 2 * np.pi * rho * (k // 2) + 0.3
    return np.where(k % 2 == 0, 1 + 0.1 * np.cos(theta), 0.2 + 0.05 * np.sin(theta + 1))


def test_a_torus_around_a_p2_is_qp_and_chaos_with_a_wide_error_bar_is_extended():
    x = torus_of_a_p2(GOLDEN - 1.5)
    assert not closed_curve(x)                 # one curve is what the plain test looks for
    assert invariant_curves(x)
    assert one(x, 0.0, 1e-4) == ("QP", 0, "")
    rhos = np.random.default_rng(3).uniform(0.03, 0.47, 100)
    assert invariant_curves(np.stack([torus_of_a_p2(r) for r in rhos])).all()
    # chaos read with a zero exponent: "no curve" is a verdict only once the
    # error bar is narrower than the chaos threshold (z se <= floor)
    x, _, _ = logistic_point(3.9)
    assert one(x, 0.0, 1e-3) == ("UN", 0, "exponent_uncertain")
    assert one(x, 0.0, 2e-4) == ("UN", 0, "no_invariant_curve")
    assert not invariant_curves(logistic(np.linspace(3.9, 4.0, 11), n=64)).any()


def test_vectorised_shape_divergence_and_reason_codes():
    x = np.stack([logistic(3.9, n=N), logistic(3.2, n=N), rotation(GOLDEN, n=N),
                  np.full(N, np.nan)])
    got = decide(x.reshape(2, 2, N), np.array([[0.5, -0.9], [0.0, 0.0]]), 1e-3, atol=1e-12,
                 diverged=np.array([[False, False], [False, False]]))
    np.testing.assert_array_equal(got["motion"], [["CH", "P2"], ["QP", "DIV"]])
    np.testing.assert_array_equal(got["period"], [[0, 2], [0, 0]])
    assert (got["reason"] == "").all()
    flagged = decide(x[:2], 0.5, 1e-3, atol=1e-12, diverged=[True, False])
    np.testing.assert_array_equal(flagged["motion"], ["DIV", "P2"])


def test_closed_curve_on_rotations_two_variables_and_chaos():
    rhos = np.random.default_rng(6).uniform(0.05, 0.45, 100)
    tori = np.stack([np.exp(2 * np.cos(2 * np.pi * r * np.arange(64) + r)) for r in rhos])
    assert closed_curve(tori).all()
    t = 2 * np.pi * GOLDEN * np.arange(64)
    assert closed_curve(np.stack([np.cos(t), np.sin(t) + 0.2 * np.cos(2 * t)]), var_axis=0)
    assert not closed_curve(logistic(np.linspace(3.9, 4.0, 11))).any()
    assert not closed_curve(rotation(GOLDEN, n=10))  # too few samples
    assert not closed_curve(np.ones(64))


def curve_acceptance():
    """Acceptance rates of closed_curve quoted in analysis/decision.py."""
    from known_maps import logistic as logi
    from bevel_taichi.analysis.resolution import resolve_period

    rhos = np.random.default_rng(0).uniform(0.03, 0.47, 500)
    shapes = {"cos": np.cos, "cos + 0.3 cos(2.)": lambda t: np.cos(t) + 0.3 * np.cos(2 * t),
              "|cos|": lambda t: np.abs(np.cos(t)), "exp(2 cos)": lambda t: np.exp(2 * np.cos(t))}
    for name, f in shapes.items():
        tori = np.stack([f(2 * np.pi * r * np.arange(64) + 3 * r) for r in rhos])
        print(f"{name:<20} {100 * closed_curve(tori).mean():.1f} % accepted")
    x = logi(np.linspace(3.57, 4.0, 200))
    chaos = x[resolve_period(x, atol=1e-12)["period"] == 0]
    print(f"logistic, non-periodic: {closed_curve(chaos).sum()} of {len(chaos)} accepted")
    h, y, out = 0.1, 0.1, []
    for _ in range(2000):
        h, y = 1 - 1.4 * h * h + y, 0.3 * h
        out.append(h)
    henon = np.stack([out[s:s + 64] for s in range(500, 1900, 64)])
    print(f"Henon windows: {closed_curve(henon).sum()} of {len(henon)} accepted")


if __name__ == "__main__":
    curve_acceptance()
