# multistable: the article's baseline (seed_baseline's calibrated physical
# block, eps, xi_p, b and b_j) on a 97-point omega grid over seed_baseline's
# window, as independent runs from 16 starts per grid point: start 0 the
# static state, the others seeded draws in the static state +- the default
# start box (3 length units for displacements, 1 for velocities). Unlike
# seed_baseline it is not an up-sweep (multi-start refuses continuation), so
# start 0 follows no branch and may sit on another attractor than the sweep.
# Shows (bevel-taichi run studies/multistable.yaml, 16 x 97 starts, none
# failed) more than one attractor at 8 of the 97 points, all single-sided:
# - 0.575-0.6, the jump region: the small P1 (x_n about 1.00-1.14) that the
#   up-sweep follows to its jump at 0.6473 beside the large P1 (x_n about
#   0.43-1.34); 7 of 16 starts on the large one at 0.575, 15 of 16 at 0.6,
#   and start 0 on the small one at 0.575, on the large one from 0.6 on;
# - 1.0-1.025, past the P1 -> P2 doubling: two P2 orbits, x_n about
#   0.28-1.28 (15 of 16 starts at 1.0, 5 of 16 at 1.025) and a larger one
#   reaching 0.05-0.09 and 1.39-1.42 (1 of 16, then 11 of 16);
# - 1.325 and 1.5, in the chaotic band: two chaotic groups each (13 + 3 and
#   12 + 4 starts), with nearly the same x_n range and lle (0.035/0.040,
#   0.045/0.045), which the grouping keeps apart on 64 periods of samples.
#   With 256 recorded periods the same starts split into 16 and 14 groups,
#   all of the same x_n range: most likely one chaotic set that the grouping
#   splits (docs/analysis.md, Limits), not two chaotic attractors;
# - 1.55-1.575, the inverse doublings: a P4 (13 and 12 of 16 starts) beside
#   three small non-periodic groups (1 start each: two CH, one P18) at 1.55
#   and a P6 (4 of 16, start 0 among them) at 1.575.
# Everywhere else, below 0.575 and from 1.6 up, one attractor. summary.json
# `attractors` and `multistable`, the report's "Coexisting attractors"
# section; README ("Coexisting attractors") has the run time.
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
