"""Analysis of sweep results (pure numpy, no taichi).

``periodicity``: motion classification from Poincaré samples (P1, P2, ...,
QP, CH, DIV) by a tolerance-based period test and the largest Lyapunov
exponent, with a sample-based chaos test as fallback. ``impacts``:
Kahraman & Singh (1990) impact regimes from the window minimum of the mesh
deflection, and the signed margins that bracket grazing and the onset of
back-side impacts.
"""

from .impacts import (
    DOUBLE_SIDED, IMPACT_REGIMES, NO_IMPACT, SINGLE_SIDED, double_sided_margin,
    grazing_margin, impact_regime,
)
from .periodicity import (
    MOTION_ORDER, SAMPLE_CHAOS_THRESHOLD, attractor_size, classify, detect_period,
    motion_sort_key, sample_lyapunov, sort_motions,
)

__all__ = [
    "DOUBLE_SIDED", "IMPACT_REGIMES", "MOTION_ORDER", "NO_IMPACT", "SAMPLE_CHAOS_THRESHOLD",
    "SINGLE_SIDED", "attractor_size", "classify", "detect_period", "double_sided_margin",
    "grazing_margin", "impact_regime", "motion_sort_key", "sample_lyapunov", "sort_motions",
]
