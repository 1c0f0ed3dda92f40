# ci_check: the regression check CI runs after the test suite
# (bevel-taichi check studies/ci_check.yaml). A coarse version of seed_baseline
# (241 omega points instead of 481, the same up-sweep, 400 + 64 periods and
# calibrated parameters) on the baseline line xi_p = 0.08 and on the article's
# damping lines read as 0.10 and 0.12 (studies/seed_damping.yaml). The expected
# points are what this grid measures (`bevel-taichi check --update` rewrites
# them): on 0.08 the article's sequence, the grazing, the jump, the P1 -> P2,
# the chaos onset (a band edge: 5e-3) and the last P2 -> P1, and a narrow
# chaotic band at 1.241 inside the torus window 1.18-1.25 (exponent +0.006;
# the finer seed_baseline reads that window QP, P14, P28, QP); on 0.10 and
# 0.12 the grazing, the jump (unaffected), the P1 -> P2 and the last P2 -> P1
# (earlier), with any chaos onset there failing (chaos suppressed); and on
# every line the folds the continuation finds over 0.58-0.66 (docs/analysis.md,
# "Which folds are smooth"). Not checked: the P2 -> P2 jumps near 1.04-1.06
# and the inverse doublings inside and after the chaotic band.
# `bevel-taichi validate studies/ci_check.yaml` prints its size and an estimate of its run time.
name: ci_check
description: Coarse baseline sweep with the bifurcation points CI expects.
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
  omega: {start: 0.1, stop: 2.5, num: 241}
  xi_p: [0.08, 0.10, 0.12]   # the baseline and the article's damping lines (docs/model.md)
integration:
  method: rk4
  steps_per_period: 128
  transient_periods: 400
  record_periods: 64
  mode: continuation       # an up-sweep, each omega starting from the last one's state
  direction: up
  initial_state: static
analysis:
  floquet: false
  max_extra_periods: 640   # the flips' slow transients: decided rather than left unresolved
  refine_points: 3     # fixed, so that the points tried do not change with the number of brackets found
record: [x_n]
expect:
  tolerance: 1.0e-3
  # a new grazing fails (impacts below the article's grazing), and so does a
  # chaos onset on the damped lines (the article: chaos suppressed there)
  kinds: [grazing, chaos_onset]
  points:   # the article's sequence as this grid reproduces it (article's values in the comments)
    - {kind: grazing, omega: 0.52104, xi_p: 0.08}                   # no_impact -> single_sided (0.5089)
    - {kind: jump, omega: 0.64729, xi_p: 0.08}                      # P1 -> P1 (0.5673)
    - {kind: period_doubling, omega: 0.87592, xi_p: 0.08}           # P1 -> P2 (0.8736)
    - {kind: chaos_onset, omega: 1.24141, tolerance: 5.0e-3, xi_p: 0.08}   # a narrow band in the torus window, before the P2 returns at 1.25
    - {kind: chaos_onset, omega: 1.30029, tolerance: 5.0e-3, xi_p: 0.08}   # after P2 -> P4 -> P8 (1.3); a band edge
    - {kind: inverse_period_doubling, omega: 1.72158, xi_p: 0.08}   # the last P2 -> P1 (1.7195)
    - {kind: fold, omega: 0.647281, source: continuation, xi_p: 0.08}   # the jump's fold, smooth
    # the damping lines: the jump unaffected, no chaos, the return to P1 earlier
    - {kind: grazing, omega: 0.54639, xi_p: 0.10}
    - {kind: jump, omega: 0.64830, xi_p: 0.10}
    - {kind: period_doubling, omega: 0.91953, xi_p: 0.10}
    - {kind: inverse_period_doubling, omega: 1.68877, xi_p: 0.10}   # the last P2 -> P1
    - {kind: grazing, omega: 0.56643, xi_p: 0.12}
    - {kind: jump, omega: 0.64998, xi_p: 0.12}
    - {kind: period_doubling, omega: 0.96152, xi_p: 0.12}
    - {kind: inverse_period_doubling, omega: 1.64, tolerance: 5.0e-3, xi_p: 0.12}   # the last P2 -> P1, through unresolved points
    # the continuation's folds there: the jump's, and the large orbit's end, which damping moves up
    - {kind: fold, omega: 0.64832, source: continuation, xi_p: 0.10}
    - {kind: fold, omega: 0.59912, source: continuation, xi_p: 0.10}
    - {kind: fold, omega: 0.65000, source: continuation, xi_p: 0.12}
    - {kind: fold, omega: 0.62189, source: continuation, xi_p: 0.12}
continuation:   # the range of the fold checked above; bevel-taichi check runs it after the sweep
  parameter: omega
  range: [0.58, 0.66]
  transient_periods: 200
  probes: 2
  ds: 0.01
  ds_max: 0.02
  max_period: 1
