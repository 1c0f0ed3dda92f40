"""The 0-1 test for chaos (Gottwald & Melbourne, correlation method) against
the logistic map, rotations and periodic orbits, with the sample counts it
needs; run as a script it prints the table in analysis/zero_one.py."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from known_maps import GOLDEN, logistic, rotation  # noqa: E402

from bevel_taichi.analysis.zero_one import _msd, frequencies, k01  # noqa: E402

PERIODIC_R = [3.2, 3.5, 3.55, 3.56, 3.83]
CHAOTIC_R = [3.7, 3.9, 4.0]


def rotations(n, count=50):
    rhos = np.random.default_rng(5).uniform(0.05, 0.45, count)
    return np.stack([rotation(r, n=n, phase=r) for r in rhos])


@pytest.mark.parametrize("r", [3.7, 3.9, 4.0])
def test_logistic_chaos_is_near_one(r):
    assert k01(logistic(r, n=512)) > 0.95


def test_periodic_and_quasi_periodic_are_near_zero():
    assert k01(logistic(3.55, n=512)) < 0.05            # P8
    assert abs(k01(np.resize([0.2, 0.9, 0.5], 512))) < 0.05
    assert abs(k01(rotation(GOLDEN, n=512))) < 0.05
    assert np.abs(k01(rotations(512))).max() < 0.05


def test_sample_count_separation():
    """N = 256 separates regular from chaotic, 64 does not (module table)."""
    for n, regular_below, chaotic_above in ((256, 0.2, 0.9), (512, 0.05, 0.95)):
        regular = np.concatenate([k01(logistic(PERIODIC_R, n=n)), k01(rotations(n))])
        assert regular.max() < regular_below
        assert k01(logistic(CHAOTIC_R, n=n)).min() > chaotic_above
    regular = np.concatenate([k01(logistic(PERIODIC_R, n=64)), k01(rotations(64))])
    assert regular.max() > k01(logistic(CHAOTIC_R, n=64)).min()  # overlap at 64


def test_msd_matches_the_direct_sum_and_k_is_seeded():
    rng = np.random.default_rng(1)
    phi, c = rng.standard_normal((2, 50)), frequencies(3)
    z = np.cumsum(phi[:, None, :] * np.exp(1j * c[:, None] * np.arange(1, 51)), axis=-1)
    direct = np.array([[[np.mean(np.abs(z[a, b, n:] - z[a, b, :-n]) ** 2) for n in range(1, 6)]
                        for b in range(3)] for a in range(2)])
    np.testing.assert_allclose(_msd(phi, c, 5), direct, rtol=1e-12, atol=1e-12)
    x = logistic([3.6, 3.9], n=300)
    assert np.array_equal(k01(x, seed=3), k01(x, seed=3))
    assert not np.array_equal(k01(x, seed=3), k01(x, seed=4))
    assert np.all((frequencies() > np.pi / 5) & (frequencies() < 4 * np.pi / 5))


def test_shapes_nan_constant_and_bad_input():
    x = np.stack([logistic(4.0, n=256), np.full(256, 0.3), np.full(256, np.nan)]).reshape(3, 1, 256)
    k = k01(x)
    assert k.shape == (3, 1) and k[0, 0] > 0.9 and k[1, 0] == 0.0 and np.isnan(k[2, 0])
    with pytest.raises(ValueError, match="n_cut"):
        k01(np.ones(15))
    with pytest.raises(ValueError, match="n_c"):
        k01(np.ones(100), n_c=0)


if __name__ == "__main__":
    print("N       periodic K (max)   rotations K (max)   chaotic K (min)")
    for n in (64, 128, 256, 512, 1024):
        per, rot = k01(logistic(PERIODIC_R, n=n)).max(), k01(rotations(n)).max()
        print(f"{n:<7} {per:<18.3f} {rot:<19.3f} {k01(logistic(CHAOTIC_R, n=n)).min():.3f}")
