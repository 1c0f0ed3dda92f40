"""Hysteresis loops from an up and a down sweep: a hardening Duffing-like
response whose two branches coexist between known folds, swept both ways
as a lab sweep would (each sweep stays on its branch until the branch
ends), gives one interval with the up sweep's jump at its upper end and
the down sweep's at its lower end; jump records there become folds."""

from __future__ import annotations

import numpy as np
import pytest

from bevel_taichi.measure import hysteresis as hy

LOW_FOLD, HIGH_FOLD = 1.153, 1.247        # where the lower and the upper branch end
OMEGAS = np.round(np.arange(1.0, 1.4001, 0.01), 10)
TOL = {"atol": 2e-6, "rtol": 1e-3, "jump_threshold": 0.1}


def upper(w):
    return 1.0 + 2.0 * (w - 1.0)           # large-amplitude branch, exists up to HIGH_FOLD


def lower(w):
    return 0.3 - 0.2 * (w - 1.0)           # small-amplitude branch, exists from LOW_FOLD


def sweep(direction: str) -> dict:
    """x_n range of the branch each sweep is on (ascending omega)."""
    if direction == "up":   # on the upper branch until it ends
        amp = np.where(OMEGAS <= HIGH_FOLD, upper(OMEGAS), lower(OMEGAS))
    else:                   # from above, on the lower branch until it ends
        amp = np.where(OMEGAS >= LOW_FOLD, lower(OMEGAS), upper(OMEGAS))
    return {"motion": np.full(OMEGAS.size, "P1"), "x_n_min": 1.0 - amp, "x_n_max": 1.0 + amp}


def test_one_loop_between_the_folds_with_each_sweep_jumping_at_its_end():
    (loop,) = hy.loops(OMEGAS, sweep("up"), sweep("down"), **TOL)
    assert OMEGAS[loop["first"]] == pytest.approx(1.16) and OMEGAS[loop["last"]] == pytest.approx(1.24)
    who_lo, (i, j) = loop["lower"]
    assert who_lo == "down" and OMEGAS[i] < LOW_FOLD < OMEGAS[j]
    who_hi, (i, j) = loop["upper"]
    assert who_hi == "up" and OMEGAS[i] < HIGH_FOLD < OMEGAS[j]
    records = [{"kind": "jump", "omega": 1.2472, "direction": "up", "xi_p": 0.08},
               {"kind": "grazing", "omega": 1.1531, "direction": "down", "xi_p": 0.08},
               {"kind": "jump", "omega": 1.1529, "direction": "down", "xi_p": 0.08},
               {"kind": "jump", "omega": 1.30, "direction": "up", "xi_p": 0.08}]
    (entry,) = hy.entries(OMEGAS, [loop], records, {"xi_p": 0.08})
    assert entry["jump_up"] == 1.2472 and entry["jump_down"] == 1.1529     # the located jumps
    assert (entry["omega_lo"], entry["omega_hi"]) == (1.1529, 1.2472) and entry["xi_p"] == 0.08
    hy.type_folds(records, [entry], {"xi_p": 0.08})
    assert [r["kind"] for r in records] == ["fold", "grazing", "fold", "jump"]
    assert records[0]["evidence"]["hysteresis"] == [1.1529, 1.2472]
    assert records[0]["evidence"]["smooth"] is None and "hysteresis loop" in records[0]["evidence"]["reading"]
    # without located points the jumps are the middles of their grid steps
    (bare,) = hy.entries(OMEGAS, [loop], [], {})
    assert bare["jump_down"] == pytest.approx(1.155) and bare["jump_up"] == pytest.approx(1.245)


def test_multiplier_evidence_is_kept_beside_the_loop():
    (entry,) = hy.entries(OMEGAS, hy.loops(OMEGAS, sweep("up"), sweep("down"), **TOL), [], {})
    rec = {"kind": "fold", "omega": 1.246,
           "evidence": {"reading": "leading multiplier 0.99", "smooth": True, "multipliers_before": [[0.99, 0]]}}
    hy.type_folds([rec], [entry], {})
    assert rec["kind"] == "fold" and rec["evidence"]["smooth"] is True
    assert rec["evidence"]["hysteresis"] == [entry["omega_lo"], entry["omega_hi"]]
    assert rec["evidence"]["reading"].startswith("leading multiplier 0.99; an end of the hysteresis loop")


def test_agreeing_sweeps_and_resolution_level_differences_give_no_loop():
    up = sweep("up")
    same = {k: v.copy() for k, v in up.items()}
    same["x_n_min"] = same["x_n_min"] + 5e-6               # within 10 accuracies of the samples
    assert hy.loops(OMEGAS, up, same, **TOL) == []
    other = {k: v.copy() for k, v in up.items()}
    other["motion"][10] = "P2"                              # a class change is a difference
    (one,) = hy.loops(OMEGAS, up, other, **TOL)
    assert one["first"] == one["last"] == 10 and one["lower"] is not None


def test_windows_of_chaos_differ_only_by_large_steps():
    up, down = sweep("up"), sweep("up")
    for s in (up, down):
        s["motion"] = np.full(OMEGAS.size, "CH")
    down["x_n_min"] = down["x_n_min"] + 0.15                # two windows of one chaotic attractor
    assert (hy.differ(up, down, **TOL) == -1).all() and hy.loops(OMEGAS, up, down, **TOL) == []
    down["x_n_min"] = down["x_n_min"] + 0.2                 # another attractor
    assert (hy.differ(up, down, **TOL) == 1).all()
    down["motion"] = np.full(OMEGAS.size, "DIV")
    assert (hy.differ(up, down, **TOL) == -1).all()


def test_loop_reaching_a_line_end_has_an_open_end():
    up, down = sweep("up"), sweep("down")
    cut = OMEGAS <= 1.2
    (loop,) = hy.loops(OMEGAS[cut], {k: v[cut] for k, v in up.items()},
                       {k: v[cut] for k, v in down.items()}, **TOL)
    assert loop["upper"] is None and loop["lower"][0] == "down"
    (entry,) = hy.entries(OMEGAS[cut], [loop], [], {})
    assert entry["omega_hi"] == pytest.approx(1.2) and entry["jump_up"] is None   # the line's end
    assert entry["omega_lo"] == entry["jump_down"] == pytest.approx(1.155)
