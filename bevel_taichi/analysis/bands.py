"""Chaotic bands along one parameter line, as intervals with their periodic
windows.

Inside a chaotic region a sweep's labels flicker: a grid point lands in a
narrow periodic window, or a weakly chaotic point is not resolved ("UN"),
and the label-change detector reports a chaos onset and exit at each
flicker. :func:`chaotic_bands` reports the region once instead:

1. *members* are the points labelled ``CH`` or ``UN`` (``members``); runs
   of consecutive members that hold at least one ``CH`` are *seeds*;
2. neighbouring seeds merge into one band, with everything between them,
   when only flicker separates them (no periodic window as in 3.), or when
   their separation (the omega distance from one seed's last point to the
   next seed's first) is below ``gap``; a ``DIV`` point between two seeds
   keeps them apart, and so does a periodic window next to a seed of fewer
   than ``min_seed`` chaotic points (one chaotic point that no neighbour
   confirms does not turn a doubling cascade beside it into a window);
3. inside a band, each run of one periodic label (P<n>) spanning at least
   ``min_window`` grid points (>= 2) is listed as a window
   {"omega_lo", "omega_hi", "motion"} (its first and last grid point);
   shorter periodic runs are flicker, absorbed;
4. a band's ``omega_start`` and ``omega_end`` are its first and last CH
   points; ``bracket_start`` = [the last grid point before it that is not a
   member, omega_start] and ``bracket_end`` likewise after omega_end (None
   at a line end) are the intervals the caller bisects to locate the edges
   (the grid neighbours, widened over unresolved points next to the edge).

UN points at a band's edge (before its first CH, after its last, or in
UN-only runs next to it) do not extend it: an unresolved point is not
evidence of chaos. Labels QP are not
members by default: a torus is not a chaotic band (pass ``members`` to
change that). Pure python/numpy; the dicts JSON-serialise.
"""

from __future__ import annotations

import numpy as np

from ..vocabulary import is_periodic

__all__ = ["MEMBERS", "chaotic_bands"]

MEMBERS = ("CH", "UN")


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of the runs of True in a bool array."""
    edges = np.diff(np.concatenate([[0], flags.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def _windows(om: np.ndarray, lab: np.ndarray, i0: int, i1: int, min_window: int) -> list[dict]:
    """Periodic runs of one label, >= min_window points, in [i0, i1)."""
    out = []
    i = i0
    while i < i1:
        j = i
        while j < i1 and lab[j] == lab[i]:
            j += 1
        if is_periodic(lab[i]) and j - i >= min_window:
            out.append({"omega_lo": float(om[i]), "omega_hi": float(om[j - 1]),
                        "motion": str(lab[i])})
        i = j
    return out


def chaotic_bands(omegas, labels, *, min_window: int = 2, gap: float | None = None,
                  members=MEMBERS, min_seed: int = 1) -> list[dict]:
    """The chaotic bands of one line (module docs), in omega order.

    ``omegas``: the line's parameter values (any order, distinct);
    ``labels``: one motion label each; ``gap``: omega distance below which
    seeds separated by a periodic window merge (default: 5 % of the line's
    span). Each band:
    {"kind": "chaotic_band", "omega_start", "omega_end", "windows": [...],
    "bracket_start", "bracket_end", "points"} ("points": grid points in the
    band).
    """
    om = np.asarray(omegas, dtype=float)
    lab = np.asarray(labels).astype(str)
    if om.ndim != 1 or lab.shape != om.shape:
        raise ValueError("omegas and labels must be 1-d and of the same length")
    if min_window < 2:
        raise ValueError("min_window must be >= 2 grid points")
    order = np.argsort(om, kind="stable")
    om, lab = om[order], lab[order]
    if om.size and (np.diff(om) == 0).any():
        raise ValueError("omegas must be distinct")
    if gap is None:
        gap = 0.05 * (om[-1] - om[0]) if om.size else 0.0
    seeds = [(a, b) for a, b in _runs(np.isin(lab, members)) if (lab[a:b] == "CH").any()]
    groups: list[list[int]] = []
    for a, b in seeds:
        if groups:
            first, last = groups[-1]
            window = bool(_windows(om, lab, last, a, min_window))
            weak = min((lab[first:last] == "CH").sum(), (lab[a:b] == "CH").sum()) < min_seed
            apart = (window and (om[a] - om[last - 1] >= gap or weak)) or (lab[last:a] == "DIV").any()
            if not apart:
                groups[-1][1] = b
                continue
        groups.append([a, b])
    inside = np.isin(lab, members)
    bands = []
    for a, b in groups:
        start = a + int(np.argmax(lab[a:b] == "CH"))
        last = b - 1 - int(np.argmax(lab[a:b][::-1] == "CH"))
        lo, hi = start - 1, last + 1
        while lo >= 0 and inside[lo]:   # unresolved members before: inside the bracket
            lo -= 1
        while hi < om.size and inside[hi]:
            hi += 1
        bands.append({
            "kind": "chaotic_band", "omega_start": float(om[start]), "omega_end": float(om[last]),
            "windows": _windows(om, lab, start, last + 1, min_window),
            "bracket_start": [float(om[lo]), float(om[start])] if lo >= 0 else None,
            "bracket_end": [float(om[last]), float(om[hi])] if hi < om.size else None,
            "points": int(last + 1 - start)})
    return bands
