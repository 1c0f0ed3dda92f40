"""The jumps at the two ends of studies/hysteresis.yaml's loop, located by
refinement: the up sweep leaves the small P1 orbit at its fold near 0.7721
onto an attractor the classifier leaves unresolved, the down sweep leaves
the large P1 orbit at its fold near 0.7207, its first points after the jump
still unresolved (a transient onto the small orbit). Each jump is located in
its grid step, its last point on the left attractor within refine_tol of
the fold (the folds of docs/analysis.md, "Which folds are smooth"), and the
hysteresis entry's jumps are those located points, not grid steps' middles.

The sweeps are short: each omega line starts on its attractor far from the
jump (the up sweep at 0.70, the down sweep at 0.776) and reaches it in a few
coarse steps, then the 0.002 grid step of the study around the jump."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from conftest import run

STUDY = Path(__file__).resolve().parents[2] / "studies" / "hysteresis.yaml"
OMEGAS = [0.70, 0.71, 0.716, 0.718, 0.72, 0.722, 0.724, 0.73, 0.74, 0.75, 0.76, 0.768, 0.77, 0.772,
          0.774, 0.776]
FOLD_DOWN, FOLD_UP = 0.720660, 0.772096     # `bevel-taichi continue studies/hysteresis.yaml`
STEP_DOWN, STEP_UP = (0.720, 0.722), (0.772, 0.774)


def summary(transient: int, record: int) -> dict:
    body = yaml.safe_load(STUDY.read_text())
    body["sweep"]["omega"] = OMEGAS
    body["integration"].update(transient_periods=transient, record_periods=record)
    return run(body).attrs["summary"]


@pytest.fixture(scope="module")
def few_periods():
    return summary(60, 16)


@pytest.fixture(scope="module")
def study_periods():
    return summary(150, 32)


def located(s: dict, direction: str, step: tuple[float, float]) -> dict:
    (rec,) = [r for r in s["bifurcations"] if r["direction"] == direction and step[0] <= r["omega"] <= step[1]]
    return rec


@pytest.mark.parametrize("name", ["few_periods", "study_periods"])
def test_each_sweep_locates_its_jump_within_refine_tol_of_its_fold(name, request):
    s = request.getfixturevalue(name)
    tol = 1e-4                                                   # the study's refine_tol (default)
    up, down = located(s, "up", STEP_UP), located(s, "down", STEP_DOWN)
    assert up["kind"] == down["kind"] == "fold"                  # jumps at the loop's ends
    assert (up["from"], up["to"]) == ("P1", "UN") and up["refined"]
    assert up["omega_hi"] - up["omega_lo"] < tol and abs(up["omega_lo"] - FOLD_UP) < tol
    assert abs(down["omega_hi"] - FOLD_DOWN) < tol               # the last point on the large orbit
    (loop,) = s["hysteresis"]
    assert (loop["jump_up"], loop["jump_down"]) == (up["omega"], down["omega"])
    assert (loop["omega_lo"], loop["omega_hi"]) == (down["omega"], up["omega"])


def test_unresolved_points_after_the_down_jump_narrow_it_as_far_as_resolved_points_allow(study_periods):
    down = located(study_periods, "down", STEP_DOWN)
    ev = down["evidence"]
    assert not down["refined"] and (down["from"], down["to"]) == ("P1", "P1")
    assert (ev["bracket_lo"], ev["bracket_hi"]) == (down["omega_lo"], down["omega_hi"])
    assert STEP_DOWN[0] < ev["bracket_lo"] < ev["bracket_hi"] < STEP_DOWN[1]
    assert ev["bracket_hi"] - ev["bracket_lo"] < 0.002 / 4 and ev["inside"] == []
    assert ev["unresolved_inside"] and all(ev["bracket_lo"] < w < ev["bracket_hi"] for w in ev["unresolved_inside"])
    assert ev["hysteresis"] == [study_periods["hysteresis"][0]["omega_lo"], study_periods["hysteresis"][0]["omega_hi"]]
    # the jump itself is narrowed by its resolved points; a class change with nothing but
    # unresolved points between its decided ends (the down sweep's P4 -> P1 across 0.74-0.75,
    # inside the loop) is located to that bracket, unrefined, with the reason and evidence saying so
    stalled = [r for r in study_periods["bifurcations"] if r.get("reason", "").startswith("only unresolved points")]
    assert "unresolved_transitions" not in study_periods
    assert not any(r["omega_lo"] < STEP_DOWN[1] and r["omega_hi"] > STEP_DOWN[0] for r in stalled
                   if r["kind"] != "jump"), stalled
    for r in stalled:
        assert not r["refined"] and r["uncertainty"] == pytest.approx((r["omega_hi"] - r["omega_lo"]) / 2)
        assert r["kind"] == "jump" or "unresolved" in r["evidence"]["reading"]
