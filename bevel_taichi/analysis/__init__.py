"""Analysis of sweep results (pure numpy, no taichi).

The words it writes (labels P<n>, QP, CH, UN, DIV; the bifurcation kinds;
the reasons of unresolved points) are defined once in ``bevel_taichi.vocabulary``.

``periodicity``: Poincaré samples as points (the shape the period test
reads), the attractor's size and the report order of motion labels. ``impacts``:
Kahraman & Singh (1990) impact regimes from the window minimum of the mesh
deflection, and the signed margins that bracket grazing and the onset of
back-side impacts. ``bifurcations``: label-change brackets along omega
lines and their refinement; ``floquet``: multipliers from monodromy
matrices; ``lyapunov``: Kaplan-Yorke dimension and the exponent with its
block standard error (``with_error``).

Judgements at the samples' own resolution:

``resolution``  ``resolve_period``: the period test relative to the
                attractor's size plus the caller's absolute accuracy, with
                per-point ``drifting`` (still a transient) and
                ``undecided`` (missed by a small margin) flags;
``decision``    ``decide``: P<n>, CH, QP or UN with a reason code from the
                period test, the drift flags and the exponent +- error;
                ``closed_curve``: the invariant-curve test QP needs;
``zero_one``    ``k01``: the 0-1 test for chaos (Gottwald & Melbourne);
``kinds``       ``type_bifurcation``: period_doubling, fold or
                neimark_sacker from the multiplier that crosses, smooth or
                not, with the splitting exponent of a flip;
``locate``      ``locate_bifurcation``: bisection on an orbit's stability, typed;
``bands``       ``chaotic_bands``: chaotic regions along a line as
                intervals with their periodic windows.
``spectra``     ``amplitude_spectrum``: the Hann-windowed amplitude
                spectrum of a series in orders of the mesh frequency.
"""

from .bands import chaotic_bands
from .decision import closed_curve, decide
from .impacts import (
    DOUBLE_SIDED, IMPACT_REGIMES, NO_IMPACT, SINGLE_SIDED, double_sided_margin,
    grazing_margin, impact_regime,
)
from .kinds import splitting_exponent, type_bifurcation
from .locate import locate_bifurcation
from .lyapunov import with_error
from .periodicity import MOTION_ORDER, attractor_size, motion_sort_key, sort_motions
from .resolution import resolve_period
from .zero_one import k01

__all__ = [
    "DOUBLE_SIDED", "IMPACT_REGIMES", "MOTION_ORDER", "NO_IMPACT",
    "SINGLE_SIDED", "attractor_size", "chaotic_bands", "closed_curve", "decide",
    "double_sided_margin", "grazing_margin", "impact_regime", "k01",
    "locate_bifurcation", "motion_sort_key", "resolve_period", "sort_motions",
    "splitting_exponent", "type_bifurcation", "with_error",
]
