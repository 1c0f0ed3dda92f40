"""The study spec's schema: pydantic models of the YAML as written, its
value types, and :class:`Study`, the validated spec resolved (every
parameter's base value, every axis's values, the hash that ties results to
the spec). Reading YAML and turning errors into located messages is
:mod:`bevel_taichi.spec.source`'s job.
"""

from __future__ import annotations

import difflib
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (AfterValidator, AllowInfNan, BaseModel, BeforeValidator, ConfigDict,
                      Discriminator, Field, Tag, TypeAdapter, create_model)

from .. import vocabulary
from ..kernels.tableaus import METHODS
from ..model import N_STATE, PARAM_NAMES, PHYSICAL_FIELDS, RECORDABLE, STATE_NAMES, PhysicalData

__all__ = ["BIFURCATION_KINDS", "CLAIM_KINDS", "CONTINUATION_KINDS", "FLOAT", "IMPACT_CLASSES", "MAX_AXIS_POINTS",
           "MAX_STARTS", "MINIMUM", "POINT_TARGET_KINDS", "RELATIVE_KINDS", "REPORT_VIEW_KEYS", "START_KEYS", "TAGS",
           "AnalysisSpec", "Axis", "BasinsSpec", "BifurcationKind", "CalibrateSpec", "CalibrationTarget",
           "CheapSettings", "ContinuationSpec", "ExecutorSpec", "ExpectSpec", "ExpectedPoint", "Float", "InitialState",
           "Int", "IntegrationSpec", "Linspace", "Pair", "ParamName", "PhysicalSpec", "PointKinds", "Positive",
           "RecordName", "ReportSpec", "ScreenSpec", "SequenceEvent", "StateName", "Study", "StudySpec",
           "TwoParameterSpec", "axis_values", "show_value", "unknown_message"]

#: Largest number of points one linspace axis may ask for (a memory guard:
#: the axis is materialised when the spec loads).
MAX_AXIS_POINTS = 10_000_000

#: Lower bounds a parameter value must respect wherever it comes from.
MINIMUM = {"omega": ">", "b": ">=", "b_j": ">="}


# --- value types --------------------------------------------------------------

def show_value(value: Any) -> str:
    """A value as a user would recognise it from YAML, kept short."""
    if isinstance(value, bool) or value is None:
        return {True: "true", False: "false", None: "null"}[value]
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, Mapping):
        return "a mapping"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def unknown_message(what: str, name: Any, allowed: tuple[str, ...]) -> str:
    """'unknown key 'x'' with a did-you-mean, or the allowed names when few."""
    close = difflib.get_close_matches(str(name), allowed, n=1)
    if close:
        return f"unknown {what} {show_value(name)}; did you mean '{close[0]}'?"
    hint = f" (allowed: {', '.join(allowed)})" if 0 < len(allowed) <= 16 else ""
    return f"unknown {what} {show_value(name)}{hint}"


def _not_bool(value: Any) -> Any:
    """Reject booleans: YAML 1.1 reads yes/no/on/off as booleans, and pydantic's
    lax mode would silently turn them into 1 and 0."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got {show_value(value)}")
    return value


def _member(allowed: tuple[str, ...], what: str):
    """A validator accepting only names in ``allowed`` (short message, unlike Literal's)."""
    def check(value: Any) -> Any:
        if value not in allowed:
            raise ValueError(unknown_message(what, value, allowed))
        return value
    return BeforeValidator(check)


def _method(value: Any) -> Any:
    """A method of the tableau registry (read when a spec is validated, so a
    tableau registered at run time counts); the error lists them all."""
    if value not in METHODS:
        names = [f"'{m}'" for m in METHODS]
        raise ValueError(f"must be {', '.join(names[:-1])} or {names[-1]} (got {show_value(value)})")
    return value


def _state_length(values: list[float]) -> list[float]:
    if len(values) != N_STATE:
        raise ValueError(f"must have exactly {N_STATE} values, one per state variable (got {len(values)})")
    return values


def _sweep_not_empty(axes: dict) -> dict:
    if not axes:
        raise ValueError("needs at least one axis, e.g. 'omega: {start: 0.1, stop: 2.5, num: 800}'")
    return axes


Float = Annotated[float, AllowInfNan(False), BeforeValidator(_not_bool)]
Int = Annotated[int, BeforeValidator(_not_bool)]
Positive = Annotated[Float, Field(gt=0)]
ParamName = Annotated[str, _member(PARAM_NAMES, "parameter")]
RecordName = Annotated[str, _member(RECORDABLE, "quantity")]
StateName = Annotated[str, _member(STATE_NAMES, "state variable")]
#: Most starts per grid point (each is one more trajectory per point).
MAX_STARTS = 1024


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Linspace(_Strict):
    """An axis of ``num`` evenly spaced values from ``start`` to ``stop`` (numpy.linspace)."""

    start: Float
    stop: Float
    num: Annotated[Int, Field(ge=1, le=MAX_AXIS_POINTS)]


def axis_values(axis: Linspace | list[float]) -> np.ndarray:
    """An axis's values, ascending, float64, read-only. An axis is a set of
    values: the order they are written in must not change the results (the
    analysis reads neighbours along an axis, a continuation's direction says
    which way omega is swept), so a list is sorted and a linspace from high
    to low is the one from low to high."""
    if isinstance(axis, Linspace):
        values = np.linspace(min(axis.start, axis.stop), max(axis.start, axis.stop), axis.num)
    else:
        values = np.sort(np.array(axis, np.float64))
    values.setflags(write=False)
    return values


# Unions are tagged so that pydantic reports the errors of the matching branch
# only. The tag shows up in the error ``loc`` right after the union's own key
# (position 2: sweep.<axis>.<tag>, integration.initial_state.<tag>).
TAGS = {"list", "range", "name", "values"}

Axis = Annotated[
    Annotated[Annotated[list[Float], Field(min_length=1)], Tag("list")] | Annotated[Linspace, Tag("range")],
    Discriminator(lambda v: "list" if isinstance(v, list) else "range" if isinstance(v, (Mapping, Linspace)) else None,
                  custom_error_type="axis_kind",
                  custom_error_message="expected a list of values or a {start, stop, num} mapping"),
]
InitialState = Annotated[
    Annotated[Literal["zeros", "static"], Tag("name")]
    | Annotated[list[Float], AfterValidator(_state_length), Tag("values")],
    Discriminator(lambda v: "name" if isinstance(v, str) else "values" if isinstance(v, list) else None,
                  custom_error_type="state_kind",
                  custom_error_message=f"expected 'zeros', 'static' or a list of {N_STATE} numbers"),
]

#: Every field of :class:`PhysicalData`, optional with the same default.
PhysicalSpec = create_model(
    "PhysicalSpec",
    __base__=_Strict,
    __doc__="The physical block: any field of model.PhysicalData (angles in degrees, in (0, 90)).",
    **{name: (Annotated[Float, Field(gt=0, lt=90)] if name.endswith("_deg") else Positive,
              getattr(PhysicalData, name)) for name in PHYSICAL_FIELDS},
)


class IntegrationSpec(_Strict):
    """How each trajectory is integrated and sampled (times in excitation periods)."""

    method: Annotated[str, BeforeValidator(_method)] = "rk4"
    steps_per_period: Annotated[Int, Field(ge=8)] = 256   # fixed step h = T/steps; adaptive: first step guess
    transient_periods: Annotated[Int, Field(ge=0)] = 400
    record_periods: Annotated[Int, Field(ge=1)] = 64
    mode: Literal["independent", "continuation"] = "independent"
    direction: Literal["up", "down", "both"] = "up"       # continuation only
    initial_state: InitialState = "static"
    rtol: Positive = 1e-9
    atol: Positive = 1e-12
    max_steps: Annotated[Int, Field(ge=1)] = 10_000_000   # rk45 step budget per trajectory
    divergence_bound: Positive = 1e6
    periods_per_launch: Annotated[Int, Field(ge=1)] | None = None  # None: automatic
    # stepped: plain fixed steps; located: each step split at the crossings of the switching
    # surfaces x_n = +-b, q = +-b_j (fixed-step methods only; docs/model.md, "Switching surfaces")
    switching: Literal["stepped", "located"] = "stepped"


class AnalysisSpec(_Strict):
    """What is computed from the trajectories (bevel_taichi.analysis)."""

    lyapunov: bool = True                        # largest exponent per point (tangent kernel)
    max_period: Annotated[Int, Field(ge=1)] = 32
    period_rtol: Positive = 1e-3                 # period tolerance, relative to the attractor's size
    period_atol: Positive = 2e-6                 # absolute accuracy of the samples (docs/analysis.md)
    max_extra_periods: Annotated[Int, Field(ge=0)] | None = None   # extension budget; null: automatic, <= 64 windows
    chaos_threshold: Annotated[Float, Field(ge=0)] = 1e-3   # lle above this (per unit t) is chaos
    floquet: bool = True                         # multipliers of every periodic point
    refine: bool = True                          # locate bifurcation points by parallel bisection
    refine_tol: Positive = 1e-4
    refine_points: Annotated[Int, Field(ge=1, le=64)] | None = None  # per bracket and round; null: automatic
    max_brackets: Annotated[Int, Field(ge=0)] = 200
    jump_threshold: Positive = 0.1               # step of peak-to-peak x_n between neighbours that is a jump
    spectrum_at: list[dict[ParamName, Float]] = Field(default_factory=list)
    spectrum_periods: Annotated[Int, Field(ge=1)] = 200
    # multi-start (bevel_taichi.attractors): starts per grid point, start 0 the initial state,
    # the others seeded draws in the static state +- start_box (defaults: starts.DEFAULT_BOX)
    starts: Annotated[Int, Field(ge=1, le=MAX_STARTS)] = 1
    start_seed: Annotated[Int, Field(ge=0)] = 0
    start_box: dict[StateName, Annotated[Float, Field(ge=0)]] = Field(default_factory=dict)

#: The multi-start keys of AnalysisSpec: left out of :meth:`Study.to_dict`
#: (and so of the hash) while ``starts`` is 1, so that single-start specs
#: keep the hash they always had.
START_KEYS = ("starts", "start_seed", "start_box")


Pair = Annotated[list[Float], Field(min_length=2, max_length=2)]


class BasinsSpec(_Strict):
    """bevel-taichi basins: a plane of initial states at one parameter point
    (bevel_taichi.attractors.basins). ``at`` sets omega and any other model
    parameter (the rest: the study's base values, the first value of other
    sweep axes); ``plane`` names two state variables, ``range`` their
    [lo, hi] (default: the start box around the static state), ``fixed``
    the other coordinates (default: the static state)."""

    at: dict[ParamName, Float]
    plane: Annotated[list[StateName], Field(min_length=2, max_length=2)] = ["th", "vth"]
    resolution: Annotated[list[Annotated[Int, Field(ge=1, le=4096)]], Field(min_length=2, max_length=2)] = [200, 200]
    range: dict[StateName, Pair] = Field(default_factory=dict)
    fixed: dict[StateName, Float] = Field(default_factory=dict)
    transient_periods: Annotated[Int, Field(ge=0)] | None = None   # null: the integration's
    record_periods: Annotated[Int, Field(ge=1)] | None = None      # null: the integration's


#: Kinds of the points a sweep locates (:mod:`bevel_taichi.vocabulary`).
BIFURCATION_KINDS = vocabulary.SWEEP_KINDS
BifurcationKind = Annotated[str, _member(BIFURCATION_KINDS, "bifurcation kind")]


#: Kinds of the special points ``bevel-taichi continue`` locates on branches.
CONTINUATION_KINDS = vocabulary.CONTINUATION_KINDS


def _kind_for_source(value: Any, info) -> Any:
    """A sweep point's kind is a bifurcation kind, a continuation point's a
    special-point kind (``source`` is validated first, so it is known here)."""
    source = info.data.get("source", "sweep")
    allowed = CONTINUATION_KINDS if source == "continuation" else BIFURCATION_KINDS
    if value not in allowed:
        raise ValueError(unknown_message(f"{source} point kind", value, allowed))
    return value


class ExpectedPoint(BaseModel):
    """One expected bifurcation point: its kind and omega, optionally its own
    tolerance and the values of the other axes (and direction) of its line,
    given as extra keys named like the axes (e.g. ``xi_p: 0.08``). ``source``
    says which measurement it is compared with: the sweep's located points
    (default) or the special points of ``bevel-taichi continue``."""

    model_config = ConfigDict(extra="allow", frozen=True)

    source: Literal["sweep", "continuation"] = "sweep"
    kind: Annotated[str, BeforeValidator(_kind_for_source)]
    omega: Positive
    tolerance: Positive | None = None
    direction: Literal["up", "down"] | None = None


class ExpectSpec(_Strict):
    """Regression expectations (bevel-taichi check)."""

    tolerance: Positive = 1e-3                  # default per-point tolerance in omega
    kinds: list[BifurcationKind] | None = None  # kinds whose unexpected points fail (default: the listed ones)
    points: list[ExpectedPoint] = Field(default_factory=list)


#: Kinds a located point may be matched as in a calibration target: the
#: sweep's bifurcation kinds (``fold`` is a jump typed by its multipliers).
POINT_TARGET_KINDS = BIFURCATION_KINDS
#: Interval claims of a calibration target (docs/calibration.md).
CLAIM_KINDS = ("no_chaos", "motion", "impact", "present", "shift", "amplitude")
#: Claims that compare the target's line with a ``reference`` line.
RELATIVE_KINDS = ("shift", "amplitude")
IMPACT_CLASSES = ("no_impact", "single_sided", "double_sided")

PointKinds = Annotated[BifurcationKind | Annotated[list[BifurcationKind], Field(min_length=1)],
                       Field(union_mode="left_to_right")]


class SequenceEvent(_Strict):
    """One event of an ordered ``sequence`` target: the first located point
    of ``kind`` (one kind or a list of kinds) after the previous event's
    point, or with ``last: true`` the last such point; ``from``/``to``
    narrow it to one sense (e.g. grazing from no_impact to single_sided)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    kind: PointKinds
    omega: Positive
    from_: Annotated[str, Field(min_length=1)] | None = Field(None, alias="from")
    to: Annotated[str, Field(min_length=1)] | None = None
    last: bool = False
    weight: Annotated[Float, Field(ge=0)] = 1.0

    @property
    def kinds(self) -> tuple[str, ...]:
        return (self.kind,) if isinstance(self.kind, str) else tuple(self.kind)


class CalibrationTarget(BaseModel):
    """A calibration target, one of:

    * a point: a bifurcation of ``kind`` at ``omega`` (the nearest located
      point of that kind on the line);
    * ``sequence``: ordered events (:class:`SequenceEvent`), each matched
      after the previous one;
    * an interval claim on [omega_lo, omega_hi]: ``no_chaos``; ``motion``
      (every point classified ``motion``, e.g. P1); ``impact`` (every point
      in impact class ``impact``); ``present`` (some located point of kind
      ``event`` lies inside); ``shift`` (the first point of kind ``event``
      inside, or the last with ``last``, ``to`` narrowing its sense, lies
      ``shift`` = [low, high] from the same point on the ``reference`` line);
      ``amplitude`` (the largest point-by-point drop of peak-to-peak x_n from
      the ``reference`` line to this one, as a fraction, near ``reduction``).

    Extra keys name the line (other axes' values), as in ExpectedPoint;
    ``reference`` names the line a relative claim compares with, in the same
    form."""

    model_config = ConfigDict(extra="allow", frozen=True)

    kind: Annotated[str, _member(POINT_TARGET_KINDS + CLAIM_KINDS, "target kind")] | None = None
    omega: Positive | None = None
    omega_lo: Positive | None = None
    omega_hi: Positive | None = None
    weight: Annotated[Float, Field(ge=0)] = 1.0
    sequence: Annotated[list[SequenceEvent], Field(min_length=1)] | None = None
    motion: Annotated[str, Field(pattern=r"^(P[1-9][0-9]*|QP|CH)$")] | None = None
    impact: Annotated[str, _member(IMPACT_CLASSES, "impact class")] | None = None
    event: PointKinds | None = None
    to: Annotated[str, Field(min_length=1)] | None = None
    last: bool = False
    reference: dict[str, Float] | None = None
    shift: Annotated[list[Float], Field(min_length=2, max_length=2)] | None = None
    reduction: Annotated[Float, Field(ge=0, le=1)] | None = None

    @property
    def form(self) -> str:
        """'sequence', 'point' or the claim's kind."""
        if self.sequence is not None:
            return "sequence"
        return self.kind if self.kind in CLAIM_KINDS else "point"


class CheapSettings(_Strict):
    """Integration and refinement settings that replace the study's while
    candidates are scored, and a coarser omega grid (``omega_num`` points
    over the same span; null: the study's own axis)."""

    omega_num: Annotated[Int, Field(ge=2)] | None = 97
    steps_per_period: Annotated[Int, Field(ge=8)] = 64
    transient_periods: Annotated[Int, Field(ge=0)] = 150
    record_periods: Annotated[Int, Field(ge=1)] = 32
    refine_tol: Positive = 1e-3


class ScreenSpec(CheapSettings):
    """The screening of ``bevel-taichi calibrate --screen``: every candidate
    of a grid of ``levels`` values per free parameter, scored with these
    cheap settings (no Floquet typing), ``batch`` candidates per batch; the
    best ``keep`` seed the search."""

    levels: Annotated[Int, Field(ge=2, le=64)] = 3
    batch: Annotated[Int, Field(ge=1)] = 32
    keep: Annotated[Int, Field(ge=1)] = 8


class CalibrateSpec(_Strict):
    """bevel-taichi calibrate: free parameters with bounds (model parameters
    or physical data fields), targets, screening and optimiser settings."""

    free: dict[Annotated[str, _member(PARAM_NAMES + PHYSICAL_FIELDS, "model parameter or physical field")],
               Annotated[list[Float], Field(min_length=2, max_length=2)]]
    targets: Annotated[list[CalibrationTarget], Field(min_length=1)]
    maxiter: Annotated[Int, Field(ge=1)] = 20
    popsize: Annotated[Int, Field(ge=2)] = 8
    seed: Int = 0
    screen: ScreenSpec = Field(default_factory=ScreenSpec)
    search: CheapSettings | None = None      # the search's settings; null: the study's own
    switches: bool = False                   # attractor switches count among the located points


class TwoParameterSpec(_Strict):
    """bevel-taichi continue --two-parameter: the fold and period-doubling
    curves of the continuation's special points in (omega, ``parameter``)
    (bevel_taichi.continuation.two_parameter). ``range`` bounds the second
    parameter (default: unbounded, above 0 for a parameter that must be
    positive) and must contain its start value; omega stays in the
    continuation's range. ``ds``... are the curves' step controls in the
    (state, omega, parameter) space; ``at`` lists values of the parameter
    at which the report tabulates where each curve lies in omega."""

    parameter: ParamName | None = None       # the default of --two-parameter
    range: Annotated[list[Float], Field(min_length=2, max_length=2)] | None = None
    ds: Positive = 0.01
    ds_min: Positive = 1e-5
    ds_max: Positive = 0.05
    max_points: Annotated[Int, Field(ge=2)] = 200
    locate_tol: Positive = 1e-9
    at: list[Float] = Field(default_factory=list)   # report: each curve's omega at these values of the parameter


class ContinuationSpec(_Strict):
    """bevel-taichi continue: periodic orbits followed in one parameter by
    shooting and pseudo-arclength continuation (bevel_taichi.continuation).
    ``range`` defaults to the span of that parameter's sweep axis; the
    other sweep axes are held at each of their values in turn (one
    continuation per line). Orbits are sought by integrating
    ``transient_periods`` periods at ``probes`` evenly spaced values of the
    range (the first one included); ``match_tol`` (relative to the state's
    size) decides whether such an attractor lies on a branch already."""

    parameter: ParamName = "omega"
    range: Annotated[list[Float], Field(min_length=2, max_length=2)] | None = None
    transient_periods: Annotated[Int, Field(ge=1)] = 300
    probes: Annotated[Int, Field(ge=1, le=1000)] = 6
    match_tol: Positive = 2e-2
    ds: Positive = 0.02
    ds_min: Positive = 1e-6
    ds_max: Positive = 0.05
    max_points: Annotated[Int, Field(ge=2)] = 400
    tol: Positive = 1e-9
    max_iter: Annotated[Int, Field(ge=1)] = 8
    max_period: Annotated[Int, Field(ge=1)] = 4
    locate_tol: Positive = 1e-10
    two_parameter: TwoParameterSpec = Field(default_factory=TwoParameterSpec)


class ExecutorSpec(_Strict):
    """Where chunks run (bevel_taichi.executors); does not change results."""

    kind: Literal["local", "dask"] = "local"
    scheduler: Annotated[str, Field(min_length=1)] | None = None   # dask: tcp://host:port; null: LocalCluster
    chunk_trajectories: Annotated[Int, Field(ge=1)] | None = None  # null: automatic


class ReportSpec(_Strict):
    """Trajectories the report shows in depth (bevel_taichi.representative),
    the dynamic load factor above which the report's hazards table names
    a speed range to avoid (max F / f_g; 2.0: the dynamic mesh force twice
    the static one), and which omega axis leads the figures and the hazards
    table: ``dimensionless`` (omega, the article's axis, with pinion rpm
    beneath) or ``physical`` (pinion rpm, with omega beneath)."""

    points: list[dict[ParamName, Float]] = Field(default_factory=list)   # nearest grid points, shown too
    auto_points: bool = True                     # one representative point per regime of the sweep
    load_factor_limit: Annotated[Float, Field(gt=1.0)] = 2.0   # presentation only: not in the hash
    units: Literal["physical", "dimensionless"] = "dimensionless"   # presentation only: not in the hash


#: ReportSpec keys that change only how results are shown: left out of the hash.
REPORT_VIEW_KEYS = ("load_factor_limit", "units")


class StudySpec(_Strict):
    """The root of a study spec, as written (before resolution)."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    physical: PhysicalSpec = Field(default_factory=PhysicalSpec)
    model: dict[ParamName, Float] = Field(default_factory=dict)
    sweep: Annotated[dict[ParamName, Axis], AfterValidator(_sweep_not_empty)]
    integration: IntegrationSpec = Field(default_factory=IntegrationSpec)
    analysis: AnalysisSpec = Field(default_factory=AnalysisSpec)
    expect: ExpectSpec | None = None
    executor: ExecutorSpec = Field(default_factory=ExecutorSpec)
    calibrate: CalibrateSpec | None = None
    continuation: ContinuationSpec | None = None
    basins: BasinsSpec | None = None
    record: Annotated[list[RecordName], Field(min_length=1)] = ["x_n"]
    report: ReportSpec = Field(default_factory=ReportSpec)
    arch: Literal["cpu", "cuda", "vulkan", "auto"] = "cpu"
    output: Annotated[str, Field(min_length=1)] | None = None


FLOAT = TypeAdapter(Float)


# --- the resolved study -------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Study:
    """A validated study, resolved: every parameter's base value and every
    axis's values (:func:`axis_values`: ascending whatever order the spec
    writes them in, so that the order cannot change the results or the hash)."""

    spec: StudySpec
    source: Path | None                 # the YAML file; None for a mapping
    base_parameters: dict[str, float]   # every PARAM_NAMES entry, physical -> model overrides
    axes: dict[str, np.ndarray]         # keys in spec order; values ascending, float64, read-only
    output_dir: Path | None             # absolute; None when the spec gives no output

    name = property(lambda self: self.spec.name)
    description = property(lambda self: self.spec.description)
    integration = property(lambda self: self.spec.integration)
    analysis = property(lambda self: self.spec.analysis)
    expect = property(lambda self: self.spec.expect)
    executor = property(lambda self: self.spec.executor)
    calibrate = property(lambda self: self.spec.calibrate)
    continuation = property(lambda self: self.spec.continuation or ContinuationSpec())
    basins = property(lambda self: self.spec.basins)
    record = property(lambda self: tuple(self.spec.record))
    report = property(lambda self: self.spec.report)
    arch = property(lambda self: self.spec.arch)

    @property
    def results_dir(self) -> Path:
        """Where results go by default: the spec's ``output`` if it gives
        one, else ``runs/<name>`` in the working directory."""
        return self.output_dir or Path("runs") / self.name

    def to_dict(self) -> dict[str, Any]:
        """The full spec with defaults filled in, axes as explicit lists and
        model overrides in PARAM_NAMES order; JSON-serialisable and accepted
        back by :func:`load_study`. The multi-start keys appear only when
        ``analysis.starts`` > 1, ``basins`` only when given and
        ``integration.switching`` only when located, so a spec that uses
        none of them keeps its hash."""
        out = self.spec.model_dump(mode="json")
        out["model"] = {k: out["model"][k] for k in PARAM_NAMES if k in out["model"]}
        out["sweep"] = {k: v.tolist() for k, v in self.axes.items()}
        out["output"] = None if self.output_dir is None else str(self.output_dir)
        if out["analysis"]["starts"] == 1:      # single start: the spec as it always was
            for key in START_KEYS:
                del out["analysis"][key]
        if out["basins"] is None:
            del out["basins"]
        if out["integration"]["switching"] == "stepped":   # the default: the spec as it always was
            del out["integration"]["switching"]
        return out

    @cached_property
    def hash(self) -> str:
        """sha256 of the canonical JSON of :meth:`to_dict`, less what does not
        change results (output, arch, description, executor, and the expect,
        calibrate, continuation and basins blocks, which only read results
        or make their own). Key order is fixed by
        :meth:`to_dict`; the sweep keeps spec order since it sets the grid layout."""
        ignored = ("output", "arch", "description", "expect", "calibrate", "executor", "continuation", "basins")
        body = {k: v for k, v in self.to_dict().items() if k not in ignored}
        body["report"] = {k: v for k, v in body["report"].items() if k not in REPORT_VIEW_KEYS}
        if body["report"] == {k: v for k, v in ReportSpec().model_dump(mode="json").items()
                              if k not in REPORT_VIEW_KEYS}:
            del body["report"]   # the default report block: the hash of a spec without one
        text = json.dumps(body, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()
