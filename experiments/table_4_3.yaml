# Table 4.3: smooth beam motions of 10..500 mm, the head moving the same distance from x_H = 0.2 m; LTI and GS2.
name: table_4_3
description: Table 4.3 (smooth motions of varying distance, moving head), simulated.
include: [lti.yaml, gs2.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67, GS2]
    profiles:
      - {distance_mm: 10, type: smooth}
      - {distance_mm: 25, type: smooth}
      - {distance_mm: 50, type: smooth}
      - {distance_mm: 100, type: smooth}
      - {distance_mm: 250, type: smooth}
      - {distance_mm: 500, type: smooth}
    heads: [moving]
    horizon: 1.5
    table: "4.3"
tables: ["gamma", "4.3"]
figures: ["4.20"]
