"""Bifurcations located to 1e-4 and typed by their multipliers on maps with
known answers: the logistic map's first three flips (r = 3, 1 + sqrt 6,
Feigenbaum's r_3), its period-3 fold (1 + sqrt 8), and the delayed logistic
map's Neimark-Sacker point (a = 2)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from known_maps import delayed_logistic_multipliers, logistic_cycle

from bevel_taichi.analysis.locate import locate_bifurcation as locate, stable

R3 = 3.5440903595519  # Feigenbaum's r_3: the P4 -> P8 flip


def cycles(p, **kw):
    """A batched evaluate: the logistic p-cycle's multipliers per r."""
    return lambda rs: [logistic_cycle(float(r), p, **kw) for r in rs]


@pytest.mark.parametrize("p, lo, hi, exact", [
    (1, 2.9, 3.1, 3.0), (2, 3.4, 3.5, 1 + math.sqrt(6)), (4, 3.5, 3.56, R3),
])
def test_logistic_flips(p, lo, hi, exact):
    got = locate(cycles(p), lo, hi, tol=1e-4, period=p)
    assert abs(got["param"] - exact) < 1e-4
    assert got["param_hi"] - got["param_lo"] < 1e-4
    assert got["kind"] == "period_doubling" and got["smooth"]
    mu = complex(*got["multipliers_before"][0])
    assert abs(mu + 1) < 0.01 and abs(mu.imag) == 0.0   # the multiplier reaching -1
    assert got["period"] == p
    json.dumps(got, allow_nan=False)


def test_located_from_either_end_and_in_batches():
    down = locate(cycles(2), 3.5, 3.4, tol=1e-4)      # stable end given second
    batched = locate(cycles(2), 3.4, 3.5, tol=1e-4, points=4)
    for got in (down, batched):
        assert abs(got["param"] - (1 + math.sqrt(6))) < 1e-4 and got["kind"] == "period_doubling"
    assert batched["rounds"] < down["rounds"]


def test_logistic_period3_fold():
    got = locate(cycles(3, iterations=20000), 3.82, 3.835, tol=1e-4, period=3)
    assert abs(got["param"] - (1 + math.sqrt(8))) < 1e-4
    assert got["kind"] == "fold" and got["smooth"] and got["multipliers_after"] == []


def test_delayed_logistic_neimark_sacker():
    got = locate(lambda a: [delayed_logistic_multipliers(float(v)) for v in a], 1.8, 2.3,
                 tol=1e-4)
    assert abs(got["param"] - 2.0) < 1e-4
    assert got["kind"] == "neimark_sacker" and got["smooth"]
    pair = [complex(*m) for m in got["multipliers_before"]]
    assert all(abs(abs(m) - 1) < 1e-3 and abs(m.imag) > 0.5 for m in pair)


def test_bad_brackets_and_stability():
    with pytest.raises(ValueError, match="stable at both ends"):
        locate(cycles(1), 2.5, 2.9)
    with pytest.raises(ValueError, match="unstable or absent at both ends"):
        locate(cycles(1), 3.1, 3.2)
    with pytest.raises(ValueError, match="tol"):
        locate(cycles(1), 2.9, 3.1, tol=0.0)
    assert stable(np.array([0.5, -0.9j])) and not stable(None)
    assert not stable(np.array([np.nan])) and not stable(np.array([1.0]))
