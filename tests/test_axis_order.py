"""A sweep axis is a set of values: a repeated value is refused where the
spec is read, and the order the values are written in changes neither the
results nor the spec hash (the resolved axes are ascending; in continuation
mode the direction alone sets the path)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from conftest import cli, study_dict

import bevel_taichi as bt
from bevel_taichi import model
from bevel_taichi.errors import SpecError
from bevel_taichi.grid import Grid

OMEGA = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5]
SHUFFLED = [1.1, 0.7, 1.5, 0.5, 1.3, 0.9, 0.6, 1.2, 0.8, 1.0]
CHEAP = {"steps_per_period": 64, "transient_periods": 40, "record_periods": 16}


def _spec_file(tmp_path, sweep: str, extra: str = "") -> str:
    path = tmp_path / "spec.yaml"
    path.write_text("name: axes\nsweep:\n" + sweep
                    + "integration: {steps_per_period: 32, transient_periods: 4, record_periods: 4}\n" + extra)
    return str(path)


# --- repeated values -----------------------------------------------------------

def test_repeated_list_value_is_refused_at_its_line_by_validate_and_run(tmp_path, capsys):
    spec = _spec_file(tmp_path, "  omega: [1.0, 1.0, 0.5]\n")
    for argv in (("validate", spec), ("run", spec, "-o", tmp_path / "out", "--quiet")):
        rc, _, err = cli(capsys, *argv)
        assert rc == 2 and "Traceback" not in err
        assert err.strip() == f"{spec}:3:10: sweep.omega: repeats the value 1.0 (2 times); list each value once"
    assert not (tmp_path / "out").exists()       # refused before anything was integrated or written


def test_every_repeated_value_is_named_in_one_line(tmp_path, capsys):
    spec = _spec_file(tmp_path, "  omega: [0.5, 1.0]\n  xi_p: [0.1, 0.2, 0.1, 0.2, 1, 1.0, 0.3]\n")
    rc, _, err = cli(capsys, "validate", spec)
    assert rc == 2 and err.count("\n") == 1
    assert err.startswith(f"{spec}:4:9: sweep.xi_p: repeats the values 0.1 (2 times), 0.2 (2 times), 1.0 (2 times)")


def test_linspace_of_equal_values_is_refused_but_a_single_point_is_not(tmp_path, capsys):
    spec = _spec_file(tmp_path, "  omega: {start: 1.0, stop: 1.0, num: 4}\n")
    rc, _, err = cli(capsys, "validate", spec)
    assert rc == 2 and "Traceback" not in err
    assert err.strip() == (f"{spec}:3:10: sweep.omega: start and stop are both 1.0, so all 4 values are equal; "
                           f"give num: 1 for a single value")
    rc, _, _ = cli(capsys, "validate", _spec_file(tmp_path, "  omega: {start: 1.0, stop: 1.0, num: 1}\n"))
    assert rc == 0


def test_linspace_finer_than_float64_is_refused():
    with pytest.raises(SpecError, match=r"sweep\.omega: 100 values from 1\.0 to 1\.0000000000000002 are closer"):
        bt.load_study(study_dict(sweep={"omega": {"start": 1.0, "stop": 1.0 + 2.2e-16, "num": 100}}))


def test_a_mapping_spec_with_a_repeated_value_raises_the_spec_error():
    with pytest.raises(SpecError) as info:
        bt.load_study(study_dict(sweep={"omega": [0.5, 1.0, 0.5]}))
    assert [str(i) for i in info.value.issues] == [("<dict>: sweep.omega: repeats the value 0.5 (2 times); "
                                                    "list each value once")]


# --- order ---------------------------------------------------------------------

def test_resolved_axes_are_ascending_and_the_hash_ignores_the_written_order():
    shuffled = bt.load_study(study_dict(sweep={"omega": SHUFFLED, "xi_p": [0.2, 0.08, 0.1]}))
    ordered = bt.load_study(study_dict(sweep={"omega": OMEGA, "xi_p": [0.08, 0.1, 0.2]}))
    assert list(shuffled.axes) == ["omega", "xi_p"]              # key order is the dimension order
    np.testing.assert_array_equal(shuffled.axes["omega"], OMEGA)
    np.testing.assert_array_equal(shuffled.axes["xi_p"], [0.08, 0.1, 0.2])
    assert shuffled.hash == ordered.hash
    assert not shuffled.axes["omega"].flags.writeable
    down = bt.load_study(study_dict(sweep={"omega": {"start": 2.5, "stop": 0.1, "num": 97}}))
    up = bt.load_study(study_dict(sweep={"omega": {"start": 0.1, "stop": 2.5, "num": 97}}))
    np.testing.assert_array_equal(down.axes["omega"], up.axes["omega"])
    assert down.hash == up.hash


@pytest.mark.parametrize("direction", ["up", "down", "both"])
def test_continuation_lines_follow_the_direction_whatever_the_written_order(direction):
    study = bt.load_study(study_dict(sweep={"omega": SHUFFLED, "xi_p": [0.2, 0.08]},
                                     integration={"mode": "continuation", "direction": direction}))
    grid = Grid.from_study(study)
    omega = grid.parameters()[:, model.PARAM_INDEX["omega"]]
    directions = grid.direction_of()
    order = grid.line_order()
    assert order.shape == (len(OMEGA), 2 * (2 if direction == "both" else 1))
    for line in order.T:
        way = directions[line[0]] or direction
        np.testing.assert_array_equal(omega[line], OMEGA if way == "up" else OMEGA[::-1])


def _same_results(a: xr.Dataset, b: xr.Dataset) -> None:
    """Every variable and coordinate equal bit for bit (NaN where NaN), the
    same spec and hash, the same located points."""
    for name in set(a.variables) | set(b.variables):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["spec"] == b.attrs["spec"] and a.attrs["spec_hash"] == b.attrs["spec_hash"]
    assert a.attrs["summary"]["bifurcations"] == b.attrs["summary"]["bifurcations"]


def test_shuffled_independent_sweep_gives_the_sorted_sweeps_results():
    runs = [bt.run_study(bt.load_study(study_dict(sweep={"omega": o}, integration=CHEAP)))
            for o in (OMEGA, SHUFFLED)]
    _same_results(*runs)
    assert runs[0].attrs["summary"]["bifurcations"]            # the comparison covers located points
    np.testing.assert_array_equal(runs[1].omega.values, OMEGA)


def test_shuffled_continuation_down_sweep_gives_the_sorted_sweeps_results():
    integration = dict(CHEAP, mode="continuation", direction="down")
    runs = [bt.run_study(bt.load_study(study_dict(sweep={"omega": o}, integration=integration)))
            for o in (OMEGA, SHUFFLED)]
    _same_results(*runs)
    assert runs[0].attrs["summary"]["bifurcations"]            # the comparison covers located points
