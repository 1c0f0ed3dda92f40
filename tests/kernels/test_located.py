"""Located switching (``integration.switching: located``): steps split at the
crossings of the switching surfaces. Checked against scipy's DOP853 on the
model written out again (tests/reference.py): the located RK4 period map of
an impacting orbit converges at fourth order where the stepped one does
not; its monodromy matches finite differences of the same map; lanes do
not interact; the adaptive method refuses the option where it is written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import reference as ref
from scipy.integrate import solve_ivp

import bevel_taichi as bt
from bevel_taichi import engine, model
from bevel_taichi.errors import SpecError

STUDY = Path(__file__).resolve().parents[2] / "studies" / "continuation.yaml"
#: Impacting orbits of the calibrated baseline: x_n crosses b twice a period.
OMEGAS = (0.6, 0.9)


def _study(switching: str, steps: int, periods: int, method: str = "rk4"):
    spec = bt.load_study(STUDY).to_dict()
    spec["integration"].update(switching=switching, steps_per_period=steps, transient_periods=0,
                               record_periods=periods, mode="independent", method=method)
    spec["sweep"] = {"omega": [OMEGAS[0]]}
    for key in ("expect", "calibrate", "output", "continuation"):
        spec.pop(key, None)
    return bt.load_study(spec)


@pytest.fixture(scope="module")
def orbits():
    """(parameter rows, states) of the impacting orbits after a transient."""
    base = _study("stepped", 128, 150)
    params = np.tile([base.base_parameters[n] for n in model.PARAM_NAMES], (len(OMEGAS), 1))
    params[:, model.PARAM_INDEX["omega"]] = OMEGAS
    return params, engine.integrate_rows(base, params)["final_state"]


def _exact(params_row, state, periods: int = 1) -> np.ndarray:
    p = dict(zip(model.PARAM_NAMES, params_row))
    sol = solve_ivp(ref.model_rhs, (0.0, periods * 2 * np.pi / p["omega"]), state, method="DOP853",
                    rtol=1e-12, atol=1e-14, args=(p,))
    return sol.y[:, -1]


def test_the_orbits_cross_the_mesh_contact(orbits):
    params, states = orbits
    for row, state in zip(params, states):
        p = dict(zip(model.PARAM_NAMES, row))
        sol = solve_ivp(ref.model_rhs, (0.0, 2 * np.pi / p["omega"]), state, method="DOP853",
                        rtol=1e-10, atol=1e-12, args=(p,), dense_output=True)
        t = np.linspace(0.0, 2 * np.pi / p["omega"], 2001)
        x_n = np.array([ref.x_n_of(ti, sol.sol(ti), p) for ti in t])
        assert x_n.min() < p["b"] < x_n.max()


@pytest.mark.slow
def test_located_map_converges_at_fourth_order_where_the_stepped_one_does_not(orbits):
    params, states = orbits
    errors = {}
    for switching in ("stepped", "located"):
        for steps in (128, 256):
            end = engine.integrate_rows(_study(switching, steps, 1), params, states)["final_state"]
            errors[switching, steps] = [np.abs(end[i] - _exact(params[i], states[i])).max()
                                        for i in range(len(OMEGAS))]
    located = np.array(errors["located", 128]) / np.array(errors["located", 256])
    stepped = np.array(errors["stepped", 128]) / np.array(errors["stepped", 256])
    assert ((located > 12) & (located < 20)).all(), located          # 2^4 = 16
    assert (np.array(errors["located", 256]) < 1e-7).all()
    # the stepped map is 100x to 1000x less accurate and not fourth order on every orbit
    assert (np.array(errors["stepped", 256]) > 50 * np.array(errors["located", 256])).all()
    assert (np.abs(stepped - 16) > 2).any(), stepped


@pytest.mark.slow
def test_located_monodromy_matches_finite_differences_of_the_located_map(orbits):
    params, states = orbits
    study = _study("located", 128, 1)
    mono = engine.monodromy(study, params, states, 1)
    eps = 1e-6
    for i in range(len(OMEGAS)):
        shifted = np.repeat(states[i:i + 1], 2 * model.N_STATE, axis=0)
        for j in range(model.N_STATE):
            shifted[2 * j, j] += eps
            shifted[2 * j + 1, j] -= eps
        end = engine.integrate_rows(study, np.repeat(params[i:i + 1], 2 * model.N_STATE, axis=0),
                                    shifted)["final_state"]
        fd = ((end[0::2] - end[1::2]) / (2 * eps)).T
        # the sub-step Jacobians' product: exact but for the d tau/dx terms of truncation size
        assert np.abs(fd - mono[i]).max() < 1e-6 * np.abs(mono[i]).max()


@pytest.mark.slow
def test_lanes_do_not_interact_on_the_split_path(orbits, monkeypatch):
    """Eight lanes with one impacting orbit among non-impacting ones (a
    linear orbit far from every surface) give that orbit's one-lane result."""
    params, states = orbits
    study = _study("located", 128, 2)
    quiet = params[:1].copy()
    quiet[0, model.PARAM_INDEX["b"]] = 50.0                       # never in contact
    quiet[0, model.PARAM_INDEX["b_j"]] = 50.0
    rows = np.concatenate([np.repeat(quiet, 3, axis=0), params[:1], np.repeat(quiet, 4, axis=0)])
    starts = np.repeat(states[:1], 8, axis=0)
    monkeypatch.setenv("BEVEL_TAICHI_LANES", "8")
    eight = engine.integrate_rows(study, rows, starts)["final_state"]
    monkeypatch.setenv("BEVEL_TAICHI_LANES", "1")
    one = engine.integrate_rows(study, params[:1], states[:1])["final_state"]
    assert np.abs(eight[3] - one[0]).max() <= 1e-13 * (1 + np.abs(one[0]).max())


def test_switching_defaults_to_stepped_and_keeps_the_hash():
    spec = bt.load_study(STUDY).to_dict()
    assert "switching" not in spec["integration"]
    stepped = dict(spec, integration=dict(spec["integration"], switching="stepped"))
    located = dict(spec, integration=dict(spec["integration"], switching="located"))
    assert bt.load_study(stepped).hash == bt.load_study(spec).hash
    assert bt.load_study(located).hash != bt.load_study(spec).hash
    assert bt.load_study(located).to_dict()["integration"]["switching"] == "located"


def test_located_switching_is_refused_for_the_adaptive_method(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text("name: t\nsweep: {omega: [0.9]}\nintegration:\n  method: rk45\n  switching: located\n")
    with pytest.raises(SpecError) as info:
        bt.load_study(path)
    assert str(info.value).splitlines() == [
        f"{path}:5:14: integration.switching: located switching needs a fixed-step method (rk4); "
        f"rk45 adapts its steps"]
    done = subprocess.run([sys.executable, "-m", "bevel_taichi", "validate", str(path)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert f"{path}:5:14: integration.switching" in done.stderr
    assert "Traceback" not in done.stderr
