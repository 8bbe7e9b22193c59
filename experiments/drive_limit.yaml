# The drive limit (issue 17 item 5, docs/motion.md "Drive limit"): Table 3.1's profiles fit |F_y| <= 890 N
# only for a moving mass of at most 20.0 kg (column M_max_890_kg of Table 3.1), while the model moves
# Table 2.1's 23.7 kg; the 0.5 m smooth and the 250 mm bang-bang moves then run into the ~900 N drive limit.
# The sweep raises the limit so that it no longer binds and shows what that does to the settling times.
name: drive_limit
description: The drive force limit against Table 3.1's profiles, and its effect on settling (LTI).
include: [lti.yaml]
scenarios:
  - controllers: [LTI]
    profiles: [{distance_mm: 500, type: smooth}, {distance_mm: 500, type: bang-bang},
               {distance_mm: 250, type: bang-bang}]
    heads: [moving]
    horizon: 1.5
sweeps:
  - name: F_max
    parameter: model.transmission.F_max
    values: [900.0, 1100.0, 1500.0]
    outputs: [settling]
    designs: [LTI]
tables: ["3.1", "sweeps"]
