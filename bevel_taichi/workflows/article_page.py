"""The article's claims beside the model's measured values (``bevel-taichi
article``): the shipped article studies run (complete runs of the same
spec reused), then docs/article.md and the generated blocks of README.md
and of the studies' headers written or compared by
:mod:`bevel_taichi.article`."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from .. import article as art
from ..errors import InputError

__all__ = ["article", "measure"]


def measure(root: Path, runs: Path, *, progress: Callable[[str], None] | None = None) -> art.Runs:
    """Run every study of :data:`bevel_taichi.article.STUDIES` from ``root/studies`` into
    ``runs/<name>`` (a complete run of the same spec there is reused) and
    return what the page reads."""
    import xarray as xr

    from ..continuation.run import continue_study
    from ..pipeline import run_study
    from ..spec import load_study

    missing = [str(art.study_path(root, n)) for n in art.STUDIES if not art.study_path(root, n).is_file()]
    if missing:
        raise InputError(f"{root}: not a bevel-taichi checkout: missing {', '.join(missing)}")
    out = art.Runs()
    for name, how in art.STUDIES.items():
        study = load_study(art.study_path(root, name))
        out.studies[name] = study
        if progress:
            progress(f"{how} {name}")
        if how == "run":
            run_study(study, out=Path(runs) / name, resume=True)
            out.summaries[name] = json.loads((Path(runs) / name / "summary.json").read_text())
            out.datasets[name] = xr.open_zarr(Path(runs) / name / "results.zarr").load()
        else:
            record = continue_study(study, out=Path(runs) / name)
            out.continuation = {k: v for k, v in record.items() if k not in ("lines", "report", "report_error")}
    return out


def article(root=".", runs=None, *, check: bool = False, progress=None) -> dict:
    """Measure and write (or, with ``check``, compare); returns
    ``{"changed": [...]}`` (written files) or ``{"stale": [...]}``."""
    root = Path(root)
    runs = Path(runs) if runs is not None else root / "runs" / "article"
    files = art.generate(root, measure(root, runs, progress=progress))
    if check:
        return {"stale": art.stale(root, files)}
    return {"changed": art.write(root, files)}
