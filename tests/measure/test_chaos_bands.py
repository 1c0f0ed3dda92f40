"""Chaotic bands of a line: flicker inside a band gives no points, each
band edge one chaos_onset or chaos_exit, refined by bisection to the edge
of chaos (against a line whose chaotic interval is known, and on the gear
model where its chaos is resolved: studies/damping_fine.yaml at xi_p = 0.06)."""

from __future__ import annotations

import pytest
from dataclasses import replace

import numpy as np
from conftest import run
from earlier_model import earlier_study

from bevel_taichi.measure import bands as chaos_bands
from bevel_taichi.analysis import bifurcations as bif

ONSET, EXIT = 0.4123, 0.6071     # the known edges of the synthetic band


def label(omega: float) -> str:
    """A line with chaos in [ONSET, EXIT], unresolved flicker inside it (away
    from the edges: an unresolved point at an edge may move the refined edge
    to the next chaotic one) and a periodic window at 0.50-0.515."""
    if omega < ONSET or omega > EXIT:
        return "P1"
    if 0.50 <= omega <= 0.515:
        return "P3"
    return "UN" if 0.45 < omega < 0.58 and int(omega * 1000) % 3 == 0 else "CH"


def point(omega: float) -> bif.Point:
    return bif.Point(omega, label(omega), 2.0, 0.5, 1.0, "no_impact")


def test_flicker_inside_a_band_gives_no_points_and_its_edges_one_each():
    omegas = np.linspace(0.1, 0.9, 81)
    pts = [point(w) for w in omegas]
    found = bif.detect(0, pts, jump_threshold=0.1)
    assert sum(br.kind in ("chaos_onset", "chaos_exit") for br in found) > 2     # the flicker
    bands, kept = chaos_bands.with_bands(0, pts, found)
    assert len(bands) == 1 and bands[0]["windows"] == [{"omega_lo": 0.5, "omega_hi": 0.51, "motion": "P3"}]
    assert sorted(br.kind for br in kept) == ["chaos_exit", "chaos_onset"]
    refined = bif.refine(kept, lambda reqs: [point(w) for _, w, _ in reqs], tol=1e-5, points=1,
                         jump_threshold=0.1)
    edges = {br.kind: br for br in refined}
    assert edges["chaos_onset"].a.omega < ONSET <= edges["chaos_onset"].b.omega
    assert edges["chaos_exit"].a.omega <= EXIT < edges["chaos_exit"].b.omega
    records = [bif.as_record(br, {}) for br in refined]
    band = chaos_bands.band_records(bands, records, {"xi_p": 0.08})[0]
    assert abs(band["omega_start"] - ONSET) < 1e-5 and abs(band["omega_end"] - EXIT) < 1e-5
    assert band["xi_p"] == 0.08 and band["kind"] == "chaotic_band"


def test_a_line_swept_downwards_enters_the_band_at_its_top():
    omegas = np.linspace(0.9, 0.1, 81)
    pts = [point(w) for w in omegas]
    bands, kept = chaos_bands.with_bands(0, pts, bif.detect(0, pts, jump_threshold=0.1))
    onset = next(br for br in kept if br.kind == "chaos_onset")
    assert onset.a.omega > onset.b.omega and onset.a.motion == "P1" and onset.b.motion == "CH"
    assert onset.a.omega > EXIT > onset.b.omega


def test_points_outside_bands_are_kept():
    pts = [replace(point(w), motion="P2" if w > 0.7 else label(w)) for w in np.linspace(0.1, 0.9, 81)]
    bands, kept = chaos_bands.with_bands(0, pts, bif.detect(0, pts, jump_threshold=0.1))
    assert any(br.kind == "period_doubling" for br in kept)


@pytest.mark.slow
def test_the_gear_models_chaotic_band_has_located_edges_and_no_flicker():
    """damping_fine's line at xi_p = 0.06 over omega 1.20-1.70 (26 points,
    400 + 64 periods): P2, chaos from about 1.24 to 1.52-1.56 (how far the
    extension resolves the weakly chaotic end), unresolved points to 1.64,
    P2 again. One band, its onset and exit refined inside the grid
    steps where chaos begins and ends, nothing located inside it. Whether
    the grid point next to the onset (1.24) reads chaotic depends on the last
    bits of its orbit, which differ between CPUs (docs/analysis.md, "Floating
    point"), so the band is held to the grid points the run classified."""
    spec = earlier_study("damping_fine")
    spec["model"]["xi_p"] = 0.06
    spec["sweep"] = {"omega": {"start": 1.20, "stop": 1.70, "num": 26}}
    ds = run(spec)
    summary = ds.attrs["summary"]
    step = 0.02
    chaotic = ds.omega.values[ds.motion.values == "CH"]
    first, last = chaotic.min(), chaotic.max()
    assert 1.22 <= first <= 1.28 and 1.50 <= last <= 1.58 and len(chaotic) >= 12
    (band,) = summary["chaotic_bands"]
    assert first - step < band["omega_start"] < first and last < band["omega_end"] < last + step
    assert band["points"] == len(chaotic) and band["windows"] == []
    onset = [r for r in summary["bifurcations"] if r["kind"] == "chaos_onset"]
    exit_ = [r for r in summary["bifurcations"] if r["kind"] == "chaos_exit"]
    assert len(onset) == len(exit_) == 1
    assert onset[0]["omega"] == band["omega_start"] and exit_[0]["omega"] == band["omega_end"]
    for edge in onset + exit_:
        assert edge["refined"] and edge["omega_hi"] - edge["omega_lo"] < 1e-4
    assert onset[0]["to"] == "CH" and exit_[0]["from"] == "CH"
    inside = [r for r in summary["bifurcations"] if band["omega_start"] < r["omega"] < band["omega_end"]]
    assert inside == []
