"""The one vocabulary: every word any part of the code writes is defined in
:mod:`bevel_taichi.vocabulary`, has a meaning, and every other list of
those words agrees with it."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from bevel_taichi import vocabulary as voc
from bevel_taichi.analysis import bifurcations, decision, glossary, kinds
from bevel_taichi.attractors import multistart
from bevel_taichi.calibration import targets
from bevel_taichi.continuation import special
from bevel_taichi.measure import hysteresis
from bevel_taichi.report import branches, figures
from bevel_taichi.spec import schema

PACKAGE = Path(voc.__file__).parent
#: The packages whose code writes kinds into results.
WRITERS = ("analysis", "measure", "continuation", "attractors")
#: numpy's sorting keyword ``kind=`` is not a located point's kind.
SORTS = ("argsort", "sort")


def _strings(node) -> list[str]:
    """The string constants an expression can evaluate to (a constant or
    either branch of a conditional)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, ast.IfExp):
        return _strings(node.body) + _strings(node.orelse)
    return []


def _written_kinds() -> dict[str, str]:
    """Every literal the writer packages put where a kind goes: a ``"kind"``
    key of a dict literal or subscript, a ``.kind`` attribute, a variable
    named ``kind`` (or ``name`` in the continuation), a ``kind=`` keyword,
    the first argument of ``Bracket``/``SpecialPoint``, and what a function
    named for kinds returns. {kind: first place}."""
    found: dict[str, str] = {}
    for path in sorted(p for w in WRITERS for p in (PACKAGE / w).rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        names = ("kind", "name") if path.parent.name == "continuation" else ("kind",)
        values = []
        for node in ast.walk(tree):
            if isinstance(node, ast.Dict):
                values += [v for k, v in zip(node.keys, node.values)
                           if isinstance(k, ast.Constant) and k.value == "kind"]
            elif isinstance(node, ast.Assign):
                for t in node.targets:
                    if ((isinstance(t, ast.Subscript) and isinstance(t.slice, ast.Constant) and t.slice.value == "kind")
                            or (isinstance(t, ast.Attribute) and t.attr == "kind")
                            or (isinstance(t, ast.Name) and t.id in names)):
                        values.append(node.value)
            elif isinstance(node, ast.Call):
                fn = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
                if fn in ("Bracket", "SpecialPoint") and node.args:
                    values.append(node.args[0])
                if fn not in SORTS:
                    values += [kw.value for kw in node.keywords if kw.arg == "kind"]
            elif isinstance(node, ast.FunctionDef) and ("kind" in node.name or node.name == "_leading"):
                for r in ast.walk(node):
                    if isinstance(r, ast.Return) and r.value is not None:
                        values.append(r.value.elts[0] if isinstance(r.value, ast.Tuple) else r.value)
            for v in values:
                for s in _strings(v):
                    found.setdefault(s, f"{path.relative_to(PACKAGE.parent)}:{v.lineno}")
            values = []
    return found


def test_every_kind_the_code_writes_is_defined_and_described():
    written = _written_kinds()
    assert {"branch_point", "chaotic_band", "fold", "grazing", "jump"} <= set(written)   # the scan sees them
    unknown = {k: where for k, where in written.items() if k not in voc.KIND}
    assert not unknown, f"kinds written but not in the vocabulary: {unknown}"
    for k in written:
        assert glossary.describe(k) == voc.KIND[k].text


def test_the_continuation_test_functions_and_the_sweep_label_changes_are_known_kinds():
    assert set(special.indicators(np.eye(3)[None])) | {"grazing", "branch_point"} == set(voc.CONTINUATION_KINDS)
    labels = ["P1", "P2", "P4", "P3", "QP", "CH", "UN"]
    changes = {bifurcations.label_kind(a, b) for a in labels for b in labels} - {None}
    assert changes <= set(voc.BRACKET_KINDS)
    typed = {kinds.type_bifurcation(np.array([m, 0.1]))["kind"] for m in (-0.999, 0.999, 0.7 + 0.7j)}
    assert typed == set(voc.MULTIPLIER_KINDS)


def test_branch_point_has_a_glossary_entry():
    assert "branches cross" in glossary.describe("branch_point")


def test_every_list_is_derived_from_the_one_table():
    assert schema.BIFURCATION_KINDS == voc.kinds("sweep") == tuple(figures.KIND_MARKERS) == tuple(figures.KIND_GLYPHS)
    assert schema.CONTINUATION_KINDS == voc.kinds("continuation") == tuple(branches.KIND_STYLE)
    assert set(bifurcations.KINDS) | {"fold", "neimark_sacker"} == set(voc.SWEEP_KINDS)
    assert set(kinds.KINDS) == {"period_doubling", "fold", "neimark_sacker"}
    assert set(hysteresis._JUMP_KINDS) == set(multistart._MOTION_KINDS) == set(voc.kinds("attractors"))
    assert set(targets._IMPACT_KINDS) == {"grazing", "double_sided_onset"}
    assert decision.REASONS == tuple(glossary.REASONS) == tuple(voc.REASONS)
    assert set(glossary.KINDS) == set(voc.KIND)
    assert figures.MOTION_PALETTE == voc.MOTION_COLOURS


def test_every_kind_has_text_and_the_report_styles_it():
    for k in voc.KINDS:
        assert k.text and k.sources, k
        if "sweep" in k.sources:
            assert k.marker and k.glyph, k
        if "continuation" in k.sources:
            assert k.marker and k.colour, k
    # one marker per kind on every figure: the sweep's and the continuation's never disagree
    assert all(figures.KIND_MARKERS[k] == branches.KIND_STYLE[k][0]
               for k in set(figures.KIND_MARKERS) & set(branches.KIND_STYLE))
    with pytest.raises(ValueError, match="unknown source"):
        voc.kinds("report")


@pytest.mark.parametrize(("label", "n"), [("P1", 1), ("P12", 12), ("P0", 0), ("P", 0), ("QP", 0), ("CH", 0),
                                          ("", 0), ("P1, impacting", 0), ("P2x", 0), (np.str_("P4"), 4)])
def test_period_of_reads_only_period_labels(label, n):
    assert voc.period_of(label) == n
    assert voc.is_periodic(label) == (n >= 1)
    assert bifurcations.period_of(label) == n


def test_motion_groups_read_periods_through_the_one_parser():
    assert [figures.motion_group(c) for c in ("P1", "P3", "P4", "P16", "P0", "QP", "DIV", "", "odd")] == \
        ["P1", "P3", "P4", "P9+", "UN", "QP", "DIV/FAIL", "DIV/FAIL", "UN"]
