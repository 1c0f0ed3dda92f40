"""``bevel-taichi continue`` end to end on a tiny study (the seed baseline's
parameters, 64 RK4 steps per period, omega in [0.70, 0.78]: one P1 branch
with its two folds), with and without a sweep in OUT, and its bad inputs."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import cli

import bevel_taichi as bt
from bevel_taichi.cli import main

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

MODEL = {"xi_p": 0.08, "b": 1.0, "b_j": 1.0, "f_g": 0.0271528, "mu1": 0.898346, "mu2": 0.339825,
         "k1x": 0.128333, "k2x": 0.0695384}
SPEC = {
    "name": "tiny_continuation", "model": MODEL,
    "sweep": {"omega": {"start": 0.70, "stop": 0.78, "num": 5}},
    "integration": {"steps_per_period": 64, "transient_periods": 100, "record_periods": 16},
    "analysis": {"floquet": False, "lyapunov": False, "refine": False},
    "continuation": {"transient_periods": 150, "probes": 3, "ds": 0.02, "ds_max": 0.04, "max_period": 2},
}


def write(folder, spec: dict, text: str | None = None):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{spec['name']}.yaml"
    path.write_text(text if text is not None else yaml.safe_dump(spec, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """The command run once into a fresh directory: (exit code, OUT)."""
    folder = tmp_path_factory.mktemp("continue")
    out = folder / "out"
    rc = main(["continue", str(write(folder, SPEC)), "-o", str(out)])
    return rc, out


def test_command_writes_branches_record_and_report(done):
    rc, out = done
    assert rc == 0
    body = json.loads((out / "continuation.json").read_text())
    assert body["parameter"] == "omega" and body["range"] == [0.70, 0.78]
    (branch,) = body["branches"]
    assert set(branch) >= {"id", "period", "n_points", "omega_min", "omega_max", "stable_intervals", "status"}
    assert branch["period"] == 1 and branch["status"] == "range" and branch["n_points"] > 5
    assert branch["omega_min"] == pytest.approx(0.70) and branch["omega_max"] <= 0.78
    folds = sorted(s["omega"] for s in body["special_points"] if s["kind"] == "fold")
    assert len(folds) == 2 and 0.70 < folds[0] < folds[1] < 0.78
    for s in body["special_points"]:
        assert set(s) >= {"kind", "omega", "branch", "period", "multipliers", "smooth"}
        assert len(s["multipliers"]) == 14 and s["branch"] == 0
    # the fold turns the branch: both ends of the stable parts meet a fold
    edges = [v for iv in branch["stable_intervals"] for v in iv]
    assert min(abs(e - folds[1]) for e in edges) < 0.01
    report = (out / "report.html").read_text()
    assert 'id="continuation"' in report and "fold" in report
    assert {"branches.zarr", "continuation.json"} <= set(json.loads((out / ".bevel-taichi.json").read_text())["paths"])


def test_branches_store_is_consistent(done):
    _, out = done
    ds = xr.open_zarr(out / "branches.zarr").load()
    n = ds.sizes["point"]
    assert n == json.loads((out / "continuation.json").read_text())["points"]
    mu = ds["multipliers_real"].values + 1j * ds["multipliers_imag"].values
    np.testing.assert_array_equal(ds["stable"].values, np.abs(mu).max(axis=1) < 1)
    x0 = ds["poincare_x_n"].values[:, 0]
    assert (ds["x_n_min"].values <= x0 + 1e-12).all() and (x0 <= ds["x_n_max"].values + 1e-12).all()
    assert not ds["stable"].values.all() and ds["stable"].values.any()   # the fold's middle part is unstable
    assert list(ds["special_kind"].values).count("fold") == 2


def test_continuation_over_a_sweep_keeps_the_sweep(tmp_path, capsys):
    spec_path = write(tmp_path, SPEC)
    out = tmp_path / "out"
    assert cli(capsys, "run", spec_path, "-o", out, "--quiet")[0] == 0
    before = json.loads((out / "summary.json").read_text())
    rc, stdout, _ = cli(capsys, "continue", spec_path, "-o", out)
    assert rc == 0 and "fold at omega" in stdout
    assert json.loads((out / "summary.json").read_text()) == before
    report = (out / "report.html").read_text()
    assert 'id="continuation"' in report and 'id="bifurcation"' in report
    assert "sweep's Poincaré samples" in report
    assert cli(capsys, "report", out)[0] == 0 and 'id="continuation"' in (out / "report.html").read_text()


def test_no_periodic_orbit_at_the_start_exits_1_and_keeps_what_was_found(tmp_path, capsys):
    spec = {**SPEC, "continuation": {**SPEC["continuation"], "range": [0.86, 0.95]}}
    out = tmp_path / "out"
    rc, _, err = cli(capsys, "continue", write(tmp_path, spec), "-o", out)
    assert rc == 1 and "no periodic orbit at omega = 0.86" in err and "Traceback" not in err
    assert (out / "continuation.json").is_file() and (out / "branches.zarr").is_dir()
    assert json.loads((out / "continuation.json").read_text())["missing_start"] == [{}]


def test_newton_that_does_not_converge_ends_the_branch_with_its_status(tmp_path, capsys):
    """One corrector step per point at a tolerance beyond round-off: the
    branch ends with the corrector's status, which the command prints. (On
    the located map the monodromy omits the crossing times' d tau/dx terms,
    of truncation size, so one Newton step never reaches 1e-15 and the
    branch ends at its first point; nothing could be followed: exit 1.)"""
    spec = {**SPEC, "continuation": {**SPEC["continuation"], "max_iter": 1, "tol": 1e-15, "probes": 1}}
    out = tmp_path / "out"
    rc, stdout, _ = cli(capsys, "continue", write(tmp_path, spec), "-o", out)
    (branch,) = json.loads((out / "continuation.json").read_text())["branches"]
    assert branch["status"] == "max_iter" and "status max_iter" in stdout
    assert rc == 1 and branch["n_points"] == xr.open_zarr(out / "branches.zarr").sizes.get("point", 0)


BAD = """\
name: bad_continuation
sweep: {omega: [0.7, 0.8]}
continuation:
  parameter: omgea
  ds_min: 0.5
  ds_max: 0.1
  range: [0.8, 0.7]
expect:
  points:
    - {source: continuation, kind: jump, omega: 0.7}
"""


def test_bad_continuation_block_is_reported_at_file_and_line(tmp_path, capsys):
    path = write(tmp_path, {"name": "bad_continuation"}, BAD)
    rc, _, err = cli(capsys, "continue", path)
    assert rc == 2 and "Traceback" not in err
    assert f"{path}:4:14: continuation.parameter: unknown parameter 'omgea'; did you mean 'omega'?" in err
    assert f"{path}:5:11: continuation.ds_min: must be <= ds_max" in err
    assert f"{path}:7:10: continuation.range: must be [low, high] with low < high" in err
    assert f"{path}:10:36: expect.points.0.kind: unknown continuation point kind 'jump'" in err


def test_parameter_off_the_sweep_needs_a_range(tmp_path, capsys):
    spec = {**SPEC, "continuation": {"parameter": "xi_p"}}
    rc, _, err = cli(capsys, "validate", write(tmp_path, spec))
    assert rc == 2 and "continuation.parameter: 'xi_p' is not a sweep axis" in err
    rc, _, err = cli(capsys, "continue", write(tmp_path, SPEC), "--parameter", "b_j", "-o", tmp_path / "o")
    assert rc == 2 and "--parameter b_j: not a sweep axis" in err and not (tmp_path / "o").exists()


def test_foreign_files_in_out_are_refused_untouched(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    rc, _, err = cli(capsys, "continue", write(tmp_path, SPEC), "-o", out)
    assert rc == 2 and "notes.txt" in err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"] and (out / "notes.txt").read_text() == "mine"


def test_continuation_block_leaves_the_spec_hash_alone():
    plain = {k: v for k, v in SPEC.items() if k != "continuation"}
    assert bt.load_study(plain).hash == bt.load_study(SPEC).hash


def test_branch_matching_interpolates_and_reaches_past_the_ends():
    """A probe's attractor is on a branch when one of its iterates is near the
    branch interpolated at its value, also one segment past the branch's end
    (a branch stops short of the range's edge), and of the same period only."""
    from bevel_taichi.continuation.arclength import Branch
    from bevel_taichi.continuation.run import interpolated, on_branch

    b = Branch(2, np.zeros(3), 0.1)
    b.states, b.p = [np.array([0.0, 0.0]), np.array([1.0, 2.0]), np.array([2.0, 2.0])], [0.0, 0.1, 0.2]
    np.testing.assert_allclose(interpolated(b, 0.05)[0], [0.5, 1.0])
    np.testing.assert_allclose(interpolated(b, 0.25)[0], [2.5, 2.0])      # past the last point
    assert interpolated(b, 0.45) == []
    other = np.array([[9.0, 9.0], [0.5, 1.0]])                            # the second iterate matches
    assert on_branch([b], other, 0.05, 2, 1e-9) and not on_branch([b], other, 0.05, 1, 1e-9)
    assert not on_branch([b], other[:1], 0.05, 2, 1e-2)


def test_diagram_runs_draw_stable_parts_only_up_to_their_last_stable_point():
    from bevel_taichi.report.branches import _runs

    stable = np.array([True, True, False, False, True])
    assert _runs(stable) == [(0, 2, True), (1, 5, False), (4, 5, True)]


def test_parameter_option_continues_in_another_axis_one_line_per_omega(tmp_path, capsys):
    spec = {**SPEC, "sweep": {"omega": [0.70, 0.74], "xi_p": {"start": 0.08, "stop": 0.10, "num": 3}}}
    spec["model"] = {k: v for k, v in MODEL.items() if k != "xi_p"}
    out = tmp_path / "out"
    rc, stdout, err = cli(capsys, "continue", write(tmp_path, spec), "-o", out, "--parameter", "xi_p")
    assert rc == 0, err
    body = json.loads((out / "continuation.json").read_text())
    assert body["parameter"] == "xi_p" and body["range"] == [0.08, 0.10] and body["line_keys"] == ["omega"]
    assert {b["omega"] for b in body["branches"]} == {0.70, 0.74}
    assert all(0.08 <= b["xi_p_min"] <= b["xi_p_max"] <= 0.10 for b in body["branches"])
    ds = xr.open_zarr(out / "branches.zarr")
    assert "xi_p" in ds and ds["omega"].dims == ("branch",)
    assert 'id="continuation"' in (out / "report.html").read_text()
