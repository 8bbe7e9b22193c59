# Tables 5.2 and A.1: hollow square beam redesigns and their stresses (Section 5.2, Appendix A).
name: table_5_2
description: Tables 5.2 and A.1, computed from the thesis's (M_B, I_z) pairs.
tables: ["5.2", "A.1"]
