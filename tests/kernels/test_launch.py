"""Direct kernel launches (engine.launch): after its first call a Launcher
sets the argument slots itself instead of Taichi's per-call walk; the
results must be Taichi's own, bit for bit, and every call it cannot set the
same way must go through Taichi's path."""


import numpy as np
import pytest
import taichi as ti
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.engine import launch


@ti.kernel
def _scale(a: ti.types.ndarray(dtype=ti.f64, ndim=1), x: ti.f64, n: ti.i32):
    for i in range(n):
        a[i] = a[i] * x + i


def _rows(omegas) -> np.ndarray:
    rows = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (len(omegas), 1))
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    return rows


def _integrate(direct: str, monkeypatch, **integration):
    """Rows integrated with direct launches on ("1") or off ("0"), and the
    Launchers that ran them."""
    monkeypatch.setenv("BEVEL_TAICHI_DIRECT_LAUNCH", direct)
    study = bt.load_study(study_dict(integration=dict(steps_per_period=48, transient_periods=6,
                                                      record_periods=4, periods_per_launch=2,
                                                      **integration)))
    runner = engine.Runner(study)
    out = engine.integrate_rows(study, _rows([0.4, 0.9, 1.3]), lyapunov=True, runner=runner)
    return out, list(runner._kernels.values())


def test_direct_launches_give_taichis_bits(monkeypatch):
    """The sweep kernel's plain and tangent variants give the same bits
    launched directly as through Taichi (the located and adaptive kernels
    take the same kinds of arguments), and a run of several launches per
    kernel launches all but the first directly."""
    direct, launchers = _integrate("1", monkeypatch)
    taichi_path, plain = _integrate("0", monkeypatch)
    for key in ("poincare", "final_state", "stats", "status", "lle", "final_tangent"):
        assert np.array_equal(direct[key], taichi_path[key], equal_nan=True), key
    assert len(launchers) == 2
    assert [k.through_taichi for k in launchers] == [1, 1]  # the compiling, zero-period launch
    assert [k.direct for k in launchers] == [1, 4]          # 2 transient periods; 4 + 4 in launches of 2
    assert all(k.direct == 0 for k in plain)


def test_a_launcher_matches_taichi_and_falls_back():
    """A small kernel: direct calls compute what Taichi's calls compute; an
    argument that does not fit the recorded plan (another dtype, not
    contiguous) goes through Taichi's path, which refuses it as a plain call
    of the kernel does."""
    k = launch.Launcher(_scale)
    a, b = np.arange(6.0), np.arange(6.0)
    k(a, 2.0, 4)
    _scale(b, 2.0, 4)
    k(a, 0.5, 6)
    _scale(b, 0.5, 6)
    assert np.array_equal(a, b) and (k.through_taichi, k.direct) == (1, 1)
    with pytest.raises(ValueError, match="dtype=f32"):
        k(np.arange(6, dtype=np.float32), 2.0, 6)
    with pytest.raises(ValueError, match="contiguous"):
        k(np.arange(12.0)[::2], 2.0, 6)
    assert (k.through_taichi, k.direct) == (3, 1)
    k(a, 1.0, 6)
    _scale(b, 1.0, 6)
    assert np.array_equal(a, b) and (k.through_taichi, k.direct) == (3, 2)


def test_a_launcher_after_a_reset_goes_through_taichi():
    """A plan belongs to the Taichi program that recorded it: after a reset
    and a new start, the next call goes through Taichi's path (which
    compiles the kernel in the new program) and records a new plan."""
    from bevel_taichi.engine import backend

    k = launch.Launcher(_scale)
    a = np.ones(4)
    k(a, 2.0, 4)
    backend.release()
    bt.init("cpu")
    k(a, 2.0, 4)
    k(a, 2.0, 4)
    assert (k.through_taichi, k.direct) == (2, 1)
    assert np.array_equal(a, 8.0 + np.arange(4) * 7.0)
