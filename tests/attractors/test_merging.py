"""The second pass of the grouping (bevel_taichi.attractors.merging) on
systems with known answers: one periodic orbit from different starts and
phases is one attractor, the Duffing oscillator's two coexisting orbits
stay two, a chaotic set (the logistic map at r = 4) that the first pass splits merges
into one while two different chaotic sets stay two, a dead zone's
continuum of neutral orbits is one family with its spread, and rare
basins are named."""

from __future__ import annotations

import numpy as np
import pytest
from attractor_oscillators import W, dead_zone_samples, duffing_with_lle, logistic
from reference import detect_period

from bevel_taichi.attractors import grouping, merging

ATOL, RTOL = 2e-6, 1e-3


def periods(samples):
    return detect_period(samples, max_period=8, rtol=RTOL, atol=ATOL, var_axis=1)


def both_passes(samples, motion, lle=None, se=None, forcing=1.0, longer=None):
    n = samples.shape[0]
    x = samples[:, 0, :]
    per = periods(samples)
    return merging.group_point(samples, np.ones(n, bool), x.min(-1), x.max(-1), per,
                               np.broadcast_to(np.asarray(motion), (n,)), lle, se, forcing,
                               atol=ATOL, rtol=RTOL, longer=longer)


def first_pass(samples):
    x = samples[:, 0, :]
    return grouping.group_starts(samples, np.ones(len(samples), bool), x.min(-1), x.max(-1), periods(samples),
                                 atol=ATOL, rtol=RTOL)


def test_one_orbit_up_to_a_cyclic_shift_and_no_other():
    orbit = np.array([[0.2, 0.5, 0.9]])
    a = np.tile(orbit, 8)
    tol = ATOL + RTOL * 0.7
    assert merging.same_orbit(a, np.roll(a, 1, axis=-1), 3, atol=ATOL, rtol=RTOL)
    assert merging.same_orbit(a, a + 0.5 * tol, 3, atol=ATOL, rtol=RTOL)
    assert not merging.same_orbit(a, a + 3 * tol, 3, atol=ATOL, rtol=RTOL)
    # the same three points visited in the other order are another orbit
    assert not merging.same_orbit(a, np.tile(orbit[:, [0, 2, 1]], 8), 3, atol=ATOL, rtol=RTOL)


def test_a_periodic_orbit_from_many_starts_and_phases_is_one_attractor():
    x = logistic(3.5, np.linspace(0.05, 0.95, 16), 32, skip=600)[:, None, :]   # the P4 of r = 3.5
    assert (periods(x) == 4).all()
    assert len({tuple(np.round(s[0, :1], 6)) for s in x}) > 1        # the starts sit at different phases
    label, info = both_passes(x, "P4")
    assert set(label.tolist()) == {0} and info == [{"family": False, "merged_from": 1}]


@pytest.fixture(scope="module")
def duffing():
    starts = np.random.default_rng(3).uniform(-4.0, 4.0, (32, 2))
    return duffing_with_lle(starts[:, 0], starts[:, 1], 1.8)


def test_the_duffing_oscillators_two_orbits_stay_two(duffing):
    samples, lle, se = duffing
    assert not merging.neutral(lle, se, 2 * np.pi / 1.8).any()       # both orbits attract (lle about -0.05)
    label, info = both_passes(samples, "P1", lle, se, 2 * np.pi / 1.8)
    assert sorted(set(label.tolist())) == [0, 1]
    assert not any(i["family"] for i in info)
    amp = np.abs(samples[:, 0, :]).max(-1)
    assert len(set(zip(label.tolist(), (amp > 1.5).tolist()))) == 2


def test_a_chaotic_set_split_by_the_first_pass_merges_into_one():
    samples = logistic(4.0, np.linspace(0.05, 0.95, 12), 256, skip=600)[:, None, :]
    assert len(set(first_pass(samples).tolist())) > 1                  # 256 samples: split in pieces

    def longer(idx):        # each start's orbit continued to the cloud test's length
        return {int(i): logistic(4.0, samples[i, 0, -1], merging.CLOUD_SAMPLES, skip=1)[None] for i in idx}

    label, info = both_passes(samples, "CH", longer=longer)
    assert set(label.tolist()) == {0}
    assert info[0]["merged_from"] > 1 and not info[0]["family"]
    # without the further integration the pieces stay apart: the first pass decides alone
    assert len(set(both_passes(samples, "CH")[0].tolist())) > 1


def test_two_different_chaotic_sets_stay_two():
    a = logistic(3.9, np.linspace(0.1, 0.9, 6), 256, skip=600)
    b = logistic(3.8, np.linspace(0.1, 0.9, 6), 256, skip=600)
    samples = np.concatenate([a, b])[:, None, :]           # overlapping ranges: 0.10-0.98 and 0.18-0.95
    r = np.array([3.9] * 6 + [3.8] * 6)
    first = first_pass(samples)
    assert set(first[:6].tolist()).isdisjoint(first[6:].tolist())

    def longer(idx):
        return {int(i): logistic(r[i], samples[i, 0, -1], merging.CLOUD_SAMPLES, skip=1)[None] for i in idx}

    label, _ = both_passes(samples, "CH", longer=longer)
    assert len(set(label[:6].tolist())) == 1 and len(set(label[6:].tolist())) == 1
    assert label[0] != label[6]


def test_a_dead_zones_continuum_of_orbits_is_one_family_with_its_spread():
    rng = np.random.default_rng(7)
    x0 = rng.uniform(-0.7, 0.7, 16)
    samples, lle, se = dead_zone_samples(x0, rng.uniform(-0.1, 0.1, 16))
    assert (periods(samples) == 1).all()
    assert merging.neutral(lle, se, 2 * np.pi / W).all()              # a multiplier 1: the shift along the clearance
    assert len(set(first_pass(samples).tolist())) > 4                 # separate orbits to the first pass
    label, info = both_passes(samples, "P1", lle, se, 2 * np.pi / W)
    assert set(label.tolist()) == {0} and info[0]["family"]
    x_min = samples[:, 0, :].min(-1)
    sp = merging.spread(np.arange(16), x_min, samples[:, 0, :].max(-1), None)
    assert sp["x_n_min"] == [x_min.min(), x_min.max()] and x_min.max() - x_min.min() > 0.5
    # without an exponent neutrality is not decided, and no family is formed
    assert len(set(both_passes(samples, "P1")[0].tolist())) > 4


def test_rare_is_at_most_one_start_in_sixteen():
    # (1 - m/S)^S: 16 starts miss a 1/16 basin 36 % of the time, a 2/16 one 12 %, a 3/16 one 3.6 %
    assert merging.is_rare(1, 16) and merging.is_rare(2, 16) and not merging.is_rare(3, 16)
    assert merging.is_rare(2, 64) and not merging.is_rare(3, 64) and merging.is_rare(2, 8)
    assert not merging.is_rare(16, 16) and not merging.is_rare(4, 8)
