"""Kinds typed by Floquet multipliers: the baseline's P2 -> P1 near omega
1.677 is a smooth flip (the P1 orbit's real multiplier reaches -1 at the
point, the doubled orbit's is born near +1)."""

from __future__ import annotations

import numpy as np
from conftest import run
from earlier_model import earlier_study

from bevel_taichi.measure import kinds as kind_typing
from bevel_taichi.analysis import bifurcations as bif



def test_smooth_flip_of_the_gear_model_is_typed_with_its_multipliers():
    spec = earlier_study()
    spec["sweep"] = {"omega": {"start": 1.60, "stop": 1.75, "num": 16}}
    spec["analysis"] = {"floquet": True}
    located = run(spec).attrs["summary"]["bifurcations"]
    flips = [r for r in located if r["kind"] == "inverse_period_doubling"]
    assert len(flips) == 1
    rec = flips[0]
    assert 1.670 < rec["omega"] < 1.685 and (rec["from"], rec["to"]) == ("P2", "P1")
    ev = rec["evidence"]
    assert ev["smooth"] is True and ev["distance"] < 0.05
    before = np.array([complex(*m) for m in ev["multipliers_before"]])   # the P1 side
    assert np.min(np.abs(before + 1)) < 0.05 and np.abs(before).max() <= 1.0
    after = np.array([complex(*m) for m in ev["multipliers_after"]])     # the doubled orbit
    assert np.min(np.abs(after - 1)) < 0.1


def test_only_brackets_with_periodic_ends_are_typed():
    p = lambda w, m: bif.Point(w, m, 2.0, 0.5, 1.0, "no_impact")   # noqa: E731
    assert kind_typing.typeable(bif.Bracket("period_doubling", "motion", 0, p(1.0, "P1"), p(1.0001, "P2"), True))
    assert not kind_typing.typeable(bif.Bracket("chaos_onset", "band", 0, p(1.0, "P1"), p(1.0001, "CH"), True))
    assert not kind_typing.typeable(bif.Bracket("grazing", "grazing", 0, p(1.0, "P1"), p(1.0001, "P1"), True))
    assert not kind_typing.typeable(bif.Bracket("period_doubling", "motion", 0, p(1.0, "P1"), p(1.1, "P2")))
