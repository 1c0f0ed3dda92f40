"""The layout of a run's raw results, shared by the kernels, the engine and
the store (no Taichi here: the store and the analysis read it without
initialising a backend).

A kernel writes, per trajectory: Poincaré samples, window statistics
(columns :data:`STATS_FIELDS`), a status code (:data:`STATUS`) with the time
of failure, the final state and, with a tangent vector, the summed log growth
behind the largest Lyapunov exponent. :class:`RawResult` holds these arrays
for a set of trajectories.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .model import RECORDABLE

__all__ = ["BEARING_COORDS", "IMPACT_FIELDS", "LYAP_BLOCKS", "RAW_FIELDS", "RECORD_CODES", "STATS_FIELDS",
           "STATS_INDEX", "STATS_START", "STATUS", "RawResult", "init_outputs", "lyap_block_periods", "stat"]

#: Status codes written by the kernels.
STATUS = {0: "ok", 1: "diverged", 2: "step_budget", 3: "step_underflow"}
#: Bearing coordinates whose clearance is watched (state indices 0..5).
BEARING_COORDS = ("x1", "y1", "z1", "x2", "y2", "z2")
#: Impact statistics (columns after the bearing gaps): entries into contact
#: between consecutive observations, front side (x_n rises through b) and back
#: side (x_n falls through -b), the weight of time in back-side contact
#: (x_n < -b), the largest and the summed |v_n| at an entry (v_n interpolated
#: linearly to the crossing), and the last observation of x_n and v_n (the
#: start of the next crossing test; NaN before the window's first one).
IMPACT_FIELDS = ("impacts_front", "impacts_back", "back_contact", "impact_v_max", "impact_v_sum",
                 "x_n_last", "v_n_last")
#: Columns of the ``stats`` array: x_n and F extremes and weighted sums of
#: squares, the total weight (1 per recorded period), the weight of time the
#: teeth are separated (|x_n| <= b), per bearing coordinate the minimum of
#: |q| - b_j (<= 0: that bearing lost contact inside its clearance), then
#: :data:`IMPACT_FIELDS`.
STATS_FIELDS = ("x_n_min", "x_n_max", "x_n_sumsq", "F_min", "F_max", "F_sumsq", "weight",
                "separated") + tuple(f"{q}_gap_min" for q in BEARING_COORDS) + IMPACT_FIELDS
#: Initial value of each window statistic (identity of its min/max/sum).
STATS_START = ((np.inf, -np.inf, 0.0, np.inf, -np.inf, 0.0, 0.0, 0.0) + (np.inf,) * len(BEARING_COORDS)
               + (0.0, 0.0, 0.0, 0.0, 0.0, np.nan, np.nan))
#: Column of each statistic in ``stats``.
STATS_INDEX = {name: i for i, name in enumerate(STATS_FIELDS)}
#: Index of each recordable quantity in a kernel's ``rec_codes``.
RECORD_CODES = {name: i for i, name in enumerate(RECORDABLE)}


def stat(stats: np.ndarray, name: str) -> np.ndarray:
    """Column ``name`` (one of :data:`STATS_FIELDS`) of a ``stats`` array;
    ``name`` may also be ``"bearing_gap_min"``, the six bearing columns."""
    if name == "bearing_gap_min":
        first = STATS_INDEX[f"{BEARING_COORDS[0]}_gap_min"]
        return stats[..., first:first + len(BEARING_COORDS)]
    return stats[..., STATS_INDEX[name]]


#: Blocks the recorded window's log growth is summed in (the exponent's
#: standard error is a batch-means error over them: at least 8 blocks).
LYAP_BLOCKS = 8


def lyap_block_periods(record_periods: int) -> np.ndarray:
    """Periods per block of the recorded window: ``LYAP_BLOCKS`` blocks of
    whole periods as equal as they can be (fewer when the window is shorter)."""
    n = max(1, min(LYAP_BLOCKS, record_periods))
    return np.array([len(c) for c in np.array_split(np.arange(record_periods), n)], dtype=np.int64)


def init_outputs(n: int, n_record: int, record_periods: int):
    """Fresh (poincare, stats, status, fail_time) arrays for n trajectories."""
    stats = np.tile(np.array(STATS_START), (n, 1))
    return (np.full((n, n_record, record_periods), np.nan), stats,
            np.zeros(n, np.int32), np.full(n, np.nan))


@dataclass
class RawResult:
    """Raw outputs of a set of trajectories, flat over trajectories."""

    poincare: np.ndarray        # (n, n_record, record_periods)
    stats: np.ndarray           # (n, len(STATS_FIELDS))
    status: np.ndarray          # (n,) int32, codes of STATUS
    fail_time: np.ndarray       # (n,) time of failure, NaN when ok
    final_state: np.ndarray     # (n, 14)
    lle: np.ndarray | None      # (n,) largest Lyapunov exponent per unit t, or None
    lyap_blocks: np.ndarray | None = None   # (n, n_blocks) log growth per block of the window
    final_tangent: np.ndarray | None = None  # (n, 14) aligned tangent vector at the end, when kept

    def as_dict(self) -> dict:
        """The fields by name (shallow: the arrays themselves)."""
        return {f: getattr(self, f) for f in RAW_FIELDS}


#: Field names of :class:`RawResult`, in order.
RAW_FIELDS = tuple(f.name for f in fields(RawResult))
