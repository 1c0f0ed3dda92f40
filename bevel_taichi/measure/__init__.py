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
from . import bands, classification, deep_point, kinds, switching
from ..analysis import bifurcations as bif
from ..analysis import floquet, impact_regime
from ..analysis.kinds import splitting
from ..grid import Grid, Line
from ..layout import RAW_FIELDS, stat

__all__ = ["Measurement", "decided", "floquet_of", "locate_bifurcations", "locate_transitions", "measure_run",
           "refine_points", "spectra"]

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
        #: (final state, finished) of the study's window from the initial
        #: state, before any extension, by parameter row (its bytes): what
        #: :meth:`settled` hands back instead of integrating it again, until
        #: :func:`locate_transitions` has located the points of those rows.
        self.first_windows: dict[bytes, tuple[np.ndarray, bool]] = {}

    def remember(self, rows: np.ndarray, out: dict, starts: Sequence | None = None) -> None:
        """Keep the final states of ``out`` (an integration of ``rows``, not
        yet extended) of the rows started from the initial state (``starts``
        None, or its entry None); a continuation's points start elsewhere."""
        if self.keep_states:
            return
        for k, row in enumerate(rows):
            if starts is None or starts[k] is None:
                self.first_windows[row.tobytes()] = (out["final_state"][k].copy(), bool(out["status"][k] == 0))

    def settled(self, rows: np.ndarray, starts: Sequence) -> tuple[np.ndarray, np.ndarray]:
        """(states, finished) of ``rows`` after the study's transient and
        window, at a period start: on the attractor, where multipliers and
        continued points start. Each row is integrated through them from
        its entry of ``starts`` (the initial state where None), in one
        batch (:func:`.kinds.settle`), unless the measurement integrated it
        from the initial state already (:meth:`remember`): the same
        trajectory, not integrated again."""
        states, ok = np.empty((len(rows), model.N_STATE)), np.ones(len(rows), dtype=bool)
        todo = []
        for k, row in enumerate(rows):
            kept = self.first_windows.get(row.tobytes()) if starts[k] is None else None
            if kept is None:
                todo.append(k)
            else:
                states[k], ok[k] = kept
        if todo:
            states[todo], ok[todo] = kinds.settle(self.study, rows[todo], [starts[k] for k in todo])
        return states, ok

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
        self.remember(rows, out, starts)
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


def _floquet_before(study, m: Measurement, brackets: list[bif.Bracket], base_row, records: list[dict]) -> None:
    """Add the Floquet multipliers just before each refined transition (the
    from side, on its attractor: :meth:`Measurement.settled`) to its record,
    as ``floquet_*_from``."""
    idx = [k for k, br in enumerate(brackets) if br.refined and bif.period_of(br.a.motion)]
    if not idx:
        return
    rows = np.array([base_row(brackets[k].line) for k in idx])
    rows[:, _OMEGA] = [brackets[k].a.omega for k in idx]
    states = m.settled(rows, [brackets[k].a.state for k in idx])[0]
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
        _floquet_before(study, m, brackets, base_row, records)
        kinds.type_kinds(study, brackets, base_row, records, m.settled)
        _keep_jump_evidence(brackets, records)
    kinds.doubling_growth(brackets, records, detected, m.refined_points,
                          atol=study.analysis.period_atol, rtol=study.analysis.period_rtol)
    band_list = []
    for key, line_key, _ in lines:
        mine = [r for br, r in zip(brackets, records) if br.line == key]
        band_list += [{**b, "_key": key} for b in bands.band_records(line_bands[key], mine, line_key)]
    aside = {name: [(br.line, bif.as_record(br, names[br.line])) for br in group_]
             for name, group_ in (("attractor_switches", switches),)}
    m.first_windows.clear()      # kept for this location only: a calibration measures many grids
    return [(br.line, r) for br, r in zip(brackets, records)], band_list, aside


def locate_bifurcations(study, lines: list[Line], params, points: list[bif.Point],
                        m: Measurement | None = None) -> tuple[list[dict], list[dict], dict]:
    """(bifurcation records, chaotic band records, records set aside) of a
    run's omega lines (:func:`locate_transitions`, one group), measured by
    ``m`` (the one that classified the run's points) or a new one."""
    located, band_list, aside = locate_transitions(
        study, m or Measurement(study), [(line.index, line.key, [points[i] for i in line.rows]) for line in lines],
        lambda j: params[lines[j].rows[0]])
    return ([r for _, r in located], [{k: v for k, v in b.items() if k != "_key"} for b in band_list],
            {name: [r for _, r in group_] for name, group_ in aside.items()})


def spectra(study) -> list[dict]:
    """Full Lyapunov spectra at the points of ``analysis.spectrum_at``, in
    one batch (:func:`.deep_point.in_depth`): the named values, the first
    value of every other sweep axis, the study's base parameters for the
    rest; each with its motion class and the largest exponent over the
    recorded window (``lle``) that class comes from."""
    wanted = []
    for where in study.analysis.spectrum_at:
        values = {k: float(v[0]) for k, v in study.axes.items()}
        values.update({k: float(v) for k, v in where.items()})
        wanted.append(values)
    if not wanted:
        return []
    rows = np.array([[{**study.base_parameters, **values}[n] for n in model.PARAM_NAMES] for values in wanted])
    found = deep_point.in_depth(study, rows, study.analysis.spectrum_periods)
    lle = found["run"]["lle"]
    return [{**values, "exponents": found["exponents"][i], "kaplan_yorke": found["kaplan_yorke"][i],
             "motion": str(found["classes"]["motion"][i]), "lle": float(lle[i]) if np.isfinite(lle[i]) else None}
            for i, values in enumerate(wanted)]


def measure_run(study, grid: Grid, run) -> tuple[dict[str, np.ndarray], dict]:
    """(flat per-point variables, summary additions) for a finished run."""
    t0 = time.perf_counter()
    m = Measurement(study)
    params = grid.parameters()
    raw = {name: getattr(run, name) for name in RAW_FIELDS}   # the run's arrays: extended in place
    m.remember(params, raw)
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
    located, band_list, aside = locate_bifurcations(study, lines, params, points, m)
    summary = {
        "motion_counts": {str(k): int(v) for k, v in zip(*np.unique(motion, return_counts=True))},
        "bifurcations": located,
        "chaotic_bands": band_list,
        **aside,
        "spectra": spectra(study),
        "analysis_seconds": time.perf_counter() - t0,
    }
    return variables, summary
