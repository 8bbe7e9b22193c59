# Table 5.1: rigid-body ideal positioning times for reduced beam mass (Section 5.1).
name: table_5_1
description: Table 5.1, computed by optimizing (a_max, v_max) under |F| <= 890 N.
tables: ["5.1"]
