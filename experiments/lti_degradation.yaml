# Issue 27, item 5: which unmodelled prototype effect reproduces the thesis's LTI degradation? On the
# prototype the LTI design's tip settled 21 % after its joint on the 0.5 m bang-bang move with the head
# moving (Table 4.2: 438 vs 363 ms); the simulated loop has tip / joint <= 1.05 (docs/uncertainty.md).
# Each sweep turns on one optional model term (simulation.model_terms, gantry/simulation/scenario.py,
# ModelTerms) across its physical range, on the literal LTI design (Section 4.1.2): Tables 4.1/4.2 (0.5 m,
# four head cases) are the cells it is judged on, Tables 4.3/4.4 (10-250 mm, moving head) are held out.
# `python benchmarks/lti_degradation.py` reads the sweeps and prints the fit per term and value.
name: lti_degradation
description: The LTI design with each unmodelled prototype effect switched on (issue 27, item 5).
include: [lti.yaml]
scenarios:
  - controllers: [LTI]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
  - controllers: [LTI]
    profiles: [{distance_mm: 500, type: bang-bang}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.2"
  - controllers: [LTI]
    profiles: [{distance_mm: 10, type: smooth}, {distance_mm: 25, type: smooth}, {distance_mm: 50, type: smooth},
               {distance_mm: 100, type: smooth}, {distance_mm: 250, type: smooth}]
    heads: [moving]
    horizon: 1.5
    table: "4.3"
  - controllers: [LTI]
    profiles: [{distance_mm: 10, type: bang-bang}, {distance_mm: 25, type: bang-bang},
               {distance_mm: 50, type: bang-bang}, {distance_mm: 100, type: bang-bang},
               {distance_mm: 250, type: bang-bang}]
    heads: [moving]
    horizon: 1.5
    table: "4.4"
sweeps:
  - name: current_loop
    parameter: simulation.model_terms.current_loop_tau_ms
    values: [0.25, 0.5, 1.0, 2.0]
    outputs: [settling]
    designs: [LTI]
  - name: belt_stiffness
    parameter: simulation.model_terms.belt_stiffness_change
    values: [-0.5, -0.25, 0.25, 0.5]
    outputs: [settling]
    designs: [LTI]
  - name: clearance
    parameter: simulation.model_terms.joint_clearance_um
    values: [10.0, 25.0, 50.0, 100.0]
    outputs: [settling]
    designs: [LTI]
simulation:
  mcap: false
tables: ["4.1", "4.2", "4.3", "4.4", "sweeps"]
