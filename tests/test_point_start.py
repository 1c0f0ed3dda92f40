"""``bevel-taichi point`` tells the sweep's story: a continuation study's
point starts where the sweep was, so inside a hysteresis loop it is the
sweep's own grid point, not the orbit the initial state falls onto; a
multi-start study's point lists every attractor its starts find.

The loop: the calibrated seed baseline swept up over 0.55-0.66 (its grid
step, short transients). Started from the static state at 0.55 the sweep
sits on the small P1 orbit up to its jump at 0.6473; at 0.62 the static
state falls onto the large P1 (x_n 0.44-1.34) instead. A second axis
(xi_p: 0.3 first, then the baseline's 0.08) makes the point pick its line
by --set."""

from __future__ import annotations

import contextlib
import io
import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from conftest import cli

import bevel_taichi as bt
from bevel_taichi.cli import main
from bevel_taichi.point import analyze_point, grid_omega, path_omegas

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

BASELINE = Path(__file__).resolve().parent.parent / "studies" / "seed_baseline.yaml"
W, XI = 0.62, 0.08            # inside the loop, on the baseline's line


def loop_spec(**integration) -> dict:
    base = yaml.safe_load(BASELINE.read_text())
    return {"name": "loop_point", "physical": base["physical"], "model": base["model"],
            "sweep": {"omega": {"start": 0.55, "stop": 0.66, "num": 23}, "xi_p": [0.3, XI]},
            "integration": {"method": "rk4", "steps_per_period": 128, "transient_periods": 150,
                            "record_periods": 32, "mode": "continuation", "direction": "up",
                            "initial_state": "static", **integration},
            "analysis": {"floquet": False, "spectrum_periods": 20}, "record": ["x_n"]}


def write(folder: Path, name: str, spec: dict) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


class ById(HTMLParser):
    """The text inside each element with an id, and the rows of each table with an id."""

    def __init__(self, html: str):
        super().__init__()
        self.text, self.rows, self._open, self._table = {}, {}, [], None
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        ident = dict(attrs).get("id")
        self._open.append((tag, ident))
        if ident:
            self.text[ident] = ""
        if tag == "table" and ident:
            self._table = self.rows.setdefault(ident, [])
        if tag == "tr" and self._table is not None:
            self._table.append([])

    def handle_endtag(self, tag):
        while self._open and self._open.pop()[0] != tag:
            pass
        if tag == "table":
            self._table = None

    def handle_data(self, data):
        for _, ident in self._open:
            if ident:
                self.text[ident] += data
        if self._table and data.strip():
            self._table[-1].append(data.strip())

    def plain(self, ident: str) -> str:
        return " ".join(self.text[ident].split())


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    """The loop study, its sweep run into RUN, and the sweep's grid point at (W, XI)."""
    folder = tmp_path_factory.mktemp("loop")
    spec = write(folder, "loop", loop_spec())
    run = folder / "run"
    assert main(["run", str(spec), "-o", str(run), "--quiet", "--no-report"]) == 0
    ds = xr.open_zarr(run / "results.zarr").load()
    at = ds.sel(omega=W, xi_p=XI, method="nearest")
    assert float(at.omega) == grid_omega(bt.load_study(spec), W)
    return folder, spec, run, ds, at


def point_json(out: Path, name: str = f"point_omega{W:g}_xi_p{XI:g}") -> dict:
    return json.loads((out / f"{name}.json").read_text())


@pytest.fixture(scope="module")
def integrated(loop):
    """The point at (W, XI) started from the integrated path, through the CLI."""
    folder, spec, *_ = loop
    out, buf = folder / "integrated", io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["point", str(spec), "--omega", str(W), "--set", f"xi_p={XI}", "-o", str(out)]) == 0
    return out, buf.getvalue(), point_json(out)


def test_the_point_inside_the_loop_is_the_sweeps_grid_point(loop, integrated):
    *_, ds, at = loop
    out, printed, s = integrated
    assert str(at.motion.values) == s["motion"] == "P1"
    # the path is the sweep's own line, launch for launch: the window is the sweep's to the bit
    assert s["window_x_n_min"] == float(at.x_n_min) and s["window_x_n_max"] == float(at.x_n_max)
    assert 0.9 < s["window_x_n_min"] and s["window_x_n_max"] < 1.2          # the small orbit
    # the figure's window, the next 32 periods on the same settled orbit
    assert s["x_n_min"] == pytest.approx(float(at.x_n_min), abs=1e-9)
    assert s["x_n_max"] == pytest.approx(float(at.x_n_max), abs=1e-9)
    lines = printed.splitlines()
    assert lines[1] == "start: the up-sweep's state after omega 0.615 (integrated path of 14 points)"
    assert lines[2] == f"x_n {float(at.x_n_min):.4g} to {float(at.x_n_max):.4g} over the recorded window"
    assert s["start"] == {"kind": "path", "text": lines[1][len("start: "):], "direction": "up",
                          "after_omega": pytest.approx(0.615, abs=1e-12), "path_points": 14, "results": None}


def test_the_page_says_where_the_point_started(integrated):
    out, _, s = integrated
    page = ById((out / s["html"]).read_text(encoding="utf-8"))
    assert page.plain("start") == "Start: the up-sweep's state after omega 0.615 (integrated path of 14 points)."
    assert "over the recorded window" in page.plain("summary")


def test_an_independent_start_lands_on_the_other_orbit(loop, tmp_path, capsys):
    *_, at = loop
    spec = write(tmp_path, "independent", loop_spec(mode="independent"))
    rc, printed, _ = cli(capsys, "point", spec, "--omega", W, "--set", f"xi_p={XI}", "-o", tmp_path / "o")
    assert rc == 0
    s = point_json(tmp_path / "o")
    assert printed.splitlines()[1] == "start: the study's initial state (static)"
    assert s["start"]["kind"] == "initial" and s["motion"] == "P1"
    sweep_pp = float(at.x_n_max - at.x_n_min)
    assert (s["window_x_n_max"] - s["window_x_n_min"]) - sweep_pp > 0.5      # the large orbit, 0.44-1.34
    assert s["window_x_n_min"] < 0.5 < 1.3 < s["window_x_n_max"]


def test_the_results_path_starts_from_the_runs_state_and_gives_the_same_point(loop, integrated, capsys):
    folder, spec, run, *_ = loop
    rc, printed, err = cli(capsys, "point", spec, "--omega", W, "--set", f"xi_p={XI}", "--results", run,
                           "-o", folder / "from_results")
    assert rc == 0, err
    s, same = point_json(folder / "from_results"), integrated[2]
    assert printed.splitlines()[1] == f"start: results of {run} at omega 0.615 (the up-sweep's final state there)"
    assert s["start"]["kind"] == "results" and s["start"]["results"] == str(run)
    for key in ("motion", "window_x_n_min", "window_x_n_max", "x_n_min", "x_n_max", "lle"):
        assert s[key] == same[key], key
    page = ById((folder / "from_results" / s["html"]).read_text(encoding="utf-8"))
    assert page.plain("start") == f"Start: results of {run} at omega 0.615 (the up-sweep's final state there)."


def test_a_stored_state_that_the_analysis_extended_is_said_to_be_later(loop):
    """A grid point the classification integrated further stores the state
    after those periods, not the one the sweep passed on: the start says so."""
    folder, spec, run, ds, _ = loop
    study = bt.load_study(spec)
    line = ds.sel(xi_p=XI)
    extra = {round(float(w), 6): int(e) for w, e in zip(line.omega.values, line.extra_periods.values)}
    assert extra[0.635] > 0 == extra[0.64]     # measured: 0.635 needed 96 periods more to decide, 0.64 none
    for w in (0.64, 0.645):
        text = analyze_point(study, w, {"xi_p": XI}, results=run).summary["start"]["text"]
        before = round(w - 0.005, 6)
        assert text.startswith(f"results of {run} at omega {before:g} (the up-sweep's final state there")
        assert (f"stored after the {extra[before]} periods more" in text) == (extra[before] > 0), text


def test_the_first_grid_point_starts_from_the_initial_state_as_the_sweep_does(loop, capsys):
    folder, spec, run, ds, _ = loop
    rc, printed, _ = cli(capsys, "point", spec, "--omega", 0.55, "--set", f"xi_p={XI}", "-o", folder / "first")
    assert rc == 0
    s = point_json(folder / "first", f"point_omega0.55_xi_p{XI:g}")
    assert printed.splitlines()[1] == ("start: the study's initial state (static), where the up-sweep starts: "
                                       "no grid omega comes before 0.55")
    first = ds.sel(omega=0.55, xi_p=XI, method="nearest")
    assert s["window_x_n_min"] == float(first.x_n_min) and s["window_x_n_max"] == float(first.x_n_max)


def test_the_point_follows_the_line_of_its_other_axis_values(loop):
    """Without --set the point is on xi_p's first value (axes resolve
    ascending, so the smallest): that line's sweep."""
    folder, spec, _, ds, _ = loop
    s = analyze_point(bt.load_study(spec), W).summary
    at = ds.sel(omega=W, xi_p=min(0.3, XI), method="nearest")
    assert s["window_x_n_min"] == float(at.x_n_min) and s["window_x_n_max"] == float(at.x_n_max)


def test_a_run_of_another_spec_is_refused(loop, tmp_path, capsys):
    folder, _, run, *_ = loop
    other = loop_spec()
    other["analysis"]["spectrum_periods"] = 21
    spec = write(tmp_path, "other", other)
    theirs = json.loads((run / "summary.json").read_text())["spec_hash"]
    assert bt.load_study(spec).hash != theirs
    rc, _, err = cli(capsys, "point", spec, "--omega", W, "--results", run, "-o", tmp_path / "o")
    assert rc == 2 and "Traceback" not in err
    assert "another spec" in err and theirs in err and bt.load_study(spec).hash in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, says", [
    (["--direction", "down"], "the study sweeps up only"),
    (["--results", "nowhere"], "no results.zarr"),
    (["--set", "xi_p=0.2", "--results", "RUN"], "not a value of the sweep axis xi_p"),
    (["--direction", "sideways"], "invalid choice"),
])
def test_bad_start_options_are_exit_2_with_a_message(loop, tmp_path, capsys, args, says):
    _, spec, run, *_ = loop
    args = [str(run) if a == "RUN" else str(tmp_path / a) if a == "nowhere" else a for a in args]
    rc, _, err = cli(capsys, "point", spec, "--omega", W, *args, "-o", tmp_path / "o")
    assert rc == 2 and says in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_an_independent_study_has_no_sweep_state_to_read(tmp_path, capsys):
    spec = write(tmp_path, "independent", loop_spec(mode="independent"))
    for extra, says in ((["--results", str(tmp_path)], "--results"), (["--direction", "up"], "--direction")):
        rc, _, err = cli(capsys, "point", spec, "--omega", W, *extra, "-o", tmp_path / "o")
        assert rc == 2 and says in err and "independent" in err and "Traceback" not in err


def test_a_sweep_both_ways_starts_up_unless_told_down(tmp_path):
    """Swept both ways, 0.62 is inside the loop: the up-sweep there is on the
    small orbit, the down-sweep on the large one; each direction's point,
    integrated or read from the run, is that sweep's grid point."""
    spec = loop_spec(direction="both")
    spec["sweep"].pop("xi_p")
    path = write(tmp_path, "both", spec)
    assert main(["run", str(path), "-o", str(tmp_path / "run"), "--quiet", "--no-report"]) == 0
    ds = xr.open_zarr(tmp_path / "run" / "results.zarr").load()
    study = bt.load_study(path)
    np.testing.assert_allclose(path_omegas(study, W, "down"), np.linspace(0.66, 0.625, 8))
    np.testing.assert_allclose(path_omegas(study, 0.6225, "up"), np.linspace(0.55, 0.62, 15))
    texts = {"up": "the up-sweep's state after omega 0.615 (integrated path of 14 points)",
             "down": "the down-sweep's state after omega 0.625 (integrated path of 8 points)"}
    for direction, given in (("up", None), ("up", "up"), ("down", "down")):
        at = ds.sel(direction=direction).sel(omega=W, method="nearest")
        window = (float(at.x_n_min), float(at.x_n_max))
        path_run = analyze_point(study, W, direction=given).summary
        read = analyze_point(study, W, direction=given, results=tmp_path / "run").summary
        assert path_run["start"]["text"] == texts[direction]
        assert read["start"]["text"].startswith(f"results of {tmp_path / 'run'} at omega "
                                                f"{0.615 if direction == 'up' else 0.625:g} (the {direction}-sweep's")
        for s in (path_run, read):
            assert (s["window_x_n_min"], s["window_x_n_max"]) == window
        assert (window[1] - window[0] < 0.3) == (direction == "up")     # small orbit up, large down


def test_an_omega_typed_for_a_grid_point_is_that_point():
    study = bt.load_study(loop_spec())
    grid = np.asarray(study.axes["omega"])
    assert grid_omega(study, 0.62) == grid[14] and grid_omega(study, float(grid[14]) * (1 + 1e-12)) == grid[14]
    assert grid_omega(study, 0.6201) == 0.6201


# --- a multi-start study's point: every attractor ------------------------------------

@pytest.fixture(scope="module")
def multistart(tmp_path_factory):
    """Independent points at 0.575 and 0.6 from 8 starts each, run as a sweep."""
    folder = tmp_path_factory.mktemp("multistart")
    spec = loop_spec(mode="independent")
    spec.update(name="ms_point", sweep={"omega": [0.575, 0.6]})
    spec["integration"].pop("direction")
    spec["analysis"].update(starts=8, refine=False)
    path = write(folder, "ms", spec)
    summary = bt.run_study(bt.load_study(path)).attrs["summary"]
    return folder, path, {a["omega"]: a["attractors"] for a in summary["attractors"]}


def test_the_point_lists_every_attractor_its_starts_find_as_the_sweep_does(multistart, capsys):
    folder, path, found = multistart
    assert len(found[0.575]) >= 2                      # the large and the small P1 coexist there
    rc, printed, _ = cli(capsys, "point", path, "--omega", 0.575, "-o", folder / "o")
    assert rc == 0
    s = point_json(folder / "o", "point_omega0.575")
    assert s["starts"] == 8 and s["attractors"] == found[0.575]
    lines = printed.splitlines()
    k = lines.index(f"attractors from 8 starts: {len(found[0.575])}")
    for i, att in enumerate(found[0.575]):
        assert lines[k + 1 + i] == (f"  {i + 1}. {att['motion']} ({att['impact']}), "
                                    f"{round(att['fraction'] * 8)}/8 of the starts, x_n {att['x_n_min']:.4g} to "
                                    f"{att['x_n_max']:.4g}, lle {att['lle']:.4g}")
    page = ById((folder / "o" / s["html"]).read_text(encoding="utf-8"))
    body = [r for r in page.rows["attractor-table"] if r and r[0].isdigit()]
    assert [r[1] for r in body] == [a["motion"] for a in found[0.575]]
    assert [" ".join(r[3].split()) for r in body] == [f"{round(a['fraction'] * 8)}/8 ({100 * a['fraction']:.3g} %)"
                                                      for a in found[0.575]]
    assert "8 starts" in page.plain("attractors")
