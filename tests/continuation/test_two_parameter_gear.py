"""``bevel-taichi continue --two-parameter xi_p`` on the gear model with the
project's former default parameters (the default physical data, no
calibration) and eps 0.3: the P1 branch folds twice near omega 0.66 and
0.71 at xi_p 0.08, and the loop closes at a cusp near xi_p 0.14, omega
0.72. The fold curve is checked against one-parameter continuations
repeated at fixed xi_p, and the cusp against where such runs stop finding
the fold pair; the design chart in the report is opened in headless
Chromium (as tests/report's browser test: /usr/bin/chromium,
BEVEL_TAICHI_SKIP_BROWSER=1 skips); then the command's bad inputs."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from PIL import Image

import bevel_taichi as bt
from bevel_taichi.cli import main
from bevel_taichi.continuation.run import continue_study
from bevel_taichi.report import design_chart

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

SPEC = {
    "name": "former_defaults_eps03", "model": {"eps": 0.3, "xi_p": 0.08, "b": 1.0, "b_j": 1.0},
    "sweep": {"omega": {"start": 0.6, "stop": 0.78, "num": 10}},
    "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 100, "record_periods": 8},
    "analysis": {"floquet": False, "lyapunov": False, "refine": False},
    "record": ["x_n"],
    "continuation": {"transient_periods": 200, "probes": 4, "ds": 0.02, "ds_max": 0.04, "max_period": 1,
                     "two_parameter": {"parameter": "xi_p", "range": [0.06, 0.3], "at": [0.1]}},
}


def write(folder, spec: dict):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{spec['name']}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def one_parameter_folds(xi_p: float, ds: float = 0.02, span=(0.6, 0.78)) -> list[float]:
    spec = json.loads(json.dumps(SPEC))
    spec["model"]["xi_p"] = xi_p
    spec["sweep"]["omega"] = {"start": span[0], "stop": span[1], "num": 10}
    spec["continuation"].update(ds=ds, ds_max=max(ds, 0.04) if ds >= 0.02 else ds)
    spec["continuation"].pop("two_parameter")
    result = continue_study(bt.load_study(spec))
    return sorted(s["omega"] for s in result["special_points"] if s["kind"] == "fold")


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    folder = tmp_path_factory.mktemp("two_parameter")
    out = folder / "out"
    rc = main(["continue", str(write(folder, SPEC)), "-o", str(out), "--two-parameter", "xi_p"])
    return rc, out, json.loads((out / "continuation.json").read_text())


def cusps(body):
    return [p for p in body["codim2_points"] if p["kind"] == "cusp"]


def test_the_command_finds_the_cusp_where_the_loop_closes(done):
    rc, _, body = done
    assert rc == 0
    assert {c["kind"] for c in body["curves"]} == {"fold"}
    for c in body["curves"]:
        assert c["points"][0]["located_to"] is None                  # located by the omega continuation
        assert all(p["located_to"] <= 1e-9 for p in c["points"][1:])  # the test function's zero, to locate_tol
    found = cusps(body)
    assert found, [c["status"] for c in body["curves"]]
    for cusp in found:
        # repeated one-parameter runs by hand: two folds at xi_p 0.136, none at 0.14 (steps 0.02-0.04)
        assert 0.136 - 0.004 < cusp["xi_p"] < 0.14 + 0.004
        assert abs(cusp["omega"] - 0.72) < 0.004
        assert cusp["evidence"]["projected_secant_cosine"] < 0 and len(cusp["evidence"]["multipliers"]) == 14


def test_the_cusp_lies_between_a_closed_and_an_open_loop(done):
    """Fine one-parameter runs (steps 0.001) 0.004 below the cusp still find
    the fold pair, within 0.004 of the cusp's omega; 0.004 above, none."""
    cusp = cusps(done[2])[0]
    below = one_parameter_folds(cusp["xi_p"] - 0.004, ds=0.001, span=(0.71, 0.73))
    assert len(below) >= 2 and max(abs(np.array(below) - cusp["omega"])) < 0.004
    assert one_parameter_folds(cusp["xi_p"] + 0.004, ds=0.001, span=(0.71, 0.73)) == []


def test_fold_curve_points_match_repeated_one_parameter_folds(done):
    """A point of each fold's curve: a one-parameter run at the point's
    xi_p has a fold within 1e-4 of its omega."""
    for start in ((0.7, 1.0), (0.6, 0.7)):
        (curve,) = [c for c in done[2]["curves"] if c["status"] == "cusp"
                    and start[0] < c["points"][0]["omega"] < start[1]]
        points = [p for p in curve["points"] if 0.09 <= p["xi_p"] <= 0.135]
        p = points[len(points) // 2]
        folds = one_parameter_folds(p["xi_p"], span=(0.62, 0.76))
        assert min(abs(np.array(folds) - p["omega"])) < 1e-4, (p, folds)


def test_curves_zarr_carries_names_and_units(done):
    _, out, body = done
    ds = xr.open_zarr(out / "curves.zarr", consolidated=True)
    assert ds.sizes["curve_point"] == sum(c["n_points"] for c in body["curves"])
    assert ds.sizes["codim2"] == len(body["codim2_points"])
    for name in ("omega", "xi_p", "state", "multipliers_real", "test_function", "located_to", "curve_kind",
                 "codim2_xi_p"):
        assert {"long_name", "units"} <= set(ds[name].attrs)


CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars", "--enable-logging=stderr", "--v=0"]
CONSOLE_ERRORS = ("Uncaught", "ERROR:CONSOLE", "Not allowed to load local resource", "net::ERR_")


@pytest.fixture(scope="module")
def page(done, tmp_path_factory):
    """The command's report opened once: (the browser's process, with the DOM on stdout; the screenshot)."""
    if not (CHROMIUM.is_file() and os.access(CHROMIUM, os.X_OK)):
        if os.environ.get("BEVEL_TAICHI_SKIP_BROWSER") == "1":
            pytest.skip("BEVEL_TAICHI_SKIP_BROWSER=1")
        pytest.fail(f"{CHROMIUM} not found: install it (Debian: apt-get install -y chromium), "
                    "or set BEVEL_TAICHI_SKIP_BROWSER=1 to skip the browser test")
    folder = tmp_path_factory.mktemp("browser")
    shot = folder / "shot.png"
    proc = subprocess.run([str(CHROMIUM), *FLAGS, f"--user-data-dir={folder / 'profile'}",
                           "--window-size=1280,2400", f"--screenshot={shot}", "--dump-dom",
                           (done[1] / "report.html").resolve().as_uri()],
                          capture_output=True, text=True, timeout=90, cwd=folder)
    return proc, shot


def test_the_report_paints_without_console_errors(page):
    proc, shot = page
    assert proc.returncode == 0 and shot.is_file(), proc.stderr[-2000:]
    assert not [line for line in proc.stderr.splitlines() if any(e in line for e in CONSOLE_ERRORS)]
    assert len(np.unique(np.asarray(Image.open(shot).convert("RGB")).reshape(-1, 3), axis=0)) > 50


def test_the_design_chart_sits_in_the_continuation_section(done, page):
    _, out, body = done
    section = re.search(r'<section id="continuation">.*?</section>', page[0].stdout, re.S).group(0)
    start = section.find('<div id="design-chart">')
    assert start >= 0, "no design chart in the continuation section"
    chart = section[start:]
    assert 'alt="design chart: fold and doubling curves in omega and xi_p"' in chart
    assert chart.count("<tr>") >= len(body["curves"]) + len(body["codim2_points"]) + 2
    assert "cusp" in chart and (out / "figures" / "design-chart.png").is_file()
    assert "= 0.1</th>" in chart                             # each curve's omega at the block's at: values


def test_the_curves_cross_xi_p_0_1_at_the_one_parameter_folds(done):
    """The table's crossings (linear between curve points) against a
    one-parameter run at xi_p 0.1 (folds 0.685481 and 0.713025)."""
    folds = one_parameter_folds(0.1)
    crossing = [w for c in done[2]["curves"] for w in design_chart.crossings(c, "xi_p", 0.1)]
    assert len(crossing) >= 2
    for w in crossing:
        assert min(abs(np.array(folds) - w)) < 1e-3


def test_the_hysteresis_band_lies_between_the_two_folds(done):
    body = done[2]
    (band,) = design_chart.hysteresis_bands(body)             # one loop: the two folds' curves meet at a cusp
    q, low, high = band
    inside = np.isfinite(low)
    assert inside.any() and (high[inside] > low[inside]).all()
    at_start = np.argmin(np.abs(q - 0.08))               # the one-parameter folds at the start value
    folds = sorted(s["omega"] for s in body["special_points"] if s["kind"] == "fold")
    assert low[at_start] == pytest.approx(folds[0], abs=5e-3) and high[at_start] == pytest.approx(folds[-1], abs=5e-3)


def test_unknown_second_parameter_is_refused(tmp_path, capsys):
    rc = main(["continue", str(write(tmp_path, SPEC)), "-o", str(tmp_path / "out"), "--two-parameter", "zeta"])
    assert rc == 2 and "'zeta': not a model parameter" in capsys.readouterr().err
    assert not (tmp_path / "out" / "continuation.json").exists()


def test_a_range_that_excludes_the_start_names_its_line_and_key(tmp_path, capsys):
    spec = json.loads(json.dumps(SPEC))
    spec["continuation"]["two_parameter"]["range"] = [0.2, 0.3]
    path = write(tmp_path, spec)
    rc = main(["continue", str(path), "-o", str(tmp_path / "out"), "--two-parameter"])
    err = capsys.readouterr().err
    assert rc == 2 and f"{path}:" in err and "continuation.two_parameter.range" in err
    assert "excludes xi_p's start value 0.08" in err


def test_a_study_without_special_points_says_so_and_keeps_its_branches(tmp_path, capsys):
    spec = json.loads(json.dumps(SPEC))
    spec["sweep"]["omega"] = {"start": 0.40, "stop": 0.50, "num": 5}
    rc = main(["continue", str(write(tmp_path, spec)), "-o", str(tmp_path / "out"), "--two-parameter", "xi_p"])
    assert rc == 2 and "found no fold or period doubling to continue" in capsys.readouterr().err
    body = json.loads((tmp_path / "out" / "continuation.json").read_text())
    assert body["branches"] and body["special_points"] == []
