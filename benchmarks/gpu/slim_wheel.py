"""Rewrite a taichi wheel without what Python never loads (the C API
library, C headers, examples, GUI assets): 56 MB -> 35 MB for taichi 1.7.4,
so the wheels fit the device tool's 64 MiB limit on what travels.

    python benchmarks/gpu/slim_wheel.py WHEEL

The wheel's RECORD keeps only the entries of the files left.
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

DROP = ("taichi/_lib/c_api/", "taichi/examples/", "taichi/assets/", ".data/")


def dropped(name: str) -> bool:
    return any(part in name for part in DROP)


def slim(wheel: Path) -> tuple[int, int]:
    tmp = wheel.with_suffix(".slim")
    with zipfile.ZipFile(wheel) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if dropped(item.filename):
                continue
            data = src.read(item)
            if item.filename.endswith(".dist-info/RECORD"):
                lines = data.decode().splitlines()
                data = ("\n".join(ln for ln in lines if not dropped(ln.split(",")[0])) + "\n").encode()
            dst.writestr(item, data)
    before = wheel.stat().st_size
    tmp.replace(wheel)
    return before, wheel.stat().st_size


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        before, after = slim(Path(arg))
        print(f"{arg}: {before / 1e6:.1f} MB -> {after / 1e6:.1f} MB")
