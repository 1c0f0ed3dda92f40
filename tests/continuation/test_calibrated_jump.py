"""The calibrated baseline's jump near omega 0.6473 read as a fold.

The calibrated seed baseline (studies/seed_baseline.yaml's physical block
and eps) swept up and down over 0.55-0.70 on its own grid step (0.005) and
continued over the same range: the up sweep stays on the small impacting P1
orbit and jumps at the end of its branch, the down sweep stays on the large
P1 orbit down to that branch's end, and the continuation turns at both ends.
Both folds are smooth saddle-nodes of the located map, where the exact flow
has them (an independent DOP853 shooting gives 0.570836 and 0.6472815).
Short transients: a few seconds, not the baseline's minutes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import run

import bevel_taichi as bt
from bevel_taichi.continuation import special
from bevel_taichi.continuation.run import continue_study

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

BASELINE = Path(__file__).resolve().parents[2] / "studies" / "seed_baseline.yaml"
UP_JUMP = 0.64729          # the calibrated up sweep's jump (studies/ci_check.yaml's expect)
#: The folds of the exact flow (Newton shooting with DOP853 at rtol 1e-11).
EXACT_FOLDS = (0.570836, 0.6472815)
#: How far the stepped RK4 map at 128 steps per period (the sweeps') moves the lower fold.
STEPPED_SHIFT = 1e-4


def spec() -> dict:
    """The baseline's parameters over 0.55-0.70, swept both ways and continued."""
    base = yaml.safe_load(BASELINE.read_text())
    return {
        "name": "calibrated_jump",
        "physical": base["physical"],
        "model": base["model"],
        "sweep": {"omega": {"start": 0.55, "stop": 0.70, "num": 31}},
        "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 150,
                        "record_periods": 32, "mode": "continuation", "direction": "both",
                        "initial_state": "static"},
        "analysis": {"floquet": False},
        "record": ["x_n"],
        "continuation": {"transient_periods": 200, "probes": 2, "ds": 0.01, "ds_max": 0.02,
                         "max_period": 1},
    }


@pytest.fixture(scope="module")
def study():
    return bt.load_study(spec())


@pytest.fixture(scope="module")
def loop_and_jumps(study):
    summary = run(spec()).attrs["summary"]
    (loop,) = summary["hysteresis"]
    folds = [r for r in summary["bifurcations"] if r["kind"] == "fold"]
    up = [r for r in folds if r["direction"] == "up"]
    down = [r for r in folds if r["direction"] == "down"]
    return loop, up, down


@pytest.fixture(scope="module")
def folds(study):
    result = continue_study(study)
    (branch,) = [b for line in result["lines"] for b in line.branches]
    return sorted((p for p in branch.special if p.kind == "fold"), key=lambda p: p.p)


def test_the_sweeps_show_a_hysteresis_loop_with_the_up_jump_at_the_baselines(loop_and_jumps):
    loop, (up,), (down,) = loop_and_jumps
    assert loop["jump_up"] == loop["omega_hi"] == up["omega"]
    assert loop["jump_down"] == loop["omega_lo"] == down["omega"]
    assert abs(up["omega"] - UP_JUMP) < 1e-4
    assert 0.565 < down["omega"] < 0.575        # the large orbit's end, 0.077 below


def test_the_up_jump_lies_within_one_grid_step_inside_the_upper_fold(study, loop_and_jumps, folds):
    step = float(np.diff(study.axes["omega"])[0])
    _, (up,), _ = loop_and_jumps
    upper = folds[-1]
    assert upper.converged and abs(upper.p - UP_JUMP) < 1e-4
    # the last point the up sweep keeps on the small orbit lies within one
    # grid step below the fold; its refined bracket holds the fold
    assert upper.p - step < up["omega_lo"] <= upper.p <= up["omega_hi"]


def test_the_down_jump_lies_at_the_lower_fold(study, loop_and_jumps, folds):
    step = float(np.diff(study.axes["omega"])[0])
    _, _, (down,) = loop_and_jumps
    (lower,) = [f for f in folds if f.p < 0.6]               # one fold, no cluster
    assert lower.converged and abs(lower.p - EXACT_FOLDS[0]) < 2e-4
    # the last point the (stepped) down sweep keeps on the large orbit lies
    # within one grid step above the fold, less the stepped map's shift of it
    assert lower.p - STEPPED_SHIFT <= down["omega_hi"] < lower.p + step


def test_the_folds_are_smooth_where_the_exact_flow_has_them(folds):
    assert len(folds) == 2
    for fold, exact in zip(folds, EXACT_FOLDS):
        assert fold.smooth and abs(fold.critical - 1) < 1e-3 and special.SMOOTH_TOL <= 1e-3
        assert abs(fold.p - exact) < 2e-5
