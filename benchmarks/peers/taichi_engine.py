"""This project's Taichi kernel, through ``engine.Runner`` (the code path of a
real run, as benchmarks/bench_engine.py uses it): batch, transient plus
recorded window, observers on. ``lanes`` sets the Runner's trajectories per
thread (``BEVEL_TAICHI_LANES``; the shipped CPU value is
``engine.LANES["cpu"]``).

Also here: :func:`reference_rk45` (the project's adaptive Dormand–Prince
kernel at a tight tolerance, the reference for the adaptive contenders) and
:func:`fixed_dopri5` (the fixed-step kernel run with the Dormand–Prince
tableau, the reference for scipy's fixed-step-equivalent RK45).
"""

from __future__ import annotations

import functools
import os
import time

import numpy as np

from .common import Out, Problem

NAME = "taichi engine.Runner"


def available() -> str:
    try:
        import taichi  # noqa: F401
    except ImportError as exc:
        return f"taichi not installed ({exc})"
    return ""


def study_for(p: Problem, method: str = "rk4", **integration):
    import bevel_taichi as bt

    return bt.load_study({"name": "bench_peers", "sweep": {"omega": [1.0]}, "record": ["x_n"],
                          "integration": {"method": method, "steps_per_period": p.steps_per_period,
                                          "transient_periods": p.transient,
                                          "record_periods": p.record,
                                          "divergence_bound": p.bound, **integration}})


class Contender:
    """The Runner path with ``lanes`` trajectories per thread. ``impacts``
    off builds the fixed-step kernel without the impact observers
    (layout.IMPACT_FIELDS stay at their start values): the window statistics
    the peers compute (common.N_STATS columns), the same work. ``constants``
    builds the kernels with every fixed parameter as a compile-time number
    (``BEVEL_TAICHI_CONSTANTS=all``: a kernel per set of values) instead of
    the shipped run-time values."""

    def __init__(self, lanes: int | None = None, method: str = "rk4", impacts: bool = True,
                 constants: bool = False, **integration):
        from bevel_taichi import engine

        self.lanes = engine.LANES["cpu"] if lanes is None else lanes
        self.method = method
        self.impacts = impacts
        self.constants = constants
        self.integration = integration
        self.name = (f"{NAME} ({method}, lanes {self.lanes}"
                     + (", constants" if constants else "")
                     + (", + impact statistics)" if impacts and method == "rk4" else ")"))
        self._runners: dict = {}
        self.last_kernel_seconds = 0.0

    def runner(self, p: Problem):
        from bevel_taichi import engine

        key = (p.transient, p.record, p.steps_per_period)
        if key not in self._runners:
            old = os.environ.get("BEVEL_TAICHI_LANES")
            os.environ["BEVEL_TAICHI_LANES"] = str(self.lanes)
            if self.constants:
                os.environ["BEVEL_TAICHI_CONSTANTS"] = "all"
            try:
                runner = engine.Runner(study_for(p, self.method, **self.integration))
                if not self.impacts and runner.fixed:
                    runner._factory = functools.partial(runner._factory, impacts=False)
                self._runners[key] = runner
            finally:
                if self.constants:
                    os.environ.pop("BEVEL_TAICHI_CONSTANTS")
                if old is None:
                    os.environ.pop("BEVEL_TAICHI_LANES")
                else:
                    os.environ["BEVEL_TAICHI_LANES"] = old
        return self._runners[key]

    def _call(self, p: Problem, lyapunov: bool = False) -> Out:
        from bevel_taichi import engine

        runner = self.runner(p)
        runner.kernel_seconds, runner.rk_steps = 0.0, 0.0
        b = runner.batch(p.params, p.states)
        runner.run_window(b, lyapunov=lyapunov)
        self.last_kernel_seconds = runner.kernel_seconds
        out = engine.finish_batch(b, p.n, p.record, lyapunov)
        return Out(out["poincare"][:, 0, :].copy(), out["stats"].copy(), out["status"].copy(),
                   runner.rk_steps, {"kernel_s": runner.kernel_seconds,
                                     "lle": None if out["lle"] is None else out["lle"].copy()})

    def compile(self, p: Problem) -> float:
        """Seconds the Runner spent compiling (plain and, for Lyapunov, the
        tangent variant) on a tiny problem; with Taichi's offline cache on,
        a warm cache makes this a load, not a compile."""
        runner = self.runner(p)
        before = runner.compile_seconds
        self._call(p.subset(slice(0, 2)))
        return runner.compile_seconds - before

    def compile_tangent(self, p: Problem) -> float:
        runner = self.runner(p)
        before = runner.compile_seconds
        self._call(p.subset(slice(0, 2)), lyapunov=True)
        return runner.compile_seconds - before

    def run(self, p: Problem) -> Out:
        return self._call(p)

    def run_lyapunov(self, p: Problem) -> Out:
        return self._call(p, lyapunov=True)


def reference_rk45(p: Problem, rtol: float = 1e-11, atol: float = 1e-13) -> Out:
    """The project's adaptive DOPRI5 kernel at a tight tolerance."""
    c = Contender(method="rk45", rtol=rtol, atol=atol, max_steps=10**9)
    return c.run(p)


def fixed_dopri5(p: Problem) -> Out:
    """Dormand–Prince 5 at the fixed step h = T/steps_per_period: the
    project's fixed-step kernel (sweep.fixed_step_kernel) run with the DOPRI5
    tableau, called directly (the registered methods pair DOPRI5 with the adaptive kernel)."""
    from bevel_taichi import engine
    from bevel_taichi import layout
    from bevel_taichi.kernels import sweep, tableaus

    engine.ensure("cpu", source="--arch")
    tab = tableaus.DOPRI5
    kernel = sweep.fixed_step_kernel(tab, 1, False)
    b = engine.Batch.new(p.params, p.states, 1, p.record, 1)
    codes = np.array([layout.RECORD_CODES["x_n"]], np.int32)
    t0 = time.perf_counter()
    kernel(b.state, b.params, sweep.forcing_table(p.steps_per_period, tab), 0, p.periods,
           p.transient, codes, b.poincare, b.stats, b.status, b.fail_time, p.bound, b.tangent,
           b.lyap, 2**30, 1, *engine.runner.NO_MARKS)
    return Out(b.poincare[:, 0, :].copy(), b.stats.copy(), b.status.copy(), p.rk_steps,
               {"seconds": time.perf_counter() - t0})
