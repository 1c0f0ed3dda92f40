"""Chaotic bands as intervals: the logistic map's bifurcation diagram over
r in [3.4, 4] (one band from the Feigenbaum point, the period-3 window
listed, no flicker), gap merging, DIV, UN-only runs and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from known_maps import logistic, logistic_log_growth

from bevel_taichi.analysis.bands import chaotic_bands
from bevel_taichi.analysis.decision import decide
from bevel_taichi.analysis.lyapunov import with_error

FEIGENBAUM = 3.5699456


@pytest.fixture(scope="module")
def diagram():
    """600 r in [3.4, 4], 320 samples each, labelled by decide()."""
    rs = np.linspace(3.4, 4.0, 600)
    x = logistic(rs, n=320)
    lle, se = with_error(logistic_log_growth(rs, x).reshape(600, 16, 20).sum(-1), 20, 1.0)
    return rs, decide(x, lle, se, atol=1e-12)["motion"]


def test_logistic_diagram_is_one_band_with_the_period3_window(diagram):
    rs, labels = diagram
    flickers = [i for i in range(1, 599) if labels[i].startswith("P")
                and labels[i - 1] == "CH" and labels[i + 1] == "CH"]
    assert len(flickers) >= 3  # isolated periodic points inside chaos exist
    bands = chaotic_bands(rs, labels, min_window=2)
    assert len(bands) == 1
    band = bands[0]
    assert abs(band["omega_start"] - FEIGENBAUM) < 3e-3
    lo, hi = band["bracket_start"]
    assert lo < FEIGENBAUM < hi and hi == band["omega_start"]
    assert band["omega_end"] == 4.0 and band["bracket_end"] is None
    p3 = [w for w in band["windows"] if w["motion"] == "P3"]
    assert len(p3) == 1
    assert abs(p3[0]["omega_lo"] - 3.8284) < 1.5e-3 and abs(p3[0]["omega_hi"] - 3.8415) < 1.5e-3
    for w in band["windows"]:   # every listed window spans >= 2 grid points, one label
        inside = labels[(rs >= w["omega_lo"]) & (rs <= w["omega_hi"])]
        assert inside.size >= 2 and (inside == w["motion"]).all()
    listed = {round(w["omega_lo"], 6) for w in band["windows"]}
    assert not listed & {round(rs[i], 6) for i in flickers}
    json.dumps(bands, allow_nan=False)
    # a wider min_window keeps only the period-3 window (13 grid points)
    assert [w["motion"] for w in chaotic_bands(rs, labels, min_window=10)[0]["windows"]] == ["P3"]


def test_gap_merges_neighbouring_bands_and_div_separates():
    om = np.arange(30) * 0.01
    lab = ["P1"] * 5 + ["CH"] * 5 + ["P2"] * 10 + ["CH"] * 5 + ["P1"] * 5
    apart = chaotic_bands(om, lab, gap=0.05)
    assert [(b["omega_start"], b["omega_end"]) for b in apart] == [(0.05, 0.09), (0.2, 0.24)]
    assert apart[0]["bracket_start"] == [0.04, 0.05] and apart[0]["bracket_end"] == [0.09, 0.1]
    one = chaotic_bands(om, lab, gap=0.2)
    assert len(one) == 1 and one[0]["windows"] == [
        {"omega_lo": 0.1, "omega_hi": pytest.approx(0.19), "motion": "P2"}]
    lab_div = list(lab)
    lab_div[15] = "DIV"
    assert len(chaotic_bands(om, lab_div, gap=0.2)) == 2
    # order of the input does not matter
    rev = chaotic_bands(om[::-1], lab[::-1], gap=0.2)
    assert rev == one


def test_unresolved_and_tori_are_not_bands_and_flicker_is_absorbed():
    om = np.linspace(0, 1, 12)
    assert chaotic_bands(om, ["P1"] * 4 + ["UN"] * 4 + ["P1"] * 4) == []
    assert chaotic_bands(om, ["QP"] * 12) == []
    lab = ["P1", "UN", "CH", "CH", "P5", "CH", "UN", "CH", "CH", "UN", "P1", "P1"]
    (band,) = chaotic_bands(om, lab)
    assert band["windows"] == [] and band["points"] == 7
    assert band["bracket_start"] == [om[0], om[2]] and band["bracket_end"] == [om[8], om[10]]


def test_bad_input():
    with pytest.raises(ValueError, match="same length"):
        chaotic_bands([0.0, 1.0], ["CH"])
    with pytest.raises(ValueError, match="min_window"):
        chaotic_bands([0.0, 1.0], ["CH", "CH"], min_window=1)
    with pytest.raises(ValueError, match="distinct"):
        chaotic_bands([0.0, 0.0], ["CH", "CH"])


def test_one_chaotic_point_does_not_make_a_doubling_cascade_beside_it_a_window():
    """A lone CH point (weak chaos, at 3 se) before a P2 -> P4 -> P8 cascade
    that ends in chaos: with ``min_seed`` 2 the cascade stays outside the
    band, with the default 1 the gap rule makes it a window of one band."""
    labels = ["P2"] * 4 + ["UN", "CH"] + ["P2"] * 2 + ["P4"] * 6 + ["P8"] + ["CH"] * 8
    omegas = 1.22 + 0.005 * np.arange(len(labels))
    merged = chaotic_bands(omegas, labels, gap=0.12)
    assert len(merged) == 1 and [w["motion"] for w in merged[0]["windows"]] == ["P2", "P4"]
    apart = chaotic_bands(omegas, labels, gap=0.12, min_seed=2)
    assert len(apart) == 2 and apart[1]["omega_start"] == pytest.approx(omegas[15])
    assert apart[1]["windows"] == [] and apart[0]["omega_start"] == apart[0]["omega_end"] == omegas[5]
