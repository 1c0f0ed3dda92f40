"""The Python API returns everything the CLI writes: ``run_study`` with or
without an output directory carries the summary mapping (summary.json's
content) as ``ds.attrs["summary"]`` and writes the report as the CLI does."""

from __future__ import annotations

import pytest
import json

import bevel_taichi as bt
from bevel_taichi import outdir, store

SPEC = {
    "name": "api_summary",
    "model": {"xi_p": 0.08, "b": 1.0, "b_j": 1.0},
    "sweep": {"omega": {"start": 0.3, "stop": 1.8, "num": 16}},
    "integration": {"method": "rk4", "steps_per_period": 32, "transient_periods": 30, "record_periods": 16},
    "analysis": {"refine": False, "spectrum_at": [{"omega": 1.0}], "spectrum_periods": 20},
    "record": ["x_n"],
}
KEYS = ("bifurcations", "motion_counts", "spectra")


@pytest.mark.slow
def test_in_memory_run_carries_what_summary_json_holds(tmp_path):
    study = bt.load_study(SPEC)
    memory = bt.run_study(study)
    on_disk = bt.run_study(study, tmp_path / "out")
    written = json.loads((tmp_path / "out" / store.SUMMARY).read_text())
    assert written["motion_counts"] and written["spectra"] and written["bifurcations"]
    for key in KEYS:
        assert memory.attrs["summary"][key] == written[key], key
        assert on_disk.attrs["summary"][key] == written[key], key
    assert on_disk.attrs["summary"] == written
    assert set(memory.attrs["summary"]) == set(written)
    # the representative points are measured in memory too, the same ones, without their files
    assert written["points"] and all((tmp_path / "out" / p["data"]).is_file() for p in written["points"])
    assert memory.attrs["summary"]["points"] == [{k: v for k, v in p.items() if k != "data"} for p in written["points"]]
    assert not any("data" in p for p in memory.attrs["summary"]["points"])
    back, summary = store.read(tmp_path / "out")
    assert back.attrs["summary"] == summary == written
    assert (tmp_path / "out" / "report.html").is_file()               # as `bevel-taichi run` does
    assert "report.html" in outdir.owned(tmp_path / "out")


def test_report_false_skips_the_report(tmp_path):
    bt.run_study(bt.load_study(dict(SPEC, analysis={"refine": False})), tmp_path / "out", report=False)
    assert (tmp_path / "out" / store.SUMMARY).is_file()
    assert not (tmp_path / "out" / "report.html").exists()
