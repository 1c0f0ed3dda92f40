"""``bevel-taichi check`` with ``source: continuation`` points: the check also
runs the continuation and pairs those points with its special points (the
tiny study of test_continue_command: two folds of the P1 branch)."""

from __future__ import annotations

import json

import pytest
from test_continue_command import SPEC, cli, write


FOLDS = (0.720652, 0.772088)     # measured by `bevel-taichi continue` on SPEC (located steps)


def spec_with(points):
    return {**SPEC, "expect": {"tolerance": 1e-4, "points": points}}


def fold(omega, **extra):
    return {"source": "continuation", "kind": "fold", "omega": omega, **extra}


@pytest.mark.slow
def test_check_compares_continuation_points(tmp_path, capsys):
    out = tmp_path / "out"
    rc, stdout, _ = cli(capsys, "check", write(tmp_path, spec_with([fold(w) for w in FOLDS])), "-o", out)
    assert rc == 0, stdout
    assert "fold (continuation)" in stdout and "PASS: 2 expected (2 ok" in stdout
    record = json.loads((out / "check.json").read_text())
    assert record["passed"] and [r["source"] for r in record["rows"]] == ["continuation"] * 2
    assert all(abs(r["difference"]) <= 1e-4 for r in record["rows"])
    assert (out / "continuation.json").is_file() and 'id="continuation"' in (out / "report.html").read_text()


@pytest.mark.slow
def test_moved_and_unexpected_continuation_points_fail(tmp_path, capsys):
    """One fold expected 8.5e-4 off (beyond its tolerance, within its capture
    distance): moved; the other fold, of a checked kind, stands for nothing."""
    out = tmp_path / "out"
    rc, stdout, _ = cli(capsys, "check", write(tmp_path, spec_with([fold(0.7215)])), "-o", out)
    assert rc == 1
    rows = json.loads((out / "check.json").read_text())["rows"]
    assert [(r["status"], r["source"]) for r in rows] == [("moved", "continuation"), ("unexpected", "continuation")]
    assert rows[0]["measured"] == pytest.approx(FOLDS[0], abs=1e-5)
    assert rows[1]["measured"] == pytest.approx(FOLDS[1], abs=1e-5)


@pytest.mark.slow
def test_update_rewrites_sweep_points_and_keeps_continuation_points(tmp_path, capsys):
    """--update rewrites the reference's sweep points from the sweep's located
    points and keeps its continuation points as they were."""
    ref = tmp_path / "ref.json"
    kept = [fold(FOLDS[0], tolerance=2e-4), fold(FOLDS[1])]
    ref.write_text(json.dumps({"tolerance": 1e-4, "points": [{"kind": "grazing", "omega": 0.1}, *kept]}))
    args = ["check", write(tmp_path, SPEC), "--reference", ref, "--update", "-o", tmp_path / "out"]
    rc, stdout, _ = cli(capsys, *args)
    assert rc == 0, stdout
    body = json.loads(ref.read_text())
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    sweep = [{"kind": b["kind"], "omega": b["omega"]} for b in summary["bifurcations"] if b["kind"] == "grazing"]
    assert body["points"] == sweep + kept
