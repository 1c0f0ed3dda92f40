"""Taichi's source-position messages kept once per position
(engine.positions): every message handed back must be the one Taichi's own
function builds for that node, a repeated position must not be built
again, and a compile error must still show Taichi's full message."""

import numpy as np
import pytest
import taichi as ti
from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext

from bevel_taichi.engine import positions


@ti.func
def _clamp(x: ti.f64, b: ti.f64) -> ti.f64:
    y = x
    if x > b:
        y = b
    return y


def _kernel():
    """A fresh kernel object over the same source each call (a for loop, an
    if, a ti.func: the compound statements whose messages span a header)."""
    @ti.kernel
    def clamped(a: ti.types.ndarray(dtype=ti.f64, ndim=1), b: ti.f64):
        for i in range(a.shape[0]):
            if a[i] > 0.0:
                a[i] = _clamp(a[i], b)
    return clamped


def test_every_message_is_taichis_own_and_a_repeat_is_kept(monkeypatch):
    kept = ASTTransformerContext.get_pos_info
    assert hasattr(kept, "taichi_get_pos_info"), "bevel_taichi.init installs the kept messages"
    built = kept.taichi_get_pos_info
    calls, mismatches = [], []

    def checked(self, node):
        message = kept(self, node)
        calls.append(positions.position_key(self, node))
        if message != built(self, node):
            mismatches.append((type(node).__name__, node.lineno))
        return message

    monkeypatch.setattr(ASTTransformerContext, "get_pos_info", checked)
    for _ in range(2):
        a = np.array([-1.0, 0.5, 3.0])
        _kernel()(a, 2.0)
        assert a.tolist() == [-1.0, 0.5, 2.0]
    assert calls and not mismatches
    assert len(set(calls)) <= len(calls) // 2, "the second kernel's positions are the first's"
    assert all(key in kept.messages for key in calls)


def test_a_compile_error_shows_taichis_message():
    @ti.kernel
    def broken(a: ti.types.ndarray(dtype=ti.f64, ndim=1)):
        for i in range(a.shape[0]):
            a[i] = undefined_name  # noqa: F821

    with pytest.raises(ti.TaichiCompilationError) as err:
        broken(np.zeros(2))
    text = str(err.value)
    assert "a[i] = undefined_name" in text and "^" in text and "in broken" in text
