"""One writer per results folder: every command that writes into OUT holds
an OS file lock on OUT/.bevel-taichi.lock for the whole command; a second
writer is refused at once (exit 2, naming the folder and the holder), the
first run is not touched, and a killed holder leaves no lock behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import xarray as xr
from conftest import cli

from bevel_taichi import outdir, store
from bevel_taichi.errors import FolderBusy

pytestmark = pytest.mark.skipif(outdir.fcntl is None, reason="no fcntl: results folders are written unlocked")

CLI = [sys.executable, "-m", "bevel_taichi"]
#: A child that takes the lock of argv[1] the way a command does, says so,
#: and holds it until its stdin closes (or it is killed).
HOLDER = ("import sys\nfrom bevel_taichi import outdir\nwith outdir.writing(sys.argv[1]):\n"
          "    print('held', flush=True)\n    sys.stdin.read()\n")


def _holder(out: Path) -> subprocess.Popen:
    child = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline() == "held\n"
    return child


def _release(child: subprocess.Popen) -> None:
    child.stdin.close()
    assert child.wait(timeout=30) == 0


def _record(out: Path) -> dict:
    return json.loads((out / outdir.LOCK).read_text())


def test_lock_held_by_another_process_refuses_and_touches_nothing(tmp_path):
    out = tmp_path / "out"
    child = _holder(out)
    try:
        before = (out / outdir.LOCK).read_bytes()
        record = _record(out)
        assert record["pid"] == child.pid and "T" in record["started"]
        with pytest.raises(FolderBusy) as info, outdir.writing(out):
            pytest.fail("entered a folder another process holds")
        message = str(info.value)
        assert str(out) in message and f"pid {child.pid}" in message and record["started"] in message
        assert info.value.exit_code == 2
        assert (out / outdir.LOCK).read_bytes() == before and os.listdir(out) == [outdir.LOCK]
    finally:
        _release(child)
    assert not out.exists()           # the holder made the folder for its lock and wrote nothing else


def test_lock_of_a_killed_process_no_longer_refuses(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "kept.txt").write_text("mine")
    child = _holder(out)
    child.send_signal(signal.SIGKILL)
    child.wait(timeout=30)
    assert (out / outdir.LOCK).exists()                  # the file stays, its lock went with the process
    assert outdir.foreign(out) == ["kept.txt"]                # and it is never a foreign file
    with outdir.writing(out):
        assert _record(out)["pid"] == os.getpid()
        with outdir.writing(out):                        # the same process takes it again
            pass
        assert (out / outdir.LOCK).exists()
    assert sorted(os.listdir(out)) == ["kept.txt"]       # released: the lock file is gone


def test_lock_is_released_when_the_block_raises(tmp_path):
    out = tmp_path / "out"
    (out / "x").mkdir(parents=True)
    with pytest.raises(RuntimeError), outdir.writing(out):
        raise RuntimeError("boom")
    child = _holder(out)                                 # another process can take it at once
    _release(child)
    assert sorted(os.listdir(out)) == ["x"]


SPEC = """\
name: locked
sweep:
  omega: [0.6, 0.9]
integration: {steps_per_period: 32, transient_periods: 4, record_periods: 4}
basins: {at: {omega: 0.9}, resolution: [2, 2]}
calibrate: {free: {xi_p: [0.02, 0.2]}, targets: [{kind: grazing, omega: 0.6}]}
expect: {points: [{kind: grazing, omega: 0.6}]}
"""


@pytest.mark.parametrize("command", [["run", "SPEC", "-o", "OUT", "--quiet"], ["report", "OUT"],
                                     ["check", "SPEC", "-o", "OUT"], ["continue", "SPEC", "-o", "OUT"],
                                     ["basins", "SPEC", "-o", "OUT", "--quiet"],
                                     ["calibrate", "SPEC", "-o", "OUT"],
                                     ["point", "SPEC", "--omega", "0.7", "-o", "OUT"]])
@pytest.mark.slow
def test_every_writing_command_is_refused_while_the_folder_is_held(tmp_path, capsys, command):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    out.mkdir()
    for name in (store.RESULTS, store.SUMMARY):        # what report needs to start
        (out / name).write_text("{}")
    outdir.claim(out, store.RESULTS, store.SUMMARY)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    child = _holder(out)
    try:
        rc, _, err = cli(capsys, *[{"SPEC": spec, "OUT": out}.get(a, a) for a in command])
        assert rc == 2 and "Traceback" not in err, err
        assert err.count("\n") == 1
        assert f"{out} is being written by another bevel-taichi process (pid {child.pid}" in err
        assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file() and p.name != outdir.LOCK} == before
    finally:
        _release(child)


RACE = """\
name: race
sweep:
  omega: {start: 0.5, stop: 1.5, num: 16}
integration: {steps_per_period: 64, transient_periods: 100000, record_periods: 16}
analysis: {lyapunov: false, floquet: false, refine: false}
report: {auto_points: false}
"""


@pytest.mark.slow
def test_a_second_run_into_the_same_folder_is_refused_and_the_first_completes(tmp_path, capsys):
    """The first run is a process of its own; the second and the rerun run
    in this one (the lock is the operating system's, whoever holds it)."""
    spec = tmp_path / "race.yaml"
    spec.write_text(RACE)
    out = tmp_path / "out"
    first = subprocess.Popen(CLI + ["run", str(spec), "-o", str(out), "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not ((out / outdir.LOCK).exists() and (out / outdir.LOCK).read_text()):
            assert first.poll() is None and time.monotonic() < deadline, "the first run never took the lock"
            time.sleep(0.05)
        rc, _, err = cli(capsys, "run", spec, "-o", out, "--quiet")
        assert first.poll() is None                      # refused while the first was still running
        assert rc == 2 and "Traceback" not in err
        assert err.count("\n") == 1
        assert f"{out} is being written by another bevel-taichi process (pid {first.pid}" in err
        _, stderr = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert first.returncode == 0, stderr
    summary = json.loads((out / store.SUMMARY).read_text())
    assert summary["trajectories"] == 16 and summary["failed"] == 0
    with xr.open_zarr(out / store.RESULTS, consolidated=True) as ds:
        assert ds.attrs["spec_hash"] == summary["spec_hash"] and ds.sizes["omega"] == 16
        assert not ds.poincare_x_n.isnull().any()
    assert (out / "report.html").exists() and not (out / store.WORK).exists()
    assert not (out / outdir.LOCK).exists() and outdir.foreign(out) == []
    rc, stdout, _ = cli(capsys, "run", spec, "-o", out, "--quiet", "--resume")
    assert rc == 0 and "nothing was run" in stdout
