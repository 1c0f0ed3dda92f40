"""Grouping starts into attractors (bevel_taichi.attractors.grouping) on
oscillators and maps with known answers: the Duffing oscillator's two
coexisting orbits with basin fractions against a dense brute-force grid,
a monostable point, a chaotic set beside a periodic orbit, invariance to
the order and number of starts, failed starts kept apart."""

from __future__ import annotations

import numpy as np
import pytest
from attractor_oscillators import duffing_samples, logistic
from reference import detect_period

from bevel_taichi.attractors import grouping

pytestmark = pytest.mark.slow   # whole studies, reports or long integrations: the full suite runs them

ATOL, RTOL = 2e-6, 1e-3
BOX = 4.0


def periods(samples):
    return detect_period(samples, max_period=8, rtol=RTOL, atol=ATOL, var_axis=1)


def group(samples, ok=None):
    n = samples.shape[0]
    ok = np.ones(n, bool) if ok is None else ok
    x = samples[:, 0, :]
    return grouping.group_starts(samples, ok, x.min(-1), x.max(-1), periods(samples), atol=ATOL, rtol=RTOL)


@pytest.fixture(scope="module")
def duffing():
    """64 random starts and a 40 x 40 brute-force grid of the box, at w = 1.8
    (bistable) and 16 random starts at w = 0.5 (monostable)."""
    rng = np.random.default_rng(3)
    starts = rng.uniform(-BOX, BOX, (64, 2))
    g = np.linspace(-BOX, BOX, 40)
    X, V = np.meshgrid(g, g)
    x0 = np.concatenate([starts[:, 0], X.ravel()])
    v0 = np.concatenate([starts[:, 1], V.ravel()])
    both = duffing_samples(x0, v0, 1.8, transient=100, record=16, steps=32)
    mono = duffing_samples(starts[:16, 0], starts[:16, 1], 0.5, transient=100, record=16, steps=32)
    return {"starts": both[:64], "grid": both[64:], "mono": mono}


def test_the_period_test_sees_p1_everywhere(duffing):
    assert (periods(duffing["starts"]) == 1).all()


def test_two_coexisting_orbits_with_the_brute_force_basin_fractions(duffing):
    att = group(duffing["starts"])
    assert sorted(set(att.tolist())) == [0, 1]
    amp = np.abs(duffing["starts"][:, 0, :]).max(-1)
    # the grouping agrees with the amplitude of every start (two orbits: 0.45 and 2.65)
    assert len(set(zip(att.tolist(), (amp > 1.5).tolist()))) == 2
    fraction_big = float(np.mean(att == att[np.argmax(amp)]))
    # independent reference: the share of a dense grid of initial states on the big orbit
    reference = float(np.mean(np.abs(duffing["grid"][:, 0, :]).max(-1) > 1.5))
    sigma = np.sqrt(reference * (1 - reference) / 64)
    assert abs(fraction_big - reference) < 3 * sigma
    assert att[np.argmax(amp)] == 1        # canonical order: the larger basin first


def test_monostable_point_has_one_attractor_whatever_n(duffing):
    for n in (1, 4, 16):
        assert set(group(duffing["mono"][:n]).tolist()) == {0}


def test_invariant_to_the_order_of_the_starts(duffing):
    samples = duffing["starts"]
    att = group(samples)
    for seed in range(3):
        perm = np.random.default_rng(seed).permutation(len(samples))
        assert (group(samples[perm]) == att[perm]).all()


def test_invariant_to_the_number_of_starts_once_every_basin_is_hit(duffing):
    samples = duffing["starts"]
    full = group(samples)
    for n in (16, 32):
        part = group(samples[:n])
        assert set(part.tolist()) == {0, 1}
        assert (part == full[:n]).all()


def test_failed_starts_are_their_own_category(duffing):
    samples = duffing["starts"][:8].copy()
    ok = np.ones(8, bool)
    ok[3] = False
    samples[5] = np.nan                   # a diverged start's samples are NaN
    att = group(samples, ok)
    assert att[3] == grouping.FAILED and att[5] == grouping.FAILED
    assert (att[[0, 1, 2, 4, 6, 7]] >= 0).all()
    assert grouping.n_attractors(att[None])[0] == len(set(att[att >= 0].tolist()))


def test_two_starts_on_one_chaotic_set_are_one_attractor():
    a, b = logistic(3.9, [0.2, 0.7], 128)
    assert grouping.same_attractor(a[None], b[None], atol=ATOL, rtol=RTOL)


def test_a_periodic_orbit_inside_a_chaotic_cloud_is_another_attractor():
    chaos = logistic(3.9, 0.2, 128)[None]
    orbit = np.tile([0.5, 0.8], 64)[None]            # a P2 within the cloud's range
    assert not grouping.same_attractor(chaos, orbit, atol=ATOL, rtol=RTOL, period=(0, 2))
    assert not grouping.same_attractor(orbit, chaos, atol=ATOL, rtol=RTOL, period=(2, 0))


def test_periodic_orbits_apart_by_more_than_the_tolerance_are_two():
    a = np.tile([1.0, 1.2], 16)[None]
    near = a + 1e-6
    far = a + 0.05
    assert grouping.same_attractor(a, near, atol=ATOL, rtol=RTOL, period=(2, 2))
    assert not grouping.same_attractor(a, far, atol=ATOL, rtol=RTOL, period=(2, 2))


def test_a_slowly_settling_orbit_is_allowed_its_remaining_distance():
    k = np.arange(64)
    q = 0.999                                         # 0.1 % a period: a multiplier near 1
    a = (1.0 + 0.002 * q ** k)[None]                  # two starts approaching x = 1 from both sides
    b = (1.0 - 0.001 * q ** k)[None]
    assert grouping.settling(a, 1)[0] == pytest.approx(0.002, rel=0.05)
    assert grouping.same_attractor(a, b, atol=ATOL, rtol=RTOL, period=(1, 1))
    c = (1.05 - 0.001 * q ** k)[None]                 # another orbit, 0.05 away
    assert not grouping.same_attractor(a, c, atol=ATOL, rtol=RTOL, period=(1, 1))


def test_canonical_order_by_fraction_then_x_n_min():
    labels = np.array([5, 5, 2, 2, 9])
    order = grouping.canonical_order(labels, np.array([1.0, 1.0, 0.5, 0.5, 0.0]), np.ones(5))
    assert order == {2: 0, 5: 1, 9: 2}


def test_the_vectorised_comparison_decides_as_the_pairwise_one(duffing):
    cells = np.concatenate([duffing["starts"], duffing["mono"]])
    per = periods(cells)
    per[::7] = 0                                   # some cells judged non-periodic: the covering test
    chaos = logistic(3.9, np.linspace(0.1, 0.9, 6), 16)
    cells = np.concatenate([cells, np.stack([chaos, chaos + 0.01], axis=1)])
    per = np.concatenate([per, np.zeros(6, int)])
    for rep in (0, int(np.argmax(np.abs(cells[:64, 0]).max(-1))), len(cells) - 1):
        many = grouping.same_as_many(cells[rep], cells, atol=ATOL, rtol=RTOL, rep_period=int(per[rep]),
                                     periods=per)
        one = [grouping.same_attractor(cells[c], cells[rep], atol=ATOL, rtol=RTOL, period=(per[c], per[rep]))
               for c in range(len(cells))]
        assert many.tolist() == one


def test_cells_group_as_starts_do(duffing):
    samples = duffing["starts"]
    x = samples[:, 0, :]
    cells = grouping.group_cells(samples, np.ones(64, bool), x.min(-1), x.max(-1), periods(samples),
                                 atol=ATOL, rtol=RTOL)
    assert (cells == group(samples)).all()
