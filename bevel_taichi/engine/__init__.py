"""Running trajectories on a Taichi backend.

* :mod:`.backend` -- :func:`init` (the one place ``ti.init`` is called,
  never at import time), lanes, compile options, :func:`backend_info`;
* :mod:`.runner` -- :class:`Batch`, :class:`Runner`, :func:`integrate`,
  :func:`integrate_rows`, :func:`extend_rows` and continuation runs
  (:func:`integrate_line`: one line of them);
* :mod:`.launch` -- :class:`~.launch.Launcher`, the Runner's kernel calls
  after the first set directly, without Taichi's per-call argument walk;
* :mod:`.positions` -- Taichi's source-position messages built once per
  position (:func:`.positions.install`, called by :func:`init`);
* :mod:`.variational` -- :func:`monodromy`, :func:`lyapunov_spectra` (and
  :func:`lyapunov_spectrum` of one trajectory) and :func:`trace`.

``from bevel_taichi import engine; engine.integrate_rows(...)`` reaches them
all from here.
"""

from .backend import (ARCHS, LANES, backend_info, compile_options, compile_options_set, ensure, init, lanes,
                      lanes_set, taichi_version)
from .runner import (Batch, Integration, Runner, extend_rows, finish_batch, initial_states, integrate, integrate_line,
                     integrate_rows, reporting)
from .variational import MONODROMY_BLOCK, lyapunov_spectra, lyapunov_spectrum, monodromy, trace

__all__ = ["ARCHS", "LANES", "MONODROMY_BLOCK", "Batch", "Integration", "Runner", "backend_info",
           "compile_options", "compile_options_set", "ensure", "extend_rows", "finish_batch", "init",
           "initial_states", "integrate", "integrate_line", "integrate_rows", "lanes", "lanes_set", "lyapunov_spectra",
           "lyapunov_spectrum",
           "monodromy", "reporting", "taichi_version", "trace"]
