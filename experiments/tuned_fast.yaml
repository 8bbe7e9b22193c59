# The tuned designs that design in a few minutes (all but GS1-tuned, 9-14 min): LTI-tuned, LTI-small-tuned,
# GS2-tuned and GS3-tuned, each the snippet its `gantry tune` study wrote (docs/tuning.md). Included by
# tuned.yaml (with GS1-tuned) and by ci.yaml, which regresses them.
name: tuned_fast
description: The tuned designs but GS1-tuned (included by tuned.yaml and ci.yaml).
designs:
  # LTI-tuned: tuned by `gantry tune experiments/tune_lti.yaml` (study 'tune_lti', sampler tpe, seed 1, 30 trials;
  # best trial 11: objective 389.8 ms, gamma 3.094230532255563).
  # gantry 0.1.0, commit 592a0e6a10650f9d901589b4ecec1c6b7845f959. Tuned weights: weights.W_d1 = 260000, weights.omega = 458, weights.W_z3 = 3.57.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: LTI-tuned
    type: LTI
    weights: {omega: 458.0, zeta: 0.9, c_I: 1000.0, W_d1: 260000.0, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 3.57}
  # LTI-small-tuned: tuned by `gantry tune experiments/tune_lti_small.yaml` (study 'tune_lti_small', sampler tpe, seed 1, 40 trials;
  # best trial 29: objective 150.3 ms, gamma 8.410219532634693).
  # gantry 0.1.0, commit 592a0e6a10650f9d901589b4ecec1c6b7845f959. Tuned weights: weights.W_d1 = 199000, weights.omega = 1370, weights.W_z3 = 10.1.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: LTI-small-tuned
    type: LTI
    weights: {omega: 1370.0, zeta: 0.9, c_I: 1000.0, W_d1: 199000.0, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 10.1}
  # GS2-tuned: tuned by `gantry tune experiments/tune_gs2.yaml` (study 'tune_gs2', sampler tpe, seed 1, 20 trials;
  # best trial 16: objective 468.8 ms, gamma 15.664288387552423).
  # gantry 0.1.0, commit 592a0e6a10650f9d901589b4ecec1c6b7845f959+dirty. Tuned weights: weights.W_d1 = 69600, weights.omega = 826, weights.W_z3 = 2.14.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS2-tuned
    type: GS2
    weights: {omega: 826.0, W_d1: 69600.0, W_d2: 0.5, W_z3: 2.14}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
  # GS3-tuned: tuned by `gantry tune experiments/tune_gs3.yaml` (study 'tune_gs3', sampler tpe, seed 1, 16 trials;
  # best trial 13: objective 396.4 ms, gamma 7.498062539170877).
  # gantry 0.1.0, commit dede4e934b14e060f1171caa761d25daa440e8a1+dirty. Tuned weights: weights.W_d1 = 123000, weights.omega = 696, weights.W_z3 = 5.3, weights.W_z1_mix.1 = 0.0203.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS3-tuned
    type: GS3
    weights:
      omega: 696.0
      W_d1: 123000.0
      W_d2: 0.1
      W_z2: 1.0e-05
      W_z3: 5.3
      W_z1_mix: [0.75, 0.0203]
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
    d2: per_sensor
