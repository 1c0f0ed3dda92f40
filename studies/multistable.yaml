# multistable: the article's baseline (seed_baseline's calibrated physical
# block, eps, xi_p, b and b_j) on a 97-point omega grid over seed_baseline's
# window, as independent runs from 16 starts per grid point: start 0 the
# static state, the others seeded draws in the static state +- the default
# start box (3 length units for displacements, 1 for velocities). Unlike
# seed_baseline it is not an up-sweep (multi-start refuses continuation), so
# start 0 follows no branch and may sit on another attractor than the sweep.
# Shows (bevel-taichi run studies/multistable.yaml, 16 x 97 starts, none
# failed) more than one attractor at 6 of the 97 points, all single-sided:
# - 0.575-0.6, the jump region: the small P1 (x_n 0.998-1.136) that the
#   up-sweep follows to its jump at 0.6473 beside the large P1 (x_n
#   0.472-1.325); 7 of 16 starts on the large one at 0.575, 15 of 16 at 0.6
#   (the small one rare there: 1 of 16), start 0 on the small one at 0.575,
#   on the large one from 0.6 on;
# - 1.0-1.025, past the P1 -> P2 doubling: two P2 orbits, x_n 0.296-1.280
#   (15 of 16 at 1.0, 5 of 16 at 1.025) and a larger one, 0.054-1.389 at 1.0
#   (1 of 16: rare) and 0.091-1.417 at 1.025 (11 of 16);
# - 1.55-1.575, the inverse doublings: a P4 (13 of 16 at 1.55, 12 at 1.575)
#   beside a chaotic set (2 of 16: rare) and a rare P18 (1 of 16) at 1.55 and
#   beside a P6 (4 of 16, start 0 among them) at 1.575.
# An attractor is rare when 16 new starts would miss a basin of its size
# with a probability above 5 % (one or two of 16 starts); 3 of the 6 points
# have more than one attractor that is not rare (0.575, 1.025, 1.575).
# The chaotic band (1.325-1.5) is one attractor at every point: the first
# grouping pass splits it in two at 1.325, 1.35, 1.375, 1.4 and 1.475, and
# the second pass's cloud test (docs/analysis.md) merges each pair.
# Everywhere else one attractor. With start_seed: 1 (a copy of this file) the
# same run finds 7 points: the same attractors, but the small P1 5 of 16 at
# 0.6 (not rare), a rare small P1 at 0.625 too, and no start on the chaotic
# set at 1.55 (its basin is about 9 % of the start box, 6 of 64 starts at
# seed 0): the two seeds' counts differ only by attractors one of them names
# rare, except at 0.6, where seed 0's one start on the small P1 is rare.
# summary.json `attractors` (with `rare`, `family`, `merged_from`) and
# `multistable`, the report's "Coexisting attractors" section; README
# ("Coexisting attractors") has the run time.
# `bevel-taichi validate studies/multistable.yaml` prints its size and an estimate of its run time.
name: multistable
description: The article's omega sweep at xi_p = 0.08 from 16 starts per point (calibrated baseline).
physical:   # calibrated on seed_baseline (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  m1: 16.2549
  m2: 27.2417
  K_b1: 1.78187e+09
  K_b2: 2.06948e+09
  r1: 0.0242818
  zeta_b: 0.077294
model:
  eps: 0.283774   # calibrated with the physical block
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 97}
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: independent
  initial_state: static
analysis:
  floquet: false
  starts: 16
  start_seed: 0
record: [x_n]
