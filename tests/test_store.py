"""Tests of bevel_taichi.store: the results Dataset layout, reading it back,
and atomic writes of OUT/results.zarr and OUT/summary.json."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import bevel_taichi
from bevel_taichi import outdir, store
from bevel_taichi.errors import RunError
from bevel_taichi.model import STATE_NAMES
from bevel_taichi.spec import load_study

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

STEPS, TRANSIENT, RECORD = 32, 4, 4
OMEGA = [0.6, 1.0, 1.4]
EPS = [0.5, 1.2]


def make_study(name="tiny_store", sweep=None, record=("x_n", "v_n", "x1"), **integration):
    return load_study({
        "name": name,
        "model": {"xi_p": 0.08, "b": 1.0, "b_j": 1.0},
        "sweep": sweep if sweep is not None else {"omega": OMEGA, "eps": EPS},
        "integration": {"method": "rk4", "steps_per_period": STEPS, "transient_periods": TRANSIENT,
                        "record_periods": RECORD, **integration},
        "record": list(record),
    })


def leftovers(out: Path) -> list[str]:
    return sorted(p for p in os.listdir(out) if p.startswith((".results-", ".old-")))


@pytest.fixture(scope="module")
def grid_run(tmp_path_factory):
    """One omega x eps run written to disk, shared by the layout tests."""
    study = make_study()
    out = tmp_path_factory.mktemp("grid") / "out"
    ds = bevel_taichi.run_study(study, out, report=False)
    return study, out, ds


# --- layout -------------------------------------------------------------------

def test_dims_follow_spec_order(grid_run):
    study, _, ds = grid_run
    assert ds["poincare_x_n"].dims == ("omega", "eps", "sample")
    assert ds["poincare_x_n"].shape == (len(OMEGA), len(EPS), RECORD)
    assert ds["x_n_max"].dims == ("omega", "eps")
    # the other order gives the transposed layout
    swapped = bevel_taichi.run_study(make_study(sweep={"eps": EPS, "omega": OMEGA}))
    assert swapped["poincare_x_n"].dims == ("eps", "omega", "sample")
    xr.testing.assert_allclose(swapped["poincare_x_n"].transpose("omega", "eps", "sample"),
                               ds["poincare_x_n"])


def test_coordinates_are_axis_values(grid_run):
    _, _, ds = grid_run
    np.testing.assert_array_equal(ds["omega"].values, OMEGA)
    np.testing.assert_array_equal(ds["eps"].values, EPS)
    np.testing.assert_array_equal(ds["sample"].values, np.arange(RECORD))
    assert "direction" not in ds.dims


def test_variables(grid_run):
    study, _, ds = grid_run
    for name in study.record:
        assert f"poincare_{name}" in ds.data_vars, name
        assert np.isfinite(ds[f"poincare_{name}"]).all(), name
    assert not any(v.startswith("poincare_") and v[len("poincare_"):] not in study.record
                   for v in ds.data_vars)
    for name in ("x_n_min", "x_n_max", "x_n_rms", "F_min", "F_max", "F_rms", "status", "fail_time"):
        assert name in ds.data_vars, name
        assert ds[name].dims == ("omega", "eps"), name
    assert not ds["diverged"].any()
    assert (ds["x_n_min"] <= ds["x_n_max"]).all()
    assert (ds["F_min"] <= ds["F_max"]).all()
    # min <= rms <= max |x| for any set of samples
    assert (ds["x_n_min"] <= ds["x_n_rms"] + 1e-12).all()
    bound = np.maximum(abs(ds["x_n_min"]), abs(ds["x_n_max"]))
    assert (ds["x_n_rms"] <= bound + 1e-12).all()
    assert (ds["F_rms"] >= 0).all()


def test_diverged_status_and_final_state(grid_run):
    _, _, ds = grid_run
    assert ds["diverged"].dtype == bool
    np.testing.assert_array_equal(ds["diverged"].values, ds["status"].values == 1)
    np.testing.assert_array_equal(ds["failed"].values, ds["status"].values != 0)
    assert ds["final_state"].dims == ("omega", "eps", "state")
    assert list(ds["state"].values) == list(STATE_NAMES)
    assert ds.sizes["state"] == 14
    assert np.isfinite(ds["final_state"]).all()


def test_attrs_carry_the_spec(grid_run):
    study, _, ds = grid_run
    spec = json.loads(ds.attrs["spec"])
    assert spec["name"] == study.name == ds.attrs["study"]
    assert spec["sweep"] == {"omega": OMEGA, "eps": EPS}
    assert ds.attrs["spec_hash"] == study.hash
    assert load_study(spec).hash == study.hash       # the stored spec reproduces the run
    assert ds.attrs["bevel_taichi_version"] == bevel_taichi.__version__
    assert ds.attrs["arch"] == "cpu"
    assert ds.attrs["rk_steps"] == len(OMEGA) * len(EPS) * (TRANSIENT + RECORD) * STEPS
    assert json.loads(ds.attrs["status_codes"])["0"] == "ok"


def test_continuation_both_has_direction_dimension(tmp_path):
    study = make_study(name="cont", sweep={"omega": OMEGA}, mode="continuation", direction="both")
    ds = bevel_taichi.run_study(study, tmp_path, report=False)
    assert ds["poincare_x_n"].dims == ("omega", "direction", "sample")
    assert list(ds["direction"].values) == ["up", "down"]
    assert ds["diverged"].dims == ("omega", "direction")
    back, summary = store.read(tmp_path)
    assert list(back["direction"].values) == ["up", "down"]
    assert summary["trajectories"] == 2 * len(OMEGA)
    assert summary["grid_shape"] == [len(OMEGA), 2]
    assert summary["dims"] == ["omega", "direction"]


def test_continuation_one_direction_has_no_direction_dimension():
    ds = bevel_taichi.run_study(make_study(name="cont_up", sweep={"omega": OMEGA},
                                           mode="continuation", direction="up"))
    assert "direction" not in ds.dims
    assert ds["poincare_x_n"].dims == ("omega", "sample")


# --- reading back -----------------------------------------------------------------

def test_round_trip(grid_run):
    study, out, ds = grid_run
    back, summary = store.read(out)
    assert set(back.data_vars) == set(ds.data_vars)
    for name in ds.data_vars:
        xr.testing.assert_equal(back[name], ds[name])
    xr.testing.assert_equal(back, ds)
    assert back.attrs == ds.attrs
    assert back["diverged"].dtype == bool
    assert summary["spec_hash"] == study.hash
    assert summary["trajectories"] == len(OMEGA) * len(EPS)


# --- atomic writes -----------------------------------------------------------------

def test_results_of_another_spec_in_the_tools_directory_are_replaced(tmp_path, capsys):
    first = make_study(name="first")
    second = make_study(name="second", sweep={"omega": [0.8, 1.2]})
    assert first.hash != second.hash
    bevel_taichi.run_study(first, tmp_path, report=False)
    assert json.loads((tmp_path / store.SUMMARY).read_text())["spec_hash"] == first.hash
    capsys.readouterr()
    ds2 = bevel_taichi.run_study(second, tmp_path, report=False)
    err = capsys.readouterr().err
    assert first.hash[:12] in err and second.hash[:12] in err and len(err.splitlines()) == 1
    back, summary = store.read(tmp_path)
    assert summary["spec_hash"] == second.hash and summary["study"] == "second"
    assert back.attrs["spec_hash"] == second.hash
    assert "eps" not in back.dims                         # nothing of the first layout survives
    xr.testing.assert_equal(back, ds2)
    assert leftovers(tmp_path) == []
    points = ["points"] if summary["points"] else []       # the representative points' files
    assert sorted(os.listdir(tmp_path)) == sorted([outdir.MARKER, store.RESULTS, store.SUMMARY] + points)
    assert json.loads((tmp_path / outdir.MARKER).read_text())["spec_hash"] == second.hash


def test_results_without_a_marker_are_refused(tmp_path):
    bevel_taichi.run_study(make_study(name="first"), tmp_path, report=False)
    (tmp_path / outdir.MARKER).unlink()                    # results the tool cannot prove it wrote
    before = (tmp_path / store.SUMMARY).read_bytes()
    with pytest.raises(bevel_taichi.InputError, match="did not write"):
        bevel_taichi.run_study(make_study(name="second", sweep={"omega": [0.8]}), tmp_path)
    assert (tmp_path / store.SUMMARY).read_bytes() == before
    points = ["points"] if json.loads(before)["points"] else []
    assert sorted(os.listdir(tmp_path)) == sorted([store.RESULTS, store.SUMMARY] + points)


def test_claim_and_owned(tmp_path):
    assert outdir.owned(tmp_path) == set() and not outdir.marked(tmp_path)
    outdir.claim(tmp_path, "a.json", "figures/x.png")
    outdir.claim(tmp_path, "a.json", "b.json")
    assert outdir.owned(tmp_path) == {"a.json", "b.json", "figures/x.png"}
    assert json.loads((tmp_path / outdir.MARKER).read_text())["spec_hash"] is None
    (tmp_path / "a.json").write_text("{}")
    (tmp_path / "mine.txt").write_text("user")
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "x.png").write_bytes(b"png")
    (tmp_path / "figures" / "user.png").write_bytes(b"png")
    (tmp_path / ".results-abc").mkdir()
    assert outdir.foreign(tmp_path) == ["figures/user.png", "mine.txt"]
    assert outdir.sweep(tmp_path) == [".results-abc"]


def test_every_variable_and_coordinate_is_described(grid_run, tmp_path):
    study, out, ds = grid_run
    back, _ = store.read(out)
    cont = bevel_taichi.run_study(make_study(name="cont", sweep={"omega": [0.6, 1.0]}, mode="continuation",
                                             direction="both"), report=False)
    for dataset in (ds, back, cont):
        for name, var in dataset.variables.items():
            assert set(var.attrs) >= {"long_name", "units", "description"}, name
            assert var.attrs["units"] == store.UNITS and var.attrs["description"], name
    assert "direction" in cont.dims
    full = make_study(name="all", record=bevel_taichi.model.RECORDABLE, sweep={"omega": [1.0]})
    assert {f"poincare_{v}" for v in full.record} <= set(store.VARIABLES)
    assert set(bevel_taichi.PARAM_NAMES) <= set(store.VARIABLES)


def test_failed_write_keeps_previous_results(tmp_path, monkeypatch):
    first = make_study(name="first")
    ds1 = bevel_taichi.run_study(first, tmp_path, report=False)
    summary_before = (tmp_path / store.SUMMARY).read_bytes()

    def broken_to_zarr(self, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_zarr", broken_to_zarr)
    with pytest.raises(RunError) as info:
        bevel_taichi.run_study(make_study(name="second", sweep={"omega": [0.8, 1.2]}), tmp_path,
                               report=False)
    assert str(tmp_path) in str(info.value)
    assert "No space left on device" in str(info.value)
    monkeypatch.undo()

    assert (tmp_path / store.SUMMARY).read_bytes() == summary_before
    back, summary = store.read(tmp_path)
    assert summary["spec_hash"] == first.hash
    xr.testing.assert_equal(back, ds1)
    assert leftovers(tmp_path) == []


def test_write_into_missing_nested_directory(tmp_path):
    out = tmp_path / "a" / "b" / "c"
    bevel_taichi.run_study(make_study(sweep={"omega": [1.0]}), out, report=False)
    assert (out / store.RESULTS).is_dir() and (out / store.SUMMARY).is_file()
    assert leftovers(out) == []


def test_failed_rename_keeps_previous_results(tmp_path, monkeypatch):
    first = make_study(name="first")
    ds1 = bevel_taichi.run_study(first, tmp_path, report=False)
    real_replace = os.replace

    def replace(src, dst):
        if ".results-" in str(src) and str(dst) == str(tmp_path / store.RESULTS):
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(RunError):
        bevel_taichi.run_study(make_study(name="second", sweep={"omega": [0.8, 1.2]}), tmp_path,
                               report=False)
    monkeypatch.undo()

    assert (tmp_path / store.RESULTS).is_dir()
    back, summary = store.read(tmp_path)
    assert summary["spec_hash"] == first.hash
    xr.testing.assert_equal(back, ds1)
    assert leftovers(tmp_path) == []


_PROBE = """
import sys
import numpy as np
import xarray as xr
from xarray.namedarray import pycompat
from bevel_taichi.store import without_dask_probe

with without_dask_probe():
    ds = xr.Dataset({"a": (("x",), np.arange(3.0))})
    ds = ds * 2 + ds
    loaded_inside = "dask.array" in sys.modules
    import dask.array as da
    wrapped = type(xr.DataArray(da.zeros(3)).data).__name__
print(loaded_inside, wrapped, "dask" in pycompat._cached_duck_array_modules,
      type(xr.DataArray(da.zeros(3)).data).__name__)
"""


def test_without_dask_probe_builds_datasets_without_dask_array_and_still_knows_dask_arrays():
    """Inside the block xarray wraps and computes numpy arrays without
    importing dask.array, a Dask array made there is still one, and the
    registry entry is gone after (a fresh process: this one may hold
    dask.array already)."""
    pytest.importorskip("dask.array")
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.split() == ["False", "Array", "False", "Array"]
