"""Study specs: the YAML describing a parameter sweep, validated and resolved.

:func:`load_study` turns a YAML file (or an already-parsed mapping) into a
:class:`Study`: base parameters for every model parameter, explicit axis
values, integration settings and a hash that ties results to the spec.

Every problem is reported at once, as a :class:`~bevel_taichi.errors.SpecIssue`
located at the offending YAML node: the text is composed into a node tree
(``yaml`` SafeLoader) and pydantic's error ``loc`` tuples are walked down that
tree, the approach of dagster and rendercv. Nothing but
:class:`~bevel_taichi.errors.SpecError` escapes :func:`load_study`.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (AfterValidator, AllowInfNan, BaseModel, BeforeValidator, ConfigDict,
                      Discriminator, Field, Tag, TypeAdapter, ValidationError, create_model)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from .errors import SpecError, SpecIssue
from .kernels.tableaus import METHODS
from .model import N_STATE, PARAM_NAMES, PHYSICAL_FIELDS, RECORDABLE, PhysicalData, parameters

__all__ = ["AnalysisSpec", "CalibrateSpec", "ExpectSpec", "IntegrationSpec", "Linspace", "PhysicalSpec", "Study", "StudySpec", "load_study"]

#: Largest number of points one linspace axis may ask for (a memory guard:
#: the axis is materialised when the spec loads).
MAX_AXIS_POINTS = 10_000_000

#: Lower bounds a parameter value must respect wherever it comes from.
_MINIMUM = {"omega": ">", "b": ">=", "b_j": ">="}


# --- value types --------------------------------------------------------------

def _show(value: Any) -> str:
    """A value as a user would recognise it from YAML, kept short."""
    if isinstance(value, bool) or value is None:
        return {True: "true", False: "false", None: "null"}[value]
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, Mapping):
        return "a mapping"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _unknown(what: str, name: Any, allowed: tuple[str, ...]) -> str:
    """'unknown key 'x'' with a did-you-mean, or the allowed names when few."""
    close = difflib.get_close_matches(str(name), allowed, n=1)
    if close:
        return f"unknown {what} {_show(name)}; did you mean '{close[0]}'?"
    hint = f" (allowed: {', '.join(allowed)})" if 0 < len(allowed) <= 16 else ""
    return f"unknown {what} {_show(name)}{hint}"


def _not_bool(value: Any) -> Any:
    """Reject booleans: YAML 1.1 reads yes/no/on/off as booleans, and pydantic's
    lax mode would silently turn them into 1 and 0."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, got {_show(value)}")
    return value


def _member(allowed: tuple[str, ...], what: str):
    """A validator accepting only names in ``allowed`` (short message, unlike Literal's)."""
    def check(value: Any) -> Any:
        if value not in allowed:
            raise ValueError(_unknown(what, value, allowed))
        return value
    return BeforeValidator(check)


def _method(value: Any) -> Any:
    """A method of the tableau registry (read when a spec is validated, so a
    tableau registered at run time counts); the error lists them all."""
    if value not in METHODS:
        names = [f"'{m}'" for m in METHODS]
        raise ValueError(f"must be {', '.join(names[:-1])} or {names[-1]} (got {_show(value)})")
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


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Linspace(_Strict):
    """An axis of ``num`` evenly spaced values from ``start`` to ``stop`` (numpy.linspace)."""

    start: Float
    stop: Float
    num: Annotated[Int, Field(ge=1, le=MAX_AXIS_POINTS)]


# Unions are tagged so that pydantic reports the errors of the matching branch
# only. The tag shows up in the error ``loc`` right after the union's own key
# (position 2: sweep.<axis>.<tag>, integration.initial_state.<tag>).
_TAGS = {"list", "range", "name", "values"}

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
    steps_per_period: Annotated[Int, Field(ge=8)] = 256   # rk45: initial step and min/max step guard
    transient_periods: Annotated[Int, Field(ge=0)] = 400
    record_periods: Annotated[Int, Field(ge=1)] = 64
    mode: Literal["independent", "continuation"] = "independent"
    direction: Literal["up", "down", "both"] = "up"       # continuation only
    initial_state: InitialState = "static"
    rtol: Positive = 1e-9
    atol: Positive = 1e-12
    max_steps: Annotated[Int, Field(ge=1)] = 10_000_000   # rk45 step budget per trajectory
    divergence_bound: Positive = 1e6
    chunk_periods: Annotated[Int, Field(ge=1)] | None = None  # None: automatic


class AnalysisSpec(_Strict):
    """What is computed from the trajectories (bevel_taichi.analysis)."""

    lyapunov: bool = True                        # largest exponent per point (tangent kernel)
    max_period: Annotated[Int, Field(ge=1)] = 32
    period_rtol: Positive = 1e-3                 # period tolerance, relative to the attractor's size
    chaos_threshold: Annotated[Float, Field(ge=0)] = 1e-3   # lle above this (per unit t) is chaos
    floquet: bool = True                         # multipliers of every periodic point
    refine: bool = True                          # locate bifurcation points by parallel bisection
    refine_tol: Positive = 1e-4
    refine_points: Annotated[Int, Field(ge=1, le=64)] | None = None  # per bracket and round; null: automatic
    max_brackets: Annotated[Int, Field(ge=0)] = 200
    jump_threshold: Positive = 0.1               # amplitude discontinuity, relative to b
    spectrum_at: list[dict[ParamName, Float]] = Field(default_factory=list)
    spectrum_periods: Annotated[Int, Field(ge=1)] = 200


BifurcationKind = Annotated[str, _member(
    ("grazing", "double_sided_onset", "jump", "period_doubling", "inverse_period_doubling",
     "chaos_onset", "chaos_exit", "period_change"), "bifurcation kind")]


class ExpectedPoint(BaseModel):
    """One expected bifurcation point: its kind and omega, optionally its own
    tolerance and the values of the other axes (and direction) of its line,
    given as extra keys named like the axes (e.g. ``xi_p: 0.08``)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    kind: BifurcationKind
    omega: Positive
    tolerance: Positive | None = None
    direction: Literal["up", "down"] | None = None


class ExpectSpec(_Strict):
    """Regression expectations (bevel-taichi check)."""

    tolerance: Positive = 1e-3                  # default per-point tolerance in omega
    kinds: list[BifurcationKind] | None = None  # kinds whose unexpected points fail (default: the listed ones)
    points: list[ExpectedPoint] = Field(default_factory=list)


class CalibrationTarget(BaseModel):
    """A calibration target: a bifurcation of ``kind`` at ``omega``; or, with
    kind ``no_chaos``, no chaotic point in [omega_lo, omega_hi]. Extra keys
    name the line (other axes' values), as in ExpectedPoint."""

    model_config = ConfigDict(extra="allow", frozen=True)

    kind: Annotated[str, _member(
        ("grazing", "double_sided_onset", "jump", "period_doubling", "inverse_period_doubling",
         "chaos_onset", "chaos_exit", "period_change", "no_chaos"), "target kind")]
    omega: Positive | None = None
    omega_lo: Positive | None = None
    omega_hi: Positive | None = None
    weight: Annotated[Float, Field(ge=0)] = 1.0


class CalibrateSpec(_Strict):
    """bevel-taichi calibrate: free parameters with bounds, targets, optimiser."""

    free: dict[ParamName, Annotated[list[Float], Field(min_length=2, max_length=2)]]
    targets: Annotated[list[CalibrationTarget], Field(min_length=1)]
    maxiter: Annotated[Int, Field(ge=1)] = 20
    popsize: Annotated[Int, Field(ge=2)] = 8
    seed: Int = 0


class ExecutorSpec(_Strict):
    """Where chunks run (bevel_taichi.executors); does not change results."""

    kind: Literal["local", "dask"] = "local"
    scheduler: Annotated[str, Field(min_length=1)] | None = None   # dask: tcp://host:port; null: LocalCluster
    chunk_trajectories: Annotated[Int, Field(ge=1)] | None = None  # null: automatic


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
    record: Annotated[list[RecordName], Field(min_length=1)] = ["x_n"]
    arch: Literal["cpu", "cuda", "vulkan", "auto"] = "cpu"
    output: Annotated[str, Field(min_length=1)] | None = None


_FLOAT = TypeAdapter(Float)


# --- the resolved study -------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Study:
    """A validated study, resolved: every parameter's base value and every axis's values."""

    spec: StudySpec
    source: Path | None                 # the YAML file; None for a mapping
    base_parameters: dict[str, float]   # every PARAM_NAMES entry, physical -> model overrides
    axes: dict[str, np.ndarray]         # float64, read-only, in spec order
    output_dir: Path | None             # absolute; None when the spec gives no output

    name = property(lambda self: self.spec.name)
    description = property(lambda self: self.spec.description)
    integration = property(lambda self: self.spec.integration)
    analysis = property(lambda self: self.spec.analysis)
    expect = property(lambda self: self.spec.expect)
    executor = property(lambda self: self.spec.executor)
    calibration = property(lambda self: self.spec.calibrate)
    record = property(lambda self: tuple(self.spec.record))
    arch = property(lambda self: self.spec.arch)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        return tuple(len(values) for values in self.axes.values())

    @property
    def n_points(self) -> int:
        return math.prod(self.grid_shape)

    def to_dict(self) -> dict[str, Any]:
        """The full spec with defaults filled in, axes as explicit lists and
        model overrides in PARAM_NAMES order; JSON-serialisable and accepted
        back by :func:`load_study`."""
        out = self.spec.model_dump(mode="json")
        out["model"] = {k: out["model"][k] for k in PARAM_NAMES if k in out["model"]}
        out["sweep"] = {k: v.tolist() for k, v in self.axes.items()}
        out["output"] = None if self.output_dir is None else str(self.output_dir)
        return out

    @cached_property
    def hash(self) -> str:
        """sha256 of the canonical JSON of :meth:`to_dict`, less what does not
        change results (output, arch, description, executor, and the expect
        and calibrate blocks, which only read results). Key order is fixed by
        :meth:`to_dict`; the sweep keeps spec order since it sets the grid layout."""
        ignored = ("output", "arch", "description", "expect", "calibrate", "executor")
        body = {k: v for k, v in self.to_dict().items() if k not in ignored}
        text = json.dumps(body, separators=(",", ":"), allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


# --- YAML ---------------------------------------------------------------------

class _Loader(yaml.SafeLoader):
    """SafeLoader whose constructor failures always carry the node's position:
    PyYAML's constructors raise bare ValueError/KeyError/AttributeError for
    bad explicitly tagged scalars (``!!int x``, ``!!timestamp 2020-13-45``)."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep)
        except (yaml.YAMLError, RecursionError):
            raise
        except Exception as exc:
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read this {node.tag.rsplit(':', 1)[-1]} value ({exc})", node.start_mark
            ) from exc


def _parse(text: str, file: str) -> tuple[Any, Node | None, list[SpecIssue]]:
    """YAML text -> (data, node tree, duplicate-key issues); SpecError on bad YAML."""
    try:
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
            duplicates = _duplicate_keys(root, file)   # before construction flattens merge keys
            data = None if root is None else loader.construct_document(root)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" (line {exc.context_mark.line + 1})" if exc.context_mark else ""
        context = f"{exc.context}{where}, " if exc.context else ""
        raise SpecError([SpecIssue("", f"invalid YAML: {context}{exc.problem}", file,
                                   mark and mark.line + 1, mark and mark.column + 1)]) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise SpecError([SpecIssue("", f"invalid YAML: {exc.reason}", file, line, column)]) from None
    except RecursionError:
        raise SpecError([SpecIssue("", "invalid YAML: nested too deeply", file)]) from None
    return data, root, duplicates


def _duplicate_keys(root: Node | None, file: str) -> list[SpecIssue]:
    """Repeated keys in any mapping (PyYAML would silently keep the last one)."""
    issues, seen, stack = [], set(), [(root, ())]
    while stack:
        node, loc = stack.pop()
        if node is None or id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, MappingNode):
            first: dict[tuple[str, str], int] = {}
            for key, value in node.value:
                if isinstance(key, ScalarNode):
                    if (key.tag, key.value) in first:
                        issues.append(SpecIssue(".".join(loc + (key.value,)),
                                                f"duplicate key '{key.value}' (first given on line "
                                                f"{first[key.tag, key.value]})", file,
                                                key.start_mark.line + 1, key.start_mark.column + 1))
                    first.setdefault((key.tag, key.value), key.start_mark.line + 1)
                    stack.append((value, loc + (key.value,)))
        elif isinstance(node, SequenceNode):
            stack.extend((child, loc + (str(i),)) for i, child in enumerate(node.value))
    return issues


def _locate(root: Node | None, loc: tuple, at_key: bool) -> Node | None:
    """The node at ``loc`` (its key node if ``at_key``), or the deepest node
    found on the way (e.g. the parent mapping of a missing key)."""
    node, key_node = root, None
    for part in loc:
        child = None
        if isinstance(node, MappingNode):
            child, key_node = next(((v, k) for k, v in reversed(node.value)   # the last one wins
                                    if isinstance(k, ScalarNode) and k.value == str(part)), (None, None))
        elif isinstance(node, SequenceNode) and isinstance(part, int) and 0 <= part < len(node.value):
            child = key_node = node.value[part]
        if child is None:
            return node
        node = child
    return key_node if at_key and key_node is not None else node


# --- validation ---------------------------------------------------------------

#: Message templates per pydantic error type; fields are the error's ctx, plus
#: ``got`` (the offending value) and ``msg`` (pydantic's own message).
_MESSAGES = {
    **dict.fromkeys(("float_type", "float_parsing"), "expected a number, got {got}"),
    **dict.fromkeys(("int_type", "int_parsing", "int_from_float"), "expected an integer, got {got}"),
    **dict.fromkeys(("dict_type", "model_type"), "expected a mapping, got {got}"),
    "string_type": "expected a string, got {got}", "list_type": "expected a list, got {got}",
    "greater_than": "must be > {gt} (got {got})", "greater_than_equal": "must be >= {ge} (got {got})",
    "less_than": "must be < {lt} (got {got})", "less_than_equal": "must be <= {le} (got {got})",
    "literal_error": "must be {expected} (got {got})", "finite_number": "must be a finite number (got {got})",
    "string_pattern_mismatch": "may only contain letters, digits, '_', '.' and '-' (got {got})",
    "axis_kind": "{msg}, got {got}", "state_kind": "{msg}, got {got}", "value_error": "{error}",
}
#: The model validating the mapping at a loc, for did-you-mean hints (sweep.<axis>: Linspace).
_MODEL_AT = {(): StudySpec, ("physical",): PhysicalSpec, ("integration",): IntegrationSpec,
             ("analysis",): AnalysisSpec, ("expect",): ExpectSpec, ("calibrate",): CalibrateSpec,
             ("executor",): ExecutorSpec}


def _pydantic_problems(exc: ValidationError) -> list[tuple[tuple, str, bool]]:
    """(loc, message, at_key) per pydantic error, with short human messages."""
    problems = []
    for err in exc.errors(include_url=False):
        loc, kind, ctx, got = err["loc"], err["type"], err.get("ctx", {}), _show(err.get("input"))
        if len(loc) > 2 and loc[0] in ("sweep", "integration") and loc[2] in _TAGS:
            loc = loc[:2] + loc[3:]
        at_key = loc[-1:] == ("[key]",) or kind in ("extra_forbidden", "invalid_key")
        loc = loc[:-1] if loc[-1:] == ("[key]",) else loc
        if kind == "missing":
            message = f"missing required key '{loc[-1]}'"
        elif kind == "extra_forbidden":
            parent = Linspace if len(loc) == 3 and loc[0] == "sweep" else _MODEL_AT.get(loc[:-1])
            message = _unknown("key", loc[-1], tuple(parent.model_fields) if parent else ())
        elif kind in ("too_short", "string_too_short"):
            message = "must not be empty" if ctx["min_length"] == 1 else \
                f"must have at least {ctx['min_length']} entries (got {ctx['actual_length']})"
        elif kind in _MESSAGES:
            message = _MESSAGES[kind].format(got=got, msg=err["msg"], **ctx)
        else:
            message = err["msg"].replace("Input should be", "must be")
        problems.append((loc, message, at_key))
    return problems


def _cross_checks(data: dict) -> list[tuple[tuple, str, bool]]:
    """Checks spanning several keys, or needing positions pydantic cannot give.

    They read the raw data and validate each piece on its own, so they run
    even when some other part of the spec is invalid.
    """
    problems = []
    model = data.get("model") if isinstance(data.get("model"), Mapping) else {}
    sweep = data.get("sweep") if isinstance(data.get("sweep"), Mapping) else None
    integration, record = data.get("integration"), data.get("record")

    if (isinstance(integration, Mapping) and integration.get("mode") == "continuation"
            and sweep is not None and "omega" not in sweep):
        problems.append((("integration", "mode"), "continuation mode needs 'omega' as a sweep axis", False))
    if isinstance(record, list):
        problems += [(("record", i), f"'{r}' is listed twice", False)
                     for i, r in enumerate(record) if isinstance(r, str) and r in record[:i]]

    # Value bounds, checked where each value is written: a model override or a
    # sweep value (physical data and the defaults never give these parameters).
    def bound(name: str, value: Any, loc: tuple) -> None:
        try:
            value = _FLOAT.validate_python(value)
        except ValidationError:
            return                      # pydantic reports it
        if not (value > 0 if _MINIMUM[name] == ">" else value >= 0):
            problems.append((loc, f"must be {_MINIMUM[name]} 0 (got {_show(value)})", False))

    for name, value in model.items():
        if name in _MINIMUM:
            bound(name, value, ("model", name))
    for name, axis in (sweep or {}).items():
        if name in _MINIMUM and isinstance(axis, list):
            for i, value in enumerate(axis):
                bound(name, value, ("sweep", name, i))
        elif name in _MINIMUM and isinstance(axis, Mapping):
            bound(name, axis.get("start"), ("sweep", name, "start"))
            if axis.get("num") != 1:    # a single point is start alone
                bound(name, axis.get("stop"), ("sweep", name, "stop"))

    if "physical" in data:
        try:
            derived = PhysicalData(**PhysicalSpec.model_validate(data["physical"]).model_dump()).dimensionless()
        except ValidationError:
            derived = {}                # pydantic reports it
        except ArithmeticError as exc:  # overflow, or a division by a product that underflowed
            derived = {}
            problems.append((("physical",), f"cannot derive the model parameters ({exc})", False))
        bad = [k for k, v in derived.items() if not math.isfinite(v) and k not in model]
        if bad:
            problems.append((("physical",), f"gives non-finite model parameters: {', '.join(bad)}", False))
    return problems


def load_study(source: str | os.PathLike | Mapping, *, name_hint: str | None = None) -> Study:
    """Load, validate and resolve a study spec.

    ``source`` is a YAML file path, or already-parsed data (a mapping; then
    issues name the file ``<dict>`` and carry no line, and a relative
    ``output`` resolves against the working directory). ``name_hint`` is the
    study name used when the spec gives none. Raises :class:`SpecError` with
    every problem found, and no other exception.
    """
    root = path = None
    issues: list[SpecIssue] = []
    if isinstance(source, (str, os.PathLike)):
        path, file = Path(source), os.fsdecode(source)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, ValueError) as exc:   # ValueError: undecodable bytes, NUL in the path
            raise SpecError([SpecIssue("", f"cannot read the spec file ({getattr(exc, 'strerror', None) or exc})",
                                       file)]) from None
        data, root, issues = _parse(text, file)
    else:
        data, file = source, "<dict>"
    if not isinstance(data, Mapping):
        got = "nothing (the spec is empty)" if data is None else _show(data)
        issues.append(SpecIssue("", f"expected a mapping of spec keys at the top level, got {got}", file,
                                root and root.start_mark.line + 1, root and root.start_mark.column + 1))
        raise SpecError(issues)
    data = dict(data)
    if name_hint is not None:
        data.setdefault("name", name_hint)

    try:
        spec, problems = StudySpec.model_validate(data), []
    except ValidationError as exc:
        spec, problems = None, _pydantic_problems(exc)
    for loc, message, at_key in problems + _cross_checks(data):
        node = _locate(root, loc, at_key)
        mark = node.start_mark if node is not None else None
        issues.append(SpecIssue(".".join(map(str, loc)), message, file,
                                mark and mark.line + 1, mark and mark.column + 1))
    if issues:
        issues.sort(key=lambda i: (i.line is None, i.line or 0, i.column or 0))
        raise SpecError(issues)

    folder = path.resolve().parent if path is not None else Path.cwd()
    output = None if spec.output is None else folder / Path(spec.output).expanduser()
    axes = {name: np.linspace(a.start, a.stop, a.num) if isinstance(a, Linspace) else np.array(a, np.float64)
            for name, a in spec.sweep.items()}
    for values in axes.values():
        values.setflags(write=False)
    return Study(
        spec=spec,
        source=None if path is None else path.resolve(),
        base_parameters=parameters(PhysicalData(**spec.physical.model_dump()), **spec.model),
        axes=axes,
        output_dir=None if output is None else output.resolve(),
    )
