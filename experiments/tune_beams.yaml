# Section 5.3 / Figure 5.2 with the thesis's method: a GS2 controller tuned per redesigned beam
# ("has been tuned for desired behavior"). `gantry tune experiments/tune_beams.yaml` runs one Optuna study
# per beam of the sweep below (Table 5.2's mass and I_z pairs), each with the same budget and seed, all
# through one executor (--jobs, or --executor dask with a scheduler: the seven beams' trials in parallel).
# Each study starts from the weights tuned on the prototype beam (GS2-tuned, experiments/tuned_fast.yaml; re-tuned
# with the back-off engine of issue 24),
# once with a negligible control weight W_z2 = 1e-6 (the thesis's GS2 has no z2) and once with W_z2 = 3e-4:
# the 30 % and 20 % beams' second bending mode (1.8-3.3 krad/s) is destabilized or left undamped by the
# designs without a control weight (docs/tuning.md, "Per-beam tuning"), so W_z2 is tuned as well. The
# third start point is the best weights of the earlier 3-parameter study of the 100 % and 75 % beams.
# The objective is the run of Figure 5.2: the 0.5 m move along the beam's own time-optimal profile
# (Table 5.1, |F_y| <= 890 N) with the head moving 0.2 -> 0.6 m (v_max 3 m/s, a_max 30 m/s^2, t_r 0.01 s);
# its value is the worst of the joint, tip and head (y) +-10 um settling times. The synthesis settings
# are the tuning studies' (docs/tuning.md). Outputs: results/tune_beams/tune/per_beam_mass.{json,csv,png}
# and each beam's study in results/tune_beams.beam_mass.<i>/tune/.
name: tune_beams
description: GS2 tuned per beam of the design study (Section 5.3, Figure 5.2), gantry tune.
designs:
  - id: GS2
    type: GS2
    weights: {omega: 737.0, W_d1: 128000.0, W_d2: 0.5, W_z3: 2.57}
    design_grid: [0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65]
scenarios:
  - controllers: [GS2]
    profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 890}]
    heads: [moving]
    head_profile: {distance: 0.4, v_max: 3.0, a_max: 30, t_r: 0.01}
    horizon: 1.5
    table: "5.3"
sweeps:
  - name: beam_mass
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct]
    values: [[100, 100.0], [75, 100.0], [60, 92.8], [50, 64.5], [40, 52.3], [30, 35.6], [20, 15.8]]
    outputs: [gamma, settling]
    designs: [GS2]
    scenario_tables: ["5.3"]
tune:
  design: GS2
  id: GS2-beam-tuned
  per: beam_mass
  parameters:
    - {path: weights.W_d1, low: 2.0e3, high: 2.0e5, log: true}
    - {path: weights.omega, low: 200.0, high: 1200.0, log: true}
    - {path: weights.W_z3, low: 1.0, high: 15.0, log: true}
    - {path: weights.W_z2, low: 1.0e-6, high: 1.0e-3, log: true}
  start:
    - {weights.W_d1: 128000.0, weights.omega: 737.0, weights.W_z3: 2.57, weights.W_z2: 1.0e-6}
    - {weights.W_d1: 128000.0, weights.omega: 737.0, weights.W_z3: 2.57, weights.W_z2: 3.0e-4}
    - {weights.W_d1: 1.07e5, weights.omega: 806.0, weights.W_z3: 13.4, weights.W_z2: 1.0e-6}
  scenarios:
    profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 890}]
    heads: [moving]
    head_profile: {distance: 0.4, v_max: 3.0, a_max: 30, t_r: 0.01}
    horizon: 1.5
  objective:
    measures: [joint, tip, head_y]
  trials: 9
  startup_trials: 4
  seed: 1
