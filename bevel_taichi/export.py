"""A results directory as flat tables, for a spreadsheet or a data frame
(``bevel-taichi export RUN``).

Two tables, written by pandas (from the results through xarray), as CSV or
Parquet (Parquet needs pyarrow: ``pip install 'bevel-taichi[export]'``):

- the points: one row per grid point (and per start of a multi-start run,
  with its ``start_*`` values and ``attractor``, and per direction of a
  continuation run both ways): the swept axes, the motion class, the
  impact regime, lle and lle_se, the window's amplitudes (x_n and F: RMS,
  min, max) and their physical values (:func:`bevel_taichi.model.units`):
  ``pinion_rpm``, ``mesh_hz``, ``x_n_pp`` and ``x_n_pp_um``,
  ``x_n_max_um``, ``F_max_N``, ``F_rms_N`` and the dynamic load factor
  ``load_factor`` = F_max / f_g;
- the located points (summary ``bifurcations``): one row each, with
  ``pinion_rpm``; nested evidence as JSON text.

The located points go to the points file's path with ``.bifurcations``
before its suffix (``sweep.csv`` and ``sweep.bifurcations.csv``). An
existing file is never replaced unless ``force`` is given: the user may
have written it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .model import PhysicalData, units

__all__ = ["COLUMNS", "FORMATS", "PARQUET_MISSING", "bifurcations_table", "paths", "points_table"]

FORMATS = ("csv", "parquet")
#: Per-point results variables exported when the run has them, in this order.
COLUMNS = ("motion", "motion_reason", "period", "impact", "lle", "lle_se", "k01",
           "x_n_rms", "x_n_min", "x_n_max", "F_rms", "F_min", "F_max", "floquet_abs_max",
           "impacts_front", "impacts_back", "separation_fraction", "back_contact_fraction", "failed", "status")
PARQUET_MISSING = ("Parquet needs pyarrow, which is not installed: pip install 'bevel-taichi[export]' "
                   "(or write --format csv)")


def paths(out: Path, fmt: str, path=None, name: str = "export") -> tuple[Path, Path]:
    """The points file and the located points' file beside it."""
    points = Path(path) if path is not None else out / f"{name}.{fmt}"
    suffix = points.suffix or f".{fmt}"
    stem = points.name[: -len(points.suffix)] if points.suffix else points.name
    return points, points.with_name(f"{stem}.bifurcations{suffix}")


def points_table(ds, study):
    """The points as a pandas DataFrame (module docs)."""
    dims = list(ds["failed"].dims)
    names = [v for v in COLUMNS if v in ds and set(ds[v].dims) <= set(dims)]
    per_start = sorted(v for v in ds.data_vars if "start" in ds[v].dims and set(ds[v].dims) <= {*dims, "start"})
    if per_start:           # a multi-start run: one row per grid point and start, the point's values repeated
        dims, names = [*dims, "start"], [*names, *per_start]
    df = ds[names].to_dataframe().reset_index()
    df = df[[*dims, *names]]
    for v in ("motion", "motion_reason", "impact", "start_motion", "start_impact"):
        if v in df:
            df[v] = df[v].astype(str)
    scale = units(PhysicalData(**study.spec.physical.model_dump()))
    f_g = df["f_g"].to_numpy(float) if "f_g" in df else study.base_parameters["f_g"]
    omega = df["omega"].to_numpy(float) if "omega" in df else np.full(len(df), study.base_parameters["omega"])
    df["pinion_rpm"], df["mesh_hz"] = scale.rpm(omega), scale.mesh_hz(omega)
    if {"x_n_min", "x_n_max"} <= set(df):
        df["x_n_pp"] = df["x_n_max"] - df["x_n_min"]
        df["x_n_pp_um"] = scale.micrometres(df["x_n_pp"])
        df["x_n_max_um"] = scale.micrometres(df["x_n_max"])
    for v in ("F_max", "F_rms"):
        if v in df:
            df[f"{v}_N"] = scale.newtons(df[v])
    if "F_max" in df:
        df["load_factor"] = scale.load_factor(df["F_max"], f_g)
    return df


def bifurcations_table(summary: dict, study):
    """The located points as a pandas DataFrame, nested values as JSON text."""
    import pandas as pd

    scale = units(PhysicalData(**study.spec.physical.model_dump()))
    rows = []
    for i, m in enumerate(summary.get("bifurcations") or []):
        row = {"n": i + 1, **{k: (json.dumps(v) if isinstance(v, (dict, list)) else v) for k, v in m.items()}}
        if m.get("omega") is not None:
            row["pinion_rpm"] = float(scale.rpm(m["omega"]))
        rows.append(row)
    columns = ["n", "kind", "omega", "pinion_rpm", "omega_lo", "omega_hi", "from", "to", "direction"]
    df = pd.DataFrame(rows)
    if df.empty:
        return pd.DataFrame(columns=columns)
    first = [c for c in columns if c in df]
    return df[first + [c for c in df if c not in first]]
