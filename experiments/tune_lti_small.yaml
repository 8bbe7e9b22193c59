# The thesis's remark on Tables 4.3/4.4: settling times for small movements "may have been better if
# controller tuning were done for these small movements". The LTI design tuned (docs/tuning.md) on the
# 10, 25, 50 and 100 mm smooth and bang-bang moves with the moving head, instead of the 0.5 m moves; the
# result (LTI-small-tuned, experiments/tuned.yaml) appears in Tables 4.3/4.4 beside LTI and LTI-tuned.
name: tune_lti_small
description: Tuning study of the LTI weights for the small moves of Tables 4.3/4.4 (gantry tune).
designs:
  - id: LTI
    type: LTI
    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 9.0e4, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 6}
    x_H: 0.5
    discretization: {T: 1.0e-4, method: zoh}
    reading: literal
tune:
  design: LTI
  id: LTI-small-tuned
  parameters:
    - {path: weights.W_d1, low: 9.0e3, high: 9.0e5, log: true}
    - {path: weights.omega, low: 100.0, high: 1600.0, log: true}
    - {path: weights.W_z3, low: 1.0, high: 25.0, log: true}
  start:   # the thesis's weights first
    - {weights.W_d1: 90000.0, weights.omega: 400.0, weights.W_z3: 6.0}
  scenarios:
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 10, type: bang-bang},
               {distance_mm: 25, type: bang-bang}, {distance_mm: 50, type: bang-bang},
               {distance_mm: 100, type: bang-bang}]
    heads: [moving]
    horizon: 1.0
  objective: {reduce: mean}
  trials: 30
  startup_trials: 8
  seed: 1
