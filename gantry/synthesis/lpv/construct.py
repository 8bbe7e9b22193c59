"""Controller construction (4.17)-(4.21) from a solution (4.16) at any (theta, theta_dot)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from gantry._validate import require_one_of
from gantry.errors import ParameterError
from gantry.synthesis.lpv.solution import LPVSolution, scale_stack
from gantry.systems.grid import Gridded
from gantry.systems.plant import GeneralizedPlant

__all__ = ["FACTORIZATIONS", "ControllerMatrices", "construct_controller", "construct_controllers", "theta_dict"]

#: Factorizations I - XY = N M of (4.17) (Scherer).
FACTORIZATIONS = ("N=I-XY,M=I", "N=X-inv(Y),M=-Y", "N=-X,M=Y-inv(X)")


@dataclass(frozen=True)
class ControllerMatrices:
    """State-space matrices (A_K, B_K, C_K, D_K) of (4.14) at one (theta, theta_dot).

    ``cond_N``, ``cond_M``: condition numbers of the factors of (4.17), the
    conditioning of the reconstruction.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    theta: dict[str, float]
    theta_dot: dict[str, float]
    cond_N: float
    cond_M: float

    def to_statespace(self, *, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None):
        """A ``control.StateSpace`` of the frozen controller."""
        import control

        kw = {}
        if inputs is not None:
            kw["inputs"] = list(inputs)
        if outputs is not None:
            kw["outputs"] = list(outputs)
        return control.ss(self.A, self.B, self.C, self.D, **kw)


def theta_dict(names: Sequence[str], value: Mapping[str, float] | float, what: str) -> dict[str, float]:
    """``{name: value}`` from a mapping or (one parameter) a float."""
    if isinstance(value, Mapping):
        missing = [n for n in names if n not in value]
        if missing:
            raise ParameterError(f"{what} must give {list(names)}; missing {missing}.")
        return {n: float(value[n]) for n in names}
    if len(names) != 1:
        raise ParameterError(f"{what}: give a mapping for the parameters {list(names)}.")
    return {names[0]: float(value)}


def _factors(X: np.ndarray, Y: np.ndarray, Xd: np.ndarray, Yd: np.ndarray, factorization: str):
    """N, M, M_dot of (4.17) (batched over a leading axis)."""
    n = X.shape[-1]
    I = np.broadcast_to(np.eye(n), X.shape)
    if factorization == "N=I-XY,M=I":
        return I - X @ Y, I, np.zeros_like(X)
    if factorization == "N=X-inv(Y),M=-Y":
        return X - np.linalg.inv(Y), -Y, -Yd
    Xi = np.linalg.inv(X)
    return -X, Y - Xi, Yd + Xi @ Xd @ Xi


def _construct(v: Mapping[str, np.ndarray], Ps: Mapping[str, np.ndarray], factorization: str):
    """(4.18)-(4.21) on stacked variables ``v`` and scaled plant matrices ``Ps`` (leading axis G)."""
    X, Y, Xd, Yd = v["X"], v["Y"], v["Xd"], v["Yd"]
    Ah, Bh, Ch, Dh = v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    A, B2, C2 = Ps["A"], Ps["B2"], Ps["C2"]
    N, M, Md = _factors(X, Y, Xd, Yd, factorization)
    inner = X @ Yd + N @ Md + Ah - X @ (A - B2 @ Dh @ C2) @ Y - Bh @ C2 @ Y - X @ B2 @ Ch
    Mi = np.linalg.inv(M)
    AK = np.linalg.solve(N, inner) @ Mi
    BK = np.linalg.solve(N, Bh - X @ B2 @ Dh)
    CK = (Ch - Dh @ C2 @ Y) @ Mi
    return AK, BK, CK, Dh.copy(), np.linalg.cond(N), np.linalg.cond(M)


def construct_controllers(solution: LPVSolution, plants: Mapping[str, np.ndarray],
                          points: np.ndarray, rates: np.ndarray, *,
                          factorization: str = "N=I-XY,M=I") -> tuple[np.ndarray, ...]:
    """(4.17)-(4.21) at many (theta, theta_dot) at once: stacked (A_K, B_K, C_K, D_K, cond_N, cond_M).

    ``plants``: the plant matrices at ``points`` (unscaled, leading axis G),
    ``rates`` (G, n_parameters) in the plant's rate units. Returned in the
    plant's time unit, as :func:`construct_controller`.
    """
    require_one_of("factorization", factorization, FACTORIZATIONS)
    w0 = solution.w0
    Pb = scale_stack(plants, w0, solution.t)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    rts = np.atleast_2d(np.asarray(rates, dtype=float)) / w0
    v = solution.evaluate(pts, rts, plant=Pb)
    AK, BK, CK, DK, cN, cM = _construct(v, Pb, factorization)
    r = np.sqrt(w0)
    return AK * w0, BK * r, CK * r, DK, cN, cM


def construct_controller(solution: LPVSolution, lpv: Gridded, theta: Mapping[str, float] | float,
                         theta_dot: Mapping[str, float] | float = 0.0, *,
                         factorization: str = "N=I-XY,M=I",
                         plant: GeneralizedPlant | None = None) -> ControllerMatrices:
    """Controller (4.14) at (theta, theta_dot) by (4.17)-(4.21).

    .. math::

        A_K = N^{-1}(X\\dot Y + N\\dot M + \\hat A - X(A - B_2\\hat D C_2)Y
              - \\hat B C_2 Y - X B_2 \\hat C) M^{-1},\\quad
        B_K = N^{-1}(\\hat B - X B_2 \\hat D),\\quad
        C_K = (\\hat C - \\hat D C_2 Y) M^{-1},\\quad D_K = \\hat D,

    computed in the solver coordinates and returned in the time unit of
    ``lpv`` (A_K * w0, B_K * sqrt(w0), C_K * sqrt(w0)). ``theta_dot`` is in
    units of ``lpv``'s rate bounds. When A_hat was eliminated it is computed
    from the plant at theta (:func:`~gantry.synthesis.lpv.lmis.ahat_from_projection`).
    """
    require_one_of("factorization", factorization, FACTORIZATIONS)
    names = lpv.names
    th = theta_dict(names, theta, "theta")
    thd = theta_dict(names, theta_dot, "theta_dot")
    P = plant if plant is not None else lpv.evaluate(**th)
    S = {k: getattr(P, k)[None] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")}
    AK, BK, CK, DK, cN, cM = construct_controllers(solution, S, np.array([[th[n] for n in names]]),
                                                   np.array([[thd[n] for n in names]]), factorization=factorization)
    return ControllerMatrices(A=np.ascontiguousarray(AK[0]), B=np.ascontiguousarray(BK[0]),
                              C=np.ascontiguousarray(CK[0]), D=np.ascontiguousarray(DK[0]),
                              theta=th, theta_dot=thd, cond_N=float(cN[0]), cond_M=float(cM[0]))
