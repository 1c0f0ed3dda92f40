"""The design chart in the continuation's report, in headless Chromium: after
``continue --two-parameter xi_p`` the page paints, logs no console error and
holds the chart (its figure and its tables of curves and codimension-2
points) inside the continuation section. Chromium as in tests/report's
browser test (/usr/bin/chromium; BEVEL_TAICHI_SKIP_BROWSER=1 skips)."""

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

from bevel_taichi.cli import main
from bevel_taichi.report import design_chart

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars", "--enable-logging=stderr", "--v=0"]
CONSOLE_ERRORS = ("Uncaught", "ERROR:CONSOLE", "Not allowed to load local resource", "net::ERR_")
SPEC = {
    "name": "design_chart_page", "model": {"eps": 0.3, "xi_p": 0.08, "b": 1.0, "b_j": 1.0},
    "sweep": {"omega": {"start": 0.6, "stop": 0.78, "num": 10}},
    "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 100, "record_periods": 8},
    "record": ["x_n"],
    "continuation": {"transient_periods": 200, "probes": 4, "ds": 0.02, "ds_max": 0.04, "max_period": 1,
                     "two_parameter": {"parameter": "xi_p", "range": [0.04, 0.3], "max_points": 80}},
}


def chromium() -> str:
    if CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK):
        return str(CHROMIUM)
    if os.environ.get("BEVEL_TAICHI_SKIP_BROWSER") == "1":
        pytest.skip("BEVEL_TAICHI_SKIP_BROWSER=1")
    pytest.fail(f"{CHROMIUM} not found: install it (Debian: apt-get install -y chromium), "
                "or set BEVEL_TAICHI_SKIP_BROWSER=1 to skip the browser test")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    browser = chromium()
    folder = tmp_path_factory.mktemp("design_chart")
    path = folder / "spec.yaml"
    path.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    out = folder / "out"
    assert main(["continue", str(path), "-o", str(out), "--two-parameter"]) == 0
    shot = folder / "shot.png"
    proc = subprocess.run([browser, *FLAGS, f"--user-data-dir={folder / 'profile'}", "--window-size=1280,2400",
                           f"--screenshot={shot}", "--dump-dom", (out / "report.html").resolve().as_uri()],
                          capture_output=True, text=True, timeout=90, cwd=folder)
    return out, proc, shot


def test_the_page_paints_without_console_errors(page):
    _, proc, shot = page
    assert proc.returncode == 0 and shot.is_file(), proc.stderr[-2000:]
    assert not [line for line in proc.stderr.splitlines() if any(e in line for e in CONSOLE_ERRORS)]
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50


def test_the_chart_sits_in_the_continuation_section_with_its_tables(page):
    out, proc, _ = page
    dom = proc.stdout
    section = re.search(r'<section id="continuation">.*?</section>', dom, re.S).group(0)
    chart = re.search(r'<div id="design-chart">.*?</div>\s*</section>', section + "</section>", re.S)
    assert chart, "no design chart in the continuation section"
    assert 'alt="design chart: fold and doubling curves in omega and xi_p"' in chart.group(0)
    body = json.loads((out / "continuation.json").read_text())
    assert chart.group(0).count("<tr>") >= len(body["curves"]) + 1
    if body["codim2_points"]:
        assert "cusp" in chart.group(0)
    assert (out / "figures" / "design-chart.png").is_file()


def test_the_hysteresis_band_lies_between_the_fold_curves(page):
    body = json.loads((page[0] / "continuation.json").read_text())
    (band,) = design_chart.hysteresis_bands(body)             # one loop: the two folds' curves meet at a cusp
    q, low, high = band
    inside = np.isfinite(low)
    assert inside.any() and (high[inside] > low[inside]).all()
    at_start = np.argmin(np.abs(q - 0.08))               # the one-parameter folds at the start value
    folds = sorted(s["omega"] for s in body["special_points"] if s["kind"] == "fold")
    assert low[at_start] == pytest.approx(folds[0], abs=5e-3) and high[at_start] == pytest.approx(folds[-1], abs=5e-3)
