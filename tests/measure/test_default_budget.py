"""Defaults that decide: on a fine grid of independent points with the
default analysis settings, the automatic extension budget leaves few
points unresolved and the doublings are located, not set aside; the rule
that stops hopeless extensions follows the error bar's square-root law."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run

import bevel_taichi as bt
from bevel_taichi.measure.classification import HOPELESS_AFTER, exponent_hopeless

#: The calibrated baseline (studies/seed_baseline.yaml) with the default
#: integration and analysis: independent points from the static state.
CALIBRATED = {
    "physical": {"m1": 16.2549, "m2": 27.2417, "K_b1": 1.78187e9, "K_b2": 2.06948e9,
                 "r1": 0.0242818, "zeta_b": 0.077294},
    "model": {"eps": 0.283774, "xi_p": 0.08, "b": 1.0, "b_j": 1.0},
}


def test_a_hopeless_exponent_is_one_whose_error_bar_cannot_narrow_enough_in_the_budget():
    window, recorded, left = 64, 8 * 64, 56 * 64
    kw = dict(z=3.0, floor=1e-3, window=window)
    # se 0.003 over 512 periods: resolving lle = 0.003 needs (3 se / lle)^2 = 9 x the time
    assert not exponent_hopeless(0.003, 0.003, False, recorded, left, **kw)
    # an exponent below the floor needs 3 se <= 1e-3: 81 x the time, far past the budget
    assert exponent_hopeless(0.0005, 0.003, False, recorded, left, **kw)
    # ... unless the samples lie on invariant curves: a torus needs 3 se <= 1e-2 only
    assert not exponent_hopeless(0.0005, 0.003, True, recorded, left, **kw)
    # too few windows to judge
    assert not exponent_hopeless(0.0005, 0.003, False, (HOPELESS_AFTER - 1) * window, left, **kw)
    # no exponent at all: more of the same time gives none
    assert exponent_hopeless(np.nan, 0.003, False, recorded, left, **kw)


@pytest.mark.slow
def test_a_fine_grid_with_default_settings_is_decided_and_its_doublings_located():
    """189 independent omegas over 0.83-1.77 across the doubling, the
    cascade and the inverse doublings. Started from the static state, the
    points sit on the P1 orbit whose flip the located map puts at 0.88585
    (studies/continuation.yaml's doubling); the sweep's plain steps place
    it at 0.8842. The last P2 -> P1 is the one the up-sweep and the
    continuation find near 1.7216."""
    ds = run({"name": "fine", **CALIBRATED, "sweep": {"omega": {"start": 0.83, "stop": 1.77, "num": 189}}})
    s = ds.attrs["summary"]
    assert np.mean(ds.motion.values == "UN") <= 0.03
    assert "unresolved_transitions" not in s
    assert all("uncertainty" in r for r in s["bifurcations"])
    (first,) = [r for r in s["bifurcations"] if r["kind"] == "period_doubling" and r["from"] == "P1"]
    assert first["refined"] and first["to"] == "P2" and first["omega"] == pytest.approx(0.8842, abs=1e-3)
    last = [r for r in s["bifurcations"] if r["kind"] == "inverse_period_doubling" and r["to"] == "P1"][-1]
    assert last["refined"] and last["from"] == "P2" and last["omega"] == pytest.approx(1.7216, abs=5e-3)


@pytest.mark.slow
def test_the_independent_points_flip_is_the_flip_of_their_own_orbit():
    """The fine grid's P1 -> P2 at 0.8842 is the period doubling of the P1
    orbit that starts from the static state settle on: continued by
    shooting from that orbit at 0.86 (on the located map), it flips (a
    multiplier through -1) at 0.88585, where DOP853 on the exact equations
    puts it (0.88583). The sweep's plain RK4 steps at 128 per period, whose
    map has kinks where stage points straddle a contact edge, place the same
    flip 0.0016 lower."""
    from bevel_taichi.continuation.run import continue_study

    study = bt.load_study({"name": "fine_flip", **CALIBRATED, "sweep": {"omega": [0.86, 0.895]},
                           "continuation": {"range": [0.86, 0.895], "transient_periods": 400, "probes": 2,
                                            "ds": 0.005, "ds_max": 0.01, "max_period": 1}})
    found = continue_study(study)
    flips = [p["omega"] for p in found["special_points"] if p["kind"] == "period_doubling" and p["period"] == 1]
    assert flips and min(abs(w - 0.88583) for w in flips) < 2e-4
