"""The package's import names the modules of importlib's frozen files for
inspect (bevel_taichi/__init__.py): inspect's answers about a frame of that
code stay what they were, and `import taichi` stops scanning every loaded
module for each function it decorates."""

from __future__ import annotations

import inspect
import subprocess
import sys

import bevel_taichi  # noqa: F401  (the import under test)

FROZEN = "<frozen importlib._bootstrap>"


def _bootstrap_frame(tmp_path, monkeypatch):
    """A frame of importlib's frozen bootstrap: the one that runs a module's
    code, captured by that module while it is imported."""
    (tmp_path / "frame_catcher.py").write_text("import sys\nFRAME = sys._getframe(1)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "frame_catcher", raising=False)
    import frame_catcher

    assert frame_catcher.FRAME.f_code.co_filename == FROZEN
    return frame_catcher.FRAME


def test_inspect_answers_the_same_about_a_frozen_frame(tmp_path, monkeypatch):
    frame = _bootstrap_frame(tmp_path, monkeypatch)
    assert inspect.modulesbyfile[FROZEN] == "importlib._bootstrap"
    named = inspect.getframeinfo(frame)
    monkeypatch.delitem(inspect.modulesbyfile, FROZEN)
    unnamed = inspect.getframeinfo(frame)
    assert named == unnamed
    assert named.code_context is None          # no source: Taichi reads "not inside a class"


_COUNT_SCANS = """
import inspect, sys
import bevel_taichi
if sys.argv[1] == "unnamed":
    for name in ("importlib._bootstrap", "importlib._bootstrap_external"):
        del inspect.modulesbyfile[f"<frozen {name}>"]
import xarray
scans = []
getmodule = inspect.getmodule
def counted(obj, filename=None):
    if filename is not None and filename not in inspect.modulesbyfile:
        scans.append(filename)
    return getmodule(obj, filename)
inspect.getmodule = counted
import taichi
print(len(scans))
"""


def test_importing_taichi_scans_no_module_list():
    def scans(mode: str) -> int:
        done = subprocess.run([sys.executable, "-c", _COUNT_SCANS, mode], capture_output=True, text=True,
                              check=True)
        return int(done.stdout.split()[-1])

    assert scans("named") == 0
    assert scans("unnamed") > 30             # about three per function Taichi decorates
