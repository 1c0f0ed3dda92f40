"""The gear model's hysteresis loop near omega 0.72-0.77 (studies/hysteresis.yaml,
the seed baseline swept up and down): the brute-force sweep's loop and its
two jumps lie within one grid step inside the two folds the continuation
finds, and both folds are smooth saddle-nodes of the located map (a real
multiplier at +1, the square-root law in their evidence); a jump at an end
of the loop is typed fold."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import run

import bevel_taichi as bt
from bevel_taichi.continuation import special
from bevel_taichi.continuation.run import continue_study

STUDY = Path(__file__).resolve().parents[2] / "studies" / "hysteresis.yaml"


def spec(**analysis) -> dict:
    body = yaml.safe_load(STUDY.read_text())
    body["analysis"].update(analysis)
    return body


@pytest.fixture(scope="module")
def sweep():
    return run(spec()).attrs["summary"]


@pytest.fixture(scope="module")
def folds():
    result = continue_study(bt.load_study(spec()))
    (branch,) = [b for line in result["lines"] for b in line.branches]
    return sorted((p for p in branch.special if p.kind == "fold"), key=lambda p: p.p)


def test_the_sweep_shows_one_loop_with_a_jump_at_each_end(sweep):
    (loop,) = sweep["hysteresis"]
    assert set(loop) == {"omega_lo", "omega_hi", "jump_up", "jump_down"}
    assert loop["jump_down"] == loop["omega_lo"] < loop["jump_up"] == loop["omega_hi"]


def test_jumps_lie_within_one_grid_step_inside_the_folds(sweep, folds):
    step = float(np.diff(bt.load_study(spec()).axes["omega"])[0])
    (loop,) = sweep["hysteresis"]
    low, high = folds
    assert low.p < high.p and low.converged and high.converged
    # each jump is the middle of the grid step it happens in; the last point
    # each sweep keeps on its branch lies within one grid step inside the fold
    last_high_down = loop["jump_down"] + step / 2       # down sweep, still on the large orbit
    last_low_up = loop["jump_up"] - step / 2            # up sweep, still on the small orbit
    assert low.p <= last_high_down + 1e-12 < low.p + step
    assert high.p - step < last_low_up - 1e-12 <= high.p
    assert 0.72 < low.p < 0.722 and 0.771 < high.p < 0.774


def test_both_folds_of_the_loop_are_smooth_saddle_nodes(folds):
    for fold in folds:
        assert fold.kind == "fold"                               # det(M - I) changes sign where omega turns
        assert fold.smooth and fold.evidence["reading"] == "smooth"
        assert abs(fold.critical - 1) < 1e-3 and special.SMOOTH_TOL <= 1e-3
        law = fold.evidence["sqrt_law"]                          # (1 - mu)^2 linear in the distance
        assert len(law["points"]) == 6 and law["r2"] > 0.99
        assert abs(law["intercept"]) < 1e-2 * max(y for _, y in law["points"])


def test_both_folds_lie_within_2e_3_of_the_brute_force_jumps(sweep, folds):
    (loop,) = sweep["hysteresis"]
    low, high = folds
    assert abs(low.p - loop["jump_down"]) < 2e-3 and abs(high.p - loop["jump_up"]) < 2e-3


def test_the_down_jump_at_the_loop_end_is_typed_fold():
    """Unrefined (the refinement's points inside that grid step change class
    and leave no jump there), the down sweep's jump sits at the loop's lower end."""
    summary = run(spec(refine=False, floquet=False)).attrs["summary"]
    (loop,) = summary["hysteresis"]
    (rec,) = [r for r in summary["bifurcations"] if r["direction"] == "down" and r["omega_hi"] < 0.73]
    assert rec["kind"] == "fold" and rec["omega"] == loop["jump_down"]
    assert rec["evidence"]["hysteresis"] == [loop["omega_lo"], loop["omega_hi"]]
