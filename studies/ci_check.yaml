# ci_check: the regression check CI runs after the test suite
# (bevel-taichi check studies/ci_check.yaml). A coarse version of seed_baseline
# (241 omega points instead of 481, the same up-sweep, 400 + 64 periods and
# calibrated parameters). The expected points are the article's sequence as
# this grid reproduces it: the grazing, the jump, the P1 -> P2, the chaos onset
# (a band edge: 5e-3) and the last P2 -> P1, and the fold the continuation
# finds at the jump (over 0.58-0.66, where it is the only fold: from the small
# orbit at 0.58 to the fold, and the large orbit from 0.66; docs/analysis.md,
# "Which folds are smooth"). Not checked: the P2 -> P2 jump near 1.039 and the
# inverse doublings inside and after the chaotic band.
# The continuation itself takes 0.7-1.0 s of the check (continuation.json
# `seconds`), besides its probes' integration and the tangent kernel.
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
  xi_p: 0.08
  b: 1.0
  b_j: 1.0
sweep:
  omega: {start: 0.1, stop: 2.5, num: 241}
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
  kinds: [grazing]   # a new grazing fails too (impacts below the article's grazing)
  points:   # the article's sequence as this grid reproduces it (article's values in the comments)
    - {kind: grazing, omega: 0.52104}                   # no_impact -> single_sided (0.5089)
    - {kind: jump, omega: 0.64729}                      # P1 -> P1 (0.5673)
    - {kind: period_doubling, omega: 0.87592}           # P1 -> P2 (0.8736)
    - {kind: chaos_onset, omega: 1.30002, tolerance: 5.0e-3}   # after P2 -> P4 -> P8 (1.3); a band edge
    - {kind: inverse_period_doubling, omega: 1.72158}   # the last P2 -> P1 (1.7195)
    - {kind: fold, omega: 0.647279, source: continuation}   # the jump's fold, non-smooth
continuation:   # the range of the fold checked above; bevel-taichi check runs it after the sweep
  parameter: omega
  range: [0.58, 0.66]
  transient_periods: 200
  probes: 2
  ds: 0.01
  ds_max: 0.02
  max_period: 1
