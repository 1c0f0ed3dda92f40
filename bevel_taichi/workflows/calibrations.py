"""Which values of the free parameters put the located points on their
targets (``bevel-taichi calibrate``): the spec's calibrate: block screened
or searched by :mod:`bevel_taichi.calibration`, resumably, into
``OUT/calibration.json``."""

from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

from .. import calibration as cal
from .. import outdir
from ..calibration.search import write_owned
from ..errors import InputError, RunError
from ..spec import CalibrateSpec, load_study
from ..textable import validation_problems

__all__ = ["RESULT", "calibrate"]

RESULT = "calibration.json"


def calibrate(path, out=None, *, screen: bool = False, progress=None, **overrides) -> dict:
    """Calibrate (or, with ``screen``, screen) the study at ``path``;
    ``overrides`` replace fields of its calibrate: block (maxiter, popsize,
    seed). Writes ``out/calibration.json`` (``out`` default: as for run)
    and returns its mapping (screening: screening.json's); ``out`` is
    locked while the calibration runs (:func:`bevel_taichi.outdir.writing`)."""
    study = load_study(path)
    if study.calibrate is None:
        raise InputError(f"{path}: the study has no calibrate: block")
    try:
        spec = CalibrateSpec.model_validate({**study.calibrate.model_dump(by_alias=True), **overrides})
    except ValidationError as exc:
        raise InputError(validation_problems(exc)) from None
    out = Path(out) if out is not None else study.results_dir
    for name in (RESULT, cal.STATE, cal.SCREENING):     # refuse before hours of work, not after
        if (out / name).exists() and name not in outdir.owned(out):
            raise InputError(f"{out / name} exists and bevel-taichi did not write it; move it away or choose "
                             f"another -o OUT")
    try:
        with outdir.writing(out):
            result = cal.run(study, spec, out, screening=screen, progress=progress)
            name = cal.SCREENING if screen else RESULT
            if not screen:
                write_owned(out, RESULT, result)
    except OSError as exc:
        raise RunError(f"cannot write into {out}: {exc.strerror or exc}") from None
    result["path"] = str(out / name)
    return result
