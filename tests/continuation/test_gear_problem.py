"""The gear model through the engine: the monodromy matrix against central
differences of the flow across a contact switch, and a short P1 branch with
its grazing of the mesh contact."""

from __future__ import annotations

import numpy as np
import pytest

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.continuation import arclength as al, shooting, special
from bevel_taichi.continuation.gear import GearProblem
from bevel_taichi.layout import stat

SPEC = {"name": "gear_continuation", "sweep": {"omega": [0.5]},
        "integration": {"steps_per_period": 64, "transient_periods": 0, "record_periods": 1}}


@pytest.fixture(scope="module")
def problem():
    return GearProblem(bt.load_study(SPEC))


@pytest.fixture(scope="module")
def orbit(problem):
    """State after 100 periods at omega = 0.5 from the static equilibrium."""
    row = problem.row(0.5)
    x0 = engine.initial_states(problem.study, row[None])
    return problem.flow_states(x0, row[None], 100)[0], row


def test_study_copy_integrates_the_asked_periods(problem):
    copy = problem.study_for(3)
    assert copy.integration.transient_periods == 0 and copy.integration.record_periods == 3
    assert dict(copy.base_parameters) == {k: v for k, v in problem.base.items()}
    assert list(copy.axes) == ["omega"]


def test_monodromy_matches_central_differences_across_contact_switch(problem, orbit):
    x, row = orbit
    stats = engine.integrate_rows(problem.study_for(1), row[None], x[None])["stats"][0]
    b = row[model.PARAM_INDEX["b"]]
    # the teeth separate and re-engage during this period: x_n crosses b
    assert stat(stats, "x_n_min") < b < stat(stats, "x_n_max")
    _, mono = problem.flow(x[None], row[None], 1)
    h = 1e-7
    k = model.N_STATE
    shifted = np.concatenate([x + h * np.eye(k), x - h * np.eye(k)])
    ends = problem.flow_states(shifted, np.tile(row, (2 * k, 1)), 1)
    fd = ((ends[:k] - ends[k:]) / (2 * h)).T
    # the located map's monodromy is the product of its sub-step Jacobians:
    # exact but for the d tau/dx terms of a crossing, of truncation size
    # (1.2e-4 at these 64 steps per period, 1e-5 at 128, 6e-7 at 256)
    assert np.linalg.norm(fd - mono[0]) < 5e-4 * np.linalg.norm(mono[0])


def test_gear_branch_locates_grazing(problem, orbit):
    x, row = orbit
    res = shooting.shoot(problem, x[None], row[None])
    assert res.status[0] == "converged" and res.iterations[0] <= 4
    settings = al.Settings(p_min=0.5, p_max=0.62, ds=0.01, ds_max=0.05, tol=1e-9, max_period=1)
    start = al.start(problem, res.states[0], row, settings=settings)
    (b,) = special.follow(problem, [start], settings)
    assert b.status == "range"
    grazings = [p for p in b.special if p.kind == "grazing"]
    assert len(grazings) == 1 and grazings[0].converged
    g = grazings[0]
    assert abs(g.event) < 1e-9 and b.p[g.index] < g.p < b.p[g.index + 1]
    # the orbits on either side: one keeps contact all period, the other loses it
    side = shooting.shoot(problem, np.tile(g.state, (2, 1)),
                          np.array([problem.row(g.p - 1e-4), problem.row(g.p + 1e-4)]))
    assert side.converged.all()
    events = problem.event(side.states, np.array([problem.row(g.p - 1e-4), problem.row(g.p + 1e-4)]), 1)
    assert events[0] * events[1] < 0
