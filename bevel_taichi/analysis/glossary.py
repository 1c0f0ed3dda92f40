"""The words the analysis writes: motion labels, bifurcation kinds and the
reasons of unresolved points, each with its meaning (one place, for the
report, the docs and the tests).

Labels (per grid point):

``P<n>``  period-n motion: the stroboscopic samples repeat after n forcing
          periods (n = 1..max_period);
``QP``    quasi-periodic: zero largest exponent, samples on a closed
          invariant curve (a torus);
``CH``    chaotic: positive largest exponent, resolved against its error;
``UN``    unresolved: the evidence does not decide (see the reasons);
``DIV``   diverged: the state left the divergence bound, or a sample is
          not finite (status 1);
``FAIL``  the integration stopped for another reason (the adaptive method's
          step budget or step underflow: status 2, 3).

Kinds (per located point or interval): see :data:`KINDS`. Reasons (of a
"UN" label): see :data:`REASONS`.
"""

from __future__ import annotations

LABELS = {
    "P<n>": "period-n motion: samples repeat after n forcing periods",
    "QP": "quasi-periodic: zero exponent, samples on a closed invariant curve",
    "CH": "chaotic: positive largest exponent beyond its uncertainty",
    "UN": "unresolved: period test, drift and exponent do not decide",
    "DIV": "diverged: state beyond the divergence bound or not finite",
    "FAIL": "the integration stopped early: step budget or step underflow",
}

KINDS = {
    "period_doubling": "a real Floquet multiplier through -1 (flip): Pn -> P2n",
    "inverse_period_doubling": "P2n -> Pn along the sweep direction",
    "fold": "a real multiplier through +1 (saddle-node): the orbit vanishes, a jump",
    "neimark_sacker": "a complex pair of multipliers through the unit circle: a torus",
    "grazing": "the window minimum of x_n crosses the backlash: contact loss begins or ends",
    "double_sided_onset": "the window minimum of x_n crosses -b: back-side impacts",
    "jump": "a step of the amplitude between two attractors, one side periodic (hysteresis end)",
    "chaos_onset": "a periodic or quasi-periodic attractor turns chaotic",
    "chaos_exit": "a chaotic attractor turns periodic or quasi-periodic",
    "chaotic_band": "an interval of chaos with its periodic windows",
    "period_change": "any other change of motion class",
}

REASONS = {
    "drifting": "the window is still a transient: integrate longer",
    "period_margin": "the period test missed by less than the margin: tighten the "
                     "integration or lengthen the window",
    "negative_nonperiodic": "negative exponent but no period up to max_period: a long "
                            "period or a slow transient",
    "exponent_uncertain": "the exponent's error bar is too wide (or it is unknown)",
    "no_invariant_curve": "zero exponent, but the samples are not on a closed curve",
}


def describe(label: str) -> str:
    """The meaning of a motion label ("P7" reads as P<n>), kind or reason;
    KeyError for a word the analysis does not write."""
    if label.startswith("P") and label[1:].isdigit() and int(label[1:]) >= 1:
        return LABELS["P<n>"].replace("period-n", f"period-{int(label[1:])}")
    for table in (LABELS, KINDS, REASONS):
        if label in table:
            return table[label]
    raise KeyError(f"not a label, kind or reason of the analysis: {label!r}")
