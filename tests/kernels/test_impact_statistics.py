"""Impact statistics of the sweep kernels (stats columns IMPACT_FIELDS,
results variables impacts_front/back, back_contact_fraction,
impact_velocity_max/mean) against a scipy DOP853 integration of the same
trajectory, its crossings of x_n = +-b counted at the same sample times and
its impact velocities located exactly by event detection."""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref
from conftest import run, study_dict
from scipy.integrate import solve_ivp

import bevel_taichi as bt
from bevel_taichi import model

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

# b = 0.2, e_m = 0.3: double-sided impacts at both omegas (back flanks hit
# once per period at 0.8, every other period at 1.4).
MODEL = {"b": 0.2, "e_m": 0.3}
OMEGAS = [0.8, 1.4]
TRANSIENT, RECORD, STEPS = 20, 8, 256


@pytest.fixture(scope="module")
def dense_reference():
    """Per omega: x_n and v_n of DOP853 at the window's step starts, and
    the exact |v_n| at every entry into contact (events x_n = +-b)."""
    out = {}
    for w in OMEGAS:
        p = dict(model.DEFAULTS, **MODEL, omega=w)
        T = 2 * np.pi / w
        start = ref.poincare(p, model.static_equilibrium(p), TRANSIENT)[-1]
        t = TRANSIENT * T + np.arange(RECORD * STEPS) * (T / STEPS)

        def edge(sign):
            def event(time, state, par):
                return ref.x_n_of(time, state, par) - sign * par["b"]
            event.direction = sign   # entering: rising through b, falling through -b
            return event

        sol = solve_ivp(ref.model_rhs, (t[0], t[-1]), start, method="DOP853", rtol=1e-12, atol=1e-13,
                        t_eval=t, args=(p,), events=[edge(1.0), edge(-1.0)], dense_output=True)
        x_n = np.array([ref.x_n_of(ti, s, p) for ti, s in zip(sol.t, sol.y.T)])
        v_n = np.array([_v_n(ti, s, p) for ti, s in zip(sol.t, sol.y.T)])
        hits = [abs(_v_n(te, se, p)) for times, states in zip(sol.t_events, sol.y_events)
                for te, se in zip(times, states)]
        out[w] = {"x_n": x_n, "v_n": v_n, "b": p["b"], "hits": np.array(hits)}
    return out


def _v_n(t, s, p):
    """dx_n/dt, written from x_n = a1(x1-x2) + a2(y1-y2) - a3(z1-z2) + th - e_m cos(w t + psi1)."""
    w = p["omega"]
    return (p["a1"] * (s[7] - s[10]) + p["a2"] * (s[8] - s[11]) - p["a3"] * (s[9] - s[12]) + s[13]
            + p["e_m"] * w * np.sin(w * t + p["psi1"]))


def _counted(x_n, v_n, b):
    """Entries counted between consecutive samples, as the kernels define
    them, with |v_n| interpolated linearly to the crossing."""
    x0, x1, v0, v1 = x_n[:-1], x_n[1:], v_n[:-1], v_n[1:]
    front = (x0 <= b) & (x1 > b)
    back = (x0 >= -b) & (x1 < -b)
    edge = np.where(front, b, -b)
    hit = front | back
    speed = np.abs(v0 + (edge - x0) / np.where(hit, x1 - x0, 1.0) * (v1 - v0))[hit]
    return front.sum(), back.sum(), np.mean(x_n < -b), speed


def _sweep(method: str, **integration):
    spec = study_dict(model=MODEL, sweep={"omega": OMEGAS},
                      integration=dict(method=method, steps_per_period=STEPS, transient_periods=TRANSIENT,
                                       record_periods=RECORD, **integration),
                      analysis={"max_extra_periods": 0, "refine": False, "floquet": False})
    return run(spec)


def test_rk4_impact_statistics_match_dop853_counted_at_the_same_samples(dense_reference):
    ds = _sweep("rk4")
    for i, w in enumerate(OMEGAS):
        r = dense_reference[w]
        x_n, v_n, b = r["x_n"], r["v_n"], r["b"]
        # every sample keeps clear of the edges, so both integrators see the same crossings
        assert np.abs(np.abs(x_n) - b).min() > 1e-5
        front, back, back_share, speed = _counted(x_n, v_n, b)
        assert front > 0 and back > 0, f"omega={w}: the point must impact on both sides"
        d = ds.isel(omega=i)
        assert float(d.impacts_front) * RECORD == front
        assert float(d.impacts_back) * RECORD == back
        assert float(d.back_contact_fraction) == pytest.approx(back_share, abs=1e-12)
        assert float(d.impact_velocity_max) == pytest.approx(speed.max(), abs=1e-4)
        assert float(d.impact_velocity_mean) == pytest.approx(speed.mean(), abs=1e-4)
        # the interpolated speed is the exact one at the crossing to O(h^2) (measured 1.3e-4 relative)
        n_entries = front + back
        exact = r["hits"]
        assert len(exact) in (n_entries, n_entries + 1)   # an event in the last step's gap
        assert float(d.impact_velocity_max) == pytest.approx(exact[:n_entries].max(), rel=5e-4)


def test_rk45_counts_the_same_impacts(dense_reference):
    """The adaptive kernel observes at its own step starts: the same
    crossings; its time in back contact is weighted by the steps it took
    (against the sample count: 1.5e-3 measured, the samples' resolution is
    2 / 256 per contact), and its short steps at the contact edges give the
    impact speed to 5e-8 (measured)."""
    ds = _sweep("rk45", rtol=1e-10, atol=1e-12)
    for i, w in enumerate(OMEGAS):
        r = dense_reference[w]
        front, back, back_share, speed = _counted(r["x_n"], r["v_n"], r["b"])
        d = ds.isel(omega=i)
        # its window weight sums the steps' h / T: whole periods to rounding
        assert float(d.impacts_front) * RECORD == pytest.approx(front, rel=1e-12)
        assert float(d.impacts_back) * RECORD == pytest.approx(back, rel=1e-12)
        assert float(d.back_contact_fraction) == pytest.approx(back_share, abs=4e-3)
        assert float(d.impact_velocity_max) == pytest.approx(r["hits"].max(), rel=1e-6)


def test_impact_free_point_has_no_impact_statistics():
    """Between the grazings (quickstart: omega 0.64) the teeth never part:
    zero counts, zero back contact, NaN impact velocities."""
    ds = run(study_dict(sweep={"omega": [0.66]},
                        integration=dict(steps_per_period=128, transient_periods=200, record_periods=4),
                        analysis={"max_extra_periods": 0, "refine": False, "floquet": False}))
    d = ds.isel(omega=0)
    assert float(d.x_n_min) > 1.0
    assert float(d.impacts_front) == 0.0 and float(d.impacts_back) == 0.0
    assert float(d.back_contact_fraction) == 0.0
    assert np.isnan(float(d.impact_velocity_max)) and np.isnan(float(d.impact_velocity_mean))


def test_spectrum_map_reads_the_closed_form_amplitude_of_the_linear_case():
    """The linear time-invariant case (b = b_j = 0, eps = 0) started on its
    exact periodic response: x_n is one sinusoid, so the spectrum map's
    window reads its amplitude at order 1 and nothing at the other
    harmonics (a bin on a harmonic spreads to its two neighbours only)."""
    from bevel_taichi import dense_windows as windows

    w = 0.7
    p = dict(model.DEFAULTS, b=0.0, b_j=0.0, eps=0.0, omega=w)
    response = ref.linear_periodic_response(p)
    t = np.linspace(0, 2 * np.pi / w, 4000, endpoint=False)
    x_n = np.array([ref.x_n_of(ti, response(ti), p) for ti in t])
    amplitude = 2 * np.abs(np.fft.rfft(x_n)[1]) / x_n.size
    study = bt.load_study(study_dict(model={"b": 0.0, "b_j": 0.0, "eps": 0.0}, sweep={"omega": [w]},
                                     integration={"steps_per_period": 256}))
    rows = np.array([[p[k] for k in model.PARAM_NAMES]])
    data = windows.spectrum_map(study, rows, response(0.0)[None, :], np.zeros(1, np.int32))
    spec = data["amplitude"][0]
    order = data["order"]
    assert spec[order == 1.0][0] == pytest.approx(amplitude, rel=1e-6)
    harmonics = (order % 1 == 0) & (order > 1)
    assert spec[harmonics].max() < 1e-8 * amplitude
