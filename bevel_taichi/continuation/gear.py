"""The bevel-gear model as a continuation problem, through the engine.

The flow over n periods is :func:`engine.integrate_rows` on a copy of the
study with no transient and ``record_periods = n`` (its final state is the
state n periods on, with the study's method and step); the monodromy is
:func:`engine.monodromy` (the tangent kernel: the exact piecewise Jacobian
of the same RK steps, so no saltation matrix is needed where x_n crosses the
backlash: the vector field is continuous there). The parameter derivative
is a central difference of the flow (:meth:`Problem.dflow_dp`).

The event function is the orbit's contact minimum ``min x_n - b`` over the
recorded periods (the kernels' ``x_n_min``, taken at the RK step starts):
its zero is a grazing of the mesh contact.
"""

from __future__ import annotations

import numpy as np

from .. import engine, model
from ..analysis.kinds import switching_distance
from ..layout import stat
from ..spec import load_study
from .problem import Problem

__all__ = ["GearProblem"]


class GearProblem(Problem):
    """Continuation of the gear model in ``parameter`` (any model parameter).

    Parameter rows are PARAM_NAMES rows: the study's base parameters, with
    ``fixed`` overriding any of them (a study's other sweep axes take their
    base value unless given there)."""

    def __init__(self, study, parameter: str = "omega", fixed: dict | None = None,
                 fd_step: float = 1e-6):
        if parameter not in model.PARAM_INDEX:
            raise ValueError(f"unknown continuation parameter {parameter!r}")
        self.study = study
        self.parameter = parameter
        self.n = model.N_STATE
        self.parameter_index = model.PARAM_INDEX[parameter]
        self.omega_index = model.PARAM_INDEX["omega"]
        self.fd_step = fd_step
        self.base = dict(study.base_parameters, **(fixed or {}))
        self._copies: dict[int, object] = {}

    def row(self, value: float | None = None) -> np.ndarray:
        """The parameter row at ``value`` of the continuation parameter (default: the base value)."""
        row = np.array([self.base[name] for name in model.PARAM_NAMES])
        if value is not None:
            row[self.parameter_index] = value
        return row

    def study_for(self, periods: int):
        """The study copy that integrates ``periods`` periods from the given
        states: no transient, ``periods`` recorded, independent rows, the
        continuation parameter as its only axis (so it stays a per-trajectory
        value in the kernels) and the fixed values as model overrides."""
        if periods not in self._copies:
            spec = self.study.to_dict()
            spec["model"] = {k: v for k, v in self.base.items() if k != self.parameter}
            spec["physical"] = {}
            spec["sweep"] = {self.parameter: [self.base[self.parameter]]}
            spec["integration"].update(transient_periods=0, record_periods=periods, mode="independent",
                                       **({} if self.study.integration.method != "rk4" else
                                          {"switching": "located"}))
            spec["record"] = ["x_n"]
            for key in ("expect", "calibrate", "output", "continuation"):
                spec.pop(key, None)
            self._copies[periods] = load_study(spec)
        return self._copies[periods]

    def _run(self, states, params, periods):
        return engine.integrate_rows(self.study_for(periods), np.asarray(params, float),
                                     np.asarray(states, float))

    def flow_states(self, states, params, periods):
        out = self._run(states, params, periods)
        end = np.array(out["final_state"], dtype=float)
        end[out["status"] != 0] = np.nan
        return end

    def flow(self, states, params, periods):
        end = self.flow_states(states, params, periods)
        mono = engine.monodromy(self.study_for(periods), np.asarray(params, float),
                                np.asarray(states, float), periods)
        return end, mono

    def switching_distance(self, states, params, periods):
        """The orbit's distance to the nearest switching surface over the
        ``periods`` periods from each state: of its x_n extremes to x_n = +-b
        and of its bearing coordinates' smallest |q| to b_j (the kernels'
        statistics, taken at the RK step starts). Zero where the orbit grazes
        a surface; a transversal crossing keeps its extremes away from it."""
        out = self._run(states, params, periods)
        b = np.asarray(params, float)[:, model.PARAM_INDEX["b"]]
        return np.where(out["status"] == 0, switching_distance(out["stats"], b), np.nan)

    def event(self, states, params, periods):
        """``min x_n - b`` over the ``periods`` periods from each state."""
        out = self._run(states, params, periods)
        x_min = np.where(out["status"] == 0, stat(out["stats"], "x_n_min"), np.nan)
        return x_min - np.asarray(params, float)[:, model.PARAM_INDEX["b"]]
