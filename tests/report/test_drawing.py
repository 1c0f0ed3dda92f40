"""The report helper's bounds: a helper that stays silent is waited for no
longer than asked and then killed, and none is started on a busy machine
or when switched off. (That a helper's share gives the bytes of one
process, and that a dead helper's figures are drawn here, is tested on a
rendered study in tests/report/test_report.py.)"""

from __future__ import annotations

import os
import time

import pytest

from bevel_taichi.report import drawing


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


def test_the_helper_takes_two_of_every_three_figures():
    assert [drawing.handed(k) for k in range(6)] == [True, True, False, True, True, False]
