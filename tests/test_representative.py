"""Representative points (bevel_taichi.representative): the automatic choice
on synthetic classes, report.points and report.auto_points, the batched
Lyapunov spectra against the one-point spectrum, and a run that stores them
as summary points with their npz files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import cli, study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model, outdir, representative as rp, store
from bevel_taichi.errors import InputError
from bevel_taichi.grid import Grid


def _grid(n: int, **axes) -> Grid:
    study = bt.load_study(study_dict(sweep={"omega": list(np.linspace(0.5, 1.5, n)), **axes}))
    return Grid.from_study(study)


def test_regimes_split_p1_by_impact_and_ignore_unresolved():
    assert rp.regime_of("P1", "no_impact") == "P1, impact-free"
    assert rp.regime_of("P1", "double_sided") == "P1, impacting"
    assert [rp.regime_of(m, "single_sided") for m in ("P2", "P12", "QP", "CH")] == ["P2", "P12", "QP", "CH"]
    assert [rp.regime_of(m, "single_sided") for m in ("UN", "DIV", "FAIL")] == ["", "", ""]


def test_middle_of_the_longest_run_first_on_a_tie():
    labels = np.array(["P2", "P2", "QP", "P2", "P2", "P2", "QP", "QP", "QP"], dtype=object)
    runs = rp.longest_runs(labels, [np.arange(9)])
    assert runs["P2"] == (3, 4)          # rows 3-5, middle 4 (not the first run 0-1)
    assert runs["QP"] == (3, 7)
    tie = rp.longest_runs(np.array(["CH", "CH", "P1, impacting", "CH", "CH"], dtype=object), [np.arange(5)])
    assert tie["CH"] == (2, 0)           # two runs of 2: the first, its middle rounded down


def test_auto_choice_one_per_regime_at_most_six_in_order():
    grid = _grid(16)
    motion = np.array(["P1"] * 3 + ["P2"] * 2 + ["P4", "P8", "P3", "P5", "QP", "CH", "UN"] + ["P1"] * 4)
    impact = np.array(["no_impact"] * 3 + ["single_sided"] * 13)
    chosen = rp.choose_auto(grid, motion, impact)
    regimes = [c["regime"] for c in chosen]
    # the P1 classes, QP and CH first, then the period-doubled P2, P4; P8, P3 and P5 left out
    assert regimes == ["P1, impact-free", "P1, impacting", "P2", "P4", "QP", "CH"]
    assert [c["index"] for c in chosen] == [1, 13, 3, 5, 9, 10]
    assert rp.choose_auto(grid, motion, impact) == chosen   # deterministic


def test_runs_follow_omega_lines_of_a_two_axis_grid():
    grid = _grid(5, xi_p=[0.08, 1.0])                          # grid order: omega outer, xi_p inner
    motion = np.array(["P2", "P1", "P2", "P1", "P2", "P1", "P2", "P1", "P1", "P1"])
    impact = np.array(["single_sided"] * 10)
    chosen = {c["regime"]: c for c in rp.choose_auto(grid, motion, impact)}
    assert chosen["P2"]["run"] == 4 and chosen["P1, impacting"]["run"] == 5
    assert chosen["P2"]["index"] == 2                          # line xi_p = 0.08: rows 0, 2, 4, 6
    assert chosen["P1, impacting"]["index"] == 5               # line xi_p = 1.0: rows 1, 3, 5, 7, 9


def test_report_points_add_nearest_grid_points_or_replace_the_choice():
    spec = study_dict(sweep={"omega": [0.5, 1.0, 1.5]}, report={"points": [{"omega": 1.4}]})
    motion, impact = np.array(["P1", "P2", "CH"]), np.array(["no_impact", "single_sided", "single_sided"])
    study = bt.load_study(spec)
    grid = Grid.from_study(study)
    picked = rp.choose(study, grid, motion, impact)
    assert [c["index"] for c in picked] == [0, 1, 2]          # omega 1.4 is the CH point already chosen
    spec["report"]["auto_points"] = False
    only = rp.choose(bt.load_study(spec), grid, motion, impact)
    assert [(c["index"], c["regime"], c["chosen"]) for c in only] == [(2, "CH", "report.points")]


@pytest.mark.parametrize("command", ["validate", "run"])
def test_report_points_must_name_sweep_axes(capsys, tmp_path, command):
    spec = tmp_path / "study.yaml"
    spec.write_text("name: pts\nsweep:\n  omega: [0.5, 1.0]\nreport:\n  points:\n"
                    "    - {omega: 1.0}\n    - {omega: 1.0, xi_p: 0.1}\n")
    args = (spec, "-o", tmp_path / "out") if command == "run" else (spec,)
    rc, out, err = cli(capsys, command, *args)
    assert rc == 2 and "Traceback" not in err
    assert err.startswith(f"{spec}:7:") and "report.points.1.xi_p: 'xi_p' is not a sweep axis (axes: omega)" in err, err
    assert not (tmp_path / "out").exists()


def test_default_report_block_keeps_the_spec_hash():
    plain = bt.load_study(study_dict())
    assert bt.load_study(study_dict(report={"auto_points": True, "points": []})).hash == plain.hash
    assert bt.load_study(study_dict(report={"auto_points": False})).hash != plain.hash


def test_batched_spectra_equal_the_one_point_spectrum():
    study = bt.load_study(study_dict(integration={"steps_per_period": 64, "transient_periods": 30}))
    rows = np.array([[{**study.base_parameters, "omega": w}[k] for k in model.PARAM_NAMES] for w in (0.5, 0.95)])
    states = engine.integrate_rows(study, rows)["final_state"]
    batch = rp.lyapunov_spectra(study, rows, states, 12, align=4)
    for i in range(2):
        np.testing.assert_array_equal(batch[i], engine.lyapunov_spectrum(study, rows[i], states[i], 12, align=4))


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    out = tmp_path_factory.mktemp("representative")
    spec = study_dict(sweep={"omega": list(np.linspace(0.5, 1.3, 9))},
                      integration={"steps_per_period": 64, "transient_periods": 60, "record_periods": 16},
                      analysis={"spectrum_periods": 10, "refine": False})
    bt.run_study(bt.load_study(spec), out, report=False)
    return out


def test_run_stores_each_point_as_summary_points_read(stored):
    ds, summary = store.read(stored)
    points = summary["points"]
    assert points and len({p["regime"] for p in points}) == len(points)
    assert summary["points_seconds"] > 0
    owned = outdir.owned(stored, by="points")
    for p in points:
        i = int(np.argmin(np.abs(ds.omega.values - p["omega"])))
        assert ds.omega.values[i] == p["omega"]                 # a grid point
        assert p["motion"] == str(ds.motion.values[i]) and p["lle"] == pytest.approx(float(ds.lle[i]))
        assert p["impacts_front"] == pytest.approx(float(ds.impacts_front[i]))
        assert len(p["exponents"]) == 14 and p["exponents"] == sorted(p["exponents"], reverse=True)
        assert (p["floquet"] is None) == (int(ds.period.values[i]) == 0)
        assert p["data"] in owned
        with np.load(stored / p["data"]) as z:
            section = z["poincare_x_n"].size
            assert section == (rp.SECTION_PERIODIC if p["floquet"] else rp.SECTION_CHAOTIC)
            assert z["x_n"].size == rp.HISTORY_PERIODS * rp.DENSE_SAMPLES
            T = 2 * np.pi / p["omega"]
            start = (60 + int(ds.extra_periods.values[i]) + 16) * T
            assert z["t"][0] == pytest.approx(start) and z["poincare_t"][1] - z["poincare_t"][0] == pytest.approx(T)
            # the window continues the trajectory: its first section sample is the final state's x_n
            fs = ds.final_state.values[i]
            p_ = dict(model.DEFAULTS, omega=p["omega"])
            x0 = (p_["a1"] * (fs[0] - fs[3]) + p_["a2"] * (fs[1] - fs[4]) - p_["a3"] * (fs[2] - fs[5]) + fs[6]
                  - p_["e_m"] * np.cos(p_["psi1"]))
            assert z["poincare_x_n"][0] == pytest.approx(x0, abs=1e-12)
    json.dumps(summary, allow_nan=False)


def test_spectrum_map_is_stored_with_the_results(stored):
    ds, summary = store.read(stored)
    spec = ds["spectrum_x_n"]
    assert spec.dims == ("omega", "order") and spec.sizes["order"] == 257
    assert ds.order.values[16] == 1.0 and spec.attrs["description"]
    assert summary["spectrum_map"]["periods"] == 16 and summary["spectrum_map"]["samples_per_period"] == 32
    assert (spec.isel(order=16) > 0).all()                      # the mesh frequency is in every spectrum


def test_bad_report_point_is_refused_when_the_study_is_read():
    spec = study_dict(report={"points": [{"b": 0.5}]})
    with pytest.raises(InputError, match=r"report\.points\.0\.b: 'b' is not a sweep axis"):
        bt.load_study(spec)


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_of_the_windows_is_shown_unless_quiet(tmp_path, capfd, quiet):
    spec = study_dict(analysis={"spectrum_periods": 4, "refine": False})
    bt.run_study(bt.load_study(spec), tmp_path, quiet=quiet, report=False)
    err = capfd.readouterr().err
    for label in ("spectrum map", "representative points"):
        assert (label in err) != quiet


def test_points_without_the_largest_exponent(tmp_path):
    """analysis.lyapunov: false: no lle to copy; the spectra are computed anyway."""
    spec = study_dict(sweep={"omega": [0.66, 2.0]}, integration={"transient_periods": 40, "record_periods": 8},
                      analysis={"lyapunov": False, "spectrum_periods": 4, "refine": False})
    bt.run_study(bt.load_study(spec), tmp_path, report=False)
    _, summary = store.read(tmp_path)
    assert [p["regime"] for p in summary["points"]] == ["P1, impact-free"]    # omega 0.66 (2.0: unresolved)
    for p in summary["points"]:
        assert "lle" not in p and len(p["exponents"]) == 14
    assert (tmp_path / "points").is_dir()
