"""Shared fixtures: one Taichi CPU runtime per test session (initialised
through the package's own entry point, never at import time) and small
study builders."""

from __future__ import annotations

import copy
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # tests/reference.py

import bevel_taichi as bt  # noqa: E402

# Under pytest-xdist (the README's test command runs two workers) each worker
# is one process per core: a kernel thread pool per worker would put two
# threads on each core, and a launch split over a preempted pair waits for
# the slower half. One Taichi thread per worker, inherited by the commands
# the tests start; a row's bits do not depend on the thread count.
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("BEVEL_TAICHI_THREADS", "1")
# Every kernel at 8 lanes, the commands the tests start included: a
# continuation of at most four lines would run at 4 (estimate.run_lanes), and
# each kernel structure would then compile at both lane counts on the empty
# cache of a CI run. A row's bits do not depend on the lanes; the rule and
# the equality of a run's results at its chosen lanes and at 8 are tested
# in tests/test_estimate.py, and the regression check after the suite runs
# at the rule's lanes.
os.environ.setdefault("BEVEL_TAICHI_LANES", "8")

TINY = {
    "name": "tiny",
    "sweep": {"omega": [0.5, 1.0]},
    "integration": {"steps_per_period": 32, "transient_periods": 4, "record_periods": 4},
}


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    """Taichi on the CPU in float64 for the whole session; tests that need
    another arch must restore cpu themselves."""
    bt.init("cpu")
    yield
    bt.init("cpu")


def write_kernel_cache() -> None:
    """Write the kernels this session has compiled into Taichi's offline
    cache, so that a fresh process started next loads them instead of
    compiling them again. Taichi writes the cache only when its runtime is
    finalised (``ti.reset``, which ``ti.init`` calls, or the process's exit),
    and :func:`bevel_taichi.init` on the arch already in use does nothing:
    so release the runtime (which writes the cache) and start it again."""
    from bevel_taichi.engine import backend

    backend.release()
    bt.init("cpu")


def study_dict(base: dict | None = None, **sections) -> dict:
    """A spec mapping: ``base`` (default TINY) with whole sections replaced
    or, for dict sections, updated."""
    spec = copy.deepcopy(base or TINY)
    for key, value in sections.items():
        if isinstance(value, dict) and isinstance(spec.get(key), dict) and key != "sweep":
            spec[key].update(value)
        else:
            spec[key] = value
    return spec


def run(spec: dict):
    """Run a spec mapping in memory; the results Dataset."""
    return bt.run_study(bt.load_study(spec))


def cli(capsys, *argv) -> tuple[int, str, str]:
    """Run the command line in this process: (exit code, stdout, stderr)."""
    from bevel_taichi.cli import main

    rc = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err
