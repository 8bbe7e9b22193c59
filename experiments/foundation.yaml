# Foundation tables: beam modes (Table 2.2), beam eigenvalues vs head position,
# reference profiles (Table 3.1), rigid-body positioning study (Table 5.1),
# modified beam designs (Tables 5.2, A.1).
name: foundation
description: Static part of the thesis (Chapters 2, 3, 5, Appendix A), computed.
tables: ["2.2", "eig", "3.1", "5.1", "5.2", "A.1"]
