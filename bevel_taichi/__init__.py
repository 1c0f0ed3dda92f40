"""bevel-taichi: nonlinear dynamics of bevel-gear transmissions.

A study (YAML) names a grid of model parameters; Taichi kernels integrate
one trajectory per grid point; the results land in ``OUT/results.zarr`` and
``OUT/summary.json``. Public API::

    import bevel_taichi as bt
    study = bt.load_study("studies/quickstart.yaml")
    ds = bt.run_study(study, out="runs/quickstart")   # xarray.Dataset
    ds.attrs["summary"]["bifurcations"]                # summary.json's content, also without out

``bt.basins(study, out=None)`` computes the basins of attraction of the
spec's ``basins:`` block (an xarray Dataset). ``bt.init(arch=...)``
chooses the Taichi backend (default: the study's arch, cpu unless it says
otherwise); nothing initialises Taichi at import time.
"""

import inspect as _inspect
import os as _os

# Taichi prints a banner on import; a CLI tool's stdout is for its own output.
_os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")
_os.environ.setdefault("TI_LOG_LEVEL", "warn")
# Taichi's import decorates about 130 of its own functions, and each
# decoration reads the importing frame's source line (inspect.getframeinfo).
# That frame is importlib's frozen bootstrap, a file inspect maps to no
# module, so each lookup scans every loaded module: half of `import taichi`
# once xarray and matplotlib are loaded (benchmarks/NOTES.md, section 56).
# Naming the modules that frozen code belongs to ends the scans; inspect's
# answers stay the same (that code has no source to read).
for _name in ("importlib._bootstrap", "importlib._bootstrap_external"):
    _inspect.modulesbyfile.setdefault(f"<frozen {_name}>", _name)

from ._version import __version__  # noqa: E402
from .engine import init  # noqa: E402
from .errors import BevelError, InputError, RunError, SpecError  # noqa: E402
from .model import DEFAULTS, PARAM_NAMES, PhysicalData  # noqa: E402
from .pipeline import RunInterrupted  # noqa: E402
from .spec import Study, load_study  # noqa: E402
from .workflows.basin_maps import basins  # noqa: E402
from .workflows.studies import run_study  # noqa: E402

__all__ = [
    "BevelError", "DEFAULTS", "InputError", "PARAM_NAMES", "PhysicalData", "RunError",
    "RunInterrupted", "SpecError", "Study", "basins", "init", "load_study", "run_study", "__version__",
]
