# basins: basins of attraction of the article's baseline (seed_baseline's
# calibrated parameters) at omega = 0.575, in the jump region, where
# studies/multistable.yaml finds two single-sided P1 orbits side by side: a
# small one (x_n 0.998-1.136), the orbit the up-sweep follows until its jump
# at 0.6473, and a large one (x_n 0.472-1.325). The plane is the relative
# torsion th and its velocity vth over the default start box around the
# static state (th0 +- 3, vth +- 1; the other coordinates at the static
# state), 200 x 200 cells, 300 + 32 periods.
# Shows (bevel-taichi basins studies/basins.yaml) both orbits on the plane:
# the large P1 on 71.3 % of the cells and the small P1 on 28.7 %, none
# failed, with the multi-start run's x_n ranges (0.472-1.325 and
# 0.998-1.136). The 16 starts of the full start box split 7 : 9 there; the
# plane varies th and vth only. It writes runs/basins/basins.zarr; README
# ("Coexisting attractors") has the measured time.
name: basins
description: Basins of attraction of the calibrated baseline at omega = 0.575 over (th, vth).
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
  omega: [0.575]
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 300
  record_periods: 32
analysis:
  floquet: false
basins:
  at: {omega: 0.575}
  plane: [th, vth]
  resolution: [200, 200]
record: [x_n]
