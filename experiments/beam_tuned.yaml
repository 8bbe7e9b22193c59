# Section 5.3 / Figure 5.2 by the thesis's method: one GS2 controller per redesigned beam, its weights tuned
# for that beam ("has been tuned for desired behavior"), as tuned.yaml does for Tables 4.1-4.4. The weights are
# each beam's best trial of `gantry tune experiments/tune_beams.yaml --jobs 2` (7 studies x 9 trials, TPE,
# seed 1; 2026-12-25, gantry 0.1.0 with the back-off GS engine of issue 24; 969 s on 2 cores; 58 trials
# complete, 5 failed their checks). Objective: the worst of the joint, tip and head-y +-10 um settling
# times of the beam's own time-optimal 0.5 m move with the head moving 0.2 -> 0.6 m. Best trials:
#   100 % 609.4 ms, 75 % 624.8, 60 % 614.2, 50 % 580.5, 40 % 589.9 (start point 3 on all five), 30 % 569.3
#   (TPE trial), 20 % 809.0 (start point 2: the control weight W_z2 = 3e-4 keeps the second bending mode
#   damped). docs/tuning.md, "Per-beam tuning". `gantry run` on this file redesigns nothing the study
#   designed (same specs: the cache entries of the trials); experiments/thesis.yaml includes the design and
#   runs the same sweep as beam_mass_tuned, beside the thesis-weight beam study.
name: beam_tuned
description: Beam design study (Section 5.3, Figure 5.2) with GS2 weights tuned per beam (gantry tune).
designs:
- id: GS2-beam-tuned
  type: GS2
  weights: {omega: 737.0, W_d1: 128000.0, W_d2: 0.5, W_z3: 2.57}
  design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
scenarios:
- controllers: [GS2-beam-tuned]
  profiles:
  - {optimal_distance: 0.5, t_r: 0.01, F_max: 890.0}
  heads: [moving]
  head_profile: {distance: 0.4, v_max: 3.0, a_max: 30.0, t_r: 0.01}
  head_start: 0.2
  horizon: 1.5
  table: '5.3'
sweeps:
- name: beam_mass
  parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct, designs.0.weights.W_d1, designs.0.weights.omega, designs.0.weights.W_z3,
    designs.0.weights.W_z2]
  values:
  - [100, 100.0, 107000.0, 806.0, 13.4, 1.0e-06]
  - [75, 100.0, 107000.0, 806.0, 13.4, 1.0e-06]
  - [60, 92.8, 107000.0, 806.0, 13.4, 1.0e-06]
  - [50, 64.5, 107000.0, 806.0, 13.4, 1.0e-06]
  - [40, 52.3, 107000.0, 806.0, 13.4, 1.0e-06]
  - [30, 35.6, 169000.0, 1030.0, 9.9, 7.35e-05]
  - [20, 15.8, 128000.0, 737.0, 2.57, 0.0003]
  outputs: [gamma, settling]
  designs: [GS2-beam-tuned]
  scenario_tables: ['5.3']
tables: ['5.3']
figures: ['5.2']
