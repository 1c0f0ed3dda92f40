"""Taichi's source-position messages, built once per position.

While Taichi 1.7 turns a kernel's Python AST into its IR, it builds for
every node it visits the message a compile error there would show
(``ASTTransformerContext.get_pos_info``: the file and line, the source
lines with a caret line under the node, each wrapped by a new
``textwrap.TextWrapper``), whether or not an error follows. The kernels
here are variants over the same source, so the same messages are built
over and over: the quick start asks for 8,889 of them, 695 distinct, and
building them took a third of Taichi's AST transform of its kernels
(benchmarks/NOTES.md, section 55).

:func:`install` keeps each message Taichi builds, keyed by every input
the message is made of, and hands back the kept one when the same inputs
come again: the same strings, so the same kernels, offline-cache keys and
error messages.
"""

from __future__ import annotations

__all__ = ["install", "position_key"]

#: Statements whose message spans their header only, up to the first line
#: of their body (as ``get_pos_info`` writes it).
_COMPOUND = ("For", "While", "FunctionDef", "If")


def position_key(ctx, node) -> tuple:
    """Everything ``get_pos_info(ctx, node)`` reads: the file, the line
    offset, the function's name, the indent, the node's line and column
    span (with its body's first line for a compound statement) and the
    source lines it covers."""
    body = node.body[0].lineno if type(node).__name__ in _COMPOUND else None
    return (ctx.file, ctx.lineno_offset, ctx.func.func.__name__, ctx.indent, node.lineno, node.end_lineno,
            node.col_offset, node.end_col_offset, body, tuple(ctx.src[node.lineno - 1:node.end_lineno]))


def install() -> None:
    """Replace ``ASTTransformerContext.get_pos_info`` by one that keeps its
    messages (module docs); a second call does nothing, and neither does a
    Taichi without that function. A context or node without the expected
    fields goes to Taichi's own function."""
    try:
        from taichi.lang.ast.ast_transformer_utils import ASTTransformerContext
    except ImportError:
        return
    built = getattr(ASTTransformerContext, "get_pos_info", None)
    if built is None or hasattr(built, "taichi_get_pos_info"):
        return
    messages: dict[tuple, str] = {}

    def get_pos_info(self, node):
        try:
            key = position_key(self, node)
        except (AttributeError, IndexError, TypeError):
            return built(self, node)
        message = messages.get(key)
        if message is None:
            message = messages[key] = built(self, node)
        return message

    get_pos_info.taichi_get_pos_info = built
    get_pos_info.messages = messages
    ASTTransformerContext.get_pos_info = get_pos_info
