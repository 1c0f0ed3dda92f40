"""Progress bars of long runs, on stderr (stdout is for the tool's output).

One small module below every workflow, so the sweep, the representative
points and the basins show the same bar without importing one another.
"""

from __future__ import annotations

import sys

__all__ = ["progress_bar"]


def progress_bar(total: int | None, initial: int, quiet: bool, label: str):
    """A tqdm bar counting trajectory-periods (None when ``quiet``)."""
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="traj·period", unit_scale=True, desc=label,
                file=sys.stderr, mininterval=0.5, dynamic_ncols=True)
