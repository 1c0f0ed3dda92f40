"""Tests of the ``bevel-taichi`` command line (bevel_taichi.cli and commands).

The CLI is called in-process through :func:`bevel_taichi.cli.main`; studies
are tiny (a few trajectories, a few periods) so the file runs in seconds.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import bevel_taichi
from bevel_taichi import engine, store
from bevel_taichi.cli import main
from bevel_taichi.spec import load_study

REPO = Path(__file__).resolve().parents[1]

STEPS, TRANSIENT, RECORD = 32, 4, 4

TINY = f"""\
name: tiny_cli
model: {{xi_p: 0.08, b: 1.0, b_j: 1.0}}
sweep:
  omega: [0.5, 0.9, 1.3, 1.7]
integration:
  method: rk4
  steps_per_period: {STEPS}
  transient_periods: {TRANSIENT}
  record_periods: {RECORD}
record: [x_n]
"""

#: steps_per_period below its minimum (line 5) and an unknown key (line 6).
INVALID = """\
name: broken
sweep:
  omega: [0.5, 1.0]
integration:
  steps_per_period: 4
  bogus_key: 1
"""

#: One healthy point (xi_p = 0.08) and one blowing up (negative mesh damping).
DIVERGING = f"""\
name: diverging
sweep:
  omega: [1.0]
  xi_p: [0.08, -2.0]
integration: {{method: rk4, steps_per_period: {STEPS}, transient_periods: {TRANSIENT}, record_periods: {RECORD}}}
record: [x_n, v_n]
"""

ISSUE_LINE = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): (?P<path>[\w.\[\]]+): (?P<msg>.+)$")


def write_spec(folder: Path, text: str, name: str = "study.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    rc = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


@pytest.fixture
def tiny(tmp_path) -> Path:
    return write_spec(tmp_path / "specs", TINY)


@pytest.fixture
def forget_taichi_arch():
    """After the test, re-initialise Taichi on the cpu from scratch, as
    tests/conftest.py expects (a refused GPU arch leaves Taichi reset)."""
    yield
    engine.backend._state["arch"] = None
    bevel_taichi.init("cpu")


# --- validate -----------------------------------------------------------------

def test_validate_valid_spec(capsys, tiny):
    rc, out, err = run_cli(capsys, "validate", tiny)
    assert rc == 0, err
    assert "'tiny_cli'" in out
    assert re.search(r"grid\s+4 \(omega\) = 4 trajectories", out), out
    assert load_study(tiny).hash[:16] in out
    assert "Traceback" not in err


def test_validate_counts_both_continuation_directions(capsys, tmp_path):
    spec = write_spec(tmp_path, TINY.replace("record_periods: 4",
                                             "record_periods: 4\n  mode: continuation\n  direction: both"))
    rc, out, err = run_cli(capsys, "validate", spec)
    assert rc == 0, err
    assert "= 8 trajectories" in out


def test_validate_invalid_spec_reports_every_problem(capsys, tmp_path):
    spec = write_spec(tmp_path, INVALID)
    rc, out, err = run_cli(capsys, "validate", spec)
    assert rc == 2
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 2, err
    parsed = [ISSUE_LINE.match(line) for line in lines]
    assert all(parsed), err
    assert {m["file"] for m in parsed} == {str(spec)}
    by_path = {m["path"]: m for m in parsed}
    assert set(by_path) == {"integration.steps_per_period", "integration.bogus_key"}
    assert by_path["integration.steps_per_period"]["line"] == "5"
    assert ">= 8" in by_path["integration.steps_per_period"]["msg"]
    assert by_path["integration.bogus_key"]["line"] == "6"
    assert "unknown key" in by_path["integration.bogus_key"]["msg"]
    assert "valid study" not in out


@pytest.mark.parametrize("command", ["validate", "run"])
def test_missing_spec_file(capsys, tmp_path, command):
    missing = tmp_path / "nope.yaml"
    rc, out, err = run_cli(capsys, command, missing, *(["-o", tmp_path / "out"] if command == "run" else []))
    assert rc == 2
    assert str(missing) in err and "cannot read" in err
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_python_dash_m_validate(tiny):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.run([sys.executable, "-m", "bevel_taichi", "validate", str(tiny)],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "valid study 'tiny_cli'" in proc.stdout


def test_python_dash_m_exits_with_the_command_exit_code(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.run([sys.executable, "-m", "bevel_taichi", "validate", str(tmp_path / "missing.yaml")],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2
    assert "missing.yaml" in proc.stderr and "Traceback" not in proc.stderr


def test_a_command_line_imports_only_the_command_it_runs():
    """The parser of `bevel-taichi run ...` is built from the run command's
    module alone (the other commands' workflows are not imported); the full
    parser, for `bevel-taichi --help`, has every command."""
    code = ("import sys; from bevel_taichi import cli, commands; cli.build_parser('run'); "
            "print(sorted(m for m in sys.modules if m.startswith('bevel_taichi.commands.'))); "
            "print('matplotlib' in sys.modules); cli.build_parser(); "
            "print(all(f'bevel_taichi.commands.{c}' in sys.modules for c in commands.COMMANDS))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:3] == ["['bevel_taichi.commands.run']", "False", "True"]


@pytest.mark.slow
def test_a_run_without_its_report_imports_no_matplotlib(tiny, tmp_path):
    code = ("import sys; from bevel_taichi import cli; "
            f"rc = cli.main(['run', {str(tiny)!r}, '-o', {str(tmp_path / 'out')!r}, '--quiet', '--no-report']); "
            "print(rc, 'matplotlib' in sys.modules, 'PIL' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, PYTHONPATH=str(REPO)))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "0 False False"


@pytest.mark.slow
def test_the_console_exit_keeps_the_results_and_caches_the_kernels(tiny, tmp_path):
    """The console script ends the process without tearing the interpreter
    down: what the run wrote is complete, and the kernels it compiled are in
    Taichi's offline cache (a fresh cache folder), so the next run loads them."""
    cache, out = tmp_path / "kernel_cache", tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(REPO), TI_OFFLINE_CACHE_FILE_PATH=str(cache))
    proc = subprocess.run([sys.executable, "-m", "bevel_taichi", "run", str(tiny), "-o", str(out), "--quiet"],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text())["trajectories"] > 0
    assert (out / "report.html").read_text().rstrip().endswith("</html>")
    assert list(cache.rglob("*.tic")), "no compiled kernel reached the offline cache"


@pytest.mark.skipif(shutil.which("nvidia-smi") is not None, reason="this machine has an NVIDIA GPU")
@pytest.mark.slow
def test_arch_auto_falls_back_to_cpu_in_a_fresh_process(tiny, tmp_path):
    """--arch auto on a machine without a GPU runs on the CPU (a fresh process,
    so Taichi really chooses: the test session's runtime is already on cpu;
    it loads the kernels this session wrote to the cache)."""
    from conftest import write_kernel_cache

    write_kernel_cache()
    env = dict(os.environ, PYTHONPATH=str(REPO))
    out = tmp_path / "auto"
    proc = subprocess.run([sys.executable, "-m", "bevel_taichi", "run", str(tiny), "-o", str(out),
                           "--arch", "auto", "--quiet", "--no-report"],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text())["arch"] == "cpu"


# --- run ----------------------------------------------------------------------

@pytest.mark.slow
def test_run_end_to_end(capsys, tiny, tmp_path):
    out = tmp_path / "out"
    rc, stdout, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 0, err
    assert (out / "results.zarr").is_dir()
    assert (out / "summary.json").is_file()
    s = json.loads((out / "summary.json").read_text())
    for key in ("study", "grid_shape", "trajectories", "rk_steps", "kernel_seconds", "steps_per_s",
                "compile_seconds", "diverged"):
        assert key in s, key
    n = 4
    assert s["study"] == "tiny_cli"
    assert s["grid_shape"] == [n]
    assert s["trajectories"] == n
    assert s["rk_steps"] == n * (TRANSIENT + RECORD) * STEPS
    assert s["kernel_seconds"] >= 0 and s["compile_seconds"] >= 0
    assert s["steps_per_s"] is None or s["steps_per_s"] > 0
    assert s["diverged"] == 0
    assert s["spec_hash"] == load_study(tiny).hash
    assert str(out / "results.zarr") in stdout
    assert "4 trajectories" in stdout
    assert "Traceback" not in err


@pytest.mark.slow
def test_run_default_output_is_runs_name_in_cwd(capsys, tiny, tmp_path, monkeypatch):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    rc, stdout, err = run_cli(capsys, "run", tiny, "--quiet", "--no-report")
    assert rc == 0, err
    assert (cwd / "runs" / "tiny_cli" / "results.zarr").is_dir()
    assert (cwd / "runs" / "tiny_cli" / "summary.json").is_file()
    assert not (tiny.parent / "runs").exists()


@pytest.mark.slow
def test_run_output_key_is_relative_to_the_spec_folder(capsys, tmp_path, monkeypatch):
    spec = write_spec(tmp_path / "specs", TINY + "output: results/here\n")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    rc, stdout, err = run_cli(capsys, "run", spec, "--quiet", "--no-report")
    assert rc == 0, err
    target = tmp_path / "specs" / "results" / "here"
    assert (target / "results.zarr").is_dir()
    assert json.loads((target / "summary.json").read_text())["study"] == "tiny_cli"
    assert not (cwd / "results").exists() and not (cwd / "runs").exists()


@pytest.mark.slow
def test_run_explicit_out_overrides_output_key(capsys, tmp_path):
    spec = write_spec(tmp_path / "specs", TINY + "output: results/here\n")
    out = tmp_path / "explicit"
    rc, _, err = run_cli(capsys, "run", spec, "-o", out, "--quiet", "--no-report")
    assert rc == 0, err
    assert (out / "summary.json").is_file()
    assert not (tmp_path / "specs" / "results").exists()


@pytest.mark.skipif(shutil.which("nvidia-smi") is not None, reason="this machine has an NVIDIA GPU")
def test_run_arch_cuda_without_gpu(capsys, tiny, tmp_path, forget_taichi_arch):
    out = tmp_path / "out"
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--arch", "cuda", "--quiet")
    assert rc == 2
    assert "cuda" in err.lower()
    assert "bevel-taichi run: error:" in err
    assert "Traceback" not in err
    assert not (out / "results.zarr").exists()


@pytest.mark.skipif(shutil.which("nvidia-smi") is not None, reason="this machine has an NVIDIA GPU")
@pytest.mark.slow
def test_cpu_run_after_failed_cuda_request(capsys, tiny, tmp_path, forget_taichi_arch):
    assert run_cli(capsys, "run", tiny, "-o", tmp_path / "a", "--quiet", "--no-report")[0] == 0   # Taichi on cpu
    assert run_cli(capsys, "run", tiny, "-o", tmp_path / "b", "--arch", "cuda", "--quiet")[0] == 2
    bevel_taichi.run_study(load_study(tiny), tmp_path / "c")
    assert (tmp_path / "c" / "summary.json").is_file()


def test_run_output_parent_is_a_file(capsys, tiny, tmp_path):
    blocker = tmp_path / "some_file"
    blocker.write_text("not a directory\n")
    out = blocker / "out"
    rc, _, err = run_cli(capsys, "run", tiny, "-o", out, "--quiet")
    assert rc == 1
    assert str(out) in err
    assert "Traceback" not in err
    assert blocker.read_text() == "not a directory\n"


def test_run_output_directory_read_only(capsys, tiny, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as root: a 0o500 directory is still writable")
        rc, _, err = run_cli(capsys, "run", tiny, "-o", locked, "--quiet")
        assert rc == 1
        assert str(locked) in err
        assert "Traceback" not in err
        assert os.listdir(locked) == []
    finally:
        locked.chmod(0o700)


@pytest.mark.slow
def test_run_with_diverging_trajectory(capsys, tmp_path):
    spec = write_spec(tmp_path, DIVERGING)
    out = tmp_path / "out"
    rc, stdout, err = run_cli(capsys, "run", spec, "-o", out, "--quiet")
    assert rc == 0, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    ds, _ = store.read(out)
    assert ds["diverged"].dims == ("omega", "xi_p")
    expected = np.broadcast_to(ds["xi_p"].values < 0, ds["diverged"].shape)
    assert summary["diverged"] == int(expected.sum()) >= 1
    assert ds["diverged"].dtype == bool
    np.testing.assert_array_equal(ds["diverged"].values, expected)
    for var in ("poincare_x_n", "poincare_v_n"):
        bad = ds[var].sel(xi_p=-2.0).values
        good = ds[var].sel(xi_p=0.08).values
        assert np.isnan(bad).all(), var
        assert np.isfinite(good).all(), var
    assert summary["failed"] == summary["diverged"]                 # negative damping: status 1 only
    assert f"{summary['failed']} failed" in stdout


# --- top-level options ----------------------------------------------------------

def test_version(capsys):
    rc, out, err = run_cli(capsys, "--version")
    assert rc == 0
    assert bevel_taichi.__version__ in out


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"], ["validate", "--help"]])
def test_help(capsys, argv):
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 0
    assert "usage: bevel-taichi" in out
    if argv == ["--help"]:
        assert "validate" in out and "run" in out
    elif argv[0] == "run":
        assert "--arch" in out and "--quiet" in out


def test_usage_error_returns_2(capsys):
    rc, out, err = run_cli(capsys, "frobnicate")
    assert rc == 2
    assert "usage:" in err
    rc, out, err = run_cli(capsys, "run", "x.yaml", "--arch", "tpu")
    assert rc == 2
    assert "--arch" in err


# --- validate: estimate and size guard ------------------------------------------

def _time_range(out: str) -> tuple[float, float]:
    m = re.search(r"time\s+~([\d.]+)-([\d.]+) s here", out)
    assert m, out
    return float(m[1]), float(m[2])


def test_validate_prints_a_time_range_with_its_stages(capsys, tiny):
    from bevel_taichi.estimate import estimate

    rc, out, err = run_cli(capsys, "validate", tiny)
    assert rc == 0, err
    low, high = _time_range(out)
    assert 0 < low <= high
    assert "compiling" in out and "report" in out and f"{STEPS} steps/period" in out
    est = estimate(load_study(tiny), 2)
    assert 0 < est["seconds_low"] <= est["seconds_high"]
    assert 0 < est["cached_low"] <= est["cached_high"] and est["cached_high"] < est["seconds_high"]
    assert re.search(r"~[\d.]+-[\d.]+ s once Taichi has cached the kernels", out), out
    for low, high in est["stages"].values():
        assert 0 <= low <= high


def test_validate_estimate_counts_what_the_study_compiles(tmp_path):
    """The tangent variant compiles only with the Lyapunov exponent, rk45's
    kernels are the slower ones to compile, and refinement or Floquet
    multipliers add analysis time."""
    from bevel_taichi.estimate import estimate

    def stages(extra):
        return estimate(load_study(write_spec(tmp_path, TINY + extra)), 2)["stages"]

    plain = stages("analysis: {lyapunov: false, refine: false, floquet: false}\n")
    tangent = stages("analysis: {lyapunov: true, refine: false, floquet: false}\n")
    refined = stages("analysis: {lyapunov: true, refine: true, floquet: false}\n")
    rk45_spec = write_spec(tmp_path, TINY.replace("method: rk4", "method: rk45")
                           + "analysis: {lyapunov: false, refine: false, floquet: false}\n")
    rk45 = estimate(load_study(rk45_spec), 2)["stages"]
    assert plain["compile"][1] < tangent["compile"][0]
    assert plain["compile"][1] < rk45["compile"][0]
    assert tangent["kernel"][1] > plain["kernel"][1] and rk45["kernel"][1] > plain["kernel"][1]
    assert refined["analysis"][1] > tangent["analysis"][1]


def test_validate_rk45_prints_its_tolerances_not_a_step_count(capsys, tmp_path):
    spec = write_spec(tmp_path, TINY.replace("method: rk4", "method: rk45\n  rtol: 1.0e-8\n  atol: 1.0e-11"))
    rc, out, err = run_cli(capsys, "validate", spec)
    assert rc == 0, err
    assert "adaptive, rtol 1e-08, atol 1e-11" in out and "steps/period" not in out


def test_validate_refuses_a_grid_run_would_refuse(capsys, tmp_path):
    spec = write_spec(tmp_path, """\
        name: huge
        sweep:
          omega: {start: 0.1, stop: 2.5, num: 100000}
          xi_p: {start: 0.01, stop: 1.0, num: 10000}
        """)
    rc, out, err = run_cli(capsys, "validate", spec)
    assert rc == 2
    assert "valid study" not in out and "Traceback" not in err
    assert str(spec) in err and "too large" in err and "1e+09 trajectories" in err


# --- help texts -------------------------------------------------------------------

def _commands():
    from bevel_taichi.commands import COMMANDS

    return COMMANDS


@pytest.mark.parametrize("command", [None, *_commands()])
def test_help_reads_as_user_documentation(capsys, command):
    """Every --help: no reStructuredText markup, every option listed with a sentence."""
    import argparse

    from bevel_taichi.cli import build_parser

    parser = build_parser()
    if command is not None:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices[command]
    rc, out, err = run_cli(capsys, *([command] if command else []), "--help")
    assert rc == 0 and "usage: bevel-taichi" in out
    assert "``" not in out and ":mod:" not in out and ":func:" not in out and ":class:" not in out
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            assert all(name in out for name in action.choices)
            continue
        assert action.help and action.help != argparse.SUPPRESS, action.dest
        for option in action.option_strings or [action.dest]:
            assert option in out, (command, option)


@pytest.mark.slow
def test_run_shows_the_analysis_progress_unless_quiet(capsys, tiny, tmp_path):
    """The analysis's batches (extension, refinement, Floquet) report on a bar
    of their own after the sweep's; --quiet silences both."""
    rc, _, err = run_cli(capsys, "run", tiny, "-o", tmp_path / "loud", "--no-report")
    assert rc == 0, err
    assert "tiny_cli" in err and "analysis" in err
    rc, _, err = run_cli(capsys, "run", tiny, "-o", tmp_path / "quiet", "--quiet", "--no-report")
    assert rc == 0, err
    assert "analysis" not in err and "tiny_cli" not in err
