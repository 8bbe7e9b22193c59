# Table 4.1: +-10 um settling times, smooth 0.5 m beam motion, fixed heads and moving head, four controllers.
name: table_4_1
description: Table 4.1 (smooth 0.5 m beam motion), simulated.
include: [lti.yaml, gs1.yaml, gs2.yaml, gs3.yaml]
scenarios:
  - controllers: [LTI, LTI-1.67, GS1, GS2, GS3]
    profiles: [{distance_mm: 500, type: smooth}]
    heads: ["0.2", "0.4", "0.6", moving]
    horizon: 1.5
    table: "4.1"
tables: ["gamma", "4.1"]
figures: ["4.19"]
