"""The report in a real browser: headless Chromium opens the file from disk,
offline, and takes a screenshot; the page must paint (not one colour), log
no console error and keep its DOM.

Chromium is a test requirement (Debian package ``chromium``; CI installs
it): without /usr/bin/chromium the test fails, unless BEVEL_TAICHI_SKIP_BROWSER=1.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import bevel_taichi as bt
from bevel_taichi.report import render_report

CHROMIUM = Path("/usr/bin/chromium")
WINDOW = (1280, 2000)
#: Offline and quiet: no network (every host name fails to resolve), no
#: first-run, sync, update or background traffic.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars",
         "--enable-logging=stderr", "--v=0"]
CONSOLE_ERRORS = ("Uncaught", "ERROR:CONSOLE", "Not allowed to load local resource", "net::ERR_")


def chromium() -> str:
    if CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK):
        return str(CHROMIUM)
    if os.environ.get("BEVEL_TAICHI_SKIP_BROWSER") == "1":
        pytest.skip("BEVEL_TAICHI_SKIP_BROWSER=1")
    pytest.fail(f"{CHROMIUM} not found: install it (Debian: apt-get install -y chromium), "
                "or set BEVEL_TAICHI_SKIP_BROWSER=1 to skip the browser test")


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("browser")
    bt.run_study(bt.load_study({
        "name": "browser", "description": "headless <b>Chromium</b> check",
        "sweep": {"omega": {"start": 0.3, "stop": 2.2, "num": 20}, "xi_p": [0.08, 1.0]},
        "integration": {"steps_per_period": 32, "transient_periods": 6, "record_periods": 8},
    }), out)
    return render_report(out)


def browse(report: Path, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([chromium(), *FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                           f"--window-size={WINDOW[0]},{WINDOW[1]}", *args, report.resolve().as_uri()],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path)


def console_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if any(e in line for e in CONSOLE_ERRORS)]


def test_screenshot_is_painted_and_console_clean(report, tmp_path):
    shot = tmp_path / "report.png"
    proc = browse(report, tmp_path, f"--screenshot={shot}")
    assert shot.is_file(), proc.stderr[-2000:]
    assert not console_errors(proc.stderr), console_errors(proc.stderr)
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert pixels.shape[:2] == (WINDOW[1], WINDOW[0])
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    assert len(colours) > 50, "the screenshot is (nearly) one colour"
    dark = (pixels.sum(axis=2) < 200).mean()
    assert 0.001 < dark < 0.5, f"{dark:.1%} of the page is dark text or lines"


def test_dom_loads_whole(report, tmp_path):
    proc = browse(report, tmp_path, "--dump-dom")
    assert proc.returncode == 0, proc.stderr[-2000:]
    dom = proc.stdout
    assert not console_errors(proc.stderr), console_errors(proc.stderr)
    assert dom.rstrip().endswith("</html>")
    assert 'id="bifurcation"' in dom and 'id="amplitude"' in dom
    assert dom.count("<img") == report.read_text(encoding="utf-8").count("<img") >= 2
    assert "&lt;b&gt;Chromium&lt;/b&gt;" in dom and "<b>Chromium</b>" not in dom
    assert "<math" in dom


def test_missing_chromium_fails_with_instructions(monkeypatch):
    monkeypatch.setitem(globals(), "CHROMIUM", Path("/nonexistent/chromium"))
    monkeypatch.delenv("BEVEL_TAICHI_SKIP_BROWSER", raising=False)
    with pytest.raises(pytest.fail.Exception, match="apt-get install -y chromium"):
        chromium()

