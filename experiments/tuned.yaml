# The tuned designs: the weights chosen by `gantry tune` (docs/tuning.md) against closed-loop simulations,
# as the thesis chose its own against the prototype (Section 4.1.2, after (4.11)). Each entry is the
# snippet its study wrote (results/<study>/tune/tuned.yaml): the study file, sampler, seed and budget are
# in the comment above it, so that it reruns. Every other setting is the base design's of the study.
# thesis.yaml shows these rows beside the thesis-weight rows; this file alone runs the tuned designs.
name: tuned
description: The tuned designs (gantry tune) on Tables 4.1-4.4, and the Section 4.3 conclusions for them.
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
  # GS1-tuned: tuned by `gantry tune experiments/tune_gs1.yaml` (study 'tune_gs1', sampler tpe, seed 1, 4 trials;
  # best trial 1: objective 454.3 ms, gamma 3.5092789205015724).
  # gantry 0.1.0, commit b1ae4bef54ed02791bc4c2af753eaa60a89d5d9b+dirty. Tuned weights: weights.W_d1 = 17400, weights.omega = 578, weights.W_z3 = 2.5.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS1-tuned
    type: GS1
    weights: {omega: 578.0, zeta: 0.9, c_I: 1100.0, W_d1: 17400.0, W_d2: 0.3, W_z3: 2.5}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
  # GS2-tuned: tuned by `gantry tune experiments/tune_gs2.yaml` (study 'tune_gs2', sampler tpe, seed 1, 20 trials;
  # best trial 16: objective 468.8 ms, gamma 15.664288387552423).
  # gantry 0.1.0, commit 592a0e6a10650f9d901589b4ecec1c6b7845f959+dirty. Tuned weights: weights.W_d1 = 69600, weights.omega = 826, weights.W_z3 = 2.14.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS2-tuned
    type: GS2
    weights: {omega: 826.0, W_d1: 69600.0, W_d2: 0.5, W_z3: 2.14}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
  # GS3-tuned: tuned by `gantry tune experiments/tune_gs3.yaml` (study 'tune_gs3', sampler tpe, seed 1, 12 trials;
  # best trial 3: objective 1253.2 ms, gamma 6.319740932835151).
  # gantry 0.1.0, commit 592a0e6a10650f9d901589b4ecec1c6b7845f959+dirty. Tuned weights: weights.W_d1 = 171000, weights.omega = 289, weights.W_z3 = 9.2.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS3-tuned
    type: GS3
    weights:
      omega: 289.0
      W_d1: 171000.0
      W_d2: 0.1
      W_z2: 1.0e-05
      W_z3: 9.2
      W_z1_mix: [0.75, 0.25]
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
    d2: per_sensor
scenarios:
  - controllers: [LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
  - controllers: [LTI-tuned, GS1-tuned, GS2-tuned, GS3-tuned]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.2"
  - controllers: [LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 250, type: smooth}, {distance_mm: 500, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.3"
  - controllers: [LTI-tuned, LTI-small-tuned, GS2-tuned]
    profiles: [{distance_mm: 10, type: bang-bang}, {distance_mm: 25, type: bang-bang},
               {distance_mm: 50, type: bang-bang}, {distance_mm: 100, type: bang-bang},
               {distance_mm: 250, type: bang-bang}, {distance_mm: 500, type: bang-bang}]
    heads: [moving]
    horizon: 1.5
    table: "4.4"
tables: ["gamma", "tuned_weights", "4.1", "4.2", "4.3", "4.4", "section_4_3", "gs_vs_lti"]
