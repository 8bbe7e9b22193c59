# Table 4.4: bang-bang beam motions of 10..500 mm, the head moving the same distance from x_H = 0.2 m; LTI and GS2.
name: table_4_4
description: Table 4.4 (bang-bang motions of varying distance, moving head), simulated.
include: [lti.yaml, gs2.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67, GS2]
    profiles:
      - {distance_mm: 10, type: bang-bang}
      - {distance_mm: 25, type: bang-bang}
      - {distance_mm: 50, type: bang-bang}
      - {distance_mm: 100, type: bang-bang}
      - {distance_mm: 250, type: bang-bang}
      - {distance_mm: 500, type: bang-bang}
    heads: [moving]
    horizon: 1.5
    table: "4.4"
tables: ["gamma", "4.4"]
figures: ["4.20"]
