"""Every label, kind and reason the analysis writes has one glossary entry."""

from __future__ import annotations

import pytest

from bevel_taichi.analysis import bifurcations, decision, glossary, kinds


def test_every_word_written_is_in_the_glossary():
    assert set(bifurcations.KINDS) <= set(glossary.KINDS)
    assert set(kinds.KINDS) <= set(glossary.KINDS)
    assert set(decision.REASONS) == set(glossary.REASONS)
    assert {"chaotic_band", "chaos_onset", "chaos_exit", "grazing"} <= set(glossary.KINDS)
    for label in ("QP", "CH", "UN", "DIV", "fold", "drifting"):
        assert glossary.describe(label)


def test_describe_periods_and_unknown_words():
    assert glossary.describe("P7").startswith("period-7 motion")
    with pytest.raises(KeyError, match="P0"):
        glossary.describe("P0")
    with pytest.raises(KeyError, match="XX"):
        glossary.describe("XX")
