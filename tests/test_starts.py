"""Where the starts begin and what they do to the spec: start 0 at the
initial state, seeded offsets inside the box and independent of the number
of starts, the hash unchanged by starts: 1 and by a basins block, and a
chunked multi-start run identical to an unchunked one."""

from __future__ import annotations

import pytest
import numpy as np

import bevel_taichi as bt
from bevel_taichi import model
from bevel_taichi import starts
from bevel_taichi.engine.runner import initial_states, start_rows
from bevel_taichi.grid import Grid

SPEC = {"name": "s", "sweep": {"omega": [0.8, 1.2, 1.6]},
        "integration": {"steps_per_period": 32, "transient_periods": 20, "record_periods": 8},
        "analysis": {"floquet": False, "refine": False}}


def with_analysis(**analysis):
    return {**SPEC, "analysis": {**SPEC["analysis"], **analysis}}


def test_offsets_are_seeded_inside_the_box_and_start_0_is_not_moved():
    half = starts.box({"th": 0.5})
    table = starts.offsets(9, 7, half)
    assert (table[0] == 0).all()
    assert (np.abs(table) <= half).all() and half[model.STATE_NAMES.index("th")] == 0.5
    assert half[model.STATE_NAMES.index("x1")] == 3.0 and half[model.STATE_NAMES.index("vth")] == 1.0
    assert np.array_equal(starts.offsets(9, 7, half), table)
    assert np.array_equal(starts.offsets(5, 7, half), table[:5])     # more starts add rows, change none
    assert not np.array_equal(starts.offsets(9, 8, half), table)


def test_start_states_are_the_initial_state_then_static_plus_offsets():
    study = bt.load_study(with_analysis(starts=4))
    params = Grid.from_study(study).parameters()
    rows, states = start_rows(study, params)
    assert rows.shape == (12, len(model.PARAM_NAMES)) and (rows[4:8] == params[1]).all()
    first = initial_states(study, params)
    static = model.static_equilibrium({n: params[:, i] for i, n in enumerate(model.PARAM_NAMES)})
    assert np.array_equal(states[0::4], first)
    assert np.allclose(states[1::4] - static, starts.start_offsets(study)[1])


def test_one_start_and_a_basins_block_keep_the_hash():
    plain = bt.load_study(SPEC)
    assert bt.load_study(with_analysis(starts=1)).hash == plain.hash
    assert "starts" not in plain.to_dict()["analysis"] and "basins" not in plain.to_dict()
    assert bt.load_study({**SPEC, "basins": {"at": {"omega": 1.2}}}).hash == plain.hash
    several = bt.load_study(with_analysis(starts=3))
    assert several.hash != plain.hash and several.to_dict()["analysis"]["starts"] == 3
    assert bt.load_study(several.to_dict()).hash == several.hash


@pytest.mark.slow
def test_a_chunked_multi_start_run_equals_the_whole_one(tmp_path):
    study = bt.load_study(with_analysis(starts=3))
    whole = bt.run_study(study)
    chunked = bt.run_study(study, tmp_path / "out", chunk_trajectories=1, report=False)
    for name in whole.data_vars:
        a, b = whole[name].values, chunked[name].values
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
