"""``bevel-taichi diff`` as a reader sees it: a moved point is one point
("moved +0.045"), long spec values are cut in the text and whole in the
page, and a closed pipe (``| head -1``) ends without a traceback. The two
runs are synthetic results directories: diff reads stored results only."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from bevel_taichi import store
from bevel_taichi.cli import main
from bevel_taichi.diff import TEXT_WIDTH, diff_runs, point_changes, text
from bevel_taichi.workflows.comparisons import html

LONG = "a description long enough to set the width of every row of the text table " * 3


def results(out, description: str, bifurcations: list[dict], n: int = 8):
    out.mkdir()
    omega = np.linspace(0.4, 1.2, n)
    spec = {"name": "synthetic", "description": description, "sweep": {"omega": omega.tolist()}, "model": {}}
    ds = xr.Dataset({"motion": ("omega", np.array(["P1"] * n)), "failed": ("omega", np.zeros(n, bool))},
                    coords={"omega": omega}, attrs={"spec": json.dumps(spec)})
    store.write(out, ds, {"bifurcations": bifurcations, "motion_counts": {"P1": n}})
    return out


@pytest.fixture
def pair(tmp_path):
    a = results(tmp_path / "a", "short", [{"kind": "grazing", "omega": 0.52099, "direction": "up"},
                                          {"kind": "fold", "omega": 0.6473, "direction": "up"}])
    b = results(tmp_path / "b", LONG, [{"kind": "grazing", "omega": 0.56642, "direction": "up"},
                                       {"kind": "fold", "omega": 0.6473, "direction": "up"},
                                       {"kind": "fold", "omega": 0.9, "direction": "up"}])
    return a, b


def test_a_moved_point_is_paired_and_shows_its_shift(pair):
    d = diff_runs(*pair)
    statuses = [(p["kind"], p["status"]) for p in d.points]
    assert statuses == [("grazing", "moved"), ("fold", "same"), ("fold", "added")]
    assert d.points[0]["shift"] == pytest.approx(0.04543)
    out = text(d)
    assert "moved +0.0454" in out and "located points: 1 same, 1 moved, 0 removed, 1 added" in out


def test_the_capture_distance_bounds_the_pairing():
    a = [{"kind": "grazing", "omega": 0.5}]
    far = [{"kind": "grazing", "omega": 0.65}]
    assert [r["status"] for r in point_changes(a, far, [])] == ["removed", "added"]
    assert [r["status"] for r in point_changes(a, far, [], capture=0.2)] == ["moved"]
    # nearest first, one to one: two close points of one kind keep their partners
    a2 = [{"kind": "period_doubling", "omega": 0.876}, {"kind": "period_doubling", "omega": 0.882}]
    b2 = [{"kind": "period_doubling", "omega": 0.883}, {"kind": "period_doubling", "omega": 0.877}]
    rows = point_changes(a2, b2, [])
    assert [r["omega_b"] for r in rows] == [0.877, 0.883]
    # another kind never pairs
    assert [r["status"] for r in point_changes(a, [{"kind": "fold", "omega": 0.5}], [])] == ["removed", "added"]


def test_long_values_are_cut_in_the_text_and_whole_in_the_page(pair):
    d = diff_runs(*pair)
    out = text(d)
    (row,) = [line for line in out.splitlines() if line.strip().startswith("description")]
    assert "…" in row and LONG.strip() not in out
    assert max(len(line) for line in out.splitlines()) < 2 * TEXT_WIDTH + 40
    assert LONG.strip() in html(d)


def test_a_closed_pipe_ends_quietly(pair):
    a, b = pair
    command = [sys.executable, "-m", "bevel_taichi", "diff", str(a), str(b)]
    # the reader is gone before a byte is written
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    # and as a user types it
    shell = subprocess.run(f"{' '.join(command)} | head -1", shell=True, capture_output=True, text=True,
                           timeout=120)
    assert shell.stdout.startswith("A: ") and shell.stdout.count("\n") == 1
    assert "Traceback" not in shell.stderr, shell.stderr


def test_the_command_takes_a_capture_distance(pair, capsys):
    a, b = pair
    assert main(["diff", str(a), str(b), "--capture", "0.01"]) == 1
    out = capsys.readouterr().out
    assert "located points: 1 same, 0 moved, 1 removed, 2 added" in out
