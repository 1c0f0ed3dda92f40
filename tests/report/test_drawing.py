"""A helper process draws a share of the report's figures: the page and
every figure file are the same bytes as those of a render in one process,
and a helper that dies, fails or stays silent costs a bounded wait, after
which this process draws its figures itself."""

from __future__ import annotations

import os
import re
import shutil
import signal
import time
from pathlib import Path

import pytest

from bevel_taichi.report import drawing, render_report
from test_report import OMEGA, enrich, make_run

pytestmark = pytest.mark.slow   # a whole study and its reports


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> Path:
    out = make_run(tmp_path_factory.mktemp("drawing"), {"omega": OMEGA})
    enrich(out)
    return out


def rendered(results: Path, where: Path, helper=None) -> tuple[str, dict[str, bytes]]:
    """The page (its render time taken out) and the figure files of a render
    of a copy of ``results`` in ``where``."""
    shutil.copytree(results, where)
    render_report(where, helper)
    html = re.sub(r"<tr><th>report rendered</th><td>[^<]*</td>", "", (where / "report.html").read_text())
    return html, {p.name: p.read_bytes() for p in sorted((where / "figures").iterdir())}


@pytest.fixture(scope="module")
def alone(results, tmp_path_factory) -> tuple[str, dict[str, bytes]]:
    return rendered(results, tmp_path_factory.mktemp("alone") / "out")


def answers(monkeypatch) -> list:
    """What each helper's answer held (None: nothing usable)."""
    seen = []
    answer = drawing.Helper.answer

    def spy(self, *args, **kwargs):
        got = answer(self, *args, **kwargs)
        seen.append(got)
        return got

    monkeypatch.setattr(drawing.Helper, "answer", spy)
    return seen


def test_a_helpers_share_gives_the_bytes_of_one_process(results, alone, tmp_path, monkeypatch):
    seen = answers(monkeypatch)
    with_helper = rendered(results, tmp_path / "out", drawing.start(always=True))
    assert with_helper == alone
    assert len(seen) == 1 and seen[0] is not None
    others = [name for name in alone[1] if not name.startswith("bifurcation_")]   # drawn here: titled after
    assert set(seen[0]) < set(others) and len(seen[0]) >= 2    # the helper drew most, this process the rest


def test_a_dead_helpers_figures_are_drawn_here(results, alone, tmp_path, monkeypatch):
    seen = answers(monkeypatch)
    helper = drawing.start(always=True)
    os.kill(helper.pid, signal.SIGKILL)
    assert rendered(results, tmp_path / "out", helper) == alone
    assert seen == [None]


def test_a_silent_helper_is_waited_for_no_longer_than_the_bound_and_killed():
    helper = drawing.start(always=True)
    pid = helper.pid
    t0 = time.monotonic()
    assert helper.answer(wait=0.3) is None                 # never asked: it waits for a job
    assert time.monotonic() - t0 < 5.0
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)                        # reaped


def test_no_helper_on_a_busy_machine_or_when_switched_off(monkeypatch):
    monkeypatch.setattr(drawing, "_idle_cores", lambda: 0.2)
    assert drawing.start() is None
    monkeypatch.setenv("BEVEL_TAICHI_REPORT_HELPER", "0")
    assert drawing.start(always=True) is None
