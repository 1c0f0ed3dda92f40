"""Classification of the gear model's points by the decision rules, with
undecided points integrated further: against answers known for this
model (a small-splitting flip transient of the baseline sweep that is no
P2, the linear limit's P1, a transient that a longer integration settles)."""

from __future__ import annotations

import pytest
import numpy as np
from conftest import run, study_dict
from earlier_model import earlier_study

import bevel_taichi as bt
from bevel_taichi import analysis, engine
from bevel_taichi.measure import classification
from bevel_taichi.analysis.glossary import describe
from bevel_taichi.grid import Grid



def baseline(omegas, **analysis) -> dict:
    """studies/seed_baseline.yaml at the given omegas, nothing refined."""
    spec = earlier_study()
    spec["sweep"] = {"omega": list(omegas)}
    spec["analysis"] = {"floquet": False, "refine": False, **analysis}
    return spec


def test_small_splitting_flip_transient_is_extended_to_p1():
    # on the P1 side of the baseline's P2 -> P1 (1.667; 1.6655 with 4000
    # transient periods): the two samples differ by 3.6e-5 around x_n =
    # 0.835 and repeat to 7e-7 (lag 2 within the tolerance), but the
    # splitting falls 2.5x through the window: a decaying flip transient,
    # not a P2. Integrated further, it is P1 (splitting 9.4e-7 < period_atol).
    ds = run(baseline([1.676], max_extra_periods=0))
    x = ds.poincare_x_n.values[0]
    split, repeat = np.abs(np.diff(x)), np.abs(x[2:] - x[:-2]).max()
    assert split.max() > 20 * repeat and split.max() < 1e-4
    q = split.size // 4
    assert split[:q].mean() > 2 * split[-q:].mean()
    assert ds.motion.values[0] == "UN" and ds.motion_reason.values[0] == "drifting"
    longer = run(baseline([1.676], max_extra_periods=640))
    assert longer.motion.values[0] == "P1" and longer.converged.values[0]
    assert 0 < int(longer.extra_periods.values[0]) <= 256
    assert np.abs(np.diff(longer.poincare_x_n.values[0])).max() < 2e-6


def test_drifting_transient_is_extended_until_it_converges():
    # 30 transient periods leave the baseline's P1 at omega 0.3 still
    # creeping; integrated further it settles to the P1 the study's own 400
    # transient periods give
    short = baseline([0.3], max_extra_periods=0)
    short["integration"]["transient_periods"] = 30
    first = run(short)
    assert first.motion.values[0] == "UN" and first.motion_reason.values[0] == "drifting"
    assert not first.converged.values[0]
    short["analysis"]["max_extra_periods"] = 256
    ds = run(short)
    assert ds.motion.values[0] == "P1" and ds.converged.values[0]
    extra = int(ds.extra_periods.values[0])
    assert 0 < extra <= 256 and extra % 64 == 0
    # the stored window is the deciding one: the samples of a direct run whose
    # transient ends where the deciding window begins
    direct = baseline([0.3], max_extra_periods=0)
    direct["integration"]["transient_periods"] = 30 + extra
    again = run(direct)
    np.testing.assert_allclose(ds.poincare_x_n.values, again.poincare_x_n.values, rtol=0, atol=1e-9)
    assert again.motion.values[0] == "P1"


def test_extension_pools_the_exponent_over_every_window():
    spec = baseline([0.3], max_extra_periods=256)
    spec["integration"]["transient_periods"] = 30
    study = bt.load_study(spec)
    rows = Grid.from_study(study).parameters()
    out = engine.integrate_rows(study, rows, lyapunov=True)
    first_se = classification.exponent(study, rows, out["lyap_blocks"], out["lle"])[1].copy()
    got = classification.classify(study, rows, out, lyapunov=True)
    windows = 1 + got["extra_periods"][0] // 64            # the kept tangent vector continues
    assert windows >= 2
    assert got["lle_se"][0] < first_se[0]                  # more blocks, a narrower error bar
    assert np.isfinite(out["lle"][0]) and out["lle"][0] < 0


@pytest.mark.slow
def test_linear_limit_has_no_points():
    # b = b_j = 0, eps = 0: no contact nonlinearity, a forced linear
    # oscillator whose only attractor is the P1 response at every omega
    spec = {"name": "linear", "model": {"b": 0.0, "b_j": 0.0, "eps": 0.0},
            "sweep": {"omega": {"start": 0.3, "stop": 2.0, "num": 35}},
            "integration": {"steps_per_period": 64, "transient_periods": 100, "record_periods": 32}}
    ds = run(spec)
    summary = ds.attrs["summary"]
    assert summary["motion_counts"] == {"P1": 35}
    assert summary["bifurcations"] == []
    assert ds.converged.values.all()


def test_divisor_that_nearly_fits_leaves_the_point_undecided():
    k = np.arange(64)
    p1_plus_ring = 0.8 + 1e-5 * 0.999 ** k * np.cos(2 * np.pi * k / 8)   # P1, a decaying mode at 1/8
    true_p2 = 0.8 + 1e-3 * (-1.0) ** k
    x = np.stack([p1_plus_ring, true_p2])[:, None, :]
    atol = np.array([2e-6])
    got = analysis.decide(x, -0.01, 1e-4, atol=atol, var_axis=-2)
    assert got["motion"].tolist() == ["P8", "P2"]           # lag 8 fits, lag 1 misses by 4x
    doubt = classification.near_divisor(x, got["period"], atol, 1e-3)
    assert doubt.tolist() == [True, False]


def test_k01_only_on_long_windows():
    ds = run(baseline([0.7], max_extra_periods=0))
    assert np.isnan(ds.k01.values).all()
    long = baseline([0.7], max_extra_periods=0)
    long["integration"]["record_periods"] = 256
    ds = run(long)
    assert ds.motion.values[0] == "P1" and abs(float(ds.k01.values[0])) < 0.2


def test_a_trajectory_that_stops_early_is_fail_and_one_that_diverges_is_div():
    """DIV means diverged (status 1) alone; the adaptive method's step budget
    (status 2) is another failure with its own label."""
    study = bt.load_study(study_dict(integration={"method": "rk45", "max_steps": 50}))
    rows = Grid.from_study(study).parameters()
    got = classification.verdict(study, np.full((len(rows), 1, 4), np.nan), np.full(len(rows), np.nan),
                                 np.full(len(rows), np.nan), np.array([1, 2] * (len(rows) // 2)))
    assert list(got["motion"][:2]) == ["DIV", "FAIL"]
    assert describe("FAIL").startswith("the integration stopped early")
