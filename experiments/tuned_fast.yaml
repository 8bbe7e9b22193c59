# The tuned designs: LTI-tuned, LTI-small-tuned, GS2-tuned, GS3-tuned and GS1-tuned, each the snippet its
# `gantry tune` study wrote (docs/tuning.md). Included by tuned.yaml and by ci.yaml, which regresses them.
# (GS1-tuned lived in tuned.yaml while a GS1 design took 9-25 min; with the back-off search it takes ~25 s.)
name: tuned_fast
description: The tuned designs (included by tuned.yaml and ci.yaml).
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
  # best trial 15: objective 470.6 ms, gamma 18.568528725158277). Re-tuned 2026-12-25 with the back-off search
  # (issue 24; the study took 455 s with --jobs 2); the earlier study's weights (W_d1 = 69600, omega = 826,
  # W_z3 = 2.14) give a design with the new engine that does not settle the moving-head 0.5 m moves.
  # gantry 0.1.0, commit 7b9a464cbb2a1ffacfc73e1dd93a7677b04ee2a5+dirty. Tuned weights: weights.W_d1 = 128000, weights.omega = 737, weights.W_z3 = 2.57.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS2-tuned
    type: GS2
    weights: {omega: 737.0, W_d1: 128000.0, W_d2: 0.5, W_z3: 2.57}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
  # GS3-tuned: tuned by `gantry tune experiments/tune_gs3.yaml` (study 'tune_gs3', sampler tpe, seed 1, 16 trials;
  # best trial 13: objective 396.4 ms, gamma 7.498062539170877). With the back-off search (issue 24) these
  # weights design to gamma 7.057 (the controller is the new engine's, not the trial's).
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
    d2: per_sensor
  # GS1-tuned: tuned by `gantry tune experiments/tune_gs1.yaml` (study 'tune_gs1', sampler tpe, seed 1, 6 trials;
  # best trial 2: objective 441.6 ms, gamma 4.795386572508422). With the back-off search (issue 24) these weights
  # design to gamma 2.914 in about 25 s (the controller is the new engine's, not the trial's).
  # gantry 0.1.0, commit 82e4420f834bc30032c60fef6fb273362644430b (the trials; the snippet written on resume). Tuned weights: weights.W_d1 = 25000, weights.omega = 650, weights.W_z3 = 1.6.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS1-tuned
    type: GS1
    weights: {omega: 650.0, zeta: 0.9, c_I: 1100.0, W_d1: 25000.0, W_d2: 0.3, W_z3: 1.6}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
