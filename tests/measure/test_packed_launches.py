"""Rows packed into shared launches compute what they compute alone: the
8-lane kernels give a row the same bits whatever rows share its lane group,
a run of :class:`~bevel_taichi.engine.packed.Packed` gives the bits of
``integrate_rows`` / ``extend_rows`` whatever else runs beside it, and the
refinement that packs every bracket's points locates what refining each
bracket alone, one batch per round, locates."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.engine.packed import Packed
from bevel_taichi.measure import Measurement, scheduling

FIELDS = ("final_state", "poincare", "stats", "status", "lle", "lyap_blocks")


def small_study(switching: str = "stepped", **integration):
    return bt.load_study({
        "name": "packed", "sweep": {"omega": [1.0]},
        "integration": {"steps_per_period": 64, "transient_periods": 45, "record_periods": 24,
                        "switching": switching, **integration},
        "analysis": {"lyapunov": True}})


def rows_at(study, omegas) -> np.ndarray:
    rows = np.tile([study.base_parameters[n] for n in model.PARAM_NAMES], (len(omegas), 1))
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    return rows


def same(a: dict, b: dict, fields=FIELDS) -> list[str]:
    """Fields of two runs that differ in any bit."""
    return [k for k in fields if not (a[k] is None and b[k] is None)
            and not np.array_equal(a[k], b[k], equal_nan=True)]


@pytest.mark.parametrize("switching", ["stepped", pytest.param("located", marks=pytest.mark.slow)])
def test_a_row_gets_the_same_bits_alone_as_in_a_batch(switching):
    study = small_study(switching)
    rows = rows_at(study, np.linspace(0.3, 2.4, 13))        # two lane groups, the second padded
    packed = engine.integrate_rows(study, rows, lyapunov=True)
    for k in (0, 6, 12):
        alone = engine.integrate_rows(study, rows[k:k + 1], lyapunov=True)
        assert same({f: v[0] for f, v in alone.items() if v is not None},
                    {f: v[k] for f, v in packed.items() if v is not None},
                    ("final_state", "poincare", "stats", "lle", "lyap_blocks", "final_tangent")) == []


def test_the_tangent_kernel_integrates_the_state_as_the_plain_one_with_stepped_steps():
    # what lets Packed run plain segments in the tangent batch's idle lanes
    study = small_study()
    rows = rows_at(study, np.linspace(0.3, 2.4, 5))
    a = engine.integrate_rows(study, rows, lyapunov=True)
    b = engine.integrate_rows(study, rows, lyapunov=False)
    assert same(a, b, ("final_state", "poincare", "stats")) == []
    assert Packed(study, rows).fill and not Packed(small_study("located"), rows).fill


def test_runs_at_different_stages_share_launches_and_keep_their_bits():
    # a transient of 45 periods and windows of 24 in blocks of 3 periods
    # (9 over three windows, the recorded window starting inside a block):
    # every segment end falls at another place in each run
    study = small_study()
    a, b, c = rows_at(study, np.linspace(0.3, 2.4, 5)), rows_at(study, [1.1, 1.9]), rows_at(study, [0.7, 1.5, 2.2])
    start_c = engine.initial_states(study, c)
    first_b = engine.integrate_rows(study, b, lyapunov=True)
    want = [engine.integrate_rows(study, a, lyapunov=True),
            engine.extend_rows(study, b, first_b["final_state"], first_b["final_tangent"], lyapunov=True, windows=3),
            engine.extend_rows(study, c, start_c, None, lyapunov=True, windows=2),
            engine.integrate_rows(study, c, lyapunov=False)]
    p = Packed(study, a)
    runs = [p.submit(a, engine.initial_states(study, a), lyapunov=True, transient=45, align=24),
            p.submit(b, first_b["final_state"], lyapunov=True, transient=0, align=0, windows=3,
                     tangents=first_b["final_tangent"])]
    steps = 0
    while p.pending:
        p.step()
        steps += 1
        if steps == 3:         # joining mid-way: a tangent aligned first, and a plain run
            runs += [p.submit(c, start_c, lyapunov=True, transient=24, align=24, windows=2),
                     p.submit(c, start_c, lyapunov=False, transient=45, align=0)]
    for w, r in zip(want, runs):
        assert same(w, r.result) == []
        tangent = w.get("tangent", w.get("final_tangent"))
        assert (tangent is None and r.result["tangent"] is None) or np.array_equal(tangent, r.result["tangent"])
    assert runs[1].result["periods"] == 72 and np.array_equal(runs[1].result["block_periods"], want[1]["block_periods"])


class _OneAtATime:
    """Each task alone, its integrations straight through the engine: the
    refinement as it ran before its brackets shared launches."""

    def __init__(self, study, rows):
        pass

    run = staticmethod(lambda tasks: [task() for task in tasks])
    integrate_rows = staticmethod(engine.integrate_rows)
    extend_rows = staticmethod(engine.extend_rows)


@pytest.mark.slow
def test_packed_refinement_locates_what_each_bracket_alone_locates(monkeypatch):
    # the baseline from 0.1 to 2.5 at 60 omegas, short windows: doublings,
    # chaos bands and jumps, with undecided points extended inside brackets
    spec = {"name": "packed", "sweep": {"omega": {"start": 0.1, "stop": 2.5, "num": 60}},
            "integration": {"steps_per_period": 64, "transient_periods": 150, "record_periods": 32},
            "analysis": {"lyapunov": True}}

    def located(ds):
        summary = ds.attrs["summary"]
        summary = json.loads(summary) if isinstance(summary, str) else summary
        return json.dumps({k: summary[k] for k in ("bifurcations", "chaotic_bands", "attractor_switches")},
                          sort_keys=True, default=str)

    packed = run(spec)
    monkeypatch.setattr(scheduling, "Concurrent", _OneAtATime)
    monkeypatch.setattr(Measurement, "_ahead", lambda self, concurrent, evaluate, br: evaluate)
    alone = run(spec)
    assert located(packed) == located(alone)
    assert len(json.loads(located(packed))["bifurcations"]) >= 5
    assert (packed.motion.values == alone.motion.values).all()
