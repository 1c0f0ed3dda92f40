"""The measurement service: integrate parameter rows, judge every point, and
locate the transitions along omega lines.

``run`` (through :func:`measure_run`), ``calibrate`` (a batch of candidate
grids), ``point``, ``check`` and the report all measure through this module,
so a point is judged the same way wherever it comes from. The pure-numpy
judgements live in :mod:`bevel_taichi.analysis`; whenever they need more
trajectories (refinement inside brackets, monodromy matrices, full spectra)
this module asks :mod:`bevel_taichi.engine` for them, in batches.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable, Sequence

import numpy as np

from .. import engine, model
from . import bands, classification, kinds, switching
from ..analysis import bifurcations as bif
from ..analysis import floquet, impact_regime
from ..analysis.kinds import splitting
from ..analysis.lyapunov import kaplan_yorke
from ..grid import Grid, Line
from ..layout import RAW_FIELDS, stat

__all__ = ["Measurement", "decided", "floquet_of", "locate_bifurcations", "locate_transitions", "measure_run",
           "refine_points", "spectra", "spectrum_at"]

_B = model.PARAM_INDEX["b"]
_OMEGA = model.PARAM_INDEX["omega"]


class Measurement:
    """Judges integrated rows of one study (its analysis settings) and
    integrates new ones on request. ``trajectories`` counts what it integrated."""

    def __init__(self, study):
        self.study = study
        self.settings = study.analysis
        self.keep_states = study.integration.mode == "continuation"
        self.trajectories = 0
        #: (line key, omega, motion, splitting) of every point the refinement
        #: integrated: the evidence of doublings (:func:`.kinds.doubling_growth`).
        self.refined_points: list[tuple[Hashable, float, str, float]] = []

    def classify(self, params: np.ndarray, out: dict) -> dict[str, np.ndarray]:
        """Motion, period, reason, lle_se, converged, extra_periods and k01
        of integrated rows (:func:`.classification.classify`:
        the decision rules, then undecided rows integrated further; their
        arrays in ``out`` become the deciding window's)."""
        return classification.classify(self.study, params, out, lyapunov=out.get("lle") is not None)

    def judge(self, params: np.ndarray, out: dict, decided: dict | None = None) -> dict:
        """Per-row judgements of an integration's raw output ``out``: motion
        (classified here unless ``decided`` is given), impact regime, window
        minimum and peak-to-peak of x_n."""
        if decided is None:
            decided = self.classify(params, out)
        x_min, x_max = stat(out["stats"], "x_n_min"), stat(out["stats"], "x_n_max")
        return {"motion": decided["motion"], "impact": impact_regime(x_min, params[:, _B]),
                "x_n_min": x_min, "amplitude": x_max - x_min}

    def points(self, params: np.ndarray, out: dict, judged: dict) -> list[bif.Point]:
        """One :class:`~bevel_taichi.analysis.bifurcations.Point` per row;
        continuation points keep their final state, so that refinement
        continues the same branch."""
        final = out["final_state"]
        return [bif.Point(float(params[k, _OMEGA]), str(judged["motion"][k]), float(judged["x_n_min"][k]),
                          float(judged["amplitude"][k]), float(params[k, _B]), str(judged["impact"][k]),
                          final[k] if self.keep_states else None)
                for k in range(len(params))]

    def integrate(self, rows: np.ndarray, starts: Sequence | None = None) -> list[bif.Point]:
        """Integrate ``rows`` in one batch (each from the study's initial
        state, or from its entry of ``starts`` when that is not None) and judge them."""
        return self._integrated(rows, starts)[0]

    def _integrated(self, rows: np.ndarray, starts: Sequence | None) -> tuple[list[bif.Point], np.ndarray]:
        """:meth:`integrate`'s points and each one's splitting (NaN unless P2n)."""
        states = engine.initial_states(self.study, rows)
        for k, start in enumerate(starts or ()):
            if start is not None:
                states[k] = start
        out = engine.integrate_rows(self.study, rows, states, lyapunov=self.settings.lyapunov)
        self.trajectories += len(rows)
        points = self.points(rows, out, self.judge(rows, out))   # out holds the deciding windows now
        split = np.array([splitting(out["poincare"][k, 0], bif.period_of(p.motion))
                          for k, p in enumerate(points)])
        return points, split

    def evaluator(self, base_row: Callable[[Hashable], np.ndarray]) -> bif.Evaluate:
        """The ``evaluate`` callback of :func:`bifurcations.refine`: requests
        (line key, omega, start) become rows ``base_row(line key)`` at that omega;
        every point is kept in :attr:`refined_points` with its splitting."""
        def evaluate(requests):
            rows = np.array([base_row(line) for line, _, _ in requests])
            rows[:, _OMEGA] = [omega for _, omega, _ in requests]
            points, split = self._integrated(rows, [start for _, _, start in requests])
            self.refined_points += [(line, p.omega, p.motion, float(x))
                                    for (line, _, _), p, x in zip(requests, points, split)]
            return points
        return evaluate

    def locate(self, groups: list[list[bif.Bracket]], evaluate: bif.Evaluate) -> list[bif.Bracket]:
        """Refine the brackets of each group, a group being what one run
        locates (a run, or one calibration candidate): ``max_brackets`` applies
        per group, the points per bracket and round are chosen from the group's
        bracket count, and groups that choose alike are refined together, one
        batch per round. Brackets come back sorted by line and omega."""
        a = self.settings
        by_points: dict[int, list[bif.Bracket]] = {}
        rest: list[bif.Bracket] = []
        for found in groups:
            chosen = found[: a.max_brackets]
            rest += found[a.max_brackets:]
            by_points.setdefault(a.refine_points or refine_points(len(chosen)), []).extend(chosen)
        refined = [br for points, group in by_points.items() if group for br in
                   (bif.refine(group, evaluate, tol=a.refine_tol, points=points, jump_threshold=a.jump_threshold)
                    if a.refine else group)]
        return sorted([br for br in refined + rest if decided(br)],
                      key=lambda br: (br.line, min(br.a.omega, br.b.omega)))

    def detect(self, key: Hashable, points: list[bif.Point]) -> list[bif.Bracket]:
        """Brackets between neighbours of one line's points (sweep order),
        less those :func:`decided` rejects."""
        return [br for br in bif.detect(key, points, jump_threshold=self.settings.jump_threshold)
                if decided(br)]


def decided(br: bif.Bracket) -> bool:
    """Whether a bracket can locate a point: contact loss needs a clearance
    (b = 0: the mesh force is linear, so the window minimum crossing b
    means nothing). A change of motion class always has decided ends
    (:func:`bif.detect` brackets it between decided points)."""
    if br.criterion in ("grazing", "double_sided_onset"):
        return br.a.b > 0
    return True


def refine_points(n_brackets: int) -> int:
    """New omegas per bracket and round when the spec leaves it open.

    Bisection (1 point) needs the fewest integrations in all (log2 of the
    width ratio per bracket: 5 for 0.003 -> 1e-4, against 9 with 3 points and
    14 with 7), but rounds of few brackets leave cores idle; so bisection
    from 16 brackets on, 3 points from 4, 7 below. It depends on the bracket
    count only, never on the machine, so located points are reproducible."""
    return 1 if n_brackets >= 16 else 3 if n_brackets >= 4 else 7


def floquet_of(study, params, states, periods) -> dict[str, np.ndarray]:
    """floquet_* summaries for rows with period > 0 (NaN elsewhere), one
    monodromy batch per period."""
    n = len(periods)
    out = {k: np.full(n, np.nan) for k in ("floquet_abs_max", "floquet_neg", "floquet_pos")}
    for p in np.unique(periods[periods > 0]):
        idx = np.nonzero(periods == p)[0]
        mu = floquet.multipliers(engine.monodromy(study, params[idx], states[idx], int(p)))
        for key, values in floquet.summarize(mu).items():
            out[key][idx] = values
    return out


def _attractor_states(study, rows, starts) -> np.ndarray:
    """States on the attractor at a period start: re-integrate each row (from
    its continuation start when given) through the study's window."""
    states = engine.initial_states(study, rows)
    for k, s in enumerate(starts):
        if s is not None:
            states[k] = s
    return engine.integrate_rows(study, rows, states)["final_state"]


def _floquet_before(study, brackets: list[bif.Bracket], base_row, records: list[dict]) -> None:
    """Add the Floquet multipliers just before each refined transition (the
    from side) to its record, as ``floquet_*_from``."""
    idx = [k for k, br in enumerate(brackets) if br.refined and bif.period_of(br.a.motion)]
    if not idx:
        return
    rows = np.array([base_row(brackets[k].line) for k in idx])
    rows[:, _OMEGA] = [brackets[k].a.omega for k in idx]
    states = _attractor_states(study, rows, [brackets[k].a.state for k in idx])
    periods = np.array([bif.period_of(brackets[k].a.motion) for k in idx])
    for key, values in floquet_of(study, rows, states, periods).items():
        for pos, k in enumerate(idx):
            records[k][f"{key}_from"] = None if np.isnan(values[pos]) else float(values[pos])


def _keep_jump_evidence(brackets: list[bif.Bracket], records: list[dict]) -> None:
    """Put the evidence of jumps (:func:`bif.evidence`: the amplitude step,
    its bracket and the points inside it) back into records whose evidence
    the multipliers replaced, their reading first, each sentence once
    (:func:`bif.join_readings`; in place)."""
    for br, rec in zip(brackets, records):
        found = bif.evidence(br)
        if found is not None:
            typed = rec.get("evidence") or {}
            rec["evidence"] = {**found, **typed, "reading": bif.join_readings(typed.get("reading"), found["reading"])}


def locate_transitions(study, m: "Measurement", lines: list[tuple[Hashable, dict, list[bif.Point]]],
                       base_row, group=lambda key: 0) -> tuple[list[tuple], list[dict], dict]:
    """The located points of ``lines`` (each: its key, its line keys for the
    records, its points in sweep order): detect, replace the flicker inside
    chaotic bands by their edges (:mod:`.bands`), refine (the lines of one
    ``group(key)`` as one run would: a run, or one calibration candidate;
    a transition whose refinement found only unresolved points inside is
    located to the bracket between its decided ends, ``refined`` false),
    set aside switches between coexisting attractors
    (``attractor_switches``, :mod:`.switching`),
    attach from-side Floquet data, type the kinds by the multipliers and
    add the splitting growth of every doubling (:mod:`.kinds`). Returns
    ((key, record) per located point, band records with their line key
    under ``"_key"``, {name: [(key, record)]} set aside)."""
    groups: dict = {}
    line_bands, names = {}, {}
    for key, line_key, points in lines:
        found = m.detect(key, points)
        line_bands[key], kept = bands.with_bands(key, points, found)
        groups.setdefault(group(key), []).extend(kept)
        names[key] = line_key
    detected = [br for group_ in groups.values() for br in group_]
    located = m.locate(list(groups.values()), m.evaluator(base_row))
    brackets, switches = switching.split_switches(study, m, located, base_row)
    records = [bif.as_record(br, names[br.line]) for br in brackets]
    if study.analysis.floquet and study.analysis.refine:
        _floquet_before(study, brackets, base_row, records)
        kinds.type_kinds(study, brackets, base_row, records)
        _keep_jump_evidence(brackets, records)
    kinds.doubling_growth(brackets, records, detected, m.refined_points,
                          atol=study.analysis.period_atol, rtol=study.analysis.period_rtol)
    band_list = []
    for key, line_key, _ in lines:
        mine = [r for br, r in zip(brackets, records) if br.line == key]
        band_list += [{**b, "_key": key} for b in bands.band_records(line_bands[key], mine, line_key)]
    aside = {name: [(br.line, bif.as_record(br, names[br.line])) for br in group_]
             for name, group_ in (("attractor_switches", switches),)}
    return [(br.line, r) for br, r in zip(brackets, records)], band_list, aside


def locate_bifurcations(study, lines: list[Line], params,
                        points: list[bif.Point]) -> tuple[list[dict], list[dict], dict]:
    """(bifurcation records, chaotic band records, records set aside) of a
    run's omega lines (:func:`locate_transitions`, one group)."""
    located, band_list, aside = locate_transitions(
        study, Measurement(study), [(line.index, line.key, [points[i] for i in line.rows]) for line in lines],
        lambda j: params[lines[j].rows[0]])
    return ([r for _, r in located], [{k: v for k, v in b.items() if k != "_key"} for b in band_list],
            {name: [r for _, r in group_] for name, group_ in aside.items()})


def spectrum_at(study, row: np.ndarray, periods: int, state: np.ndarray | None = None, *,
                carry_tangent: bool = True) -> dict:
    """One point in depth: its window (with the largest exponent), motion
    class, final state, and the full Lyapunov spectrum over ``periods``
    periods with its Kaplan–Yorke dimension (None where it failed). The
    point starts from ``state`` (default the study's initial state): a
    continuation sweep's point starts from its predecessor's final state.
    ``carry_tangent`` False classifies the window as a run classifies its
    grid points, whose stored windows keep no tangent vector: an extension
    aligns a new one first."""
    run = engine.integrate_rows(study, row[None, :], None if state is None else np.asarray(state, float)[None, :],
                                lyapunov=True)
    if not carry_tangent:
        run["final_tangent"] = None
    got = Measurement(study).classify(row[None, :], run)
    out = {"run": run, "motion": str(got["motion"][0]), "period": int(got["period"][0]),
           "reason": str(got["reason"][0]), "lle_se": float(got["lle_se"][0]),
           "exponents": None, "kaplan_yorke": None}
    if run["status"][0] == 0:
        exps = engine.lyapunov_spectrum(study, row, run["final_state"][0], periods)
        if np.isfinite(exps).all():
            out.update(exponents=[float(x) for x in exps], kaplan_yorke=kaplan_yorke(exps))
    return out


def spectra(study) -> list[dict]:
    """Full Lyapunov spectra at the points of ``analysis.spectrum_at``: the
    named values, the first value of every other sweep axis, the study's base
    parameters for the rest; each with its motion class and the largest
    exponent over the recorded window (``lle``) that class comes from."""
    out = []
    for where in study.analysis.spectrum_at:
        values = {k: float(v[0]) for k, v in study.axes.items()}
        values.update({k: float(v) for k, v in where.items()})
        row = np.array([{**study.base_parameters, **values}[n] for n in model.PARAM_NAMES])
        point = spectrum_at(study, row, study.analysis.spectrum_periods)
        lle = float(point["run"]["lle"][0])
        out.append({**values, "exponents": point["exponents"], "kaplan_yorke": point["kaplan_yorke"],
                    "motion": point["motion"], "lle": lle if np.isfinite(lle) else None})
    return out


def measure_run(study, grid: Grid, run) -> tuple[dict[str, np.ndarray], dict]:
    """(flat per-point variables, summary additions) for a finished run."""
    t0 = time.perf_counter()
    m = Measurement(study)
    params = grid.parameters()
    raw = {name: getattr(run, name) for name in RAW_FIELDS}   # the run's arrays: extended in place
    got = m.classify(params, raw)
    judged = m.judge(params, raw, got)
    points = m.points(params, raw, judged)
    motion, period = got["motion"], got["period"]
    variables = {"motion": motion, "motion_reason": got["reason"], "period": period,
                 "impact": judged["impact"], "converged": got["converged"],
                 "extra_periods": got["extra_periods"], "k01": got["k01"]}
    if run.lle is not None:
        variables["lle_se"] = got["lle_se"]
    if study.analysis.floquet:
        variables.update(floquet_of(study, params, run.final_state, period))
    lines = grid.lines() if len(grid.axes.get("omega", ())) >= 2 else []
    located, band_list, aside = locate_bifurcations(study, lines, params, points)
    summary = {
        "motion_counts": {str(k): int(v) for k, v in zip(*np.unique(motion, return_counts=True))},
        "bifurcations": located,
        "chaotic_bands": band_list,
        **aside,
        "spectra": spectra(study),
        "analysis_seconds": time.perf_counter() - t0,
    }
    return variables, summary
