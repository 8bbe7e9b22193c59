"""Benchmark plants of Namerikawa (1996), rebuilt from the printed data.

* Electromagnetic suspension (EMS), Section 3.1: Model[A1] (3.4), nominal
  model (3.12)/(3.13), weights (3.16)-(3.20), the generalized plant of
  Figure 3.4 (reconstructed, see :func:`ems_generalized_plant`), the central
  H-infinity controller at gamma = 1.3 (3.27) against the printed K1 (3.28),
  and mu (block structure (3.22)) with the printed K1 (3.28) and K2 (3.30).
* Magnetic bearing, Section 3.2: the 12-state model (3.31)-(3.33) with
  Table 3.3, the shaping weights (3.57)-(3.61) and the McFarlane-Glover
  stability margin eps_max.
* Active pantograph, Chapter 4: the model (4.14)-(4.15) with Table 4.1
  (transfer function (4.16)), and stability of the closed loops with the
  printed K_mu (4.33) and K_game (4.34) over the Table 4.2 parameter box.

The printed numbers live in :mod:`gantry.bench.namerikawa_printed`; they are
shown beside the computed values by :func:`run_namerikawa_bench`, never used
as results. Choices and findings are documented in ``docs/namerikawa.md``.

One module per plant: :mod:`~gantry.bench.ems`, :mod:`~gantry.bench.magnetic_bearing`,
:mod:`~gantry.bench.pantograph` (zpk helpers in :mod:`~gantry.bench.zpk`); this
module builds the benchmark table.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gantry.bench.ems import (ems_central_k1, ems_gamma_reproducing_print, ems_k2_diagnostic, ems_model, ems_mu_peak,
                              ems_printed_controller)
from gantry.bench.magnetic_bearing import ncf_stability_margin, omega0_limit, shaped_plant
from gantry.bench.namerikawa_printed import printed, source
from gantry.bench.pantograph import pantograph_box_stability, pantograph_model, pantograph_printed_controller
from gantry.bench.zpk import match_roots, zpk_of

__all__ = ["run_namerikawa_bench"]


def _row(quantity: str, computed: Any, key: str | None, *, note: str = "", printed_value: Any = None) -> dict:
    pv = printed(key) if key is not None else printed_value
    row: dict[str, Any] = {"quantity": quantity, "computed": computed, "printed": pv,
                           "source": source(key) if key is not None else ""}
    if isinstance(computed, (int, float)) and isinstance(pv, (int, float)) and pv != 0:
        row["rel_error"] = abs(float(computed) - float(pv)) / abs(float(pv))
    if note:
        row["note"] = note
    return row


def _roots(x: np.ndarray) -> list:
    return [complex(v) if abs(complex(v).imag) > 0 else float(complex(v).real) for v in x]


def _root_rows(prefix: str, zc: np.ndarray, key: str) -> list[dict]:
    ref = printed(key)
    matched, rel = match_roots(zc, ref)
    return [{"quantity": prefix, "computed": _roots(matched), "printed": _roots(np.asarray(ref, dtype=complex)),
             "source": source(key), "rel_error": float(np.max(rel))}]


def run_namerikawa_bench(*, include_box: bool = True, n_grid: int = 3) -> list[dict]:
    """All benchmark rows {"quantity", "computed", "printed", "source", ["rel_error"], ["note"]}.

    Parameters
    ----------
    include_box : bool
        Run the pantograph parameter-box stability check (n_grid^5 loops).
    n_grid : int
        Grid levels per parameter for the box check.
    """
    rows: list[dict] = []
    # ---- EMS model
    Gp = ems_model("printed")
    zg = zpk_of(Gp)
    rows.append(_row("EMS G_nom (3.13) gain, from (3.12)", zg.gain, "ems.G_nom.gain"))
    rows += _root_rows("EMS G_nom (3.13) poles, from (3.12)", zg.poles, "ems.G_nom.poles")
    zt = zpk_of(ems_model("table"))
    rows.append(_row("EMS G_nom gain, Model[A1] (3.4) from Table 3.1", zt.gain, "ems.G_nom.gain",
                     note="third-digit difference from (3.12): see docs/namerikawa.md"))
    rows += _root_rows("EMS G_nom poles, Model[A1] from Table 3.1", zt.poles, "ems.G_nom.poles")
    # ---- EMS central controller
    for model in ("printed", "table"):
        res = ems_central_k1(model=model)
        zk = zpk_of(res.K)
        tag = "(3.12)" if model == "printed" else "Table 3.1"
        rows.append(_row(f"EMS central K1 at gamma=1.3, model {tag}: gain", zk.gain, "ems.K1.gain"))
        rows += _root_rows(f"EMS central K1 at gamma=1.3, model {tag}: zeros", zk.zeros, "ems.K1.zeros")
        rows += _root_rows(f"EMS central K1 at gamma=1.3, model {tag}: poles", zk.poles, "ems.K1.poles")
        rows.append(_row(f"EMS central K1, model {tag}: closed-loop H-inf norm", res.closed_loop_norm, None,
                         printed_value="< 1.3 (3.27)"))
    g_fit = ems_gamma_reproducing_print()
    rows.append(_row("EMS gamma at which the central K1's fastest pole equals the printed 734.7 (diagnostic)",
                     g_fit, "ems.gamma1", note="print consistent with a gamma slightly below 1.3"))
    # ---- EMS mu with printed controllers
    for name, key in (("K1", "ems.K1.mu_peak"), ("K2", "ems.K2.mu_peak")):
        sw = ems_mu_peak(ems_printed_controller(name))
        rows.append(_row(f"EMS mu peak (3.25) upper bound, printed {name}", sw.peak_upper, key))
        rows.append(_row(f"EMS mu peak (3.25) lower bound, printed {name}", sw.peak_lower, key))
        rows.append(_row(f"EMS mu peak frequency, printed {name} [rad/s]", sw.omega_peak, None, printed_value=None))
    res2, g2 = ems_k2_diagnostic()
    zk2 = zpk_of(res2.K)
    rows.append(_row("EMS K2 rebuilt at gamma=1.0, D(s) = g(s+176.6)/(s+15.75), g fitted (diagnostic): gain",
                     zk2.gain, "ems.K2.gain", note=f"g = {g2:.4g}; D zero/pole read off the printed K2"))
    rows += _root_rows("EMS K2 rebuilt (diagnostic): zeros", zk2.zeros, "ems.K2.zeros")
    rows += _root_rows("EMS K2 rebuilt (diagnostic): poles", zk2.poles, "ems.K2.poles")
    # ---- magnetic bearing
    for d, ke, kg in (("v", "mb.eps_v_max", "mb.gamma_v"), ("h", "mb.eps_h_max", "mb.gamma_h")):
        eps = ncf_stability_margin(shaped_plant(d))
        rows.append(_row(f"Magnetic bearing eps_max ({'vertical' if d == 'v' else 'horizontal'}), 12-state G_s", eps, ke))
        rows.append(_row(f"Magnetic bearing gamma_min = 1/eps_max ({d})", 1.0 / eps, kg,
                         note="printed gamma is the chosen design value >= gamma_min"))
    w0 = min(omega0_limit("v", printed("mb.gamma_v")), omega0_limit("h", printed("mb.gamma_h")))
    rows.append(_row("Magnetic bearing omega0 limit of (3.47) [rad/s], 12-state G_s", w0, "mb.omega0_limit",
                     note="thesis used 8-state reduced shaped plants; not reproducible exactly"))
    # ---- pantograph
    zp = zpk_of(pantograph_model())
    rows.append(_row("Pantograph G(s) (4.16) gain", zp.gain, "pg.G.gain"))
    rows += _root_rows("Pantograph G(s) (4.16) zeros", zp.zeros, "pg.G.zeros")
    rows += _root_rows("Pantograph G(s) (4.16) poles", zp.poles, "pg.G.poles")
    if include_box:
        for name in ("K_mu", "K_game"):
            bs = pantograph_box_stability(pantograph_printed_controller(name), n_grid=n_grid)
            quantity = f"Pantograph {name}: stable points of the Table 4.2 box (n_grid={n_grid})"
            if name == "K_mu":
                rows.append(_row(quantity, f"{bs.n_stable}/{bs.n_points}", "pg.box_stable"))
            else:
                rows.append(_row(quantity, f"{bs.n_stable}/{bs.n_points}", None,
                                 note="the text makes no robustness claim for K_game"))
            rows.append(_row(f"Pantograph {name}: worst closed-loop spectral abscissa over the box [1/s]",
                             bs.worst_abscissa, None, printed_value=None))
    return rows
