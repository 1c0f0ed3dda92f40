"""The kernels' source text, held as the process imported it.

Taichi compiles a ``ti.kernel`` or ``ti.func`` from its Python source, read
when it first compiles (``inspect.getsourcelines``, through
:mod:`linecache`), not when its module was imported. The kernels here
compile lazily, one variant at a time (tangent, located, shared
parameters), so a long run compiles some of them minutes or hours after the
import. Were the file edited or reinstalled meanwhile, Taichi would read
the new file at the old function's line numbers: another function's text,
a wrong kernel, or a compile error (a ``ti.func`` whose parsed arguments do
not match its signature fails an assertion in Taichi's ``build_FunctionDef``).

:func:`pin` stores a module's text in :mod:`linecache` with no modification
time, the form :func:`linecache.checkcache` leaves alone, so every compile
in the process reads the code that the process runs.
"""

from __future__ import annotations

import linecache

__all__ = ["pin"]


def pin(path: str) -> None:
    """Hold the source file at ``path`` (a module's ``__file__``) in
    :mod:`linecache` as it is now, for the rest of the process. Call it
    from the module's top level, so that the text is the one just imported."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    linecache.cache[path] = (len(text), None, text.splitlines(keepends=True), path)
