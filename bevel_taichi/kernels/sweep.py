"""Taichi sweep kernels: many trajectories of the model integrated at once.

Two kernel families share one right-hand side (:mod:`.rhs`), one stage loop
and one end-of-period block (:mod:`.stages`) and read their method from a
Butcher tableau (:mod:`.tableaus`): a tableau without an error estimate runs
in :func:`~.fixed.fixed_step_kernel`, an embedded pair in
:func:`~.adaptive.adaptive_kernel` (:func:`kernel_family` picks). In both,
``lanes`` trajectories run in one thread as ``ti.types.vector(lanes)``
values (:mod:`.lanes`).

Both integrate ``n_periods`` periods starting at global period ``period0``
and leave the state in ``state``, so a sweep runs in chunks of periods
between launches (progress, Ctrl-C). Observers, only inside the recording
window (periods >= ``transient``):

* ``poincare[i, r, k]``: variable ``rec_codes[r]`` at t = (transient + k) T;
* ``stats[i]``: accumulators over the window, columns
  :data:`~bevel_taichi.layout.STATS_FIELDS`.

Built with ``tangent=True`` a kernel also carries one tangent vector per
trajectory (``tangent`` array) through the same stages, using the exact
piecewise Jacobian (:func:`.rhs.tangent`). With ``renormalize`` set it is
rescaled to unit length at every period end and, from period ``lyap_from``
on, ``log`` of its growth is added to ``lyap[i]`` (Benettin's method); with
``renormalize`` off it is left to grow (monodromy columns).

``status[i]`` is a code from :data:`~bevel_taichi.layout.STATUS` (errors
are data, not exceptions): a trajectory whose |state|_1 leaves ``bound`` or
turns non-finite is marked, its time stored in ``fail_time[i]``, and its
outputs are masked by the caller.

The result layout (status codes, statistics columns, record codes) lives in
:mod:`bevel_taichi.layout`, which imports no Taichi.
"""

from .adaptive import adaptive_kernel
from .fixed import fixed_step_kernel, trace_kernel
from .lanes import forcing_table
from .tableaus import ButcherTableau

__all__ = ["adaptive_kernel", "fixed_step_kernel", "forcing_table", "kernel_family", "trace_kernel"]


def kernel_family(tableau: ButcherTableau):
    """The kernel builder that runs ``tableau``: the adaptive kernel for an
    embedded pair (``b_error`` set), the fixed-step kernel otherwise."""
    return adaptive_kernel if tableau.adaptive else fixed_step_kernel
