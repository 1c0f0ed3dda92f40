"""Chaotic bands of a run's omega lines: each band is reported once, as an
interval with its periodic windows, instead of one chaos_onset/chaos_exit
pair per flicker of the labels inside it.

Per line, :func:`bevel_taichi.analysis.chaotic_bands` finds the bands on
the grid (members ``CH`` and ``UN``, seeded by ``CH``). Every bracket the
label-change detector found that lies on or inside a band's extent (from
the last non-member before its first ``CH`` to the first non-member after
its last) is dropped: it is flicker. Each band edge that is not a line end
becomes one bracket, ``chaos_onset`` where the sweep enters the band and
``chaos_exit`` where it leaves, with the criterion ``band`` (chaotic or not),
so bisection refines it to the edge of chaos itself: an unresolved point
next to the edge is not evidence of chaos. A band of fewer than
:data:`MIN_CHAOTIC` chaotic grid points is not reported and has no edges,
but the flicker around it is dropped all the same.
"""

from __future__ import annotations

from collections.abc import Hashable

import numpy as np

from ..analysis import bifurcations as bif
from ..analysis import chaotic_bands

__all__ = ["MIN_CHAOTIC", "band_records", "inside", "line_bands", "with_bands"]

#: Fewest chaotic grid points a band is reported with: one chaotic point
#: among unresolved ones is evidence at one omega, which no neighbour
#: confirms; it and the flicker around it locate nothing.
MIN_CHAOTIC = 2


def line_bands(key: Hashable, points: list[bif.Point]) -> tuple[list[dict], list[bif.Bracket]]:
    """(bands, edge brackets) of one line's points (sweep order). A band is
    chaotic_bands' dict less its bracket fields; its ``extent`` is
    [first, last] omega of the region the flicker lies in."""
    omegas = np.array([p.omega for p in points])
    motions = [p.motion for p in points]
    if len(points) < 2:
        return [], []
    ascending = omegas[-1] >= omegas[0]
    at = {float(p.omega): p for p in points}
    bands, edges = [], []
    for band in chaotic_bands(omegas, motions, min_seed=MIN_CHAOTIC):
        lo = band["bracket_start"][0] if band["bracket_start"] else band["omega_start"]
        hi = band["bracket_end"][1] if band["bracket_end"] else band["omega_end"]
        chaotic = sum(m == "CH" and band["omega_start"] <= w <= band["omega_end"]
                      for w, m in zip(omegas, motions))
        if chaotic < MIN_CHAOTIC:    # flicker around one point: dropped, no edges
            bands.append({"extent": [lo, hi], "reported": False})
            continue
        enter = band["bracket_start"] if ascending else band["bracket_end"]
        leave = band["bracket_end"] if ascending else band["bracket_start"]
        if enter is not None:
            a, b = (enter if ascending else enter[::-1])
            edges.append(bif.Bracket("chaos_onset", "band", key, at[a], at[b]))
        if leave is not None:
            a, b = (leave if ascending else leave[::-1])
            edges.append(bif.Bracket("chaos_exit", "band", key, at[a], at[b]))
        bands.append({"kind": "chaotic_band", "omega_start": band["omega_start"],
                      "omega_end": band["omega_end"], "windows": band["windows"],
                      "points": band["points"], "extent": [lo, hi], "reported": True})
    return bands, edges


def inside(br: bif.Bracket, bands: list[dict]) -> bool:
    """Whether a detected bracket lies within a band's extent (flicker)."""
    lo, hi = sorted((br.a.omega, br.b.omega))
    return any(b["extent"][0] <= lo and hi <= b["extent"][1] for b in bands)


def with_bands(key: Hashable, points: list[bif.Point],
               brackets: list[bif.Bracket]) -> tuple[list[dict], list[bif.Bracket]]:
    """A line's bands and its brackets with the flicker inside the bands
    replaced by one refined-to-be bracket per band edge."""
    bands, edges = line_bands(key, points)
    return bands, [br for br in brackets if not inside(br, bands)] + edges


def band_records(bands: list[dict], located: list[dict], line_key: dict) -> list[dict]:
    """summary.json entries of one line's bands: ``omega_start`` and
    ``omega_end`` are the refined chaos_onset/chaos_exit points at the
    band's edges where there are some (else its first and last chaotic
    grid points), then the line's keys."""
    def edge(a: float, b: float, default: float) -> float:
        hits = [r["omega"] for r in located
                if r["kind"] in ("chaos_onset", "chaos_exit") and a <= r["omega"] <= b]
        return float(hits[0]) if hits else float(default)

    out = []
    for band in (b for b in bands if b["reported"]):
        lo, hi = band["extent"]
        out.append({"kind": "chaotic_band", **line_key,
                    "omega_start": edge(lo, band["omega_start"], band["omega_start"]),
                    "omega_end": edge(band["omega_end"], hi, band["omega_end"]),
                    "windows": band["windows"], "points": band["points"]})
    return out
