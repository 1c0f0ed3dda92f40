# seed_damping: the article's damping study: the seed_baseline up-sweep (omega
# 0.1-2.5, b = b_j = 1, calibrated parameters) for mesh damping xi_p = 0.08, 1.0
# and 1.2. The article reports that xi_p = 1.0 and 1.2 suppress the chaos of
# omega in [1.35, 1.6] while the low-frequency jumps persist; the targets of
# the calibrate block below score both.
# Shows: at xi_p = 1.0 and 1.2 every point of the sweep is P1 (no chaos in
# [1.35, 1.6], met) with one grazing each (0.858 and 0.993) and no jump (the
# article's persisting jump is not reproduced); at 0.08 the seed_baseline
# sequence, the same points located (34 of the 51 points of [1.35, 1.6] CH).
# docs/calibration.md.
# `bevel-taichi validate studies/seed_damping.yaml` prints its size and an estimate of its run time.
name: seed_damping
description: The article's omega sweep for mesh damping xi_p = 0.08, 1.0 and 1.2 (calibrated parameters).
physical:   # calibrated (bevel-taichi calibrate studies/seed_baseline.yaml; docs/calibration.md)
  m1: 16.2549
  m2: 27.2417
  K_b1: 1.78187e+09
  K_b2: 2.06948e+09
  r1: 0.0242818
  zeta_b: 0.077294
model:
  eps: 0.283774   # calibrated with the physical block
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 481}
  xi_p: [0.08, 1.0, 1.2]
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400   # several hundred: slow bearing drifts must decay (docs/analysis.md)
  record_periods: 64
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
analysis:
  floquet: false
  max_extra_periods: 640   # the flips' slow transients: decided rather than left unresolved
  refine_points: 3         # as seed_baseline fixes it: its three lines would otherwise bisect
record: [x_n]
calibrate:
  # The seed_baseline calibration (its free fields and xi_p = 0.08 targets)
  # with the article's damping claims: at xi_p = 1.0 and 1.2 no chaos in
  # [1.35, 1.6] and the low-frequency jump still present. Not searched on its
  # own (three lines cost three times as much): the seed_baseline values are
  # shipped and scored here (docs/calibration.md).
  free:
    m1: [12.0, 24.0]
    m2: [16.0, 32.0]
    K_b1: [1.1e+9, 2.3e+9]
    K_b2: [1.4e+9, 2.9e+9]
    r1: [0.021, 0.028]
    zeta_b: [0.05, 0.09]
    eps: [0.22, 0.4]
  targets:
    - sequence:
        - {kind: grazing, omega: 0.5089, from: no_impact, to: single_sided}
        - {kind: [jump, fold], omega: 0.5673}
        - {kind: period_doubling, omega: 0.8736, from: P1, to: P2}
        - {kind: chaos_onset, omega: 1.3}
        - {kind: inverse_period_doubling, omega: 1.7195, to: P1, last: true}
      xi_p: 0.08
    - {kind: motion, motion: P1, omega_lo: 0.1, omega_hi: 0.5, weight: 0.2, xi_p: 0.08}
    - {kind: impact, impact: no_impact, omega_lo: 0.1, omega_hi: 0.5, weight: 0.2, xi_p: 0.08}
    - {kind: motion, motion: P1, omega_lo: 0.58, omega_hi: 0.86, weight: 0.2, xi_p: 0.08}
    - {kind: no_chaos, omega_lo: 0.1, omega_hi: 0.87, weight: 0.2, xi_p: 0.08}
    - {kind: motion, motion: P1, omega_lo: 1.73, omega_hi: 2.5, weight: 0.2, xi_p: 0.08}
    # the damping lines
    - {kind: no_chaos, omega_lo: 1.35, omega_hi: 1.6, xi_p: 1.0}
    - {kind: no_chaos, omega_lo: 1.35, omega_hi: 1.6, xi_p: 1.2}
    - {kind: present, event: [jump, fold], omega_lo: 0.3, omega_hi: 0.9, xi_p: 1.0}
    - {kind: present, event: [jump, fold], omega_lo: 0.3, omega_hi: 0.9, xi_p: 1.2}
  maxiter: 8
  popsize: 3
  seed: 1
