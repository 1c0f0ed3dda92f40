"""The calibrated baseline's hysteresis loop swept both ways with Floquet
typing: each sweep's jump at its end of the loop (P1 -> P1) reads as its
amplitude step, from the small orbit to the large one going up and back
going down, beside the multipliers' reading and the loop, each sentence
once in the record and in the report's evidence column."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from conftest import run

from bevel_taichi.report.tables import by_line

BASELINE = Path(__file__).resolve().parents[2] / "studies" / "seed_baseline.yaml"


@pytest.fixture(scope="module")
def jumps():
    base = yaml.safe_load(BASELINE.read_text())
    spec = {"name": "loop_evidence", "physical": base["physical"], "model": base["model"],
            "sweep": {"omega": {"start": 0.55, "stop": 0.66, "num": 23}},
            "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 150,
                            "record_periods": 32, "mode": "continuation", "direction": "both",
                            "initial_state": "static"},
            "analysis": {"floquet": True, "spectrum_periods": 20}, "record": ["x_n"]}
    found = run(spec).attrs["summary"]["bifurcations"]
    return {r["direction"]: r for r in found if r["from"] == r["to"] == "P1" and r["kind"] in ("jump", "fold")}


def test_each_sweeps_jump_reads_as_its_amplitude_step_once(jumps):
    assert set(jumps) == {"up", "down"}
    for direction, rec in jumps.items():
        ev = rec["evidence"]
        parts = ev["reading"].split("; ")
        assert len(parts) == len(set(parts)), ev["reading"]
        assert "label change" not in parts
        (step,) = [p for p in parts if p.startswith("amplitude step: ")]
        got = re.fullmatch(r"amplitude step: peak-to-peak x_n ([\d.]+) -> ([\d.]+) \(x([\d.]+)\) "
                           r"across \[([\d.]+), ([\d.]+)\], both sides P1", step)
        assert got, step
        a, b, ratio, lo, hi = map(float, got.groups())
        assert a == pytest.approx(ev["amplitude_from"], rel=5e-3) and b == pytest.approx(ev["amplitude_to"], rel=5e-3)
        assert ratio == pytest.approx(ev["amplitude_to"] / ev["amplitude_from"], rel=5e-2)
        assert (lo, hi) == (pytest.approx(rec["omega_lo"], abs=1e-6), pytest.approx(rec["omega_hi"], abs=1e-6))
        # up: from the small orbit onto the large one; down: back
        assert (ev["amplitude_to"] > 2 * ev["amplitude_from"]) == (direction == "up")
        assert (ev["amplitude_from"] > 2 * ev["amplitude_to"]) == (direction == "down")
        assert "hysteresis" in ev and any(p.startswith("an end of the hysteresis loop") for p in parts)
        (group,) = by_line([rec], [])
        text = group["rows"][0]["evidence_text"]
        assert text.count(step) == 1 and text.startswith(ev["reading"])
