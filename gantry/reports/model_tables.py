"""Report rows for the model: Table 2.2 and the beam eigenvalues vs head position.

Every value is computed by :mod:`gantry.model`; the thesis's printed value is
placed beside it under the same key plus ``_thesis``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gantry.params import PROTOTYPE, GantryParameters
from gantry.reference import thesis_tables


def table_2_2_rows(params: GantryParameters = PROTOTYPE, N: int = 5) -> list[dict[str, Any]]:
    """Table 2.2: omega_i, alpha_i, c_{1..4,i}, zeta_i for i = 0..N (2.7)-(2.9)."""
    from gantry.model.modes import beam_modes

    modes = beam_modes(params.beam, N=N)
    ref = thesis_tables()["table_2_2"]
    rows = []
    for i in range(N + 1):
        row: dict[str, Any] = {"mode": i,
                               "omega": float(modes.omega[i]), "alpha": float(modes.alpha[i])}
        for j in range(4):
            row[f"c{j + 1}"] = float(modes.c[i, j])
        row["zeta"] = float(modes.zeta[i])
        if i < len(ref["omega"]):
            for key in ("omega", "alpha", "c1", "c2", "c3", "c4", "zeta"):
                row[f"{key}_thesis"] = ref[key][i]
        rows.append(row)
    return rows


def eigenvalue_rows(params: GantryParameters = PROTOTYPE, N: int = 5,
                    x_H_values: tuple[float, ...] = (0.2, 0.4, 0.6)) -> list[dict[str, Any]]:
    """Eigenvalues of the 2(N+1)-order beam model (2.22) at several head positions.

    One row per head position: the undamped bending frequencies (rad/s), their
    damping ratios, and the complex eigenvalues. The thesis prints no such
    table; Table 2.2's omega_1 = 579.41 rad/s (head mass zero) is the reference
    for the unloaded beam.
    """
    from gantry.model.beam import lpv_beam

    beam = lpv_beam(params, N=N)
    rows = []
    for x_H in x_H_values:
        ev = np.asarray(beam.eigenvalues(x_H))
        flex = ev[np.abs(ev) > 1e-6]
        flex = flex[flex.imag > 0]
        flex = flex[np.argsort(np.abs(flex))]
        wn = np.abs(flex)
        zeta = -flex.real / wn
        row: dict[str, Any] = {"x_H": x_H}
        for k, (w, z) in enumerate(zip(wn, zeta), start=1):
            row[f"omega_{k}"] = float(w)
            row[f"zeta_{k}"] = float(z)
        row["eigenvalues"] = "; ".join(f"{e.real:.4g}{e.imag:+.6g}j" for e in np.sort_complex(ev))
        rows.append(row)
    return rows
