"""Basins of attraction (bevel-taichi basins, bt.basins) and the command
line of multi-start runs: a basin plane of the model whose attractors are
the multi-start result's at the same point, what basins.zarr holds and who
owns it, exit 2 with the file, line and key on bad input, and a run with
starts > 1 (summary keys, store dims)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from conftest import cli

import bevel_taichi as bt
from bevel_taichi import model, outdir

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

BASE = """\
name: bistable
model: {xi_p: 0.08, b: 1.0, b_j: 1.0, f_g: 0.0271528, mu1: 0.898346, mu2: 0.339825, k1x: 0.128333, k2x: 0.0695384}
sweep: {omega: [1.75]}
integration: {steps_per_period: 128, transient_periods: 400, record_periods: 64}
analysis: {floquet: false}
"""
BASINS = "basins: {at: {omega: 1.75}, plane: [th, vth], resolution: [10, 8]}\n"


def write(tmp_path, text, name="study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture(scope="module")
def plane(tmp_path_factory):
    out = tmp_path_factory.mktemp("basins")
    ds = bt.basins(bt.load_study(write(out, BASE + BASINS)), out / "out")
    return ds, out / "out"


def test_the_plane_holds_the_attractors_of_the_multi_start_run(plane, tmp_path):
    ds, _ = plane
    assert ds.attractor.dims == ("vth", "th") and ds.attractor.shape == (8, 10)
    found = json.loads(ds.attrs["attractors"])
    spec = bt.load_study(write(tmp_path, BASE.replace("floquet: false", "floquet: false, starts: 8")))
    multi = bt.run_study(spec).attrs["summary"]["attractors"][0]["attractors"]
    assert [a["motion"] for a in found] == [a["motion"] for a in multi] == ["P1", "P2"]
    for cell, start in zip(found, multi):
        assert cell["x_n_min"] == pytest.approx(start["x_n_min"], abs=2e-3)
        assert cell["x_n_max"] == pytest.approx(start["x_n_max"], abs=2e-3)
    assert sum(a["fraction"] for a in found) == pytest.approx(1.0 - ds.attrs["failed_fraction"])
    # cells are labelled consistently with their motion class
    for k, att in enumerate(found):
        assert set(np.unique(ds.motion.values[ds.attractor.values == k])) == {att["motion"]}


def test_the_plane_spans_the_start_box_around_the_static_state(plane):
    ds, _ = plane
    study = bt.load_study({"name": "s", "sweep": {"omega": [1.75]},
                           "model": {"f_g": 0.0271528, "mu1": 0.898346, "mu2": 0.339825,
                                     "k1x": 0.128333, "k2x": 0.0695384}})
    th0 = model.static_equilibrium({**study.base_parameters, "omega": 1.75})[6]
    assert ds.th.values[0] == pytest.approx(th0 - 3.0) and ds.th.values[-1] == pytest.approx(th0 + 3.0)
    assert ds.vth.values[0] == pytest.approx(-1.0) and ds.vth.values[-1] == pytest.approx(1.0)


def test_basins_zarr_is_written_and_claimed(plane):
    ds, out = plane
    back = xr.open_zarr(out / "basins.zarr").load()
    assert np.array_equal(back.attractor.values, ds.attractor.values)
    assert "basins.zarr" in outdir.owned(out, by="basins")


def test_the_command_prints_the_attractors_and_refuses_a_foreign_directory(capsys, tmp_path):
    spec = write(tmp_path, BASE + BASINS.replace("[10, 8]", "[3, 2]"))
    rc, out, err = cli(capsys, "basins", spec, "-o", tmp_path / "out", "--quiet")
    assert rc == 0, err
    assert "attractor 0:" in out and "basins.zarr" in out and err == ""
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("mine")
    rc, out, err = cli(capsys, "basins", spec, "-o", theirs, "--quiet")
    assert rc == 2 and "notes.txt" in err and "Traceback" not in err
    assert (theirs / "notes.txt").read_text() == "mine" and not (theirs / "basins.zarr").exists()


@pytest.mark.parametrize("block, where, message", [
    ("basins: {at: {omega: 1.75}, plane: [th, qq]}\n", ":6:", "basins.plane.1: unknown state variable 'qq'"),
    ("basins: {at: {omega: 1.75}, resolution: [0, 10]}\n", ":6:", "basins.resolution.0: must be >= 1 (got 0)"),
    ("basins: {at: {omega: 1.75}, plane: [vth, vth]}\n", ":6:", "basins.plane.1: names 'vth' twice"),
    ("basins: {at: {omega: 1.75}, range: {x1: [0, 1]}}\n", ":6:", "basins.range.x1: 'x1' is not a plane"),
    ("basins: {plane: [th, vth]}\n", ":6:", "basins.at: missing required key 'at'"),
    ("", "", "basins: the study has no basins: block"),
])
def test_bad_basins_input_exits_2_naming_file_line_and_key(capsys, tmp_path, block, where, message):
    spec = write(tmp_path, BASE + block)
    rc, out, err = cli(capsys, "basins", spec, "-o", tmp_path / "out")
    assert rc == 2
    assert err.startswith(f"{spec}{where}") and message in err, err
    assert "Traceback" not in err and not (tmp_path / "out").exists()


def test_starts_need_an_independent_run(capsys, tmp_path):
    spec = write(tmp_path, BASE.replace("record_periods: 64}", "record_periods: 64, mode: continuation}")
                 .replace("floquet: false", "floquet: false, starts: 4"))
    rc, out, err = cli(capsys, "validate", spec)
    assert rc == 2 and "analysis.starts: several starts need integration.mode: independent" in err


def test_a_run_with_several_starts_writes_the_start_dimension(capsys, tmp_path):
    text = BASE.replace("[1.75]", "[1.7, 1.75]").replace("floquet: false", "floquet: false, starts: 4")
    spec = write(tmp_path, text.replace("transient_periods: 400, record_periods: 64",
                                        "transient_periods: 300, record_periods: 32"))
    rc, out, err = cli(capsys, "run", spec, "-o", tmp_path / "out", "--quiet")
    assert rc == 0, err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["starts"] == 4 and "attractors" in summary and "multistable" in summary
    assert summary["attractor_seconds"] > 0
    ds = xr.open_zarr(tmp_path / "out" / "results.zarr")
    assert ds.sizes["start"] == 4
    assert ds.attractor.dims == ("omega", "start") and ds.n_attractors.dims == ("omega",)
    assert ds.start_poincare_x_n.dims == ("omega", "start", "sample")
    assert ds.start_offset.dims == ("start", "state")
    assert (ds.start_offset.isel(start=0).values == 0).all()
    html = (tmp_path / "out" / "report.html").read_text()
    assert 'id="attractors"' in html and "figures/attractors_strip.png" in html
    assert "figures/basins.png" not in html
    # basins of the same spec in the same directory join the section when the report is rendered again
    with_block = write(tmp_path, text.replace("transient_periods: 400, record_periods: 64",
                                              "transient_periods: 300, record_periods: 32")
                       + BASINS.replace("[10, 8]", "[4, 3]"), "with_basins.yaml")
    assert cli(capsys, "basins", with_block, "-o", tmp_path / "out", "--quiet")[0] == 0
    assert cli(capsys, "report", tmp_path / "out")[0] == 0
    assert "figures/basins.png" in (tmp_path / "out" / "report.html").read_text()
