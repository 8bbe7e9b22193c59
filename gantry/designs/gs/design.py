"""The GS designs of Section 4.2.3 from weights to verified, interpolated 10 kHz controllers."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from gantry._validate import require_int_at_least, require_positive
from gantry.designs.gs.checks import (FrozenBound, FrozenCheck, FrozenNormCheck, PoleRegionCheck, SampledCheck,
                                      final_controllers, frozen_lower_bound, frozen_norms, frozen_stability,
                                      lower_bound_failure, pole_region_check, sampled_stability)
from gantry.designs.gs.plants import (DEFAULT_POLE_REGION, DESIGN_GRID, RATE_BOUNDS, GSWeights,
                                      design_scaling, gs_lpv_plant, gs_weights)
from gantry.designs.lti import DesignCoordinates
from gantry.errors import VerificationError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.synthesis.lpv import LPVSynthesisOptions, LPVSynthesisResult, Rejection, hinf_lpv

__all__ = ["GSDesign", "default_gs_options", "design_gs", "final_controller"]

#: The 12th-order loop model of the frozen and sampled-data checks: (N, actuator, label).
_FULL_MODEL = (5, "compensated", "12th-order beam (N=5), compensated transmission")


def _models(weights: GSWeights) -> tuple[tuple[int, str, str], ...]:
    """The loop models of the frozen and sampled-data checks: the design model (N = ``weights.design_modes``,
    ideal actuator) and the 12th-order beam."""
    N = weights.design_modes
    return ((N, "ideal", f"design model (N={N}, ideal actuator)"), _FULL_MODEL)


def default_gs_options(*, design_modes: int = 1, **changes: Any) -> LPVSynthesisOptions:
    """Synthesis options of the GS designs (docs/gs_design.md, section 2).

    * the LMIs are solved on the plants in the common design coordinates of
      :func:`design_scaling` (as the LTI design): the engine's own frequency
      and state scaling are off (``frequency_scale=1``, ``state_scaling=False``)
      and the bound R = 1e8 applies in design coordinates;
    * quadratic basis X(theta) = X_0 + p X_1 + p^2 X_2 for X, Y and the hats.
      Deviation: (4.29) is affine; the affine basis costs gamma here (table in
      docs/gs_design.md); ``basis="affine"`` runs the thesis's choice;
    * D_hat = 0 (thesis), A_hat in the basis (the pole-region LMIs contain it);
    * the pole region |s| < 3e3 rad/s (:data:`DEFAULT_POLE_REGION`) on the
      frozen closed loops at the design points, so that the 10 kHz loop is
      stable and the controller's gain bounded without z2 (the thesis's structure);
    * gamma by the back-off search (``gamma_search="backoff"``, docs/gs_design.md, section 3): one
      min-gamma solve, then certified feasibility solves (no objective, no variable bound) at 2 %, 5 %,
      12.5 %, ... above it, each checked on the dense grid and by the frozen and 10 kHz acceptance test;
    * with a design model of ``design_modes`` > 1 flexible modes (the light beams of Section 5.3): a cubic
      basis and 2 rebalancing re-solves of the first min-gamma problem (``rebalance_iter``). With the
      second mode, the quadratic basis gives gamma ~ 90-110 where the frozen optimum is 4.9 (40 % beam of
      Table 5.2), and the design coordinates of :func:`design_scaling` leave X with eigenvalues from 2e-4
      to 1e5, so that Clarabel fails on the fixed-gamma problems; cubic + rebalanced: min-gamma 5.84,
      certified 6.38 without a pole region (docs/gs_design.md, section 9).
    """
    base = dict(basis="quadratic", solver_eps=1e-7, frequency_scale=1.0, state_scaling=False, ahat="basis",
                pole_region=DEFAULT_POLE_REGION, gamma_search="backoff", backoff=0.02, variable_bound=None,
                fixed_objective="none")
    if require_int_at_least("design_modes", design_modes, 1) > 1:
        base.update(basis="cubic", rebalance_iter=2)
    base.update(changes)
    if base.get("pole_region") is None and "ahat" not in changes:
        base["ahat"] = "eliminated"     # without a region, A_hat is eliminated (same LMIs, faster)
    return LPVSynthesisOptions(**base)


def final_controller(synth: LPVSynthesisResult, weights: GSWeights, x_H: float, x_H_dot: float = 0.0,
                     factorization: str = "N=I-XY,M=I", *, params: GantryParameters
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Final continuous controller (A, B, C, D) at (x_H, x_H_dot), inputs [r, e_J(, e_T)], output u_K.

    (4.18)-(4.21) with the design plant of ``params`` (the model the synthesis was run on: the
    construction uses its A(x_H), B, C); for GS1 with the integrator filter G_I (4.8) on the eps input
    (K diag(1, G_I), order n + 1), as the LTI design (Section 4.1.2).
    """
    K = final_controllers(synth, weights, [x_H], x_H_dot, params=params, factorization=factorization)
    return tuple(np.ascontiguousarray(M[0]) for M in K)  # type: ignore[return-value]


@dataclass(frozen=True, eq=False)
class GSDesign:
    """One GS design (Section 4.2.3): synthesis, verification, controllers, checks.

    Attributes
    ----------
    kind : str
    weights : GSWeights
    synthesis : LPVSynthesisResult
        Certified gamma, bracket, solver reports, dense-grid verification (4.15),
        in the design coordinates ``synthesis.coordinates`` (:func:`design_scaling`).
    controller : InterpolatedController or None
        The 2q discretized controllers (4.23) for online interpolation (4.28).
    frozen_checks : tuple of FrozenCheck
        Continuous-time frozen-parameter stability (design model, 12th-order beam).
    thesis_gamma : float or None
    elapsed : float
    factorization : str
    sampled_checks : tuple of SampledCheck
        Stability of the sampled-data loop with the discrete controller.
    frozen_norm : FrozenNormCheck or None
        Independent (Hamiltonian) H-inf norm of the frozen loops against gamma.
    pole_region : PoleRegionCheck or None
        Frozen closed-loop poles against the imposed region.
    lower_bound : FrozenBound or None
        Frozen-parameter optima over the design grid (no LPV gamma can be lower).
    timings : dict
        Seconds per stage (lower bound, synthesis, controllers, checks).
    params : GantryParameters
        The model the design was made for (its plant enters the controller construction (4.17)-(4.21)).
    """

    kind: str
    weights: GSWeights
    synthesis: LPVSynthesisResult
    controller: Any
    frozen_checks: tuple[FrozenCheck, ...]
    thesis_gamma: float | None
    elapsed: float
    factorization: str = "N=I-XY,M=I"
    sampled_checks: tuple[SampledCheck, ...] = ()
    frozen_norm: FrozenNormCheck | None = None
    pole_region: PoleRegionCheck | None = None
    lower_bound: FrozenBound | None = None
    timings: dict[str, float] = field(default_factory=dict)
    params: GantryParameters = PROTOTYPE

    @property
    def gamma(self) -> float:
        """Certified L2-gain bound (verified on the dense grid)."""
        return self.synthesis.gamma

    def continuous_controller(self, x_H: float, x_H_dot: float = 0.0):
        """Final continuous controller (A, B, C, D) at (x_H, x_H_dot) in SI units, inputs [r, e_J(, e_T)]."""
        return final_controller(self.synthesis, self.weights, x_H, x_H_dot, self.factorization, params=self.params)

    def record(self) -> dict[str, Any]:
        """JSON-able record: certified gamma beside the thesis value and the frozen lower bound, solves, checks."""
        rec = self.synthesis.record()
        rec.update({
            "kind": self.kind,
            "gamma_thesis": self.thesis_gamma,
            "frozen_lower_bound": None if self.lower_bound is None else self.lower_bound.to_record(),
            "weights": self.weights.to_record(),
            "frozen_checks": [c.to_record() for c in self.frozen_checks],
            "sampled_checks": [c.to_record() for c in self.sampled_checks],
            "frozen_norm": None if self.frozen_norm is None else self.frozen_norm.to_record(),
            "pole_region": None if self.pole_region is None else self.pole_region.to_record(),
            "design_elapsed_seconds": self.elapsed,
            "stage_seconds": dict(self.timings),
            "factorization": self.factorization,
            "controller_grid_q": None if self.controller is None else int(self.controller.theta_grid.size),
        })
        return rec


def _thesis_gamma(kind: str) -> float | None:
    from gantry.reference import thesis_tables

    try:
        return float(thesis_tables()["designs"][kind]["gamma"])
    except (KeyError, TypeError, ValueError):  # pragma: no cover - reference file incomplete
        return None


def _failure(c: FrozenCheck | SampledCheck) -> str:
    """A failed stability check in words: which check, which loop model, where and by how much."""
    chk = c.check()
    return f"{chk.name}: {chk.detail} is {chk.value:.4g} (must be < {chk.limit:g})"


def design_gs(kind: str = "GS2", params: GantryParameters = PROTOTYPE, *,
              options: LPVSynthesisOptions | None = None, verify: bool = True,
              controllers: bool = True, checks: bool = True, q: int = 41, T: float = 1e-4,
              method: str = "zoh", factorization: str = "N=I-XY,M=I",
              design_grid: Sequence[float] = DESIGN_GRID, rate_bounds: tuple[float, float] = RATE_BOUNDS,
              coordinates: DesignCoordinates | None = DesignCoordinates(), lower_bound: bool = True,
              controller_range: tuple[float, float] = (0.2, 0.6), verify_step: float = 0.001,
              accept_sampled: bool = True, progress: Callable[[str], None] | None = None,
              **weights: Any) -> GSDesign:
    """Run one of the thesis's GS designs (Section 4.2.3) (default options: :func:`default_gs_options`).

    Parameters
    ----------
    kind : {"GS1", "GS2", "GS3"}
    params : GantryParameters
    options : LPVSynthesisOptions, optional
        Default: :func:`default_gs_options`.
    verify : bool
        Dense-grid check on x_H in ``controller_range`` with ``verify_step`` (thesis: 0.2:0.001:0.6); a
        gamma counts only if it passes.
    controllers : bool
        Build the q controllers (4.23), discretized (``method``, T), for interpolation.
    checks : bool
        Frozen-parameter checks: continuous-time stability with the design model
        and with the 12th-order beam + compensated transmission, sampled-data
        stability of both with the discrete controller (needs ``controllers``),
        the independent frozen H-inf norm against gamma, the pole region, and
        gamma against the frozen lower bound. A failed check raises
        :class:`~gantry.errors.VerificationError`.
    q, T, method :
        Controller grid size, sampling time [s], "zoh" or "tustin".
    controller_range : (float, float)
        [theta_1, theta_q] of the controller grid (4.22) [m] (thesis: 0.2, 0.6); also the range of the
        dense verification and of the checks.
    verify_step : float
        Step of the dense verification grid [m] (thesis: 0.001, i.e. 401 points).
    factorization : str
        Choice in (4.17).
    design_grid, rate_bounds :
        (4.30).
    coordinates : DesignCoordinates or None
        Common design coordinates of all grid plants (:func:`design_scaling`);
        None = solve on the SI plants with the engine's own scaling (then pass
        options with ``frequency_scale=None, state_scaling=True``).
    lower_bound : bool
        Compute the frozen Riccati lower bound (:func:`frozen_lower_bound`): the
        lower end of the gamma bisection and a check of the result.
    accept_sampled : bool
        A gamma counts as achieved in the search only if the frozen controllers of
        its solution (continuous, dense grid) and its interpolated discrete
        controllers stabilize the loop with both plant models (the frozen and the
        10 kHz sampled-data checks, run on every candidate); needs ``checks`` and
        ``controllers``.
    progress : callable, optional
        Called with a short text after each conic solve (stage, gamma, verdict, bracket, time per solve)
        and when the controllers are built and checked.
    **weights :
        Overrides of :func:`gs_weights` (omega, W_d1, ...).

    Returns
    -------
    GSDesign
    """
    from gantry.controllers.interpolation import build_interpolated_controller

    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    wt = gs_weights(kind, **weights)
    sc = None if coordinates is None else design_scaling(wt, params, coordinates=coordinates)
    lpv = gs_lpv_plant(kind, weights=wt, params=params, grid=design_grid, rate_bounds=rate_bounds)
    if options is None:
        options = (default_gs_options(design_modes=wt.design_modes) if sc is not None else
                   default_gs_options(design_modes=wt.design_modes, frequency_scale=None, state_scaling=True))
    bound = None
    if lower_bound:
        bound = frozen_lower_bound(wt, x_H=design_grid, params=params)
        timings["lower_bound"] = time.perf_counter() - t0
    grid = np.linspace(controller_range[0], controller_range[1], require_int_at_least("q", q, 2))
    n_dense = int(round((controller_range[1] - controller_range[0]) / require_positive("verify_step", verify_step)))
    dense = tuple(np.round(np.linspace(controller_range[0], controller_range[1], n_dense + 1), 9))

    def interpolated(s: LPVSynthesisResult):
        return build_interpolated_controller(
            lambda th, thd: final_controller(s, wt, th, thd, factorization, params=params),
            theta_grid=grid, rate_bounds=rate_bounds, T=T, method=method,
            input_names=("r", "e_J", "e_T") if kind == "GS3" else ("r", "e_J"), output_names=("u_K",))

    def sampled_checks(c) -> list[SampledCheck]:
        return [sampled_stability(c, kind=kind, x_H=dense, params=params, N=N, actuator=act,
                                  label=f"{lab}, {method.upper()} T = {T:g} s") for N, act, lab in _models(wt)]

    accepted: dict[str, Any] = {}      # the last accepted candidate: its controller and 10 kHz checks

    def frozen_checks(s: LPVSynthesisResult) -> list[FrozenCheck]:
        K = final_controllers(s, wt, dense, params=params, factorization=factorization)
        return [frozen_stability(s, wt, x_H=dense, params=params, N=N, actuator=act, label=lab, controllers=K)
                for N, act, lab in _models(wt)]

    def rejection(kind_: str, bad: list[FrozenCheck | SampledCheck]) -> Rejection:
        """The verdict, with the worst x_H of each failed check: the search adds them to the design grid and the
        pole-region points and solves again (once per gamma). The frozen loop with the 12th-order beam that is
        unstable near x_H = 0.35 m stays unstable at that gamma, but the added points carry the higher rungs of
        the back-off ladder (without them: GS2 5.358 instead of 4.895, GS2-tuned 18.01 instead of 15.87)."""
        pts = np.array(sorted({round(c.worst_x_H, 9) for c in bad}))[:, None]
        return Rejection(f"{kind_} ({'; '.join(_failure(c) for c in bad)})", pts)

    def implementable(s: LPVSynthesisResult) -> Rejection | None:
        """The acceptance test of a candidate: its frozen controllers (continuous, dense grid) and its
        interpolated 10 kHz controller stabilize both loop models (the design model and the 12th-order beam).

        The frozen check is part of it so that the search does not stop at a gamma whose controller the final
        checks then reject (a GS2 candidate can pass at 10 kHz and fail frozen with the 12th-order beam).
        """
        frozen_done = frozen_checks(s)
        bad = [chk for chk in frozen_done if not chk.stable]
        if bad:
            return rejection("loop unstable", bad)
        c = interpolated(s)
        done = sampled_checks(c)
        bad = [chk for chk in done if not chk.stable]
        if bad:
            return rejection("10 kHz loop unstable", bad)
        accepted.update(solution=s.solution, controller=c, sampled=done, frozen=frozen_done)
        return None

    t1 = time.perf_counter()
    sampled_accept = checks and controllers and method != "continuous" and accept_sampled
    synth = hinf_lpv(lpv, options=options, verify_grid={"x_H": dense} if verify else None, coordinates=sc,
                     lower_bound=None if bound is None else bound.lower_bound, progress=progress,
                     accept=implementable if sampled_accept else None)
    timings["synthesis"] = time.perf_counter() - t1
    if progress is not None:
        progress(f"certified gamma {synth.gamma:.5g} after {len(synth.solves)} solves; building and checking the "
                 "controllers")
    t1 = time.perf_counter()
    # the certified result is an accepted candidate: its controller and 10 kHz checks are not redone
    reuse = accepted.get("solution") is synth.solution
    ctrl = (accepted["controller"] if reuse else interpolated(synth)) if controllers else None
    timings["controllers"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    frozen: list[FrozenCheck] = []
    sampled: list[SampledCheck] = []
    fnorm = region = None
    if checks:
        frozen = accepted["frozen"] if reuse else frozen_checks(synth)
        if ctrl is not None and ctrl.method != "continuous":
            sampled = accepted["sampled"] if reuse else sampled_checks(ctrl)
        fnorm = frozen_norms(synth, wt, x_H=grid, params=params, factorization=factorization)
        if options.pole_region is not None:
            region = pole_region_check(synth, wt, options.pole_region, x_H=dense, design_x_H=design_grid,
                                       params=params, factorization=factorization)
        failed = ([_failure(c) for c in frozen if not c.stable] + [_failure(c) for c in sampled if not c.stable]
                  + ([] if fnorm.passed else [f"frozen H-inf norm {np.max(fnorm.norm):.4g} > gamma {fnorm.gamma:.4g}"])
                  + ([] if region is None or region.passed else
                     [f"frozen closed-loop poles outside the pole region {region.region.to_record()} at a "
                      f"design point (margin {np.min(region.design_margin):.3g} rad/s)"]))
        msg = lower_bound_failure(synth.gamma, bound)
        if msg:
            failed.append(msg)
        if failed:
            raise VerificationError(f"{kind} design failed its checks: {'; '.join(failed)}.")
    timings["checks"] = time.perf_counter() - t1
    return GSDesign(kind=kind, weights=wt, synthesis=synth, controller=ctrl, frozen_checks=tuple(frozen),
                    thesis_gamma=_thesis_gamma(kind), elapsed=time.perf_counter() - t0, factorization=factorization,
                    sampled_checks=tuple(sampled), frozen_norm=fnorm, pole_region=region, lower_bound=bound,
                    timings=timings, params=params)
