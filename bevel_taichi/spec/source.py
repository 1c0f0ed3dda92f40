"""Study specs from YAML: :func:`load_study` turns a YAML file (or an
already-parsed mapping) into a :class:`~bevel_taichi.spec.schema.Study`.

Every problem is reported at once, as a :class:`~bevel_taichi.errors.SpecIssue`
located at the offending YAML node: the text is composed into a node tree
(``yaml`` SafeLoader) and pydantic's error ``loc`` tuples are walked down that
tree, the approach of dagster and rendercv. Nothing but
:class:`~bevel_taichi.errors.SpecError` escapes :func:`load_study`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ..errors import SpecError, SpecIssue
from ..kernels.tableaus import METHODS
from ..model import PhysicalData, parameters
from .schema import (FLOAT, MINIMUM, TAGS, AnalysisSpec, BasinsSpec, CalibrateSpec, ContinuationSpec,
                     ExecutorSpec, ExpectSpec, IntegrationSpec, Linspace, PhysicalSpec, Study, StudySpec,
                     TwoParameterSpec, show_value, unknown_message, axis_values)

__all__ = ["load_study", "located"]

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


def located(file: str | os.PathLike | None, problems: list[tuple[str, str]]) -> list[SpecIssue]:
    """Issues for (dotted key path, message) pairs found after loading (checks
    that need the resolved study), each at its node of the YAML ``file``
    (None: a spec given as a mapping, no positions)."""
    root = None
    if file is not None:
        try:
            root = _parse(Path(file).read_text(encoding="utf-8"), os.fsdecode(file))[1]
        except (OSError, ValueError, SpecError):
            root = None
    issues = []
    for path, message in problems:
        loc = tuple(int(p) if p.isdigit() else p for p in path.split("."))
        node = _locate(root, loc, False)
        mark = node.start_mark if node is not None else None
        issues.append(SpecIssue(path, message, os.fsdecode(file) if file is not None else "<dict>",
                                mark and mark.line + 1, mark and mark.column + 1))
    return sorted(issues, key=lambda i: (i.line is None, i.line or 0, i.column or 0))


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
             ("executor",): ExecutorSpec, ("continuation",): ContinuationSpec, ("basins",): BasinsSpec}


def _pydantic_problems(exc: ValidationError) -> list[tuple[tuple, str, bool]]:
    """(loc, message, at_key) per pydantic error, with short human messages."""
    problems = []
    for err in exc.errors(include_url=False):
        loc, kind, ctx, got = err["loc"], err["type"], err.get("ctx", {}), show_value(err.get("input"))
        if len(loc) > 2 and loc[0] in ("sweep", "integration") and loc[2] in TAGS:
            loc = loc[:2] + loc[3:]
        at_key = loc[-1:] == ("[key]",) or kind in ("extra_forbidden", "invalid_key")
        loc = loc[:-1] if loc[-1:] == ("[key]",) else loc
        if kind == "missing":
            message = f"missing required key '{loc[-1]}'"
        elif kind == "extra_forbidden":
            parent = Linspace if len(loc) == 3 and loc[0] == "sweep" else _MODEL_AT.get(loc[:-1])
            message = unknown_message("key", loc[-1], tuple(parent.model_fields) if parent else ())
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
    if (isinstance(integration, Mapping) and integration.get("switching") == "located"
            and integration.get("method") in METHODS and METHODS[integration["method"]].adaptive):
        problems.append((("integration", "switching"), f"located switching needs a fixed-step method "
                                                       f"(rk4); {integration['method']} adapts its steps", False))
    if isinstance(record, list):
        problems += [(("record", i), f"'{r}' is listed twice", False)
                     for i, r in enumerate(record) if isinstance(r, str) and r in record[:i]]

    # Value bounds, checked where each value is written: a model override or a
    # sweep value (physical data and the defaults never give these parameters).
    def bound(name: str, value: Any, loc: tuple) -> None:
        try:
            value = FLOAT.validate_python(value)
        except ValidationError:
            return                      # pydantic reports it
        if not (value > 0 if MINIMUM[name] == ">" else value >= 0):
            problems.append((loc, f"must be {MINIMUM[name]} 0 (got {show_value(value)})", False))

    for name, value in model.items():
        if name in MINIMUM:
            bound(name, value, ("model", name))
    for name, axis in (sweep or {}).items():
        if name in MINIMUM and isinstance(axis, list):
            for i, value in enumerate(axis):
                bound(name, value, ("sweep", name, i))
        elif name in MINIMUM and isinstance(axis, Mapping):
            bound(name, axis.get("start"), ("sweep", name, "start"))
            if axis.get("num") != 1:    # a single point is start alone
                bound(name, axis.get("stop"), ("sweep", name, "stop"))

    for name, axis in (sweep or {}).items():
        problem = _repeated_values(axis)
        if problem is not None:
            problems.append((("sweep", name), problem, False))

    if isinstance(data.get("continuation"), Mapping):
        problems += _continuation_checks(data["continuation"], sweep, data.get("model"))
    analysis = data.get("analysis")
    if (isinstance(integration, Mapping) and integration.get("mode") == "continuation"
            and isinstance(analysis, Mapping) and isinstance(analysis.get("starts"), int)
            and not isinstance(analysis.get("starts"), bool) and analysis["starts"] > 1):
        problems.append((("analysis", "starts"), "several starts need integration.mode: independent "
                                                 "(a continuation run follows one branch)", False))
    if isinstance(data.get("basins"), Mapping):
        problems += _basins_checks(data["basins"])
    report = data.get("report")
    if isinstance(report, Mapping) and isinstance(report.get("points"), list) and sweep is not None:
        problems += [(("report", "points", i, key), f"'{key}' is not a sweep axis (axes: {', '.join(sweep)}); "
                                                    f"a point shown is the nearest grid point", True)
                     for i, where in enumerate(report["points"]) if isinstance(where, Mapping)
                     for key in where if key not in sweep]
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


def _repeated_values(axis: Any) -> str | None:
    """Why a sweep axis does not give distinct values (None: it does, or
    pydantic reports the axis). Each value of an axis is one grid point; a
    repeated one would be integrated twice and leave the grid with two
    points at the same coordinate, which no analysis along the axis can
    read."""
    if isinstance(axis, list):
        values = []
        for value in axis:
            try:
                values.append(FLOAT.validate_python(value))
            except ValidationError:
                pass                    # pydantic reports it
        counts: dict[float, int] = {}
        for value in values:
            counts[value] = counts.get(value, 0) + 1
        repeated = [f"{show_value(v)} ({n} times)" for v, n in counts.items() if n > 1]
        if not repeated:
            return None
        shown = ", ".join(repeated[:5]) + (f" and {len(repeated) - 5} more" if len(repeated) > 5 else "")
        return f"repeats {'the value' if len(repeated) == 1 else 'the values'} {shown}; list each value once"
    if isinstance(axis, Mapping):
        try:
            space = Linspace.model_validate(axis)
        except ValidationError:
            return None                 # pydantic reports it
        if space.num == 1:
            return None
        if space.start == space.stop:
            return (f"start and stop are both {show_value(space.start)}, so all {space.num} values are equal; "
                    f"give num: 1 for a single value")
        values = np.linspace(space.start, space.stop, space.num)
        same = np.flatnonzero(np.diff(values) == 0)
        if same.size:
            return (f"{space.num} values from {show_value(space.start)} to {show_value(space.stop)} are closer than "
                    f"float64 resolves: {show_value(float(values[same[0]]))} repeats; give fewer points")
    return None


def _continuation_checks(block: Mapping, sweep: Mapping | None,
                         model: Mapping | None = None) -> list[tuple[tuple, str, bool]]:
    """The continuation block's cross-key rules: ds_min <= ds <= ds_max, a
    range low < high, and a range given unless the parameter is a sweep axis."""
    valid = {}
    for key, value in block.items():    # each key on its own: pydantic reports the invalid ones
        try:
            ContinuationSpec.model_validate({key: value})
            valid[key] = value
        except ValidationError:
            pass
    c, problems = ContinuationSpec.model_validate(valid), []
    if c.ds_min > c.ds_max:
        problems.append((("continuation", "ds_min"), f"must be <= ds_max ({c.ds_min:g} > {c.ds_max:g})", False))
    elif not c.ds_min <= c.ds <= c.ds_max:
        problems.append((("continuation", "ds"), f"must lie in [ds_min, ds_max] = [{c.ds_min:g}, {c.ds_max:g}] "
                                                 f"(got {c.ds:g})", False))
    if c.range is not None and not c.range[0] < c.range[1]:
        problems.append((("continuation", "range"), f"must be [low, high] with low < high (got "
                                                    f"[{c.range[0]:g}, {c.range[1]:g}])", False))
    if c.range is None and sweep is not None and c.parameter not in sweep:
        where = ("continuation", "parameter") if "parameter" in block else ("continuation",)
        problems.append((where, f"'{c.parameter}' is not a sweep axis, so the continuation needs a "
                                f"range: [low, high]", False))
    if c.range is not None and c.parameter in MINIMUM and c.range[0] <= 0 and MINIMUM[c.parameter] == ">":
        problems.append((("continuation", "range"), f"{c.parameter} must be > 0 (got {c.range[0]:g})", False))
    if isinstance(block.get("two_parameter"), Mapping):
        problems += _two_parameter_checks(block["two_parameter"], model if isinstance(model, Mapping) else {})
    return problems


def _two_parameter_checks(block: Mapping, model: Mapping) -> list[tuple[tuple, str, bool]]:
    """The two_parameter sub-block's cross-key rules: ds_min <= ds <= ds_max,
    a range low < high that holds the parameter's start value when the
    model block gives it (otherwise bevel_taichi.continuation.curves checks
    it once the study is resolved)."""
    valid = {}
    for key, value in block.items():
        try:
            TwoParameterSpec.model_validate({key: value})
            valid[key] = value
        except ValidationError:
            pass
    t, problems, where = TwoParameterSpec.model_validate(valid), [], ("continuation", "two_parameter")
    if not t.ds_min <= t.ds <= t.ds_max:
        problems.append(((*where, "ds"), f"must lie in [ds_min, ds_max] = [{t.ds_min:g}, {t.ds_max:g}] "
                                         f"(got {t.ds:g})", False))
    if t.range is not None and not t.range[0] < t.range[1]:
        problems.append(((*where, "range"), f"must be [low, high] with low < high (got "
                                            f"[{t.range[0]:g}, {t.range[1]:g}])", False))
    start = model.get(t.parameter) if t.parameter is not None else None
    if t.range is not None and isinstance(start, (int, float)) and not t.range[0] <= start <= t.range[1]:
        problems.append(((*where, "range"), f"[{t.range[0]:g}, {t.range[1]:g}] excludes {t.parameter}'s start "
                                            f"value {start:g} (model.{t.parameter})", False))
    return problems


def _basins_checks(block: Mapping) -> list[tuple[tuple, str, bool]]:
    """The basins block's cross-key rules: two different plane coordinates,
    ranges only for plane coordinates with low < high, fixed values only for
    the others, and omega in ``at``."""
    problems = []
    plane = block.get("plane", ["th", "vth"])
    plane = plane if isinstance(plane, list) else []
    if len(plane) == 2 and plane[0] == plane[1] and isinstance(plane[0], str):
        problems.append((("basins", "plane", 1), f"names '{plane[0]}' twice; a plane needs two "
                                                 f"different state variables", False))
    at = block.get("at")
    if isinstance(at, Mapping) and "omega" not in at:
        problems.append((("basins", "at"), "must give omega (the basins are computed at one point)", False))
    ranges = block.get("range")
    for name, pair in (ranges.items() if isinstance(ranges, Mapping) else ()):
        if name not in plane:
            problems.append((("basins", "range", name), f"'{name}' is not a plane coordinate "
                                                        f"(plane: {', '.join(map(str, plane))})", True))
        elif (isinstance(pair, list) and len(pair) == 2 and all(isinstance(v, (int, float))
                                                                and not isinstance(v, bool) for v in pair)
              and not pair[0] < pair[1]):
            problems.append((("basins", "range", name), f"must be [low, high] with low < high "
                                                        f"(got [{pair[0]:g}, {pair[1]:g}])", False))
    fixed = block.get("fixed")
    for name in (fixed if isinstance(fixed, Mapping) else ()):
        if name in plane:
            problems.append((("basins", "fixed", name), f"'{name}' is a plane coordinate; fixed "
                                                        f"sets the other coordinates", True))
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
        got = "nothing (the spec is empty)" if data is None else show_value(data)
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
    axes = {name: axis_values(a) for name, a in spec.sweep.items()}
    return Study(
        spec=spec,
        source=None if path is None else path.resolve(),
        base_parameters=parameters(PhysicalData(**spec.physical.model_dump()), **spec.model),
        axes=axes,
        output_dir=None if output is None else output.resolve(),
    )
