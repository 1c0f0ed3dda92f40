"""``bevel-taichi export``: the results as flat CSV / Parquet tables, read back with pandas."""

from __future__ import annotations

import importlib.util
import json
import textwrap

import numpy as np
import pandas as pd
import pytest
import yaml

from bevel_taichi import export as export_module
from bevel_taichi.workflows import exports
from bevel_taichi import store
from bevel_taichi.cli import main
from bevel_taichi.model import PhysicalData, units

STUDY = """\
name: exported
physical: {r1: 0.03}
model: {xi_p: 0.08, b: 1.0, b_j: 1.0}
sweep:
  omega: {start: 0.4, stop: 1.4, num: 6}
  xi_p: [0.08, 0.2]
integration: {steps_per_period: 32, transient_periods: 20, record_periods: 8}
analysis: {floquet: false, refine: false}
report: {auto_points: false}
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("export")
    spec = folder / "exported.yaml"
    spec.write_text(textwrap.dedent(STUDY))
    out = folder / "run"
    assert main(["run", str(spec), "-o", str(out), "--quiet", "--no-report"]) == 0
    ds, summary = store.read(out)      # one located point, so the second table has a row
    summary["bifurcations"] = [{"kind": "fold", "omega": 0.9, "omega_lo": 0.88, "omega_hi": 0.92,
                                "from": "P1", "to": "P1", "xi_p": 0.08, "evidence": {"reading": "a, b"}}]
    store.write(out, ds, summary)
    return out


def test_csv_has_a_row_per_point_with_the_physical_columns(run, tmp_path, capsys):
    target = tmp_path / "sweep.csv"
    assert main(["export", str(run), "-o", str(target)]) == 0
    assert str(target) in capsys.readouterr().out
    df = pd.read_csv(target)
    ds, _ = store.read(run)
    assert len(df) == ds["failed"].size == 12
    for column in ("omega", "xi_p", "motion", "impact", "lle", "lle_se", "x_n_rms", "x_n_max", "F_max",
                   "pinion_rpm", "mesh_hz", "x_n_pp_um", "F_max_N", "load_factor"):
        assert column in df, column
    u = units(PhysicalData(r1=0.03))
    row = df[(df["omega"] == ds["omega"].values[2]) & (df["xi_p"] == 0.2)].iloc[0]
    point = ds.sel(omega=ds["omega"].values[2], xi_p=0.2)
    assert row["x_n_max"] == pytest.approx(float(point["x_n_max"]))
    assert row["pinion_rpm"] == pytest.approx(float(u.rpm(row["omega"])))
    assert row["x_n_pp_um"] == pytest.approx(float(point["x_n_max"] - point["x_n_min"]) * 100.0)
    assert json.loads(ds.attrs["spec"])["physical"]["r1"] == 0.03
    located = pd.read_csv(tmp_path / "sweep.bifurcations.csv")
    assert located["kind"].tolist() == ["fold"] and located["pinion_rpm"][0] == pytest.approx(float(u.rpm(0.9)))
    assert json.loads(located["evidence"][0]) == {"reading": "a, b"}


def test_the_load_factor_is_over_the_static_load_of_the_physical_block(run, tmp_path):
    import bevel_taichi as bt

    target = tmp_path / "lf.csv"
    assert main(["export", str(run), "-o", str(target)]) == 0
    df = pd.read_csv(target)
    f_g = bt.load_study(yaml.safe_load(STUDY)).base_parameters["f_g"]
    assert f_g == pytest.approx(300.0 / (0.03 * np.cos(np.radians(20.0)) * 2e9 * 1e-4))   # T_g / (r_b1 K_m b_c)
    assert np.allclose(df["load_factor"], df["F_max"] / f_g)


def test_a_file_the_user_has_is_not_replaced(run, tmp_path, capsys):
    target = tmp_path / "mine.csv"
    target.write_text("my notes\n")
    assert main(["export", str(run), "-o", str(target)]) == 2
    assert "refusing to replace" in capsys.readouterr().err
    assert target.read_text() == "my notes\n"
    assert not (tmp_path / "mine.bifurcations.csv").exists()
    assert main(["export", str(run), "-o", str(target), "--force"]) == 0
    assert target.read_text().startswith("omega,")


@pytest.mark.skipif(importlib.util.find_spec("pyarrow") is None, reason="pyarrow (the export extra) not installed")
def test_parquet_reads_back_the_same_table(run, tmp_path):
    assert main(["export", str(run), "--format", "parquet", "-o", str(tmp_path / "s.parquet")]) == 0
    assert main(["export", str(run), "-o", str(tmp_path / "s.csv")]) == 0
    pq, csv = pd.read_parquet(tmp_path / "s.parquet"), pd.read_csv(tmp_path / "s.csv")
    assert list(pq.columns) == list(csv.columns)
    assert np.allclose(pq["pinion_rpm"], csv["pinion_rpm"])
    assert pd.read_parquet(tmp_path / "s.bifurcations.parquet")["kind"].tolist() == ["fold"]


def test_parquet_without_pyarrow_says_what_to_install(run, tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(exports.importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyarrow" else real(name, *a))
    assert main(["export", str(run), "--format", "parquet", "-o", str(tmp_path / "s.parquet")]) == 2
    err = capsys.readouterr().err
    assert "bevel-taichi[export]" in err and "Traceback" not in err
    assert not (tmp_path / "s.parquet").exists()


def test_a_folder_without_results_exits_2(tmp_path, capsys):
    assert main(["export", str(tmp_path)]) == 2
    assert "not a results directory" in capsys.readouterr().err


def test_a_multi_start_run_has_a_row_per_point_and_start():
    import bevel_taichi as bt
    import xarray as xr

    study = bt.load_study(yaml.safe_load(STUDY))
    omega, xi_p, start = np.array([0.5, 0.9]), np.array([0.08, 0.2]), np.arange(3)
    grid = ("omega", "xi_p")
    ds = xr.Dataset({"failed": (grid, np.zeros((2, 2), bool)), "motion": (grid, np.full((2, 2), "P1")),
                     "x_n_min": (grid, np.full((2, 2), 0.5)), "x_n_max": (grid, np.full((2, 2), 1.5)),
                     "F_max": (grid, np.full((2, 2), 0.1)),
                     "start_motion": (grid + ("start",), np.array(["P1", "P2", "P1"] * 4).reshape(2, 2, 3)),
                     "attractor": (grid + ("start",), np.tile([0, 1, 0], (2, 2, 1))),
                     "start_poincare_x_n": (grid + ("start", "sample"), np.zeros((2, 2, 3, 4)))},
                    coords={"omega": omega, "xi_p": xi_p, "start": start})
    df = export_module.points_table(ds, study)
    assert len(df) == 12 and {"start", "start_motion", "attractor"} <= set(df.columns)
    assert "start_poincare_x_n" not in df
    assert df[df["start"] == 1]["start_motion"].tolist() == ["P2"] * 4
    assert (df["x_n_pp"] == 1.0).all()
