"""The thesis's reference for Figure 5.2 (settling time against beam mass), whose plot is lost.

The text of Section 5.3 gives the best beam ("Settling times improve until M_B = 50 % of M_B,0";
``beam_design_study.best_beam_mass_pct`` of the reference tables) and says that the time gained down
to 50 % "corresponds roughly to the time that can be gained because of choosing a reference trajectory
with lower positioning time": Table 5.1's time-optimal move times T_s. Both are drawn beside our
settling times in the Figure 5.2 style plots (the beam study's and the per-beam tuning's).
"""

from __future__ import annotations

from typing import Any, Sequence

__all__ = ["thesis_beam_reference", "draw_thesis_beam_reference"]


def thesis_beam_reference() -> tuple[dict[float, float], float | None]:
    """({beam_mass_pct: Table 5.1 time-optimal move time T_s [ms]}, the thesis's best beam mass [%])."""
    from gantry.reference import thesis_tables

    ref = thesis_tables()
    moves = {float(r["beam_mass_pct"]): float(r["T_s_ms"]) for r in ref.get("table_5_1") or []}
    best = (ref.get("beam_design_study") or {}).get("best_beam_mass_pct")
    return moves, None if best is None else float(best)


def draw_thesis_beam_reference(ax: Any, masses: Sequence[float], *, x_of=lambda m: m) -> None:
    """Draw Table 5.1's move times at ``masses`` (dotted) and the thesis's best beam (dashed vertical line);
    ``x_of`` maps a beam mass [%] to the axis's x (e.g. a bar index)."""
    moves, best = thesis_beam_reference()
    pts = [(x_of(m), moves[float(m)]) for m in masses if float(m) in moves]
    if pts:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "k:", marker=".",
                label="thesis Table 5.1: time-optimal move time T_s")
    if best is not None and any(float(m) == best for m in masses):
        ax.axvline(x_of(best), color="0.5", ls="--", label=f"thesis: best beam {best:g} % (Figure 5.2, text)")
