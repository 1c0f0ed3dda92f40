"""A kernel compiled late in a process reads the source the process imported.

Taichi parses a ti.func's text when a kernel first uses it. Editing a
kernel module after the import once made a located tangent kernel, first
compiled deep inside a long test run, parse the function above ``advance``
at ``advance``'s old line numbers (an assertion on its argument count in
Taichi's ``build_FunctionDef``). The kernel modules pin their text at
import (bevel_taichi/kernels/source.py)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "bevel_taichi"

# Import located.py, insert lines above its functions on disk, then ask for
# advance's source the way Taichi does when it compiles it.
EDIT_AFTER_IMPORT = """
import inspect, pathlib, sys
sys.path.insert(0, sys.argv[1])
from bevel_taichi.kernels import located
path = pathlib.Path(located.__file__)
assert path.is_relative_to(sys.argv[1]), path
path.write_text(path.read_text().replace('\"\"\"Located crossings:', '\"\"\"Located crossings:' + chr(10) * 4, 1))
lines, _ = inspect.getsourcelines(located.advance)
print(next(line for line in lines if line.startswith("def ")).split("(")[0])
"""


def test_a_module_edited_after_import_compiles_from_the_imported_text(tmp_path):
    shutil.copytree(PACKAGE, tmp_path / "bevel_taichi", ignore=shutil.ignore_patterns("__pycache__"))
    out = subprocess.run([sys.executable, "-c", EDIT_AFTER_IMPORT, str(tmp_path)], check=True,
                         capture_output=True, text=True, timeout=300).stdout
    assert out.strip() == "def advance"
