# The weight-tuning loop (docs/tuning.md) for GS design 1: W_d1, omega and W_z3 against the objective of
# tune_gs2.yaml, with the coarser search of the tuning designs. A GS1 design takes 8-35 min on 2 cores
# (docs/gs_design.md): the budget is small.
name: tune_gs1
description: Tuning study of the GS1 weights against closed-loop settling times (gantry tune).
designs:
  - id: GS1
    type: GS1
    weights: {omega: 450, zeta: 0.9, c_I: 1100, W_d1: 2000, W_d2: 0.3, W_z3: 5}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    rate_bounds: [-3.5, 3.5]
    controller_grid: {start: 0.2, stop: 0.6, q: 41}
tune:
  design: GS1
  id: GS1-tuned
  parameters:
    - {path: weights.W_d1, low: 5.0e3, high: 1.0e5, log: true}
    - {path: weights.omega, low: 250.0, high: 800.0, log: true}
    - {path: weights.W_z3, low: 1.0, high: 10.0, log: true}
  # The first study started from the lead of docs/gs_design.md "Settling" (W_d1 = 2e4, omega 450, W_z3 5:
  # frozen GS1 designs settled in ~400 ms; the thesis's W_d1 = 2000 leaves the joint stuck, Tables 4.1/4.2),
  # the ranges around it (the GS2 study lost 9 of 20 trials to designs that fail the 12th-order-beam check
  # far from it). The second study (session 7) widened W_z3 down to 1.0: the first study's best trial (#1: W_d1 1.74e4,
  # omega 578, W_z3 2.5; 454.3 ms) sat on its lower bound 2.5, and GS2-tuned has W_z3 = 2.14. It starts
  # from that trial and two points below the old bound; the first study (12 trials, best 454.3 ms) is in
  # docs/tuning.md.
  start:
    - {weights.W_d1: 17400.0, weights.omega: 578.0, weights.W_z3: 2.5}
    - {weights.W_d1: 17400.0, weights.omega: 578.0, weights.W_z3: 1.8}
    - {weights.W_d1: 25000.0, weights.omega: 650.0, weights.W_z3: 1.6}
  trials: 6   # the second study's budget (planned 12; stopped at 6 for time, docs/tuning.md)
  startup_trials: 4
  seed: 1
