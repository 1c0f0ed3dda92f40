"""Switching between coexisting attractors is listed apart from the
bifurcations: the baseline's amplitude jump near omega 0.197 joins two P1
orbits that coexist there (the lower one continued past the jump stays
stable), while its smooth flip near 1.667 stays a bifurcation."""

from __future__ import annotations

from conftest import run
from earlier_model import earlier_study

from bevel_taichi.measure import switching
from bevel_taichi.analysis import bifurcations as bif



def baseline(start, stop, num) -> dict:
    spec = earlier_study()
    spec["sweep"] = {"omega": {"start": start, "stop": stop, "num": num}}
    return spec


def test_jump_between_coexisting_orbits_is_a_switch():
    summary = run(baseline(0.19, 0.205, 4)).attrs["summary"]
    assert [r["kind"] for r in summary["bifurcations"]] == []
    (switch,) = summary["attractor_switches"]
    assert switch["kind"] == "jump" and 0.195 < switch["omega"] < 0.2


def test_a_flip_is_not_a_switch():
    spec = baseline(1.66, 1.69, 4)
    # the P1 side's flip transient decays slowly: the budget that decides it
    spec["analysis"]["max_extra_periods"] = 1280
    summary = run(spec).attrs["summary"]
    assert summary["attractor_switches"] == []
    assert [r["kind"] for r in summary["bifurcations"]] == ["inverse_period_doubling"]


def test_continuation_runs_have_no_switch_candidates():
    spec = baseline(1.66, 1.69, 4)
    spec["integration"]["mode"] = "continuation"
    from bevel_taichi import load_study
    p = bif.Point(1.0, "P1", 2.0, 0.5, 1.0, "no_impact")
    br = bif.Bracket("jump", "jump", 0, p, p, True)
    assert switching.candidates(load_study(spec), [br]) == []


def test_persisting_needs_the_left_class_and_for_a_jump_its_amplitude():
    left = bif.Point(1.0, "P1", 2.0, 0.5, 1.0)
    right = bif.Point(1.0001, "P1", 2.0, 1.5, 1.0)
    assert switching.persists(left, right, bif.Point(1.0001, "P1", 2.0, 0.55, 1.0), "jump")
    assert not switching.persists(left, right, bif.Point(1.0001, "P1", 2.0, 1.4, 1.0), "jump")
    assert not switching.persists(left, right, bif.Point(1.0001, "P2", 2.0, 0.5, 1.0), "motion")
