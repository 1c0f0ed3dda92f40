"""studies/continuation.yaml (the calibrated baseline over 0.55-1.05) on the
located map: one lower P1 fold where the exact flow has it (0.570836 by
Newton shooting with DOP853 at rtol 1e-11; the stepped map gave a cluster
of folds over 0.570763-0.571202), the upper fold at 0.6472815 and the P2
fold near 1.038835, each a smooth saddle-node: a real multiplier within
1e-3 of +1 and (1 - mu)^2 linear in the distance to the fold."""

from __future__ import annotations

from pathlib import Path

import pytest

import bevel_taichi as bt
from bevel_taichi.continuation.run import continue_study

pytestmark = pytest.mark.slow

STUDY = Path(__file__).resolve().parents[2] / "studies" / "continuation.yaml"


@pytest.fixture(scope="module")
def folds():
    result = continue_study(bt.load_study(STUDY))
    return [p for line in result["lines"] for b in line.branches for p in b.special if p.kind == "fold"]


def test_one_lower_fold_where_the_exact_flow_has_it(folds):
    lower = [f for f in folds if f.branch.period == 1 and f.p < 0.6]
    assert len(lower) == 1 and abs(lower[0].p - 0.570836) < 2e-4
    (upper,) = [f for f in folds if f.branch.period == 1 and f.p > 0.6]
    assert abs(upper.p - 0.6472815) < 2e-5
    assert any(abs(f.p - 1.038835) < 1e-4 for f in folds if f.branch.period == 2)


def test_every_fold_is_a_smooth_saddle_node(folds):
    for f in folds:
        assert f.converged and f.smooth and abs(f.critical - 1) < 1e-3
        law = f.evidence["sqrt_law"]
        assert f.evidence["reading"] == "smooth" and law["r2"] > 0.97
        assert abs(law["intercept"]) < 1e-2 * max(y for _, y in law["points"])
