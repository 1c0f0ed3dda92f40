# quickstart: the README's first command. A coarse up-sweep of the article's
# baseline (xi_p = 0.08, b = b_j = 1) at the calibrated parameters of
# seed_baseline: 240 points from 0.1 to 2.5, 200 transient + 48 recorded
# periods, rk4 at 192 steps per period, Floquet typing on. It finds
# impact-free P1 up to the grazing at 0.521, a jump typed as a fold at
# 0.647, P1 -> P2 at 0.875, the P2 branch's fold at 1.039, a torus window
# from 1.195 (P14), the doublings P2 -> P4 at 1.262 and P4 -> P8 at 1.291
# into chaos at 1.300 (the route seed_baseline finds on a finer omega grid),
# chaos to 1.519, inverse doublings P8 -> P4 at 1.544 and P4 -> P2 at 1.579,
# and P1 again from 1.721. In the torus window a chaotic attractor coexists
# with the P2 branch, and which one an up-sweep follows depends on its
# transient: at 256 steps and 300 transient periods it jumps into chaos at
# 1.2245 instead (benchmarks/NOTES.md, section 48). Measured by
# `bevel-taichi run studies/quickstart.yaml` (summary.json's bifurcations)
# on a 2-core AMD EPYC, 2026-12-25.
# `bevel-taichi validate studies/quickstart.yaml` prints its size and an estimate of its run time.
name: quickstart
description: Coarse omega sweep of the baseline bevel pair (quick start).
physical:   # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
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
  omega: {start: 0.1, stop: 2.5, num: 240}
integration:
  method: rk4
  steps_per_period: 192
  transient_periods: 200
  record_periods: 48
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
record: [x_n]
