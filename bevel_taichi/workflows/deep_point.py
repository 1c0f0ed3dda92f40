"""One point in depth (``bevel-taichi point``): the point analysed by
:func:`bevel_taichi.point.analyze_point` and written as
``point_<tag>.npz``, ``.json`` and its own page ``point_<tag>.html`` (with
``figures/point_<tag>.png``)."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np

from .. import outdir
from ..files import write_atomic
from ..point import PointResult, analyze_point, point_files
from ..spec import load_study

__all__ = ["point", "write_point"]


def point(path, omega: float, sets: dict | None = None, out=None, *, direction: str | None = None,
          results=None):
    """Analyse one point of the study at ``path`` and write its files;
    returns (PointResult, {kind: path}) (kinds: npz, json, html, png).
    ``direction`` and ``results`` choose the start of a continuation study's
    point (:func:`bevel_taichi.point.point_start`). The output directory is
    locked for the whole command (:func:`bevel_taichi.outdir.writing`)."""
    study = load_study(path)
    out = Path(out) if out is not None else study.results_dir
    with outdir.writing(out):
        result = analyze_point(study, omega, sets, direction=direction, results=results)
        paths = write_point(out, result, study)
    return result, paths


def write_point(out: str | os.PathLike, result: PointResult, study=None) -> dict[str, Path]:
    """Write point_<tag>.npz, .json and .html (and figures/point_<tag>.png)
    into ``out``; return their paths by kind. Refuses (InputError) before
    writing anything when one of those names holds a file this tool did not
    write. ``study`` gives the page its parameter table (None: the point's
    own values only). ``out`` is locked while they are written
    (:func:`bevel_taichi.outdir.writing`)."""
    out = Path(out)
    files = point_files(result)
    with outdir.writing(out):
        return _write_point_locked(out, files, result, study)


def _write_point_locked(out: Path, files: dict[str, str], result: PointResult, study) -> dict[str, Path]:
    """:func:`write_point` once ``out`` is locked."""
    from ..report.point_page import render_point

    out.mkdir(parents=True, exist_ok=True)
    outdir.refuse_foreign(out, files.values())
    outdir.claim(out, *files.values(), by="point")   # before writing: an interrupt leaves nothing unclaimed
    paths = {k: out / rel for k, rel in files.items()}
    npz = io.BytesIO()
    np.savez_compressed(npz, **result.arrays)
    write_atomic(paths["npz"], npz.getvalue())
    body = {**result.summary, "data": files["npz"], "html": files["html"]}
    write_atomic(paths["json"], json.dumps(body, indent=2, allow_nan=False) + "\n")
    html, png = render_point(result, study, files["png"])
    if png is not None:
        paths["png"].parent.mkdir(exist_ok=True)
        write_atomic(paths["png"], png)
    else:
        paths.pop("png")
        outdir.disown(out, files["png"])
    write_atomic(paths["html"], html)
    return paths
