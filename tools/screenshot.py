"""The docs' screenshots of the design report, from headless Chromium.

    python tools/screenshot.py [--runs DIR] [--chromium PATH] [--docs DIR]

Runs the quick start and the seed baseline (``bevel-taichi run``, into
``--runs``, default ``runs/``; an existing results folder of the same study
is reused by rendering its report again) and writes, under ``--docs``
(default ``docs/``):

* ``report.png``: the quick start's first screen (summary box, speed ranges
  to avoid, contents, bifurcation diagram with its rpm axis);
* ``report_seed_baseline.png``: the seed baseline's first screen;
* ``report_seed_baseline_figures.png``: its bifurcation diagram and
  amplitudes alone (the window's peak beside the samples, the load factor);
* ``report_key.png``: the quick start's key (the glossary of the page).

A view that shows some sections alone is a copy of the page with a style
hiding the others, in a temporary folder: the report itself is never
touched. Chromium runs offline (every host name fails to resolve).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bevel_taichi as bt  # noqa: E402
from bevel_taichi import store  # noqa: E402
from bevel_taichi.report import render_report  # noqa: E402

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND"]
WIDTH = 1100
#: (file, study, sections shown alone or None for the whole page's top, window height).
SHOTS = (("report.png", "quickstart", None, 1560),
         ("report_seed_baseline.png", "seed_baseline", None, 1560),
         ("report_seed_baseline_figures.png", "seed_baseline", ("bifurcation", "amplitude"), 1900),
         ("report_key.png", "quickstart", ("key",), 1100))


def results(study: str, runs: Path) -> Path:
    """The study's results folder under ``runs``, run now unless it holds
    results of the same spec (then only its report is rendered again)."""
    spec = bt.load_study(ROOT / "studies" / f"{study}.yaml")
    out = runs / study
    if store.existing_hash(out) == spec.hash:
        render_report(out)
    else:
        subprocess.run([sys.executable, "-m", "bevel_taichi", "run", str(ROOT / "studies" / f"{study}.yaml"),
                        "-o", str(out), "--quiet"], check=True, cwd=ROOT)
    return out / "report.html"


def alone(page: Path, sections: tuple[str, ...], folder: Path) -> Path:
    """A copy of ``page`` in ``folder`` that shows only ``sections`` (ids)."""
    keep = "".join(f":not(#{s})" for s in sections)
    style = f"<style>main > *{keep} {{ display: none !important; }}</style>"
    copy = folder / f"{page.parent.name}_{'_'.join(sections)}.html"
    copy.write_text(page.read_text(encoding="utf-8").replace("</head>", style + "</head>", 1), encoding="utf-8")
    return copy


def shoot(chromium: str, page: Path, target: Path, height: int, profile: Path) -> None:
    subprocess.run([chromium, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WIDTH},{height}",
                    f"--screenshot={target}", page.resolve().as_uri()],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    print(f"{target}: {target.stat().st_size / 1e3:.0f} kB from {page.name}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", default="runs", help="results folders (default: runs/)")
    parser.add_argument("--docs", default=str(ROOT / "docs"), help="where the screenshots go (default: docs/)")
    parser.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = parser.parse_args(argv)
    runs, docs = Path(args.runs), Path(args.docs)
    docs.mkdir(parents=True, exist_ok=True)
    pages = {study: results(study, runs) for study in {s[1] for s in SHOTS}}
    with tempfile.TemporaryDirectory() as tmp:
        for name, study, sections, height in SHOTS:
            page = alone(pages[study], sections, Path(tmp)) if sections else pages[study]   # figures embedded
            shoot(args.chromium, page, docs / name, height, Path(tmp) / "profile")
    return 0


if __name__ == "__main__":
    sys.exit(main())
