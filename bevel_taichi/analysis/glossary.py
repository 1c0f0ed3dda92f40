"""The words the analysis writes, with their meaning, as plain tables.

The definitions live in :mod:`bevel_taichi.vocabulary`; this module shows
them as the dicts the report, the docs and the tests read: ``LABELS``
(motion label families), ``KINDS`` (every kind of located point) and
``REASONS`` (of a "UN" label), each word -> its meaning.
"""

from __future__ import annotations

from .. import vocabulary
from ..vocabulary import LABELS, REASONS, describe

KINDS = {k.name: k.text for k in vocabulary.KINDS}

__all__ = ["KINDS", "LABELS", "REASONS", "describe"]
