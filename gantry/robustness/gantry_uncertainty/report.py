"""All margins of each controller in one record (the ``gantry robustness`` entry point).

:func:`gantry_robustness` runs the real-parameter margins over a grid of
frozen head positions, the dynamic covers and the quantity-of-uncertainty
loop; :class:`ControllerRobustness` holds them with their summary lines and
table rows (the CLI prints them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import control
import numpy as np

from gantry.blocks.loop import LoopParameters
from gantry.params import PROTOTYPE, GantryParameters
from gantry.robustness.gantry_uncertainty.dynamic_margins import (DynamicMargin, bending_modes_margin,
                                                                  head_position_margin)
from gantry.robustness.gantry_uncertainty.loop import DEFAULT_OMEGA, as_controller
from gantry.robustness.gantry_uncertainty.parameter_margins import (ParameterMargin, QuantityResult,
                                                                    parameter_margin, percent_text,
                                                                    quantity_of_uncertainty)

__all__ = ["ControllerRobustness", "gantry_robustness"]


@dataclass(frozen=True)
class ControllerRobustness:
    """All margins of one controller.

    Attributes
    ----------
    controller : str
        Name ("LTI", "GS2", ...).
    x_H_grid : list of float
        Frozen head positions analysed.
    parameters : dict
        {parameter name: [ParameterMargin per x_H]}.
    worst : dict
        {parameter name: ParameterMargin with the smallest exact margin over the grid}.
    head_position : DynamicMargin or None
    modes : DynamicMargin or None
    quantity : QuantityResult or None
        Largest tolerated belt-stiffness variation (at x_H = 0.5).
    """

    controller: str
    x_H_grid: list
    parameters: dict
    worst: dict
    head_position: DynamicMargin | None
    modes: DynamicMargin | None
    quantity: QuantityResult | None

    def summary_lines(self) -> list[str]:
        """Human-readable lines (the CLI prints them)."""
        out = [f"[{self.controller}] frozen x_H grid {self.x_H_grid} m"]
        for name, lst in self.parameters.items():
            mu_min = min(m.mu_margin for m in lst)
            ex_lo = min(m.exact_minus for m in lst)
            ex_hi = min(m.exact_plus for m in lst)
            ex = min(ex_lo, ex_hi)
            cons = f"x{ex / mu_min:.3g}" if np.isfinite(ex) and mu_min > 0 else "n/a (no exact loss found)"
            if name == "M_H":
                out.append(f"  worst over the grid: {self.worst[name].summary}")
            else:
                lo_txt = "down to 0" if ex_lo >= 0.999 else f"-{percent_text(ex_lo)}"
                hi_txt = f"+{percent_text(ex_hi)}" if np.isfinite(ex_hi) else "no loss found above"
                out.append(f"  {name}: robustly stable within +-{percent_text(mu_min)} (mu, all x_H) / "
                           f"{lo_txt} .. {hi_txt} (exact, all x_H); mu conservatism {cons}")
        if self.head_position is not None:
            out.append("  " + self.head_position.summary)
        if self.modes is not None:
            out.append("  " + self.modes.summary)
        if self.quantity is not None:
            q = self.quantity
            out.append(f"  quantity of uncertainty (F_v +-{100 * q.fv_variation:.0f} %): largest k variation "
                       f"+-{100 * q.mu_variation:.1f} % (mu) / +-{percent_text(q.exact_variation)} (exact)")
        return out

    def table_rows(self) -> list[dict]:
        """One row per uncertainty: {"controller", "uncertainty", "mu", "exact", "conservatism"} (for CLI tables)."""
        rows = []
        for name, lst in self.parameters.items():
            mu_min = min(m.mu_margin for m in lst)
            ex_lo = min(m.exact_minus for m in lst)
            ex_hi = min(m.exact_plus for m in lst)
            ex = min(ex_lo, ex_hi)
            rows.append({"controller": self.controller, "uncertainty": f"{name} (relative, worst x_H)",
                         "mu": f"+-{percent_text(mu_min)}",
                         "exact": f"-{percent_text(min(ex_lo, 1.0))} .. +{percent_text(ex_hi)}",
                         "conservatism": (ex / mu_min) if np.isfinite(ex) and mu_min > 0 else None})
        for dm in (self.head_position, self.modes):
            if dm is not None:
                rows.append({"controller": self.controller, "uncertainty": f"{dm.name} (additive cover)",
                             "mu": f"peak {dm.mu_peak:.3g}",
                             "exact": "family stable" if dm.family_stable else "family UNSTABLE",
                             "conservatism": None})
        if self.quantity is not None:
            q = self.quantity
            rows.append({"controller": self.controller,
                         "uncertainty": f"largest k variation with F_v +-{100 * q.fv_variation:.0f} %",
                         "mu": f"+-{100 * q.mu_variation:.1f} %", "exact": f"+-{percent_text(q.exact_variation)}",
                         "conservatism": (q.exact_variation / q.mu_variation) if q.mu_variation > 0 and
                         np.isfinite(q.exact_variation) else None})
        return rows

    def to_record(self) -> dict:
        """JSON-able record."""
        from dataclasses import asdict

        def clean(v):
            if isinstance(v, float) and not np.isfinite(v):
                return None if np.isnan(v) else ("inf" if v > 0 else "-inf")
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            return v

        return clean({
            "controller": self.controller, "x_H_grid": list(self.x_H_grid),
            "parameters": {k: [asdict(p) for p in v] for k, v in self.parameters.items()},
            "worst": {k: asdict(v) for k, v in self.worst.items()},
            "head_position": asdict(self.head_position) if self.head_position else None,
            "modes": asdict(self.modes) if self.modes else None,
            "quantity": asdict(self.quantity) if self.quantity else None,
            "summary": self.summary_lines(),
        })


def gantry_robustness(controllers: Mapping[str, control.StateSpace | Callable[[float], control.StateSpace]], *,
                      x_H_grid: Sequence[float] = (0.2, 0.35, 0.5, 0.6), parameters: Sequence[str] = ("k", "F_v", "M_H"),
                      params: GantryParameters = PROTOTYPE, N: int = 5, omega: np.ndarray = DEFAULT_OMEGA,
                      dynamic: bool = True, quantity: bool = True, fv_variation: float = 0.5
                      ) -> list[ControllerRobustness]:
    """Robustness report for each controller (the CLI ``gantry robustness`` calls this).

    Parameters
    ----------
    controllers : mapping name -> controller or callable x_H -> controller
        An LTI controller, or a gain-scheduled one frozen at x_H (e.g.
        ``GSDesign.continuous_controller``, which returns (A, B, C, D)). A
        controller is a StateSpace or (A, B, C, D) with inputs [r, e_J] or
        [r, e_J, e_T] (see :func:`as_controller`) and output u_K.
    x_H_grid : sequence of float
        Frozen head positions [m].
    parameters : sequence of {"k", "F_v", "M_H"}
        Real parameters to analyse.
    N : int
        Flexible modes of the evaluation beam.
    dynamic : bool
        Also analyse the head-position cover and the unmodelled modes.
    quantity : bool
        Run the quantity-of-uncertainty bisection on k (at x_H = 0.5).
    fv_variation : float
        Friction uncertainty used in the quantity loop.

    Returns
    -------
    list of ControllerRobustness
    """
    out = []
    for cname, ctrl in controllers.items():
        if callable(ctrl) and not isinstance(ctrl, control.StateSpace):
            def K_at(x: float, f=ctrl) -> control.StateSpace:
                return as_controller(f(x))
        else:
            fixed = as_controller(ctrl)

            def K_at(x: float, c=fixed) -> control.StateSpace:
                return c
        per: dict[str, list[ParameterMargin]] = {p: [] for p in parameters}
        for x in x_H_grid:
            lp = LoopParameters(x_H=float(x), N=N)
            for p in parameters:
                per[p].append(parameter_margin(K_at(float(x)), p, lp=lp, params=params, omega=omega))
        worst = {p: min(v, key=lambda m: m.exact_margin) for p, v in per.items()}
        hp = md = None
        if dynamic:
            hp = head_position_margin(K_at, lp=LoopParameters(N=N), params=params, omega=omega)
            md = bending_modes_margin(K_at, N_true=max(N, 2), lp=LoopParameters(N=N), params=params, omega=omega)
        q = quantity_of_uncertainty(K_at(0.5), lp=LoopParameters(N=N), params=params,
                                    fv_variation=fv_variation) if quantity else None
        out.append(ControllerRobustness(controller=cname, x_H_grid=[float(x) for x in x_H_grid], parameters=per,
                                        worst=worst, head_position=hp, modes=md, quantity=q))
    return out
