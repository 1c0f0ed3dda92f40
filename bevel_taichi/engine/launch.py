"""Kernel launches that skip Taichi's per-call argument walk.

Every call of a Taichi kernel from Python (``Kernel.__call__``, Taichi 1.7)
looks up the kernel's template instance from all its arguments, walks each
argument's annotation to convert and set it, and asks the compilation
manager for the compiled kernel: about 0.2 ms per call of this project's
16-argument sweep kernels, against about 0.06 ms for the launch itself. A
continuation sweep launches short windows thousands of times, so on the
quick start that walk was a third of the kernel time (benchmarks/NOTES.md,
section 53).

A :class:`Launcher` makes its first call through Taichi's own path, which
compiles (or loads) the kernel and checks every argument, and records what
that call passed: which arguments are arrays (dtype and dimension count),
floats and integers. Later calls whose arguments are of the same kinds set
the same argument slots directly, an array by its data pointer, byte size
and shape exactly as Taichi sets a C-contiguous numpy array, and launch the
same compiled kernel: the same work on the same bits. Any other call (an
array of another dtype or dimension count, or not C-contiguous; another
Taichi program after a reset; a kernel with template, vector or return
values; an arch other than the CPU) goes through Taichi's path, and so does
every call with ``BEVEL_TAICHI_DIRECT_LAUNCH=0``.
"""

from __future__ import annotations

import inspect
import os
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Launcher"]

_ARRAY, _FLOAT, _INT = "array", "float", "int"


@dataclass
class _Plan:
    """What a direct launch needs: the Taichi program and compiled kernel of
    the recorded call, and one (kind, dtype, ndim) per argument."""

    program: object
    kernel: object        # Taichi's C++ kernel (it makes launch contexts)
    compiled: object      # its compiled data, as the compilation manager returns it
    slots: tuple
    #: Per argument slot, the last array passed and its data pointer (numpy's
    #: ``ctypes.data`` costs more than setting the slot). The reference kept
    #: here also keeps the pointer valid: numpy refuses to resize an array
    #: in place while another reference to it exists.
    last: dict = field(default_factory=dict)

    def pointer(self, slot: int, array: np.ndarray) -> int:
        """The data pointer of ``array``, passed in ``slot``."""
        seen = self.last.get(slot)
        if seen is not None and seen[0] is array:
            return seen[1]
        pointer = array.ctypes.data
        self.last[slot] = (array, pointer)
        return pointer


class Launcher:
    """``kernel`` (a Taichi kernel, or a function wrapping one with
    ``functools.wraps``) called with direct launches after its first call;
    see the module docs."""

    def __init__(self, kernel):
        self.kernel = kernel
        self._plan: _Plan | None = None
        self._enabled = os.environ.get("BEVEL_TAICHI_DIRECT_LAUNCH", "1") != "0"
        #: Calls launched directly and through Taichi's path.
        self.direct = self.through_taichi = 0

    def __call__(self, *args):
        plan = self._plan
        context = _context(plan, args) if plan is not None else None
        if context is not None:
            plan.program.launch_kernel(plan.compiled, context)
            self.direct += 1
            return None
        self.through_taichi += 1
        result = self.kernel(*args)
        if self._enabled:
            self._plan = _record(self.kernel, args)
        return result


def _record(kernel, args) -> _Plan | None:
    """The plan of a call of ``kernel`` with ``args`` that Taichi has just
    launched, or None where direct launches do not apply."""
    import taichi as ti
    from taichi.lang import impl
    from taichi.types import primitive_types
    from taichi.lang.enums import AutodiffMode
    from taichi.types import ndarray_type

    primal = getattr(inspect.unwrap(kernel, stop=lambda f: hasattr(f, "_primal")), "_primal", None)
    if (primal is None or primal.return_type is not None or primal.has_print
            or primal.autodiff_mode != AutodiffMode.NONE or len(args) != len(primal.arguments)
            or impl.current_cfg().arch not in (ti.x64, ti.arm64)):
        return None
    slots = []
    for argument, value in zip(primal.arguments, args):
        slot = _slot(argument.annotation, value, primitive_types, ndarray_type)
        if slot is None:
            return None
        slots.append(slot)
    program = impl.get_runtime().prog
    cpp = primal.compiled_kernels[primal.ensure_compiled(*args)]
    compiled = program.compile_kernel(program.config(), program.get_device_caps(), cpp)
    return _Plan(program, cpp, compiled, tuple(slots))


def _slot(annotation, value, primitive_types, ndarray_type) -> tuple | None:
    """(kind, dtype, ndim) of one argument, or None for an annotation that
    direct launches do not set (templates, vectors, structs, unsigned)."""
    if id(annotation) in primitive_types.real_type_ids:
        return (_FLOAT, None, None)
    if id(annotation) in primitive_types.integer_type_ids:
        from taichi.lang.util import cook_dtype
        from taichi.types.utils import is_signed

        return (_INT, None, None) if is_signed(cook_dtype(annotation)) else None
    if (isinstance(annotation, ndarray_type.NdarrayType) and isinstance(value, np.ndarray)
            and (annotation.dtype is None or id(annotation.dtype) in primitive_types.type_ids)
            and value.flags.c_contiguous):
        return (_ARRAY, value.dtype, value.ndim)
    return None


def _context(plan: _Plan, args):
    """A launch context with ``args`` set in the plan's slots, or None when
    an argument is not of its slot's kind or Taichi runs another program."""
    if _runtime().prog is not plan.program or len(args) != len(plan.slots):
        return None
    context = plan.kernel.make_launch_context()
    for i, ((kind, dtype, ndim), value) in enumerate(zip(plan.slots, args)):
        index = (i,)
        if kind is _ARRAY:
            if (type(value) is not np.ndarray or value.dtype != dtype or value.ndim != ndim
                    or not value.flags.c_contiguous):
                return None
            context.set_arg_external_array_with_shape(index, plan.pointer(i, value), value.nbytes, value.shape, 0)
        elif kind is _FLOAT:
            if not isinstance(value, (float, int, np.floating, np.integer)):
                return None
            context.set_arg_float(index, float(value))
        else:
            if not isinstance(value, (int, np.integer)):
                return None
            context.set_arg_int(index, int(value))
    return context


def _runtime():
    """Taichi's Python runtime (a new one after each reset)."""
    from taichi.lang import impl

    return impl.get_runtime()
