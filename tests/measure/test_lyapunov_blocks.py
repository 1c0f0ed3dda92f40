"""The Lyapunov window in blocks: the exponent is the same running sum as
in one launch, the blocks add up to it, and the dataset carries the
exponent's standard error."""

from __future__ import annotations

import numpy as np
from conftest import run, study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.grid import Grid
from bevel_taichi.layout import LYAP_BLOCKS, lyap_block_periods
from bevel_taichi.measure.classification import exponent

SPEC = study_dict(sweep={"omega": [0.45, 0.9, 1.35]},
                  integration={"steps_per_period": 64, "transient_periods": 40, "record_periods": 24})


def _rows(study):
    return Grid.from_study(study).parameters()


def test_block_periods_are_whole_and_cover_the_window():
    assert lyap_block_periods(64).tolist() == [8] * 8
    assert lyap_block_periods(20).sum() == 20 and len(lyap_block_periods(20)) == LYAP_BLOCKS
    assert lyap_block_periods(3).tolist() == [1, 1, 1]


def test_blocks_leave_the_exponent_unchanged_and_sum_to_it():
    study = bt.load_study(SPEC)
    rows = _rows(study)
    out = engine.integrate_rows(study, rows, lyapunov=True)
    # one launch per period: the kernels do not depend on launch boundaries,
    # so the blocks' launches give the exponent of one running sum, bit for bit
    per_period = bt.load_study(study_dict(SPEC, integration={"periods_per_launch": 1}))
    again = engine.integrate_rows(per_period, rows, lyapunov=True)
    assert np.array_equal(out["lle"], again["lle"])
    assert out["lyap_blocks"].shape == (3, LYAP_BLOCKS)
    T = 2 * np.pi / rows[:, model.PARAM_INDEX["omega"]]
    np.testing.assert_allclose(out["lyap_blocks"].sum(axis=1) / (24 * T), out["lle"], rtol=1e-12)
    plain = engine.integrate_rows(study, rows)
    assert plain["lyap_blocks"] is None


def _blocks_launch_by_launch(study, rows) -> tuple[np.ndarray, np.ndarray]:
    """(lle running sums, blocks) with a launch per block, each block the
    difference of the running sum after and before its launch."""
    integ = study.integration
    runner = engine.Runner(study)
    b = runner.batch(rows, engine.initial_states(study, rows))
    transient, record = integ.transient_periods, integ.record_periods
    runner.advance(b, 0, transient - record, transient)
    runner.advance(b, transient - record, record, transient, tangent=True, lyap_from=transient)
    blocks, q = [], transient
    for m in lyap_block_periods(record):
        before = b.lyap.copy()
        runner.advance(b, q, int(m), transient, tangent=True, lyap_from=transient)
        blocks.append(b.lyap - before)
        q += int(m)
    return b.lyap[:len(rows)], np.stack(blocks, axis=1)[:len(rows)]


def test_the_kernels_block_marks_are_a_launch_per_block_bit_for_bit():
    """The window runs in one launch of the fixed-step kernel, the kernel
    copying the running sum at each block's end: the blocks are the
    differences that a launch per block gives, to the last bit. (The
    adaptive kernel keeps a launch per block; its marks are tested in
    tests/kernels/test_lanes.py, where its tangent variant is compiled
    anyway.)"""
    study = bt.load_study(SPEC)
    rows = _rows(study)
    out = engine.integrate_rows(study, rows, lyapunov=True)
    sums, blocks = _blocks_launch_by_launch(study, rows)
    T = 2 * np.pi / rows[:, model.PARAM_INDEX["omega"]]
    assert np.array_equal(out["lle"], sums / (24 * T))
    assert np.array_equal(out["lyap_blocks"], blocks)
    assert (np.abs(blocks) > 0).all()


def test_dataset_has_the_standard_error_and_it_is_the_batch_means_error():
    spec = study_dict(SPEC, analysis={"max_extra_periods": 0})   # each point's own window only
    study = bt.load_study(spec)
    ds = run(spec)
    assert (ds.extra_periods.values == 0).all()
    assert "lle_se" in ds and ds.lle_se.attrs["long_name"]
    out = engine.integrate_rows(study, _rows(study), lyapunov=True)
    blocks = out["lyap_blocks"]
    T = 2 * np.pi / _rows(study)[:, model.PARAM_INDEX["omega"]]
    rates = blocks / (3 * T[:, None])                     # 8 equal blocks of 3 periods
    expected = rates.std(axis=1, ddof=1) / np.sqrt(LYAP_BLOCKS)
    np.testing.assert_allclose(ds.lle_se.values, expected, rtol=1e-9)
    np.testing.assert_allclose(exponent(study, _rows(study), blocks, out["lle"])[1], expected, rtol=1e-9)
    assert (ds.lle_se.values > 0).all()


def test_no_standard_error_without_the_exponent():
    ds = run(study_dict(SPEC, analysis={"lyapunov": False}))
    assert "lle_se" not in ds and "lle" not in ds
