"""benchmarks/flops.py's operation tally (the figures bench_peers.py's
ceiling fraction and rk45 cost are measured against) against its hand
count."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/

import flops  # noqa: E402


def test_right_hand_side_and_rk4_step_match_the_hand_count():
    assert flops.count_rhs()["flops"] == 79
    step = flops.count_step()
    assert step["flops"] == 516
    # fixed-step kernel: 17 flops of each right-hand side are shared by a lane group
    assert step["per_trajectory_flops"] == 4 * (79 - 17) + 84 + 112 + 4


def test_adaptive_step_shares_nothing_between_lanes():
    """Each lane of the adaptive kernel has its own step and forcing angle,
    so only work on the compile-time parameters alone could be shared, and
    rhs.coefficients already hoists that out of the step."""
    step = flops.count_dopri5_step()
    assert step["per_trajectory_flops"] == step["flops"]
    assert not any(k.startswith("shared_") and k != "shared_neg" for k in step["tally"])


def test_a_swept_forcing_phase_makes_its_angle_additions_per_trajectory():
    """Sweeping phi (the mesh stiffness phase) leaves cos_phi per trajectory:
    its angle addition (3 flops) and k_m + k_m eps cos_phi (2) move out of
    the shared work, in each of the 4 right-hand sides."""
    shared = flops.count_step()
    per_lane = flops.count_step(swept=("omega", "phi"))
    assert per_lane["flops"] == shared["flops"]
    assert per_lane["per_trajectory_flops"] - shared["per_trajectory_flops"] == 4 * 5
