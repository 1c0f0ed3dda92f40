"""The motion palette is colour-vision-deficiency safe: any two of its
colours, and each against the white page, stay apart under simulated
protanopia, deuteranopia and tritanopia (Machado, Oliveira & Fernandes 2009,
severity 1, applied to linear sRGB) as in normal vision, by the CIE 1976
colour difference in CIELAB (D65)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from bevel_taichi import vocabulary
from bevel_taichi.report import figures

#: Machado et al. (2009), severity 1.0.
DEFICIENCIES = {
    "normal": np.eye(3),
    "protanopia": np.array([[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216],
                            [-0.003882, -0.048116, 1.051998]]),
    "deuteranopia": np.array([[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413],
                              [-0.011820, 0.042940, 0.968881]]),
    "tritanopia": np.array([[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602],
                            [0.004733, 0.691367, 0.303900]]),
}
SRGB_TO_XYZ = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
WHITE_D65 = np.array([0.95047, 1.0, 1.08883])
#: The least CIELAB difference between two colours of the palette (or one and white) in every vision.
MIN_DIFFERENCE = 15.0
#: The failed points' grey (the diagram marks them by a cross as well).
MIN_FAILED_DIFFERENCE = 12.0
#: Chaos against the longer periods it follows in a cascade: far apart (black against colours).
MIN_CHAOS_DIFFERENCE = 30.0


def linear(colour: str) -> np.ndarray:
    c = np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def lab(rgb: np.ndarray) -> np.ndarray:
    xyz = SRGB_TO_XYZ @ np.clip(rgb, 0, 1) / WHITE_D65
    f = np.where(xyz > 216 / 24389, np.cbrt(xyz), (24389 / 27 * xyz + 16) / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def difference(a: str, b: str) -> float:
    """The least CIE76 difference of ``a`` and ``b`` over the four visions."""
    return min(float(np.linalg.norm(lab(m @ linear(a)) - lab(m @ linear(b)))) for m in DEFICIENCIES.values())


def test_the_difference_is_the_cie76_distance():
    assert difference("#000000", "#FFFFFF") == pytest.approx(100.0, abs=0.01)
    assert difference("#0072B2", "#0072B2") == 0.0
    # red and green, far apart to normal vision, come close to a deuteranope
    assert difference("#FF0000", "#00AA00") < 0.5 * np.linalg.norm(lab(linear("#FF0000")) - lab(linear("#00AA00")))


def test_every_pair_of_motion_colours_stays_apart_in_every_vision():
    colours = dict(figures.MOTION_PALETTE, page="#FFFFFF")
    least = {(a, b): difference(colours[a], colours[b]) for a, b in itertools.combinations(colours, 2)}
    close = {pair: round(d, 1) for pair, d in least.items()
             if d < (MIN_FAILED_DIFFERENCE if "DIV/FAIL" in pair else MIN_DIFFERENCE)}
    assert not close


def test_each_period_up_to_p8_has_its_own_colour_and_longer_ones_share_one():
    groups = [figures.motion_group(f"P{n}") for n in range(1, 30)]
    assert groups[:8] == [f"P{n}" for n in range(1, 9)]
    assert set(groups[8:]) == {"P9+"} and vocabulary.MAX_COLOURED_PERIOD == 8
    assert len(set(figures.MOTION_PALETTE.values())) == len(figures.MOTION_PALETTE)
    for n in range(4, 9):
        assert difference(figures.MOTION_PALETTE["CH"], figures.MOTION_PALETTE[f"P{n}"]) >= MIN_CHAOS_DIFFERENCE
    assert difference(figures.MOTION_PALETTE["CH"], figures.MOTION_PALETTE["P9+"]) >= MIN_CHAOS_DIFFERENCE
