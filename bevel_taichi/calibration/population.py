"""Candidates of the free parameters measured as runs of the study would be.

A free parameter is a model parameter (set directly) or a field of the
physical data (``m1``, ``K_b1``, ``zeta_b``, ...): a candidate's physical
fields replace the study's ``physical:`` values and the model parameters
they determine are derived again together (:meth:`PhysicalData.dimensionless`:
k_ij = K_bi/(m_i w_n^2), xi_ij = zeta_b sqrt(k_ij), mu_i = m_e/m_i,
f_g = T_g/(r_b1 K_m b_c)), so a candidate is always a consistent physical
pair. Which model parameters a free field governs is found by varying it
(:func:`governed`); the study may not also fix them under ``model:``.

:class:`Population` integrates a whole population as one batch: independent
points in one launch family, or, for ``mode: continuation``, every
candidate's lines advancing together one omega step at a time (each point
starting from its predecessor on the same line). It then locates all
candidates' transitions with :func:`bevel_taichi.measure.locate_transitions`
(each candidate a group of its own), so a candidate scores what a run of the
study with its values would report; with ``switches`` its attractor switches
count among its located points (an independent sweep lands on a coexisting
orbit at a switch, where an up-sweep would jump).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .. import engine, model
from ..grid import Grid
from ..measure import Measurement, locate_transitions
from ..measure.hysteresis import hysteresis
from ..model import PHYSICAL_FIELDS, PhysicalData
from ..spec import load_study

__all__ = ["Population", "cheap_study", "derived", "governed", "physical_of"]


def physical_of(study) -> dict[str, float]:
    """The study's physical data, every field (its ``physical:`` block over the defaults)."""
    return study.spec.physical.model_dump()


def derived(physical: Mapping[str, float]) -> dict[str, float]:
    """Model parameters derived from physical data (omega and the
    non-physical parameters excluded)."""
    return PhysicalData(**physical).dimensionless()


def governed(study, fields: Sequence[str], bounds: Mapping[str, Sequence[float]]) -> list[str]:
    """Model parameters that change when any of the physical ``fields``
    moves within its bounds (the others held at the study's values)."""
    base = physical_of(study)
    ref = derived(base)
    out: set[str] = set()
    for f in fields:
        for v in bounds[f]:
            got = derived({**base, f: float(v)})
            out |= {k for k in ref if not np.isclose(got[k], ref[k], rtol=1e-12, atol=0.0)}
    return [k for k in model.PARAM_NAMES if k in out]


def cheap_study(study, settings, *, floquet: bool = False):
    """The study with ``settings``' integration, refinement and omega grid
    (:class:`~bevel_taichi.spec.schema.CheapSettings`), Floquet typing on
    only with ``floquet`` (and the study's own setting)."""
    data = study.to_dict()
    data["integration"].update(steps_per_period=settings.steps_per_period,
                               transient_periods=settings.transient_periods,
                               record_periods=settings.record_periods)
    data["analysis"].update(refine_tol=settings.refine_tol, spectrum_at=[],
                            floquet=floquet and study.analysis.floquet)
    if settings.omega_num is not None:
        omega = study.axes["omega"]
        data["sweep"]["omega"] = np.linspace(omega.min(), omega.max(), settings.omega_num).tolist()
    for key in ("expect", "output", "continuation"):
        data.pop(key, None)
    data["name"] = f"{study.name}-cheap"
    return load_study(data)


class Population:
    """Scores candidates of the free parameters, a whole population per batch."""

    def __init__(self, study, free: Sequence[str], *, switches: bool = False):
        self.study, self.free, self.switches = study, list(free), switches
        self.physical = [n for n in self.free if n in PHYSICAL_FIELDS and n not in model.PARAM_INDEX]
        self.direct = [n for n in self.free if n not in self.physical]
        grid = Grid.from_study(study)
        self.grid = grid
        self.template = grid.parameters()                                   # (n_grid, n_params)
        self.lines = grid.lines()
        self.measurement = Measurement(study)
        self.continuation = study.integration.mode == "continuation"

    @property
    def trajectories(self) -> int:
        return self.measurement.trajectories

    def model_values(self, values: Sequence[float]) -> dict[str, float]:
        """The model parameters one candidate sets (direct ones and those its
        physical fields govern)."""
        got = dict(zip(self.free, map(float, values)))
        out = {n: got[n] for n in self.direct}
        if self.physical:
            phys = {**physical_of(self.study), **{n: got[n] for n in self.physical}}
            d = derived(phys)
            keep = governed(self.study, self.physical, {n: [got[n]] for n in self.physical})
            out.update({k: d[k] for k in keep if k not in out})
        return out

    def rows(self, values: np.ndarray) -> np.ndarray:
        """(S * n_grid, n_params): each candidate's grid with its values."""
        n = len(self.template)
        rows = np.tile(self.template, (len(values), 1))
        for s, v in enumerate(values):
            for name, value in self.model_values(v).items():
                rows[s * n:(s + 1) * n, model.PARAM_INDEX[name]] = value
        return rows

    def _integrate(self, rows: np.ndarray, n_candidates: int):
        """Judged points of every row, in row order."""
        m = self.measurement
        if not self.continuation:
            return m.integrate(rows)
        n = len(self.template)
        engine.ensure(self.study.arch)
        order = np.concatenate([self.grid.line_order() + s * n for s in range(n_candidates)], axis=1)
        out = engine.runner.run_continuation(self.study, rows, order, engine.Runner(self.study),
                                          self.study.analysis.lyapunov)
        m.trajectories += len(rows)
        slots = order.T.reshape(-1)                       # out is in slot order (line after line)
        raw = {k: (v[np.argsort(slots)] if isinstance(v, np.ndarray) and len(v) == len(rows) else v)
               for k, v in out.items()}
        return m.points(rows, raw, m.judge(rows, raw))

    def _type_folds(self, measured: list, records: list[dict]) -> None:
        """Type a candidate's jumps at the ends of its hysteresis loops as
        folds, as a run does after its measurement
        (:func:`bevel_taichi.measure.hysteresis.hysteresis`)."""
        lo = np.array([p.x_n_min for p in measured])
        hysteresis(self.study, self.lines, np.array([p.omega for p in measured]),
                   np.array([p.motion for p in measured]), lo,
                   lo + np.array([p.amplitude for p in measured]), records)

    def evaluate(self, values: np.ndarray) -> list[tuple[list[dict], list[dict]]]:
        """(bifurcation records, grid points) per candidate; ``values``: (S, n_free)."""
        values = np.atleast_2d(np.asarray(values, dtype=float))
        n = len(self.template)
        rows = self.rows(values)
        measured = self._integrate(rows, len(values))
        lines = [((s, line.index), line.key, [measured[s * n + i] for i in line.rows])
                 for s in range(len(values)) for line in self.lines]
        base_row = lambda key: rows[key[0] * n + self.lines[key[1]].rows[0]]   # noqa: E731
        located, _, aside = locate_transitions(self.study, self.measurement, lines, base_row,
                                               group=lambda key: key[0])
        out = [([], []) for _ in values]
        for (s, _), record in located:
            out[s][0].append(record)
        if self.switches:                  # an independent sweep's landing on a coexisting orbit counts
            for (s, _), record in aside.get("attractor_switches", []):
                out[s][0].append({**record, "switch": True})
        for s, (records, _) in enumerate(out):
            self._type_folds(measured[s * n:(s + 1) * n], records)
        for s in range(len(values)):
            for line in self.lines:
                out[s][1].extend({"omega": measured[s * n + i].omega, "motion": measured[s * n + i].motion,
                                  "impact": measured[s * n + i].impact,
                                  "amplitude": measured[s * n + i].amplitude, **line.key} for i in line.rows)
        return out
