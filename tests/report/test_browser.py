"""The report in a real browser, for every kind of study: a 1-D sweep, a
2-D map, a multi-start sweep, a continuation run both ways, continuation
branches over a sweep (``bevel-taichi continue``) and the quick start's own
study, with its representative points chosen automatically. Headless Chromium opens each page from
disk, offline, takes a screenshot and dumps the DOM in one launch: the page
must paint (not one colour), log no console error, keep its DOM, and hold
every section that kind of study has, each listed in the table of contents.

Chromium is a test requirement (Debian package ``chromium``; CI installs
it): without /usr/bin/chromium the test fails, unless BEVEL_TAICHI_SKIP_BROWSER=1.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import bevel_taichi as bt
from bevel_taichi.cli import main
from bevel_taichi.report import render_report

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

CHROMIUM = Path("/usr/bin/chromium")
WINDOW = (1280, 2000)
#: Offline and quiet: no network (every host name fails to resolve), no
#: first-run, sync, update or background traffic.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars",
         "--enable-logging=stderr", "--v=0"]
CONSOLE_ERRORS = ("Uncaught", "ERROR:CONSOLE", "Not allowed to load local resource", "net::ERR_")
TINY = {"steps_per_period": 32, "transient_periods": 6, "record_periods": 8}
#: Sections of every sweep's report, and those each kind adds (the quick
#: start's own study: the representative points chosen automatically).
SECTIONS = {"overview", "bifurcation", "located", "spectrum-map", "impacts", "amplitude", "run", "model", "spec"}
QUICKSTART = Path(__file__).resolve().parents[2] / "studies" / "quickstart.yaml"
KINDS = {
    "sweep": ({"name": "browser_sweep", "description": "headless <b>Chromium</b> check",
               "sweep": {"omega": {"start": 0.3, "stop": 2.2, "num": 16}}, "integration": TINY}, set()),
    "map": ({"name": "browser_map", "sweep": {"omega": {"start": 0.3, "stop": 2.2, "num": 10},
                                              "xi_p": [0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16]},
             "integration": TINY}, {"maps"}),
    "multistart": ({"name": "browser_multistart", "sweep": {"omega": {"start": 0.3, "stop": 2.2, "num": 8}},
                    "integration": TINY, "analysis": {"starts": 4}}, {"attractors"}),
    "both_ways": ({"name": "browser_both", "sweep": {"omega": {"start": 0.3, "stop": 2.2, "num": 12}},
                   "integration": {**TINY, "mode": "continuation", "direction": "both"}}, set()),
    "quickstart": (yaml.safe_load(QUICKSTART.read_text()), {"representative", "points"}),
    "branches": ({"name": "browser_branches", "model": {"f_g": 0.0271528, "mu1": 0.898346, "mu2": 0.339825,
                                                        "k1x": 0.128333, "k2x": 0.0695384},
                  "sweep": {"omega": {"start": 0.70, "stop": 0.78, "num": 5}},
                  "integration": {"steps_per_period": 64, "transient_periods": 100, "record_periods": 16},
                  "analysis": {"floquet": False, "lyapunov": False, "refine": False},
                  "continuation": {"transient_periods": 150, "probes": 3, "ds": 0.02, "ds_max": 0.04,
                                   "max_period": 2}}, {"continuation"}),
}


def chromium() -> str:
    if CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK):
        return str(CHROMIUM)
    if os.environ.get("BEVEL_TAICHI_SKIP_BROWSER") == "1":
        pytest.skip("BEVEL_TAICHI_SKIP_BROWSER=1")
    pytest.fail(f"{CHROMIUM} not found: install it (Debian: apt-get install -y chromium), "
                "or set BEVEL_TAICHI_SKIP_BROWSER=1 to skip the browser test")


def make(kind: str, folder: Path) -> Path:
    """The report of one tiny study of ``kind``."""
    spec, _ = KINDS[kind]
    out = folder / "out"
    bt.run_study(bt.load_study(spec), out)
    if kind == "branches":
        path = folder / "spec.yaml"
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        assert main(["continue", str(path), "-o", str(out)]) == 0
        return out / "report.html"
    return render_report(out)


def browse(report: Path, tmp_path: Path) -> tuple[subprocess.CompletedProcess, Path]:
    """Open ``report`` once: (the process, with the DOM on stdout; the screenshot)."""
    shot = tmp_path / "shot.png"
    proc = subprocess.run([chromium(), *FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                           f"--window-size={WINDOW[0]},{WINDOW[1]}", f"--screenshot={shot}", "--dump-dom",
                           report.resolve().as_uri()], capture_output=True, text=True, timeout=90, cwd=tmp_path)
    return proc, shot


def console_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if any(e in line for e in CONSOLE_ERRORS)]


@pytest.fixture(scope="module", params=list(KINDS))
def opened(request, tmp_path_factory):
    """(kind, the report's file, the browser's process, the screenshot) per kind of study."""
    chromium()
    folder = tmp_path_factory.mktemp(request.param)
    report = make(request.param, folder)
    proc, shot = browse(report, folder)
    return request.param, report, proc, shot


def test_screenshot_is_painted_and_console_clean(opened):
    _, _, proc, shot = opened
    assert shot.is_file(), proc.stderr[-2000:]
    assert not console_errors(proc.stderr), console_errors(proc.stderr)
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape[:2] == (WINDOW[1], WINDOW[0])
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    assert len(colours) > 50, "the screenshot is (nearly) one colour"
    dark = (pixels.sum(axis=2) < 200).mean()
    assert 0.001 < dark < 0.5, f"{dark:.1%} of the page is dark text or lines"


def test_dom_loads_whole_with_every_section_in_the_contents(opened):
    kind, report, proc, _ = opened
    assert proc.returncode == 0, proc.stderr[-2000:]
    dom = proc.stdout
    assert dom.rstrip().endswith("</html>")
    sections = re.findall(r'<section id="([\w-]+)"', dom)
    assert SECTIONS | KINDS[kind][1] <= set(sections), sections
    contents = re.search(r'<nav id="contents".*?</nav>', dom, re.S).group(0)
    assert set(sections) <= set(re.findall(r'href="#([\w-]+)"', contents))
    ids = set(re.findall(r'id="([\w-]+)"', dom))
    assert all(h in ids for h in re.findall(r'href="#([\w-]+)"', dom)), "a link to nothing"
    assert dom.count("<img") == report.read_text(encoding="utf-8").count("<img") >= 2
    assert "<math" in dom
    if kind == "sweep":
        assert "&lt;b&gt;Chromium&lt;/b&gt;" in dom and "<b>Chromium</b>" not in dom
    if kind == "quickstart":          # its regimes' points, each with its figure, and its chaotic band
        chosen = json.loads((report.parent / "summary.json").read_text())["points"]
        assert len(chosen) >= 4 and dom.count('alt="trajectory at') == len(chosen)
        assert 'id="bands"' in dom


def test_missing_chromium_fails_with_instructions(monkeypatch):
    monkeypatch.setitem(globals(), "CHROMIUM", Path("/nonexistent/chromium"))
    monkeypatch.delenv("BEVEL_TAICHI_SKIP_BROWSER", raising=False)
    with pytest.raises(pytest.fail.Exception, match="apt-get install -y chromium"):
        chromium()
