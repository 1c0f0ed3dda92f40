"""Reference files of expected points (the format is in the package docs)."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from pydantic import ValidationError

from ..errors import InputError
from ..files import write_atomic
from ..spec import ExpectSpec
from ..textable import validation_problems
from .compare import Row

__all__ = ["read_reference", "reference_points", "write_reference"]

#: Keys of a reference file besides those of an expect: block.
_REFERENCE_INFO = ("study", "spec_hash")


def read_reference(path: str | os.PathLike) -> tuple[ExpectSpec, dict]:
    """(expectations, informational keys) of a reference file; InputError
    (naming the file) when it cannot be read or does not have the
    documented format."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read reference file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(f"reference file {path} is not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"reference file {path} is not valid JSON: {exc.msg} "
                         f"(line {exc.lineno}, column {exc.colno})") from None
    if not isinstance(data, dict):
        raise InputError(f"reference file {path}: expected a JSON object with 'tolerance' and 'points'")
    body = {k: v for k, v in data.items() if k not in _REFERENCE_INFO}
    try:
        return ExpectSpec.model_validate(body), {k: data[k] for k in _REFERENCE_INFO if k in data}
    except ValidationError as exc:
        raise InputError(f"reference file {path}: {validation_problems(exc)}") from None


def reference_points(measured: Sequence[Mapping], rows: Sequence[Row], kinds: Sequence[str] | None,
                     line_keys: Sequence[str], keep: Sequence[dict] = ()) -> list[dict]:
    """Reference entries for the measured points of ``kinds`` (all when
    None), in measured order, then the entries ``keep`` as they are (the
    expected points of kinds not checked); an expected point's own tolerance
    is kept on the point that matched it."""
    own = {r.index: r.source.own_tolerance for r in rows
           if r.source is not None and r.index is not None and r.source.own_tolerance is not None}
    points = []
    for i, rec in enumerate(measured):
        if kinds is not None and rec["kind"] not in kinds:
            continue
        point = {"kind": rec["kind"], "omega": float(rec["omega"])}
        point.update({k: rec[k] for k in line_keys if k in rec})
        if i in own:
            point["tolerance"] = own[i]
        points.append(point)
    return points + [dict(p) for p in keep]


def write_reference(path: str | os.PathLike, *, study: str, spec_hash: str, tolerance: float,
                    kinds: Sequence[str] | None, points: list[dict]) -> Path:
    """Write a reference file atomically (temporary name, then rename)."""
    path = Path(path)
    body = {"study": study, "spec_hash": spec_hash, "tolerance": tolerance}
    if kinds is not None:
        body["kinds"] = list(kinds)
    body["points"] = points
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, json.dumps(body, indent=2, allow_nan=False) + "\n")
    except OSError as exc:
        raise InputError(f"cannot write reference file {path}: {exc.strerror or exc}") from None
    return path
