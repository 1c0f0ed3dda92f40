"""Bifurcation kinds from Floquet multipliers on maps with known answers:
the logistic map's flips and period-3 fold, the delayed logistic map's
Neimark-Sacker point, a doubling without a smooth crossing (non-smooth
only with a grazing witness), the supercritical splitting exponent, the
orbit's distance to a switching surface, and JSON output."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from known_maps import delayed_logistic_multipliers, logistic_cycle, logistic_orbit

from bevel_taichi.analysis.kinds import GRAZING_TOL, splitting_exponent, switching_distance, type_bifurcation, typing
from bevel_taichi.layout import BEARING_COORDS, STATS_FIELDS, STATS_INDEX

FOLD3 = 1 + math.sqrt(8)


def test_flip_of_the_fixed_point_at_r3():
    before = [logistic_cycle(r, 1) for r in (2.9, 2.95, 2.99)]
    got = type_bifurcation(before, logistic_cycle(3.01, 1))
    assert got["kind"] == "period_doubling" and got["smooth"]
    assert got["distance"] == pytest.approx(0.01)
    assert got["multipliers_after"] == [[pytest.approx(-1.01), 0.0]]
    assert type_bifurcation(before)["smooth"]         # nothing known beyond: the approach
    inside = type_bifurcation(before, np.array([-0.98 + 0j]))
    assert inside["kind"] == "period_doubling" and not inside["smooth"]
    # the doubled orbit beyond: its multiplier is born at +1
    doubled = type_bifurcation(before, logistic_cycle(3.01, 2), period_before=1, period_after=2)
    assert doubled["kind"] == "period_doubling" and doubled["smooth"]
    json.dumps(doubled, allow_nan=False)


def test_doubling_without_approach_is_not_smooth():
    # labels P1 -> P2, but the multiplier jumps from -0.5: not a smooth flip
    far = [np.array([-0.5 + 0j])]
    got = type_bifurcation(far, logistic_cycle(3.2, 2), period_before=1, period_after=2)
    assert got["kind"] == "period_doubling" and not got["smooth"]
    assert "not approaching" in got["evidence"]
    # a receding multiplier is not an approach either, even when it ends near -1
    recede = [np.array([-0.95 + 0j]), np.array([-0.9 + 0j])]
    assert not type_bifurcation(recede, np.array([-1.1 + 0j]))["smooth"]


def test_period3_fold_of_the_logistic_map():
    before = [logistic_cycle(FOLD3 + d, 3) for d in (1e-3, 1e-4, 1e-5)]  # mu -> +1
    assert logistic_cycle(FOLD3 - 1e-3, 3) is None  # no period-3 orbit below
    got = type_bifurcation(before, None)
    assert got["kind"] == "fold" and got["smooth"] and got["multipliers_after"] == []


def test_neimark_sacker_of_the_delayed_logistic_map():
    before = [delayed_logistic_multipliers(a) for a in (1.9, 1.95, 1.99)]
    got = type_bifurcation(before, delayed_logistic_multipliers(2.01))
    assert got["kind"] == "neimark_sacker" and got["smooth"]
    assert len(got["multipliers_before"]) == 2
    assert abs(complex(*got["multipliers_before"][0])) == pytest.approx(math.sqrt(0.99))


def test_no_multiplier_at_the_circle_gives_the_fallback():
    inside = [np.array([0.3 + 0j, -0.2 + 0j])]
    got = type_bifurcation(inside, np.array([0.31 + 0j, -0.2 + 0j]), fallback="grazing")
    assert got["kind"] == "grazing" and not got["smooth"]
    assert type_bifurcation(inside, np.array([0.31 + 0j]))["kind"] is None
    with pytest.raises(ValueError, match="before"):
        type_bifurcation(None)


def test_supercritical_splitting_exponent():
    rs = 3 + np.array([1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2])
    split = [np.ptp(logistic_orbit(r, 2)) for r in rs]
    fit = splitting_exponent(rs, split, critical=3.0)
    assert fit["exponent"] == pytest.approx(0.5, abs=0.01) and fit["supercritical"]
    free = splitting_exponent(rs, split)
    assert free["critical"] == pytest.approx(3.0, abs=1e-4)
    before = [logistic_cycle(r, 1) for r in (2.9, 2.99)]
    got = type_bifurcation(before, logistic_cycle(3.01, 1), splitting=(rs, split), critical=3.0)
    assert got["splitting_exponent"] == pytest.approx(0.5, abs=0.01) and got["supercritical"]
    # a linear growth (beta = 1) is not a supercritical flip
    assert not splitting_exponent(rs, rs - 3, critical=3.0)["supercritical"]
    with pytest.raises(ValueError, match="3"):
        splitting_exponent(rs[:2], split[:2])


def test_splitting_of_alternate_samples():
    from bevel_taichi.analysis.kinds import splitting

    p2 = np.tile([0.4, 0.7], 8)
    assert splitting(p2, 2) == pytest.approx(0.3)
    p4 = np.tile([0.1, 0.5, 0.2, 0.6], 4)         # a P4: lag-2 distances 0.1 and 0.1
    assert splitting(p4, 4) == pytest.approx(0.1)
    assert np.isnan(splitting(p2, 1)) and np.isnan(splitting(p2, 3)) and np.isnan(splitting(p2[:2], 2))


def test_splitting_growth_of_the_logistic_flip():
    from bevel_taichi.analysis.kinds import splitting_growth

    rs = 3 + np.array([2e-4, 5e-4, 1e-3, 3e-3, 8e-3])
    split = [np.ptp(logistic_orbit(r, 2)) for r in rs]
    got = splitting_growth(rs, split, 3.00005, (2.9999, 3.0001))
    assert got["critical_from"] == "fit" and got["omega_c"] == pytest.approx(3.0, abs=2e-5)
    assert got["exponent"] == pytest.approx(0.5, abs=0.02) and got["supercritical"]
    # the 2-cycle splits by sqrt((r - 3)(r + 1)) / r, about (2/3) sqrt(r - 3)
    assert got["c"] == pytest.approx(2 / 3, rel=0.01)
    assert [p[0] for p in got["points"]] == pytest.approx(list(rs))   # nearest first
    # a linear growth does not fit the square-root law
    linear = splitting_growth(rs, 10 * (rs - 3), 3.00005, (2.9999, 3.0001))
    assert linear["critical_from"] == "bracket" and not linear["supercritical"]
    assert linear["exponent"] == pytest.approx(1.0, abs=0.1)
    few = splitting_growth(rs[:2], split[:2], 3.00005, (2.9999, 3.0001))
    assert few["fit"] == "not enough points" and len(few["points"]) == 2
    json.dumps(got, allow_nan=False)


def test_a_crossing_that_is_not_smooth_is_non_smooth_only_with_a_grazing_witness():
    far = [np.array([-0.5 + 0j])]            # the multiplier jumps from -0.5: no smooth flip
    after = logistic_cycle(3.2, 2)
    grazing = type_bifurcation(far, after, period_before=1, period_after=2, witness=2e-4)
    assert not grazing["smooth"] and grazing["typing"] == "non-smooth"
    assert grazing["switching_distance"] == pytest.approx(2e-4) and "(grazing)" in grazing["evidence"]
    transversal = type_bifurcation(far, after, period_before=1, period_after=2, witness=0.05)
    assert transversal["typing"] == "unresolved" and "(grazing)" not in transversal["evidence"]
    assert type_bifurcation(far, after, period_before=1, period_after=2)["typing"] == "unresolved"
    # a smooth flip stays smooth whatever the orbit's distance to a surface
    smooth = type_bifurcation([logistic_cycle(r, 1) for r in (2.95, 2.99)], logistic_cycle(3.01, 1), witness=1e-5)
    assert smooth["typing"] == "smooth"
    json.dumps(grazing, allow_nan=False)
    assert typing(False, GRAZING_TOL / 2) == "non-smooth" and typing(False, 2 * GRAZING_TOL) == "unresolved"
    assert typing(False, float("nan")) == "unresolved"


def _stats(x_n_min, x_n_max, gap_min):
    """One row of window statistics with the given x_n extremes and every
    bearing coordinate's min |q| - b_j at ``gap_min``."""
    row = np.zeros(len(STATS_FIELDS))
    row[STATS_INDEX["x_n_min"]], row[STATS_INDEX["x_n_max"]] = x_n_min, x_n_max
    for q in BEARING_COORDS:
        row[STATS_INDEX[f"{q}_gap_min"]] = gap_min
    return row


def test_switching_distance_is_that_of_the_extremes_nearest_a_surface():
    b = 1.0
    stats = np.array([_stats(0.8, 1.3, 0.02),      # crosses x_n = b twice a period, bearings in contact
                      _stats(1.00001, 1.4, 0.02),  # its minimum grazes the front flanks' edge from above
                      _stats(-0.99995, 0.5, 0.3),  # its minimum grazes the back flanks' edge from inside
                      _stats(0.8, 1.3, -1e-5),     # a bearing coordinate just leaves its contact
                      _stats(np.nan, np.nan, np.nan)])
    got = switching_distance(stats, np.full(len(stats), b))
    assert got[:4] == pytest.approx([0.02, 1e-5, 5e-5, 1e-5])
    assert np.isnan(got[4])
