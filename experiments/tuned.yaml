# The tuned designs: the weights chosen by `gantry tune` (docs/tuning.md) against closed-loop simulations,
# as the thesis chose its own against the prototype (Section 4.1.2, after (4.11)). Each entry is the
# snippet its study wrote (results/<study>/tune/tuned.yaml): the study file, sampler, seed and budget are
# in the comment above it, so that it reruns. Every other setting is the base design's of the study.
# thesis.yaml shows these rows beside the thesis-weight rows; this file alone runs the tuned designs.
# LTI-tuned, LTI-small-tuned, GS2-tuned and GS3-tuned are in tuned_fast.yaml (which CI regresses).
name: tuned
description: The tuned designs (gantry tune) on Tables 4.1-4.4, and the Section 4.3 conclusions for them.
include: [tuned_fast.yaml]
designs:
  # GS1-tuned: tuned by `gantry tune experiments/tune_gs1.yaml` (study 'tune_gs1', sampler tpe, seed 1, 6 trials;
  # best trial 2: objective 441.6 ms, gamma 4.795386572508422).
  # gantry 0.1.0, commit 82e4420f834bc30032c60fef6fb273362644430b (the trials; the snippet written on resume). Tuned weights: weights.W_d1 = 25000, weights.omega = 650, weights.W_z3 = 1.6.
  # Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry).
  - id: GS1-tuned
    type: GS1
    weights: {omega: 650.0, zeta: 0.9, c_I: 1100.0, W_d1: 25000.0, W_d2: 0.3, W_z3: 1.6}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
    synthesis: {bisection_rtol: 0.05, special_cases: false, region_steps: 1}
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
