"""The baseline sweep at an earlier, independent-point calibration (f_g,
mu1, mu2, k1x, k2x fitted to the nearest points of a kind), frozen here as a
gear-model case with known answers for the analysis tests: impacts from
omega 0.11, a P2 window at 0.36-0.40 entered by an attractor switch, an
amplitude jump between coexisting P1 orbits near 0.197, grazings at 0.543
and 0.641, a smooth P2 -> P1 flip near 1.667. The shipped studies carry the
current calibration (docs/calibration.md); these tests pin the analysis,
not the calibration."""

from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

EARLIER = {"xi_p": 0.08, "b": 1.0, "b_j": 1.0, "f_g": 0.0271528, "mu1": 0.898346, "mu2": 0.339825,
           "k1x": 0.128333, "k2x": 0.0695384, "eps": 1.0}


def earlier_study(name: str = "seed_baseline") -> dict:
    """studies/<name>.yaml as a dict with the earlier parameters: independent
    points from the static state, the default physical data, no calibrate,
    expect or output block."""
    spec = yaml.safe_load((ROOT / "studies" / f"{name}.yaml").read_text())
    for key in ("output", "calibrate", "expect", "physical"):
        spec.pop(key, None)
    spec["model"] = dict(EARLIER)
    spec["integration"] = {**spec["integration"], "mode": "independent", "initial_state": "static"}
    spec["integration"].pop("direction", None)
    spec["analysis"] = {k: v for k, v in spec.get("analysis", {}).items() if k != "max_extra_periods"}
    return spec
