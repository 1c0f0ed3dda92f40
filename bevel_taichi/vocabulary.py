"""The words the results are written in, each defined once.

Every motion label family, every kind of located point and every reason of
an unresolved point lives here with its meaning; the kinds also carry how
they are found, where their records are written, and their marker, text
glyph and colour in the report. Every other list of these words (the
spec's allowed kinds, the report's marker tables, the sets the measurement
filters by, the glossary) is derived from the tables below, so a word
cannot be written by one part of the code and be unknown to another.
Plain Python (no numpy, no Taichi), so anything may import it.

Motion labels (one per grid point):

``P<n>``  period-n motion: the stroboscopic samples repeat after n forcing
          periods (n = 1..max_period); :func:`period_of` is the one parser;
``QP``    quasi-periodic: zero largest exponent, samples on a closed
          invariant curve (a torus);
``CH``    chaotic: positive largest exponent, resolved against its error;
``UN``    unresolved: the evidence does not decide (see :data:`REASONS`);
``DIV``   diverged: the state left the divergence bound, or a sample is
          not finite (status 1);
``FAIL``  the integration stopped for another reason (the adaptive method's
          step budget or step underflow: status 2, 3).

Kinds of located points: :data:`KINDS`. Each is written to one or more
places (:attr:`Kind.sources`):

``sweep``         the summary's ``bifurcations`` (located along a sweep line);
``attractors``    the summary's ``attractor_switches`` (a change of attractor
                  whose left attractor coexists beyond it, moved there by the
                  multi-start grouping);
``bands``         the summary's ``chaotic_bands``;
``continuation``  the special points of ``bevel-taichi continue``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["ATTRACTOR_KINDS", "BRACKET_KINDS", "CONTACT_KINDS", "CONTINUATION_KINDS", "KIND", "KINDS", "LABELS",
           "MAX_COLOURED_PERIOD", "MOTION_COLOURS", "MULTIPLIER_KINDS", "OKABE_ITO", "REASONS", "SOURCES",
           "SWEEP_KINDS", "TOL", "Kind", "describe", "is_periodic", "kinds", "period_of"]

#: Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple,
#: orange, sky blue, yellow, black; distinguishable under colour-vision deficiency.
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

#: Motion label families and their meaning ("P<n>" stands for P1, P2, ...).
LABELS = {
    "P<n>": "period-n motion: samples repeat after n forcing periods",
    "QP": "quasi-periodic: zero exponent, samples on a closed invariant curve",
    "CH": "chaotic: positive largest exponent beyond its uncertainty",
    "UN": "unresolved: period test, drift and exponent do not decide",
    "DIV": "diverged: state beyond the divergence bound or not finite",
    "FAIL": "the integration stopped early: step budget or step underflow",
}

#: Paul Tol's colour-blind-safe schemes (bright, muted, vibrant: personal.sron.nl/~pault), the
#: colours the motion palette takes beside Okabe-Ito's.
TOL = {"sand": "#DDCC77", "wine": "#882255", "indigo": "#332288", "red": "#CC3311", "orange": "#EE7733"}

#: The colour of each group of motion labels in every figure: each period up
#: to P8 its own colour (the P4 -> P8 cascade shows), every longer period one
#: group (P9+), QP and CH. Chaos is black, told apart from every period by
#: lightness alone. Picked from Okabe-Ito and Tol so that, under simulated
#: protanopia, deuteranopia and tritanopia (Machado et al. 2009) as in normal
#: vision, any two colours (and white) differ by at least 15 CIELAB units
#: (12 for the DIV/FAIL grey, whose points the diagram also marks by a
#: cross). Unresolved points are light grey and failed ones mid grey: the
#: eye reads them as "no answer", not as a regime.
MOTION_COLOURS = {"P1": OKABE_ITO[0], "P2": OKABE_ITO[5], "P3": OKABE_ITO[2], "P4": OKABE_ITO[4],
                  "P5": TOL["sand"], "P6": TOL["orange"], "P7": TOL["indigo"], "P8": TOL["red"],
                  "P9+": TOL["wine"], "QP": OKABE_ITO[3], "CH": OKABE_ITO[7], "UN": "#c8c8c8",
                  "DIV/FAIL": "#707070"}
#: The longest period with a colour of its own; longer ones share "P9+".
MAX_COLOURED_PERIOD = 8

#: Why a point is unresolved (the ``reason`` of a "UN" label), in the order
#: the decision tests them.
REASONS = {
    "drifting": "the window is still a transient: integrate longer",
    "period_margin": "the period test missed by less than the margin: tighten the "
                     "integration or lengthen the window",
    "negative_nonperiodic": "negative exponent but no period up to max_period: a long "
                            "period or a slow transient",
    "exponent_uncertain": "the exponent's error bar is too wide (or it is unknown)",
    "no_invariant_curve": "zero exponent, but the samples are not on a closed curve",
}

_PERIODIC = re.compile(r"P([0-9]+)")


def period_of(label) -> int:
    """n of a "Pn" motion label (n >= 1), 0 for any other label."""
    m = _PERIODIC.fullmatch(str(label))
    return int(m.group(1)) if m else 0


def is_periodic(label) -> bool:
    """Whether ``label`` is a period-n label P1, P2, ..."""
    return period_of(label) >= 1


@dataclass(frozen=True)
class Kind:
    """One kind of located point.

    ``located_by``: how a sweep finds it: ``contact`` (a sign change of a
    contact margin), ``labels`` (a change of motion label), ``amplitude``
    (a step of the amplitude between attractors), ``multipliers`` (only by
    typing a bracket's Floquet multipliers); None where no sweep writes it.
    ``crossing``: the Floquet multiplier that crosses the unit circle, where
    the multipliers type it ("+1", "-1" or "pair"). ``continuation``: its
    place among the continuation's special-point kinds (the order of its
    test functions), None where the continuation does not write it.
    ``marker`` (matplotlib), ``glyph`` (text, the located-points table) and
    ``colour`` (the continuation's branch diagram) are None where the report
    has none for it.
    """

    name: str
    text: str
    located_by: str | None = None
    crossing: str | None = None
    bands: bool = False
    continuation: int | None = None
    marker: str | None = None
    glyph: str | None = None
    colour: str | None = None

    @property
    def sources(self) -> frozenset[str]:
        """Where its records are written (module docs)."""
        out = set()
        if self.located_by is not None:
            out.add("sweep")
        if self.located_by in ("labels", "amplitude", "multipliers"):
            out.add("attractors")
        if self.bands:
            out.add("bands")
        if self.continuation is not None:
            out.add("continuation")
        return frozenset(out)


#: Every kind, in the order the spec and the report list them.
KINDS: tuple[Kind, ...] = (
    Kind("grazing", "the window minimum of x_n crosses the backlash: contact loss begins or ends",
         located_by="contact", continuation=3, marker="^", glyph="▲", colour=OKABE_ITO[4]),
    Kind("double_sided_onset", "the window minimum of x_n crosses -b: back-side impacts",
         located_by="contact", marker="v", glyph="▼"),
    Kind("jump", "a step of the amplitude between two attractors, one side periodic (hysteresis end)",
         located_by="amplitude", marker="X", glyph="✖"),
    Kind("period_doubling", "a real Floquet multiplier through -1 (flip): Pn -> P2n",
         located_by="labels", crossing="-1", continuation=1, marker="D", glyph="◆", colour=OKABE_ITO[2]),
    Kind("inverse_period_doubling", "P2n -> Pn along the sweep direction",
         located_by="labels", marker="d", glyph="♦"),
    Kind("chaos_onset", "a periodic or quasi-periodic attractor turns chaotic",
         located_by="labels", marker=">", glyph="▶"),
    Kind("chaos_exit", "a chaotic attractor turns periodic or quasi-periodic",
         located_by="labels", marker="<", glyph="◀"),
    Kind("period_change", "any other change of motion class",
         located_by="labels", marker="o", glyph="●"),
    Kind("fold", "a real multiplier through +1 (saddle-node): the orbit vanishes, a jump",
         located_by="multipliers", crossing="+1", continuation=0, marker="s", glyph="■", colour=OKABE_ITO[1]),
    Kind("neimark_sacker", "a complex pair of multipliers through the unit circle: a torus",
         located_by="multipliers", crossing="pair", continuation=2, marker="*", glyph="★", colour=OKABE_ITO[3]),
    Kind("chaotic_band", "an interval of chaos with its periodic windows", bands=True),
    Kind("branch_point", "a real multiplier through +1 where the branch does not turn: two branches cross",
         continuation=4, marker="X", colour=OKABE_ITO[7]),
)

KIND = {k.name: k for k in KINDS}


def kinds(source: str) -> tuple[str, ...]:
    """The names of the kinds written to ``source`` (module docs), in the
    order of :data:`KINDS` (the continuation's: its own order)."""
    if source not in SOURCES:
        raise ValueError(f"unknown source {source!r}; one of {', '.join(SOURCES)}")
    chosen = [k for k in KINDS if source in k.sources]
    if source == "continuation":
        chosen.sort(key=lambda k: k.continuation)
    return tuple(k.name for k in chosen)


SOURCES = ("sweep", "attractors", "bands", "continuation")

#: The kinds a sweep writes to ``bifurcations`` (the spec's sweep point kinds).
SWEEP_KINDS = kinds("sweep")
#: The special-point kinds of the continuation.
CONTINUATION_KINDS = kinds("continuation")
#: Sweep kinds found from a bracket of labels, contact margins or amplitudes
#: (the rest only by typing a bracket's multipliers).
BRACKET_KINDS = tuple(k for k in SWEEP_KINDS if KIND[k].located_by != "multipliers")
#: Sweep kinds the Floquet multipliers type.
MULTIPLIER_KINDS = tuple(k for k in SWEEP_KINDS if KIND[k].crossing is not None)
#: Sweep kinds that are changes of contact (not of attractor).
CONTACT_KINDS = tuple(k for k in SWEEP_KINDS if KIND[k].located_by == "contact")
#: Sweep kinds that are changes of attractor: a jump of the sweep may stand
#: on one, and the multi-start grouping may move one to ``attractor_switches``.
ATTRACTOR_KINDS = kinds("attractors")


def describe(word: str) -> str:
    """The meaning of a motion label ("P7" reads as P<n>), kind or reason;
    KeyError for a word the results are not written in."""
    n = period_of(word)
    if n >= 1:
        return LABELS["P<n>"].replace("period-n", f"period-{n}")
    if word in LABELS:
        return LABELS[word]
    if word in KIND:
        return KIND[word].text
    if word in REASONS:
        return REASONS[word]
    raise KeyError(f"not a label, kind or reason of the analysis: {word!r}")
