"""The "backoff" gamma search of :func:`~gantry.synthesis.lpv.search.hinf_lpv` (docs/gs_design.md, section 3):
one min-gamma solve, then certified fixed-gamma solves on a fixed ladder of back-offs from it."""

from __future__ import annotations

from typing import Any

from gantry.errors import VerificationError
from gantry.synthesis.lpv.options import LPVSynthesisOptions

__all__ = ["backoff_ladder", "backoff_search"]


#: The largest back-off of the ladder: gamma up to (1 + 4) gamma_min.
_MAX_BACKOFF = 4.0


def backoff_ladder(options: LPVSynthesisOptions) -> tuple[float, ...]:
    """The back-offs tried in turn by the "backoff" search: ``backoff`` times 1, 2.5, 2.5^2, ... (at most
    ``backoff_steps`` values, none above 4)."""
    out = []
    d = max(options.backoff, 1e-3)
    for _ in range(options.backoff_steps):
        out.append(min(d, _MAX_BACKOFF))
        if d >= _MAX_BACKOFF:
            break
        d *= 2.5
    return tuple(out)


def backoff_search(run: Any, main: str, options: LPVSynthesisOptions) -> tuple[Any, float, float | None]:
    """Min-gamma, then one certified solve at a back-off from it (docs/gs_design.md, section 3).

    1. minimize gamma on the design grid (with the pole region, if any): gamma_min;
    2. solve at gamma_b = (1 + delta) gamma_min (the fixed-gamma margins and objective) and certify:
       dense-grid check with refinement, reconstruction check, acceptance test;
    3. a refinement that makes gamma_b infeasible re-solves step 1 on the refined grid; a rejection, a
       failed dense check or a solver error moves to the next back-off of :func:`backoff_ladder`;
    4. when a rung above the first is certified, ``backoff_bisect`` geometric bisection steps between it and
       the rung below.

    The certified gamma is (1 + delta) times the optimum of a convex problem, a continuous function of
    the plant data; no accept/reject decision near the optimum steers it.
    ``run`` is the search state of :func:`~gantry.synthesis.lpv.search.hinf_lpv` (its ``certify``, ``bisect``,
    ``min_gamma`` and ``rebalanced_min_gamma``). Returns (certificate, gamma_min on the final grid, first
    gamma_min).
    """
    g_min = run.rebalanced_min_gamma(main, options)
    if g_min is None:
        raise VerificationError("The min-gamma solve of the back-off search failed: "
                                + "; ".join(f"{s.stage}: {s.status} {s.detail[:120]}" for s in run.solves[-3:]))
    first = g_min
    grid_of_min = run.design.size
    ladder = backoff_ladder(options)
    k = 0
    while k < len(ladder):
        g = (1.0 + ladder[k]) * g_min
        if g > options.gamma_max:
            break
        cert = run.certify(main, g, "back-off", options)
        if cert is not None:
            if k == 0:
                return cert, g_min, first
            # a rung above the first: bisect (geometric) between the rung below, not achieved, and this one
            cert, _ = run.bisect(main, cert, (1.0 + ladder[k - 1]) * g_min, options, "back-off bisect",
                                 options.backoff_bisect, rtol=0.0)
            return cert, g_min, first
        if run.last_outcome == "infeasible" and run.design.size > grid_of_min:
            # the refined grid costs gamma: its own optimum, then the same back-off again
            grid_of_min = run.design.size
            g_new = run.min_gamma(main, options, stage="min-gamma (refined grid)")
            if g_new is not None:
                g_min = g_new
                continue
        k += 1
    raise VerificationError(
        f"No back-off up to {ladder[min(k, len(ladder) - 1)]:.3g} from gamma_min = {g_min:.5g} gave a certified "
        f"solution ({run.design.size} design points); last steps: "
        + "; ".join(f"{st.gamma:.5g}: {st.outcome}" for st in run.steps[-3:]))
