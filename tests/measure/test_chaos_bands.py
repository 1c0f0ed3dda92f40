"""Chaotic bands of a line: flicker inside a band gives no points, each
band edge one chaos_onset or chaos_exit, refined by bisection to the edge
of chaos (against a line whose chaotic interval is known)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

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
