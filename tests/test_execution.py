"""Chunked, resumable runs and the Dask executor: results are bitwise
identical whatever the chunking, the resume history or the executor; an
interrupted run resumes where it stopped; partial results of another spec
are discarded, never mixed in; absurd grids are refused before allocation."""

from __future__ import annotations

import json
import os
import signal

import pytest
import xarray as xr
from conftest import study_dict, write_kernel_cache

import bevel_taichi as bt
from bevel_taichi import executors, store
from bevel_taichi.grid import Grid
from bevel_taichi.cli import main

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

SPEC = study_dict(sweep={"omega": {"start": 0.3, "stop": 1.5, "num": 9}, "xi_p": [0.08, 0.3]},
                  integration={"steps_per_period": 32, "transient_periods": 20, "record_periods": 8},
                  analysis={"refine": False})
CONT = study_dict(SPEC, integration={"mode": "continuation", "direction": "both"})


def _data(ds: xr.Dataset) -> xr.Dataset:
    return ds.drop_attrs()


@pytest.mark.parametrize("spec", [SPEC, CONT], ids=["independent", "continuation"])
def test_results_do_not_depend_on_chunking(tmp_path, spec):
    study = bt.load_study(spec)
    whole = bt.run_study(study, tmp_path / "whole", report=False)
    for size in (1, 5):
        ds = bt.run_study(study, tmp_path / f"c{size}", chunk_trajectories=size, report=False)
        xr.testing.assert_identical(_data(ds), _data(whole))
        summary = json.loads((tmp_path / f"c{size}" / store.SUMMARY).read_text())
        assert summary["chunks"] > 1


def test_interrupted_run_resumes_and_redoes_only_missing_chunks(tmp_path, monkeypatch):
    study = bt.load_study(SPEC)
    reference = bt.run_study(study, tmp_path / "ref", report=False)
    out = tmp_path / "out"
    real_write = store.ChunkStore.write_chunk
    calls = []

    def interrupt_after_two(self, cid, arrays, meta):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(cid)
        real_write(self, cid, arrays, meta)

    monkeypatch.setattr(store.ChunkStore, "write_chunk", interrupt_after_two)
    with pytest.raises(KeyboardInterrupt) as info:
        bt.run_study(study, out, chunk_trajectories=3, report=False)
    assert isinstance(info.value, bt.RunInterrupted)
    assert f"2 of 6 chunks kept in {out / store.WORK}" in info.value.message
    monkeypatch.undo()
    manifest = json.loads((out / store.WORK / store.MANIFEST).read_text())
    assert sorted(manifest["done"]) == ["0", "1"] and len(manifest["chunks"]) == 6
    assert not (out / store.RESULTS).exists()

    ran = []
    real_run = executors.run_chunk
    monkeypatch.setattr(executors, "run_chunk", lambda p, progress=None: ran.append(p["id"]) or real_run(p, progress))
    ds = bt.run_study(study, out, chunk_trajectories=3, report=False)
    assert sorted(ran) == [2, 3, 4, 5]
    xr.testing.assert_identical(_data(ds), _data(reference))
    assert not (out / store.WORK).exists()
    # --resume on complete results of the same spec recomputes nothing
    ran.clear()
    again = bt.run_study(study, out, chunk_trajectories=3, resume=True, report=False)
    assert ran == []
    xr.testing.assert_identical(_data(again), _data(reference))


def test_partial_run_of_another_spec_is_discarded(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    real_write = store.ChunkStore.write_chunk
    calls = []

    def interrupt_after_one(self, cid, arrays, meta):
        if calls:
            raise KeyboardInterrupt
        calls.append(cid)
        real_write(self, cid, arrays, meta)

    monkeypatch.setattr(store.ChunkStore, "write_chunk", interrupt_after_one)
    first = bt.load_study(SPEC)
    with pytest.raises(KeyboardInterrupt):
        bt.run_study(first, out, chunk_trajectories=3)
    monkeypatch.undo()
    other = tmp_path / "other.yaml"
    other.write_text(json.dumps(study_dict(SPEC, model={"eps": 0.5})))
    capsys.readouterr()
    assert main(["run", str(other), "-o", str(out), "--quiet", "--no-report"]) == 0
    err = capsys.readouterr().err
    second = bt.load_study(other)
    assert "discarding the partial run" in err and first.hash[:12] in err and second.hash[:12] in err
    assert "Traceback" not in err
    assert store.read(out)[1]["spec_hash"] == second.hash
    assert not (out / store.WORK).exists()


def test_absurd_grid_is_refused_before_allocation(tmp_path, capsys):
    spec = tmp_path / "huge.yaml"
    spec.write_text(json.dumps(study_dict(sweep={"omega": {"start": 0.1, "stop": 2.5, "num": 5_000_000},
                                                 "xi_p": {"start": 0.01, "stop": 1.0, "num": 100_000}})))
    assert main(["run", str(spec), "-o", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "too large" in err and "GiB" in err and "--force" in err
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def dask_executor():
    ex = executors.DaskExecutor(n_workers=2)
    yield ex
    ex.close()


@pytest.mark.slow
def test_dask_results_identical_to_local_and_survive_a_killed_worker(tmp_path, monkeypatch, dask_executor):
    study = bt.load_study(SPEC)
    local = bt.run_study(study, tmp_path / "local", report=False)
    write_kernel_cache()              # the workers load the local run's kernels, compiling none
    ds = bt.run_study(study, tmp_path / "dask", executor=dask_executor, chunk_trajectories=3,
                      report=False)
    xr.testing.assert_identical(_data(ds), _data(local))
    assert json.loads((tmp_path / "dask" / store.SUMMARY).read_text())["executor"] == "dask"

    # kill a worker as soon as the first chunk has come back: its chunks are retried elsewhere
    client = dask_executor.client
    real_write = store.ChunkStore.write_chunk
    written = []

    def kill_one(self, cid, arrays, meta):
        if not written:
            pid = next(iter(client.run(os.getpid).values()))
            os.kill(pid, signal.SIGKILL)
        written.append(cid)
        real_write(self, cid, arrays, meta)

    monkeypatch.setattr(store.ChunkStore, "write_chunk", kill_one)
    ds = bt.run_study(study, tmp_path / "killed", executor=dask_executor, chunk_trajectories=1,
                      report=False)
    assert sorted(written) == list(range(Grid.from_study(study).size))      # each chunk once: none lost or doubled
    xr.testing.assert_identical(_data(ds), _data(local))


def test_dask_without_scheduler_address_error_is_a_run_error():
    with pytest.raises(bt.RunError, match="cannot reach the Dask scheduler"):
        executors.DaskExecutor("tcp://127.0.0.1:9", timeout=2)


def test_local_executor_does_not_touch_dask():
    """The local executor never imports dask.distributed (Dask is an optional extra)."""
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, bevel_taichi as bt; "
            "bt.run_study({'name': 'x', 'sweep': {'omega': [1.0]}, "
            "'integration': {'steps_per_period': 16, 'transient_periods': 2, 'record_periods': 2}}); "
            "print('distributed' in sys.modules)")
    root = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=root + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False"


class _Counter:
    """A stand-in progress bar: the work its updates add up to."""

    def __init__(self):
        self.n = 0

    def update(self, k):
        self.n += k


def test_runners_made_inside_reporting_update_its_bar():
    """The analysis's runners are made deep inside the measurement; inside
    engine.reporting they report to its bar (one trajectory-period per
    period of each row), and outside it to none."""
    import numpy as np

    from bevel_taichi import engine

    study = bt.load_study(study_dict())
    rows = Grid.from_study(study).parameters()
    bar = _Counter()
    with engine.reporting(bar):
        engine.integrate_rows(study, rows)
    periods = study.integration.transient_periods + study.integration.record_periods
    assert bar.n == len(rows) * periods
    assert engine.Runner(study).progress is None
    assert np.isfinite(engine.integrate_rows(study, rows)["final_state"]).all() and bar.n == len(rows) * periods
