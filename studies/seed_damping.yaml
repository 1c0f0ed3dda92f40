# seed_damping: the article's damping study: the seed_baseline sweep (omega 0.1-2.5,
# b = b_j = 1, calibrated parameters) for mesh damping xi_p = 0.08, 1.0 and 1.2.
# The article reports that xi_p = 1.0 and 1.2 suppress the chaos of
# omega in [1.35, 1.6]; the no_chaos targets below score exactly that.
# Shows: at xi_p = 1.0 and 1.2 every grid point of [1.35, 1.6] is P1 (at 0.08
# 39 of its 51 points are unresolved, an exponent of zero within its error,
# and the rest P2 or long periods), the whole sweep is P1 but for 2 QP points
# and 1 unresolved one, and impacts begin later (grazing at 0.896 and 0.985
# instead of 0.641).
# `bevel-taichi validate studies/seed_damping.yaml` prints its size and an estimate of its run time.
name: seed_damping
description: The article's omega sweep for mesh damping xi_p = 0.08, 1.0 and 1.2 (calibrated parameters).
model:
  b: 1.0
  b_j: 1.0
  # calibrated on seed_baseline (docs/calibration.md)
  f_g: 0.0271528
  mu1: 0.898346
  mu2: 0.339825
  k1x: 0.128333
  k2x: 0.0695384
sweep:
  omega: {start: 0.1, stop: 2.5, num: 481}
  xi_p: [0.08, 1.0, 1.2]
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: independent
  initial_state: static
analysis:
  floquet: false
record: [x_n]
calibrate:
  # the free parameters and point targets of seed_baseline on the xi_p = 0.08
  # line, and the article's damping result on the other two lines
  free:
    f_g: [0.02, 0.15]
    mu1: [0.2, 1.0]
    mu2: [0.05, 0.5]
    k1x: [0.05, 0.5]
    k2x: [0.02, 0.3]
  targets:
    - {kind: grazing, omega: 0.5089, xi_p: 0.08}
    - {kind: jump, omega: 0.5673, xi_p: 0.08}
    - {kind: period_doubling, omega: 0.8736, xi_p: 0.08}
    - {kind: chaos_onset, omega: 1.3, xi_p: 0.08}
    - {kind: inverse_period_doubling, omega: 1.7195, xi_p: 0.08}
    - {kind: no_chaos, omega_lo: 1.35, omega_hi: 1.6, xi_p: 1.0}
    - {kind: no_chaos, omega_lo: 1.35, omega_hi: 1.6, xi_p: 1.2}
  maxiter: 12
  popsize: 6
  seed: 1
