"""The cost model of a continuation sweep (bevel_taichi.estimate): a launch
per omega step and stage is the cost, so the estimate counts the launches
the runner makes, and prices them and the lane groups' steps. The fitted
rates themselves are measured in benchmarks (benchmarks/bench_estimate.py),
never here."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

import bevel_taichi as bt
from bevel_taichi import estimate as est

SPEC = """\
name: cont
sweep:
  omega: {{start: 0.5, stop: 1.0, num: {num}}}
{extra}integration:
  method: {method}
  steps_per_period: {spp}
  transient_periods: {transient}
  record_periods: {record}
  mode: {mode}
analysis: {{lyapunov: {lyapunov}, refine: false, floquet: false}}
report: {{auto_points: false}}
"""


def study(tmp_path, num=5, extra="", spp=32, transient=20, record=16, mode="continuation", lyapunov="true",
          method="rk4"):
    path = tmp_path / "cont.yaml"
    path.write_text(textwrap.dedent(SPEC.format(num=num, extra=extra, spp=spp, transient=transient,
                                                record=record, mode=mode, lyapunov=lyapunov, method=method)))
    return bt.load_study(path)


def test_the_estimate_copies_the_runners_launch_constants():
    from bevel_taichi.engine import backend, runner

    assert est.STEPS_PER_LAUNCH == runner._STEPS_PER_LAUNCH
    assert est.LANES == backend.LANES["cpu"]


def test_launches_per_step_follow_the_runners_stages(tmp_path):
    # lyapunov: the transient before alignment, then the alignment and the window in one launch
    assert est.launches_per_step(study(tmp_path), 1) == 1 + 1
    assert est.launches_per_step(study(tmp_path, lyapunov="false"), 1) == 1
    # adaptive: the transient before alignment, the alignment, and 8 blocks of the window
    assert est.launches_per_step(study(tmp_path, method="rk45"), 1) == 1 + 1 + 8
    assert est.launches_per_step(study(tmp_path, record=4, method="rk45"), 1) == 1 + 1 + 4   # fewer blocks than 8
    # a stage longer than a launch's steps allow is split: 1e7 / (8 lanes x 32 steps) = 39062 periods
    long = study(tmp_path, transient=100_000, lyapunov="false")
    assert est.launches_per_step(long, 1) == -(-100_016 // 39062)
    assert est.launches_per_step(long, 9) == -(-100_016 // 19531)            # two lane groups


def test_a_continuation_costs_its_launches_plus_its_lane_groups_steps(tmp_path):
    s = study(tmp_path, num=5)
    steps = (20 + 16) * 32
    low, high = est.continuation_kernel(s, cores=2)
    launches = 5 * 2
    assert low == pytest.approx((launches * est.LAUNCH_SECONDS[0]
                                 + 5 * steps / est.LANE_GROUP_STEPS_PER_S[1] * est.LYAPUNOV_COST[0]))
    assert high == pytest.approx((launches * est.LAUNCH_SECONDS[1]
                                  + 5 * steps / est.LANE_GROUP_STEPS_PER_S[0] * est.LYAPUNOV_COST[1]))
    # twice the omega steps: twice the time; up to 8 lines share a lane group and cost what one does
    assert est.continuation_kernel(study(tmp_path, num=10), 2)[1] == pytest.approx(2 * high)
    eight = study(tmp_path, extra="  xi_p: [0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12, 0.13]\n")
    assert est.continuation_kernel(eight, 2) == pytest.approx((low, high))
    # nine lines: two groups, one per core, no slower in steps; on one core twice the steps
    nine = study(tmp_path, extra="  xi_p: [0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12, 0.13]\n")
    assert est.continuation_kernel(nine, 2)[1] == pytest.approx(high)
    one_core = est.continuation_kernel(nine, 1)[1] - launches * est.LAUNCH_SECONDS[1]
    assert one_core == pytest.approx(2 * (high - launches * est.LAUNCH_SECONDS[1]))


def test_a_continuation_is_dearer_than_its_points_side_by_side(tmp_path):
    """A single line runs one trajectory per launch on one thread: dearer
    than the same points as a batch spread over the cores."""
    cont = est.stages(study(tmp_path, num=200, spp=128, transient=300, record=48), 2)
    side = est.stages(study(tmp_path, num=200, spp=128, transient=300, record=48, mode="independent"), 2)
    assert cont["kernel"][0] > side["kernel"][1]
    assert cont["analysis"] == side["analysis"]        # the analysis runs batches either way


@pytest.mark.parametrize("method, per_step", [("rk4", 1), ("rk45", 9)])
def test_the_runner_makes_the_launches_the_estimate_counts(method, per_step, tmp_path, monkeypatch):
    """rk4: the alignment and the window in one launch of the tangent
    kernel (the transient is the alignment here); rk45: the alignment and
    each of the 8 blocks apart."""
    from bevel_taichi.engine import runner

    calls = []

    def counting(self, kernel, b, period0, n_periods, *args):
        if n_periods:                     # a zero-period launch only compiles
            calls.append(n_periods)       # counted, not run: no kernel compiles


    monkeypatch.setattr(runner.Runner, "_launch", counting)
    s = study(tmp_path, num=3, spp=16, transient=6, record=8, method=method)
    runner.integrate(s, lyapunov=True)
    assert est.launches_per_step(s, 1) == per_step
    assert len(calls) == 3 * per_step


def test_long_sweeps_compile_their_fixed_values_in_and_short_ones_do_not():
    root = Path(__file__).resolve().parents[1]
    assert not est.compiles_values(bt.load_study(root / "studies" / "quickstart.yaml"), 2)
    big = bt.load_study(root / "benchmarks" / "map_1e5.yaml")
    assert est.batch_kernel(big, 2)[0] >= est.COMPILED_VALUES_KERNEL_SECONDS
    assert est.compiles_values(big, 2)


def test_the_run_passes_the_choice_to_the_kernels(monkeypatch, tmp_path):
    from conftest import TINY

    seen = []
    integrate = bt.engine.integrate

    def spy(*args, **kwargs):
        seen.append(kwargs["compiled_values"])
        return integrate(*args, **kwargs)

    monkeypatch.setattr(bt.engine, "integrate", spy)
    bt.run_study(bt.load_study(TINY), report=False, quiet=True)
    monkeypatch.setattr(est, "COMPILED_VALUES_KERNEL_SECONDS", 0.0)
    bt.run_study(bt.load_study(TINY), report=False, quiet=True)
    assert seen[0] is False and seen[-1] is True


def test_continuations_of_few_lines_run_at_four_lanes_and_the_rest_at_the_archs():
    root = Path(__file__).resolve().parents[1]
    quickstart, backlash = (bt.load_study(root / "studies" / f"{name}.yaml") for name in ("quickstart", "backlash"))
    assert est.sweep_rows(quickstart) == 1 and est.run_lanes(quickstart, 8) == est.SMALL_LANES == 4
    assert est.sweep_rows(backlash) == 6 and est.run_lanes(backlash, 8) == 8
    assert est.run_lanes(quickstart, 1) == 1                      # a GPU's one lane stays
    grid = bt.load_study(root / "studies" / "basins.yaml")
    assert grid.integration.mode != "continuation" and est.run_lanes(grid, 8) == 8


def test_a_run_at_its_chosen_lanes_gives_the_bits_of_eight_lanes(tmp_path, monkeypatch):
    s = study(tmp_path, num=6)
    assert est.run_lanes(s, 8) == 4
    monkeypatch.delenv("BEVEL_TAICHI_LANES", raising=False)      # the suite's 8 (conftest)
    chosen = bt.run_study(s, report=False, quiet=True)
    monkeypatch.setenv("BEVEL_TAICHI_LANES", "8")
    eight = bt.run_study(s, report=False, quiet=True)
    assert chosen.attrs["summary"]["backend"]["lanes"] == 4 and eight.attrs["summary"]["backend"]["lanes"] == 8
    assert {"poincare_x_n", "lle", "lle_se"} <= set(eight.data_vars) and set(chosen.data_vars) == set(eight.data_vars)
    assert [name for name in eight.data_vars if not chosen[name].equals(eight[name])] == []
