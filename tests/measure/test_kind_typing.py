"""Kinds typed by Floquet multipliers: the earlier baseline's P2 -> P1 near
omega 1.667 is no smooth flip on the located map (the P1 orbit's real
multiplier stays 0.024 from -1 and the P2 orbit's splitting does not vanish
there: a discontinuous period change; the stepped map's kinks had carried
that multiplier to within 0.05 of -1). Its orbits stay 0.024 from every
switching surface (a bearing coordinate's contact), so no grazing explains
it: typed ``unresolved``, not ``non-smooth``; the orbit at the grazing the
sweep locates near 0.5426 is its witness's counterpart, within
GRAZING_TOL of the front flanks' edge. Doublings carry the growth of
the doubled orbit's splitting: the square-root law on the logistic map's
flip refined as a sweep refines, and on the gear model the splittings the
refinement measured near that flip."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run
from earlier_model import earlier_study

from bevel_taichi import load_study, model
from bevel_taichi.analysis import bifurcations as bif
from bevel_taichi.analysis.kinds import GRAZING_TOL
from bevel_taichi.grid import Grid
from bevel_taichi.measure import kinds as kind_typing



#: Extension budget near the flip: its P1 side carries a slowly decaying flip
#: transient (a period test that reads it is no P2, analysis.resolution);
#: with the default 256 extra periods the grid point 1.67 stays undecided
#: and hides the flip, with 640 the refinement's points inside do.
FLIP_EXTRA_PERIODS = 1280


@pytest.fixture(scope="module")
def located():
    """The baseline's bifurcations over omega 1.60-1.75 (16 grid points), floquet on."""
    spec = earlier_study()
    spec["sweep"] = {"omega": {"start": 1.60, "stop": 1.75, "num": 16}}
    spec["analysis"] = {"floquet": True, "max_extra_periods": FLIP_EXTRA_PERIODS}
    return run(spec).attrs["summary"]["bifurcations"]


def test_the_period_change_near_1_667_is_typed_non_smooth_with_its_multipliers(located):
    flips = [r for r in located if r["kind"] == "inverse_period_doubling"]
    assert len(flips) == 1
    rec = flips[0]
    assert 1.666 < rec["omega"] < 1.668 and (rec["from"], rec["to"]) == ("P2", "P1")
    ev = rec["evidence"]
    assert ev["smooth"] is False and 0.01 < ev["distance"] < 0.05
    # transversal crossings only: a kinked multiplier without a grazing witness is unresolved
    assert ev["typing"] == "unresolved" and 0.01 < ev["switching_distance"] < 0.05
    before = np.array([complex(*m) for m in ev["multipliers_before"]])   # the P1 side, stable
    assert np.min(np.abs(before + 1)) > 0.01 and np.abs(before).max() <= 1.0
    after = np.array([complex(*m) for m in ev["multipliers_after"]])     # the doubled orbit
    assert np.min(np.abs(after - 1)) < 0.1
    # the P2 orbit's splitting does not vanish at the point: no square-root law
    assert ev["splitting"]["exponent"] < 0.3 and not ev["splitting"]["supercritical"]


def test_the_orbit_at_a_located_grazing_is_within_the_grazing_tolerance_of_a_surface():
    """The sweep's grazing near 0.5426 (single-sided impacts end): the
    orbits at its bracket's ends are the grazing witness's true case; a
    point 0.04 away crosses transversally."""
    spec = earlier_study("ci_check")
    spec["sweep"] = {"omega": {"start": 0.53, "stop": 0.56, "num": 4}}
    spec["integration"].update(transient_periods=400, record_periods=64)
    study = load_study(spec)
    (graze,) = [r for r in run(spec).attrs["summary"]["bifurcations"] if r["kind"] == "grazing"]
    omegas = [graze["omega"] - 5e-5, graze["omega"] + 5e-5, graze["omega"] - 0.04]
    rows = np.tile(Grid.from_study(study).parameters()[:1], (3, 1))
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    states, ok = kind_typing.settle(study, rows, [None] * 3)
    near, at_end, away = kind_typing.switching_distances(study, rows, states, ok)
    assert max(near, at_end) < GRAZING_TOL < away


def test_only_brackets_with_periodic_ends_are_typed():
    p = lambda w, m: bif.Point(w, m, 2.0, 0.5, 1.0, "no_impact")   # noqa: E731
    assert kind_typing.typeable(bif.Bracket("period_doubling", "motion", 0, p(1.0, "P1"), p(1.0001, "P2"), True))
    assert not kind_typing.typeable(bif.Bracket("chaos_onset", "band", 0, p(1.0, "P1"), p(1.0001, "CH"), True))
    assert not kind_typing.typeable(bif.Bracket("grazing", "grazing", 0, p(1.0, "P1"), p(1.0001, "P1"), True))
    assert not kind_typing.typeable(bif.Bracket("period_doubling", "motion", 0, p(1.0, "P1"), p(1.1, "P2")))


def logistic_point(r: float) -> bif.Point:
    """The logistic map x -> r x (1 - x) at r as a sweep point: P2 beyond its
    flip at r = 3, its 2-cycle x = ((r + 1) +- sqrt((r - 3)(r + 1))) / 2r
    split by sqrt((r - 3)(r + 1)) / r (the amplitude), else P1."""
    if r <= 3:
        return bif.Point(r, "P1", 2.0, 0.0, 1.0, "no_impact")
    return bif.Point(r, "P2", 2.0, float(np.sqrt((r - 3) * (r + 1)) / r), 1.0, "no_impact")


def test_refined_logistic_flip_grows_like_a_square_root():
    grid = [logistic_point(r) for r in np.linspace(2.9, 3.1, 11)]
    found = bif.detect(0, grid, jump_threshold=0.1)
    assert [br.kind for br in found] == ["period_doubling"]
    logged = []

    def evaluate(requests):
        pts = [logistic_point(r) for _, r, _ in requests]
        logged.extend((line, p.omega, p.motion, p.amplitude if p.motion == "P2" else np.nan)
                      for (line, _, _), p in zip(requests, pts))
        return pts

    refined = bif.refine(found, evaluate, tol=1e-4, points=3, jump_threshold=0.1)
    records = [bif.as_record(br, {}) for br in refined]
    kind_typing.doubling_growth(refined, records, found, logged)
    growth = records[0]["evidence"]["splitting"]
    assert abs(growth["omega_c"] - 3.0) < 1e-4
    assert growth["exponent"] == pytest.approx(0.5, abs=0.05) and growth["supercritical"]
    assert len(growth["points"]) >= 3 and all(3.0 < w <= 3.02 for w, _ in growth["points"])
    # a P2 beside the grid bracket (another line, or outside it) is not evidence
    kind_typing.doubling_growth(refined, records, found, [(1, 3.001, "P2", 0.1), (0, 3.05, "P2", 0.1)])
    assert records[0]["evidence"]["splitting"]["fit"] == "not enough points"


def test_gear_flip_after_400_periods_resolves_its_splitting(located):
    """The P2 -> P1 near 1.667 (400 + 64 periods): the P2 points the
    refinement integrated below it are all resolved, split by more than
    5e-3, and the law is no square root, as with 4000 transient periods
    (next test). Without the flip-transient rule the flip read 1.67728 and
    13 of the 15 P2 points split by less than 2e-5: a P1 whose flip
    transient had not decayed, taken for a P2."""
    (rec,) = [r for r in located if r["kind"] == "inverse_period_doubling"]
    growth = rec["evidence"]["splitting"]
    assert growth["unresolved"] == 0 and len(growth["points"]) >= 10
    assert all(w < rec["omega"] and s > 5e-3 for w, s in growth["points"])
    assert growth["exponent"] < 0.3 and not growth["supercritical"]


def test_gear_flip_with_a_long_transient_is_born_with_a_finite_splitting():
    """With 4000 transient periods the flip moves to about 1.6655 and the P2
    side is resolved: its splitting is 6.6e-3 within 5e-4 of the point, not
    a square root growing from zero (a discontinuous doubling), although the
    P1 orbit's multiplier nears -1 (-0.986)."""
    spec = earlier_study()
    spec["sweep"] = {"omega": {"start": 1.655, "stop": 1.675, "num": 5}}
    spec["integration"]["transient_periods"] = 4000
    spec["analysis"] = {"floquet": True}
    (rec,) = [r for r in run(spec).attrs["summary"]["bifurcations"] if r["kind"] == "inverse_period_doubling"]
    assert 1.665 < rec["omega"] < 1.666
    growth = rec["evidence"]["splitting"]
    assert len(growth["points"]) >= 3 and growth["unresolved"] == 0
    assert all(w < rec["omega"] and s > 5e-3 for w, s in growth["points"])
    assert growth["exponent"] < 0.15 and not growth["supercritical"]
