"""Several trajectories per thread (SIMD lanes, engine.LANES) must not change
what a trajectory computes: the same results as one trajectory per thread
(the GPU layout), a lane that fails leaves the others bit for bit as they
were, and the helpers behind the lanes are exact where they claim to be."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import study_dict

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.kernels import adaptive, lanes as klanes
from bevel_taichi.kernels.tableaus import STEP_CONTROL

OMEGAS = [0.3, 0.55, 0.9, 1.3, 1.8, 2.0]   # 6 rows: not a multiple of 4 or 8, the last lanes are padding


def _rows(omegas, **overrides) -> np.ndarray:
    rows = np.tile([model.DEFAULTS[k] for k in model.PARAM_NAMES], (len(omegas), 1))
    rows[:, model.PARAM_INDEX["omega"]] = omegas
    for name, values in overrides.items():
        rows[:, model.PARAM_INDEX[name]] = values
    return rows


def _study(method: str, **integration):
    return bt.load_study(study_dict(integration=dict(method=method, steps_per_period=64,
                                                     transient_periods=20, record_periods=8,
                                                     divergence_bound=1e4, **integration)))


def _integrate(method: str, rows: np.ndarray, lanes: int, monkeypatch, lyapunov: bool = True,
               **integration) -> dict:
    monkeypatch.setenv("BEVEL_TAICHI_LANES", str(lanes))
    study = _study(method, **integration)
    runner = engine.Runner(study)
    assert runner.lanes == lanes
    return engine.integrate_rows(study, rows, lyapunov=lyapunov, runner=runner)


@pytest.mark.parametrize("method, lyapunov", [("rk4", True), ("rk45", False)])
@pytest.mark.slow
def test_simd_lanes_match_one_trajectory_per_thread(method, lyapunov, monkeypatch):
    """The same bits at the CPU's lanes and at one lane per thread: IEEE
    arithmetic, nothing fused, every lane its own operations, so even the
    adaptive rk45, whose step sequence a last-bit difference would change,
    takes the same steps. rk45 runs without its tangent (the suite's slowest
    kernel to compile); the tangent's lanes are the rk4 case's."""
    lanes = engine.LANES["cpu"]
    if lanes == 1:
        pytest.skip("the CPU runs one trajectory per thread")
    rows = _rows(OMEGAS)
    tol = dict(rtol=1e-11, atol=1e-14) if method == "rk45" else {}
    simd = _integrate(method, rows, lanes, monkeypatch, lyapunov, **tol)
    single = _integrate(method, rows, 1, monkeypatch, lyapunov, **tol)
    assert (simd["status"] == 0).all() and (single["status"] == 0).all()
    for key in ("poincare", "final_state", "stats") + (("lle", "final_tangent") if lyapunov else ()):
        assert np.array_equal(simd[key], single[key], equal_nan=True), key


@pytest.mark.parametrize("method", ["rk4", "rk45"])
@pytest.mark.slow
def test_a_failing_lane_leaves_its_neighbours_bit_for_bit(method, monkeypatch):
    """Rows 0-3 share one thread's lanes; row 1 diverges (negative mesh
    damping). The healthy rows must be exactly what they are next to healthy
    neighbours."""
    lanes = engine.LANES["cpu"]
    healthy = _integrate(method, _rows([0.5, 0.7, 1.1, 1.4]), lanes, monkeypatch)
    mixed = _integrate(method, _rows([0.5, 0.7, 1.1, 1.4], xi_p=[0.08, -1.0, 0.08, 0.08]), lanes,
                       monkeypatch)
    assert mixed["status"].tolist() == [0, 1, 0, 0]
    assert np.isfinite(mixed["fail_time"][1])
    keep = [0, 2, 3]
    for key in ("poincare", "stats", "final_state", "lle"):
        np.testing.assert_array_equal(mixed[key][keep], healthy[key][keep], err_msg=key)


@pytest.mark.slow
def test_the_adaptive_kernels_block_marks_are_its_launches_differences(monkeypatch):
    """rk45 runs each Lyapunov block as a launch of its own (its step size
    and first stage restart at a launch), and its kernel marks the running
    sum at each block's end: the blocks are the differences of the running
    sum around each launch, bit for bit (the fixed-step case:
    tests/measure/test_lyapunov_blocks.py). The tangent variant is the one
    the failing-lane test compiles."""
    from bevel_taichi.layout import lyap_block_periods

    rows = _rows([0.5, 0.7, 1.1, 1.4])
    out = _integrate("rk45", rows, engine.LANES["cpu"], monkeypatch)
    study = _study("rk45")
    runner = engine.Runner(study)
    b = runner.batch(rows, engine.initial_states(study, rows))
    runner.advance(b, 0, 12, 20)
    runner.advance(b, 12, 8, 20, tangent=True, lyap_from=20)
    blocks, q = [], 20
    for m in lyap_block_periods(8):
        before = b.lyap.copy()
        runner.advance(b, q, int(m), 20, tangent=True, lyap_from=20)
        blocks.append(b.lyap - before)
        q += int(m)
    assert np.array_equal(out["lyap_blocks"], np.stack(blocks, axis=1)[:4])
    assert (out["lyap_blocks"] != 0).all()


@pytest.mark.parametrize("node", [1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
def test_forcing_angle_series_is_exact_to_rounding(node):
    """rk45 advances the forcing angle with this series instead of cos/sin
    calls, cut to the range of each DOPRI5 node (|x| <= c pi/8); over that
    range it must be within 2 ulp of libm."""
    x_max = node * math.pi / 8
    x = np.linspace(-x_max, x_max, 2001)
    cos, sin = zip(*(adaptive.cos_sin_small(float(v), x_max) for v in x))
    np.testing.assert_allclose(cos, np.cos(x), rtol=0, atol=4.5e-16)
    np.testing.assert_allclose(sin, np.sin(x), rtol=0, atol=4.5e-16)


@pytest.mark.filterwarnings("ignore:.*non-taichi function")
def test_step_factor_root_matches_numpy():
    """The adaptive kernel's e^(-1/5) (bit-pattern guess + Newton, no libm
    pow) on 4-wide lanes against numpy's power, over the error norms a step
    controller sees and beyond; inf must give a value the factor clamp turns
    into the 0.2x shrink (pow gives 0 there). Measured: 6.7e-16 relative over
    1e-12..1e12, 7.6e-15 at 1e-300 and 1e300."""
    import taichi as ti

    x = np.concatenate([np.logspace(-12, 12, 4001), [1e-300, 1e300, np.inf]])
    n = len(x) // 4 * 4 + 4
    values = np.full(n, 1.0)
    values[:len(x)] = x
    out = np.zeros(n)

    def roots(src, dst):
        for g in range(src.shape[0] // 4):
            v = ti.types.vector(4, ti.f64)([src[4 * g + l] for l in ti.static(range(4))])
            y = adaptive.inverse_root(v, 5)
            for l in ti.static(range(4)):
                dst[4 * g + l] = y[l]

    roots.__annotations__ = {"src": klanes.arr1, "dst": klanes.arr1}  # not strings (future import)
    ti.kernel(roots)(values, out)
    finite = np.isfinite(x)
    np.testing.assert_allclose(out[:len(x)][finite], x[finite] ** -0.2, rtol=1e-14, atol=0)
    assert max(0.2, 0.9 * out[len(x) - 1]) == 0.2


@pytest.mark.filterwarnings("ignore:.*non-taichi function")
@pytest.mark.parametrize("rtol, atol", [(1e-9, 1e-12), (1e-3, 1e-6), (1e-6, 1e-200)])
def test_error_norm_matches_numpy(rtol, atol):
    """The adaptive kernel's error norm, sqrt(mean_k (err_k w_k)^2) with the
    step start's weights w_k = 1 / (atol + rtol |s_k|), on 8-wide lanes
    against numpy's sqrt(mean((err / (atol + rtol |s|))^2)): within a few
    ulps, for states and errors spread over 1e-20..1e6 with signs and zeros,
    and for an atol of 1e-200 (infinite where a state is 0, as in numpy;
    finite elsewhere: no rescaling that could overflow)."""
    import taichi as ti

    rng = np.random.default_rng(7)
    n, width = 64, 8
    s, err = rng.choice([-1.0, 1.0], size=(2, n, 14)) * 10.0 ** rng.uniform(-20, 6, size=(2, n, 14))
    s[:3] = 0.0
    err[5:9, 4:] = 0.0
    with np.errstate(over="ignore"):   # atol 1e-200 at s = 0: an infinite norm, as in numpy
        expected = np.sqrt(np.mean((err / (atol + rtol * np.abs(s))) ** 2, axis=1))
    assert np.isinf(expected[:3]).all() == (atol < 1e-100)
    out = np.zeros(n)

    def norms(a, e, dst, r, t):
        for g in range(a.shape[0] // width):
            base = width * g
            weights = adaptive.error_weights(klanes.gather(a, base, width, 14), r, t)
            value = adaptive.error_norm(klanes.gather(e, base, width, 14), weights)
            for l in ti.static(range(width)):
                dst[base + l] = value[l]

    norms.__annotations__ = {"a": klanes.arr2, "e": klanes.arr2, "dst": klanes.arr1, "r": ti.f64,
                             "t": ti.f64}  # not strings (future import)
    ti.kernel(norms)(s, err, out, rtol, atol)
    np.testing.assert_allclose(out, expected, rtol=1e-14, atol=0)


def test_fsal_tableau_must_end_at_its_solution():
    """The adaptive kernel takes the last stage's input as the solution, so a
    tableau that claims FSAL without b = (last row of a, 0) is refused."""
    from bevel_taichi.kernels.tableaus import DOPRI5, ButcherTableau

    bad_b = (DOPRI5.b[0] + 1e-3, DOPRI5.b[1], DOPRI5.b[2] - 1e-3) + DOPRI5.b[3:]
    with pytest.raises(ValueError, match="FSAL"):
        ButcherTableau(name="bad", order=5, c=DOPRI5.c, a=DOPRI5.a, b=bad_b,
                       b_error=DOPRI5.b_error, fsal=True)


def test_adaptive_steps_stay_within_the_series_range(monkeypatch):
    """At a loose tolerance the controller would take steps far longer than
    T/16; the kernel caps them (MAX_STEP_FRACTION), so omega h <= pi/8."""
    monkeypatch.setenv("BEVEL_TAICHI_LANES", str(engine.LANES["cpu"]))
    study = bt.load_study(study_dict(integration=dict(method="rk45", rtol=1e-3, atol=1e-3,
                                                      transient_periods=2, record_periods=2)))
    runner = engine.Runner(study)
    b = runner.batch(_rows([0.5, 2.0]), model.static_equilibrium(model.DEFAULTS)[None].repeat(2, 0))
    runner.advance(b, 0, 4, 2)   # recording periods 2 and 3: the two Poincaré slots
    period = 2 * math.pi / b.params[:, model.PARAM_INDEX["omega"]]
    assert (b.step <= period * STEP_CONTROL.max_step_fraction * (1 + 1e-12)).all()
    assert (b.steps[:2] >= 4 * 16).all()


def test_monodromy_in_blocks_equals_one_batch(monkeypatch):
    study = bt.load_study(study_dict(integration=dict(steps_per_period=32)))
    rows = _rows([0.4, 0.8, 1.2, 1.6, 2.0])
    states = np.repeat(model.static_equilibrium(model.DEFAULTS)[None], len(rows), axis=0)
    whole = engine.monodromy(study, rows, states, 1)
    monkeypatch.setattr(engine.variational, "MONODROMY_BLOCK", 2)
    blocks = engine.monodromy(study, rows, states, 1)
    np.testing.assert_array_equal(blocks, whole)


SCALARISED = """
import sys, numpy as np
from bevel_taichi import engine
# the GPU configuration on the CPU: Taichi's scalarised matrices, one trajectory per thread
engine.backend._CPU_TUNING.pop("real_matrix_scalarize")
engine.LANES["cpu"] = 1
import bevel_taichi as bt
bt.init("cpu")
study = bt.load_study(dict(name="gpu_path", sweep={"omega": [0.3, 0.55, 1.3, 1.8, 2.0]},
                           integration=dict(steps_per_period=64, transient_periods=20, record_periods=8)))
out = engine.integrate(study, lyapunov=True)
np.savez(sys.argv[1], poincare=out.poincare, stats=out.stats, lle=out.lle)
"""


@pytest.mark.slow
def test_gpu_code_path_agrees_with_the_simd_lanes(tmp_path):
    """GPUs run the kernels with Taichi's scalarised matrices and one
    trajectory per thread; no GPU here, so that configuration runs on the
    CPU in a fresh process and must reproduce the SIMD results."""
    import subprocess
    import sys

    path = tmp_path / "gpu_path.npz"
    subprocess.run([sys.executable, "-c", SCALARISED, str(path)], check=True, timeout=600)
    other = np.load(path)
    study = bt.load_study(dict(name="gpu_path", sweep={"omega": [0.3, 0.55, 1.3, 1.8, 2.0]},
                               integration=dict(steps_per_period=64, transient_periods=20,
                                                record_periods=8)))
    here = engine.integrate(study, lyapunov=True)
    for key in ("poincare", "stats", "lle"):
        np.testing.assert_allclose(getattr(here, key), other[key], rtol=1e-12, atol=1e-12, err_msg=key)


def test_cpu_kernels_compile_with_their_own_options_and_lanes(monkeypatch):
    """rk4 and rk45 run engine.LANES lanes on the CPU and compile without
    Taichi's advanced optimisation (engine.backend._CPU_COMPILE); the setting is
    Taichi's global config, so it must be back as it was once each kernel is
    built."""
    import taichi as ti

    monkeypatch.delenv("BEVEL_TAICHI_LANES", raising=False)
    cfg = ti.lang.impl.current_cfg()
    seen = []
    real = engine.backend.compile_options_set

    def spy(options):
        seen.append(dict(options))
        return real(options)

    monkeypatch.setattr(engine.backend, "compile_options_set", spy)
    for method in ("rk45", "rk4"):
        study = bt.load_study(study_dict(integration=dict(method=method, transient_periods=1,
                                                          record_periods=1)))
        runner = engine.Runner(study)
        assert runner.lanes == engine.LANES["cpu"] == 8
        b = runner.batch(_rows([0.5, 1.5]), model.static_equilibrium(model.DEFAULTS)[None].repeat(2, 0))
        runner.advance(b, 0, 2, 1)
        assert cfg.advanced_optimization
    assert seen == [{"advanced_optimization": False}] * 2
