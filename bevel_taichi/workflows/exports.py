"""A results folder as two flat tables, CSV or Parquet (``bevel-taichi
export``): the grid points and the located points, built by
:mod:`bevel_taichi.export`."""

from __future__ import annotations

import importlib.util
import io
import json
from pathlib import Path

from .. import store
from ..errors import InputError, RunError
from ..export import FORMATS, PARQUET_MISSING, bifurcations_table, paths, points_table
from ..files import write_atomic

__all__ = ["export", "table_bytes"]


def table_bytes(df, fmt: str) -> bytes:
    """A table as the bytes of a CSV or Parquet file."""
    if fmt == "csv":
        return df.to_csv(index=False).encode("utf-8")
    buffer = io.BytesIO()
    df.to_parquet(buffer, index=False)
    return buffer.getvalue()


def export(run, fmt: str = "csv", path=None, *, force: bool = False) -> tuple[Path, Path]:
    """Write the points and the located points of the results directory
    ``run`` as ``fmt`` tables (module docs); return both paths. InputError
    (exit 2) when ``run`` holds no results, the format is unknown, Parquet
    lacks pyarrow, or a file to write exists and ``force`` is not given."""
    from ..spec import load_study

    out = Path(run)
    if fmt not in FORMATS:
        raise InputError(f"unknown format {fmt!r}: use one of {', '.join(FORMATS)}")
    if fmt == "parquet" and importlib.util.find_spec("pyarrow") is None:
        raise InputError(PARQUET_MISSING)
    missing = [n for n in (store.RESULTS, store.SUMMARY) if not (out / n).exists()]
    if missing:
        raise InputError(f"{out}: no {' or '.join(missing)} here: not a results directory")
    ds, summary = store.read(out)
    try:
        study = load_study(json.loads(ds.attrs["spec"]))
    except (KeyError, ValueError) as exc:
        raise InputError(f"{out}: results carry no readable spec ({exc})") from exc
    targets = paths(out, fmt, path, study.name)
    there = [str(p) for p in targets if p.exists()]
    if there and not force:
        raise InputError(f"{' and '.join(there)} exist{'s' if len(there) == 1 else ''}; refusing to replace "
                         f"{'it' if len(there) == 1 else 'them'}: pass --force, or -o another file")
    if not targets[0].parent.is_dir():
        raise InputError(f"{targets[0].parent}: no such folder")
    tables = (points_table(ds, study), bifurcations_table(summary, study))
    try:
        for target, df in zip(targets, tables):
            write_atomic(target, table_bytes(df, fmt))
    except OSError as exc:
        raise RunError(f"cannot write {target}: {exc.strerror or exc}") from None
    return targets
