"""Numbers printed in Namerikawa (1996), with the equation/table they come from.

References only: shown in the "printed" column beside computed values and
used by tests; never returned as results. Page numbers are those of the
thesis's table of contents for the section (the scanned text has no page
marks inside sections).
"""

from __future__ import annotations

from typing import Any

PRINTED: dict[str, dict[str, Any]] = {
    # ---------------------------------------------------------------- Section 3.1 EMS
    "ems.G_nom.gain": {"value": -36.27, "source": "(3.13), Sec. 3.1.3, p. 35-41"},
    "ems.G_nom.poles": {"value": [-66.94, 66.94, -45.69], "source": "(3.13)"},
    "ems.A_nom": {"value": [[0.0, 1.0, 0.0], [4481.0, 0.0, -18.43], [0.0, 0.0, -45.69]], "source": "(3.12)"},
    "ems.B_nom": {"value": [0.0, 0.0, 1.969], "source": "(3.12)"},
    "ems.gamma1": {"value": 1.3, "source": "(3.27), Sec. 3.1.4, p. 42-47"},
    "ems.K1.gain": {"value": -5.22e8, "source": "(3.28)"},
    "ems.K1.zeros": {"value": [-12.46, -30.0, -35.0, -38.0, -45.69, -66.94], "source": "(3.28)"},
    "ems.K1.poles": {"value": [-0.10, complex(-31.6, 5.12), complex(-31.6, -5.12), -39.77,
                               complex(-315.2, 329.6), complex(-315.2, -329.6), -734.7], "source": "(3.28)"},
    "ems.K2.gain": {"value": -8.01e9, "source": "(3.30)"},
    "ems.K2.zeros": {"value": [-10.54, -15.75, -30.0, -35.0, -38.0, -45.69, -66.94, -169.6], "source": "(3.30)"},
    "ems.K2.poles": {"value": [-0.10, complex(-19.59, 5.32), complex(-19.59, -5.32), complex(-38.48, 2.70),
                               complex(-38.48, -2.70), -176.6, complex(-420.1, 272.8), complex(-420.1, -272.8),
                               -8180.0], "source": "(3.30)"},
    "ems.K1.mu_peak": {"value": ">= 1", "source": "text after (3.28), Fig. 3.5"},
    "ems.K2.mu_peak": {"value": "< 1", "source": "text after (3.30), Fig. 3.6"},
    # ---------------------------------------------------------------- Section 3.2 magnetic bearing
    "mb.eps_v_max": {"value": 0.19944, "source": "(3.59), Sec. 3.2.4, p. 59-63"},
    "mb.gamma_v": {"value": 5.25, "source": "(3.59) (design choice >= 1/eps_max)"},
    "mb.eps_h_max": {"value": 0.27432, "source": "(3.62)"},
    "mb.gamma_h": {"value": 3.75, "source": "(3.62) (design choice >= 1/eps_max)"},
    "mb.omega0_limit": {"value": 324.63, "source": "text after (3.62), Fig. 3.14 (p = 3100 rpm)"},
    # ---------------------------------------------------------------- Chapter 4 pantograph
    "pg.G.gain": {"value": 63.27, "source": "(4.16), Sec. 4.3.2, p. 79-81"},
    "pg.G.zeros": {"value": [complex(-0.3846, 95.27), complex(-0.3846, -95.27),
                             complex(-4.348, 22.67), complex(-4.348, -22.67)], "source": "(4.16)"},
    "pg.G.poles": {"value": [-42.50, complex(-8.289, 25.21), complex(-8.289, -25.21),
                             complex(-27.30, 67.00), complex(-27.30, -67.00)], "source": "(4.16)"},
    "pg.Kmu.mu_peak": {"value": 0.851, "source": "text before (4.33), Sec. 4.4.3, p. 88"},
    "pg.Kmu.scaled_norm": {"value": 0.885, "source": "text before (4.33)"},
    "pg.box_stable": {"value": "sup mu = 0.851 < 1: robust performance, hence stability over Table 4.2",
                      "source": "text before (4.33), Sec. 4.4.3, p. 88"},
}


def printed(key: str) -> Any:
    """The printed value under ``key`` (KeyError if unknown)."""
    return PRINTED[key]["value"]


def source(key: str) -> str:
    """Where the printed value under ``key`` comes from."""
    return PRINTED[key]["source"]
