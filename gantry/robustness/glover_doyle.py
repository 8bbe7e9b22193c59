"""Glover-Doyle central H-infinity controller (Namerikawa Theorems 2.1-2.2, (2.11)-(2.28)).

An independent two-Riccati implementation (ordered real Schur form of the
Hamiltonians (2.11)-(2.12); no Slycot), used to rebuild the printed
controllers of the second thesis and as the K step of D-K iteration.

Procedure
---------
1. Normalize the plant to assumption (A7): orthogonal transformations of w and
   z and invertible scalings of u and y give ``D12 = [0; I]``,
   ``D21 = [0 I]`` (via SVDs). A nonzero ``D22`` is removed by loop shifting
   and restored at the end, ``K = K0 (I + D22 K0)^{-1}``.
2. Check (i) of Theorem 2.1 and solve ``X_inf = Ric(H_X)`` (2.11),
   ``Y_inf = Ric(H_Y)`` (2.12) with R, R~ of (2.13)-(2.14); require
   ``X, Y >= 0`` and ``rho(X Y) < gamma^2``.
3. Form F (2.25), H (2.26), Z (2.27), D^11 (2.22), D^12, D^21 (Cholesky
   factors of (2.23)-(2.24)) and the central controller (2.17)-(2.21), (2.28).

Typos of the printed text (checked by dimensions and against the 1988 paper)
-----------------------------------------------------------------------------
* (2.5): the output matrix is ``[C1; C2]``, printed ``[C12; C12]``.
* (2.6): the lower-left D block is ``D21``, printed ``D12``.
* (2.24): ``D^21^* D^21 = I - D1112^* (gamma^2 I - D1111 D1111^*)^{-1} D1112``;
  the text prints ``D1121`` (an m2 x (m1-p2) block, which does not fit the
  (p1-m2) x (p1-m2) inverse); ``D1112`` is (p1-m2) x p2 and gives the p2 x p2
  D^21 required.
* (2.16): the lower-left D of K_a is ``D^21``, printed ``D^12``.

The returned controller is verified: the closed loop is stable and its
H-infinity norm (:func:`gantry.analysis.norms.hinf_norm`, Hamiltonian
bisection) is below gamma; otherwise VerificationError.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from gantry._validate import require_positive
from gantry.errors import DimensionError, InfeasibleError, StabilizabilityError, VerificationError
from gantry.analysis.norms import hinf_norm
from gantry.systems.lft import closed_loop
from gantry.systems.plant import GeneralizedPlant


@dataclass(frozen=True)
class CentralController:
    """Result of :func:`central_controller`.

    Attributes
    ----------
    K : control.StateSpace
        The central controller K11 (2.28), u = K y, in the plant's original u and y.
    gamma : float
        The gamma used.
    X, Y : ndarray
        Stabilizing solutions X_inf (2.11), Y_inf (2.12) (of the normalized plant).
    rho_XY : float
        Spectral radius of X Y (must be < gamma^2).
    closed_loop_norm : float
        Verified H-infinity norm of F_l(P, K) (< gamma).
    """

    K: control.StateSpace
    gamma: float
    X: np.ndarray
    Y: np.ndarray
    rho_XY: float
    closed_loop_norm: float


def ric(H: np.ndarray, *, what: str = "Ric") -> np.ndarray:
    """Stabilizing solution X = Ric(H) of a Hamiltonian matrix H (2.11).

    Computes the stable invariant subspace [X1; X2] by an ordered real Schur
    form and returns X = X2 X1^{-1} (symmetrized).

    Raises
    ------
    InfeasibleError
        If H has eigenvalues on the imaginary axis or X1 is singular
        (H not in dom(Ric)).
    """
    n2 = H.shape[0]
    n = n2 // 2
    ev = np.linalg.eigvals(H)
    scale = max(1.0, float(np.max(np.abs(ev))))
    if np.min(np.abs(ev.real)) < 1e-9 * scale:
        raise InfeasibleError(f"{what}: the Hamiltonian has eigenvalues on the imaginary axis (not in dom Ric).")
    T, U, sdim = sla.schur(H, output="real", sort="lhp")
    if sdim != n:
        raise InfeasibleError(f"{what}: expected {n} stable eigenvalues of the Hamiltonian, found {sdim}.")
    X1, X2 = U[:n, :n], U[n:, :n]
    if np.linalg.cond(X1) > 1e12:
        raise InfeasibleError(f"{what}: X1 is singular; the stable subspace is not complementary (not in dom Ric).")
    X = np.linalg.solve(X1.T, X2.T).T
    return 0.5 * (X + X.T)


def _normalize(A, B1, B2, C1, C2, D11, D12, D21, D22):
    """Transform to D12 = [0; I], D21 = [0 I] (assumption (A7)).

    Returns the normalized matrices and (Theta_z, R_u, Theta_w, R_y) with
    z~ = Theta_z^T z, u = R_u u~, w = Theta_w w~, y~ = R_y y.
    """
    p1, m2 = D12.shape
    p2, m1 = D21.shape
    if m2 > p1 or np.linalg.matrix_rank(D12) < m2:
        raise StabilizabilityError(f"Assumption (A3) fails: D12 ({p1}x{m2}) must have full column rank {m2}.")
    if p2 > m1 or np.linalg.matrix_rank(D21) < p2:
        raise StabilizabilityError(f"Assumption (A4) fails: D21 ({p2}x{m1}) must have full row rank {p2}.")
    U, s, Vt = np.linalg.svd(D12)  # D12 = U[:, :m2] diag(s) Vt
    R_u = Vt.T @ np.diag(1.0 / s)
    Theta_z = np.hstack([U[:, m2:], U[:, :m2]])  # so Theta_z^T D12 R_u = [0; I]
    U2, s2, V2t = np.linalg.svd(D21)  # D21 = U2 diag(s2) V2t[:p2]
    R_y = np.diag(1.0 / s2) @ U2.T
    V2 = V2t.T
    Theta_w = np.hstack([V2[:, p2:], V2[:, :p2]])  # R_y D21 Theta_w = [0 I]
    B1n = B1 @ Theta_w
    B2n = B2 @ R_u
    C1n = Theta_z.T @ C1
    C2n = R_y @ C2
    D11n = Theta_z.T @ D11 @ Theta_w
    D12n = Theta_z.T @ D12 @ R_u
    D21n = R_y @ D21 @ Theta_w
    D22n = R_y @ D22 @ R_u
    return (A, B1n, B2n, C1n, C2n, D11n, D12n, D21n, D22n), (Theta_z, R_u, Theta_w, R_y)


def central_controller(P: GeneralizedPlant, *, gamma: float, verify: bool = True) -> CentralController:
    """Central H-infinity controller K11 (2.28) for ``||F_l(P, K)||_inf < gamma`` (Theorem 2.2).

    Parameters
    ----------
    P : GeneralizedPlant
        Generalized plant (2.1)-(2.3) with its w, u, z, y groups.
    gamma : float
        Performance level, > 0.
    verify : bool
        Check closed-loop stability and norm < gamma (VerificationError if not).

    Returns
    -------
    CentralController

    Raises
    ------
    InfeasibleError
        If a condition of Theorem 2.1 fails for this gamma.
    StabilizabilityError
        If assumption (A3) or (A4) fails.
    """
    gamma = require_positive("gamma", gamma)
    if not isinstance(P, GeneralizedPlant):
        raise DimensionError(f"central_controller: P must be a GeneralizedPlant; got {type(P).__name__}.")
    A, B, C, D = P.packed()
    n = A.shape[0]
    m1, p1, m2, p2 = P.nw, P.nz, P.nu, P.ny
    if m1 < p2 or p1 < m2:
        raise StabilizabilityError(f"Need m1 >= p2 and p1 >= m2; got m1={m1}, p2={p2}, p1={p1}, m2={m2}.")
    B1, B2 = B[:, :m1], B[:, m1:]
    C1, C2 = C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    (A, B1, B2, C1, C2, D11, D12, D21, D22n), (Tz, R_u, Tw, R_y) = _normalize(
        A, B1, B2, C1, C2, D11, D12, D21, D22)

    # partition D11 (Theorem 2.1 (i))
    D1111 = D11[:p1 - m2, :m1 - p2]
    D1112 = D11[:p1 - m2, m1 - p2:]
    D1121 = D11[p1 - m2:, :m1 - p2]
    D1122 = D11[p1 - m2:, m1 - p2:]
    s1 = np.linalg.norm(np.hstack([D1111, D1112]), 2) if (p1 - m2) > 0 else 0.0
    s2 = np.linalg.norm(np.vstack([D1111, D1121]), 2) if (m1 - p2) > 0 else 0.0
    if not gamma > max(s1, s2):
        raise InfeasibleError(f"Theorem 2.1 (i) fails: gamma = {gamma:.6g} must exceed {max(s1, s2):.6g}.")

    Bfull = np.hstack([B1, B2])
    Cfull = np.vstack([C1, C2])
    D1d = np.hstack([D11, D12])           # D_{1.}
    Dd1 = np.vstack([D11, D21])           # D_{.1}
    R = D1d.T @ D1d - sla.block_diag(gamma ** 2 * np.eye(m1), np.zeros((m2, m2)))     # (2.13)
    Rt = Dd1 @ Dd1.T - sla.block_diag(gamma ** 2 * np.eye(p1), np.zeros((p2, p2)))    # (2.14)
    Ri = np.linalg.inv(R)
    Rti = np.linalg.inv(Rt)
    HX = (np.block([[A, np.zeros((n, n))], [-C1.T @ C1, -A.T]])
          - np.vstack([Bfull, -C1.T @ D1d]) @ Ri @ np.hstack([D1d.T @ C1, Bfull.T]))        # (2.11)
    HY = (np.block([[A.T, np.zeros((n, n))], [-B1 @ B1.T, -A]])
          - np.vstack([Cfull.T, -B1 @ Dd1.T]) @ Rti @ np.hstack([Dd1 @ B1.T, Cfull]))       # (2.12)
    X = ric(HX, what="X_inf (2.11)")
    Y = ric(HY, what="Y_inf (2.12)")
    tolpsd = -1e-8 * max(1.0, np.max(np.abs(X)))
    if np.min(np.linalg.eigvalsh(X)) < tolpsd:
        raise InfeasibleError(f"Theorem 2.1 (ii) fails at gamma = {gamma:.6g}: X_inf is not positive semidefinite.")
    tolpsd = -1e-8 * max(1.0, np.max(np.abs(Y)))
    if np.min(np.linalg.eigvalsh(Y)) < tolpsd:
        raise InfeasibleError(f"Theorem 2.1 (ii) fails at gamma = {gamma:.6g}: Y_inf is not positive semidefinite.")
    rho = float(np.max(np.abs(np.linalg.eigvals(X @ Y))))
    if not rho < gamma ** 2:
        raise InfeasibleError(f"Theorem 2.1 (ii) fails: rho(X Y) = {rho:.6g} >= gamma^2 = {gamma ** 2:.6g}.")

    F = -Ri @ (D1d.T @ C1 + Bfull.T @ X)          # (2.25)
    Hm = -(B1 @ Dd1.T + Y @ Cfull.T) @ Rti        # (2.26)
    F12 = F[m1 - p2:m1]
    F2 = F[m1:]
    H12 = Hm[:, p1 - m2:p1]
    H2 = Hm[:, p1:]
    Z = np.linalg.inv(np.eye(n) - Y @ X / gamma ** 2)   # (2.27)
    g2 = gamma ** 2
    if (p1 - m2) > 0 and (m1 - p2) > 0:
        Dh11 = -D1121 @ D1111.T @ np.linalg.solve(g2 * np.eye(p1 - m2) - D1111 @ D1111.T, D1112) - D1122  # (2.22)
        M12 = np.eye(m2) - D1121 @ np.linalg.solve(g2 * np.eye(m1 - p2) - D1111.T @ D1111, D1121.T)        # (2.23)
        M21 = np.eye(p2) - D1112.T @ np.linalg.solve(g2 * np.eye(p1 - m2) - D1111 @ D1111.T, D1112)        # (2.24)
    else:
        Dh11 = -D1122
        M12 = np.eye(m2) - (D1121 @ D1121.T / g2 if (m1 - p2) > 0 else 0.0)
        M21 = np.eye(p2) - (D1112.T @ D1112 / g2 if (p1 - m2) > 0 else 0.0)
    try:
        Dh12 = np.linalg.cholesky(M12)            # Dh12 Dh12^T = M12
        Dh21 = np.linalg.cholesky(M21).T          # Dh21^T Dh21 = M21
    except np.linalg.LinAlgError:
        raise InfeasibleError(f"(2.23)/(2.24): the Cholesky factors do not exist at gamma = {gamma:.6g}.") from None
    Bh2 = (B2 + H12) @ Dh12                                    # (2.19)
    Ch2 = -Dh21 @ (C2 + F12) @ Z                               # (2.21)
    Bh1 = -H2 + Bh2 @ np.linalg.solve(Dh12, Dh11)              # (2.18)
    Ch1 = F2 @ Z + Dh11 @ np.linalg.solve(Dh21, Ch2)           # (2.20)
    Ah = A + Hm @ Cfull + Bh2 @ np.linalg.solve(Dh12, Ch1)     # (2.17)
    # K11 (2.28) in normalized coordinates: u~ = K0 y~ (for the D22 = 0 plant)
    Ak, Bk, Ck, Dk = Ah, Bh1, Ch1, Dh11
    # loop shifting: the plant has y~ = ... + D22n u~; K~ = K0 (I + D22n K0)^{-1}
    if np.any(D22n):
        E = np.linalg.inv(np.eye(m2) + Dk @ D22n)
        Ak2 = Ak - Bk @ D22n @ E @ Ck
        Bk2 = Bk - Bk @ D22n @ E @ Dk
        Ck2 = E @ Ck
        Dk2 = E @ Dk
        Ak, Bk, Ck, Dk = Ak2, Bk2, Ck2, Dk2
    # back to original signals: u = R_u u~, y~ = R_y y
    K = control.ss(Ak, Bk @ R_y, R_u @ Ck, R_u @ Dk @ R_y, inputs=list(P.y_names), outputs=list(P.u_names))
    nrm = np.nan
    if verify:
        cl = closed_loop(P, K)
        if cl.nstates and np.max(np.linalg.eigvals(np.asarray(cl.A)).real) >= 0:
            raise VerificationError(f"The central controller at gamma = {gamma:.6g} does not stabilize the plant.")
        nrm = hinf_norm(cl)[0]
        if not nrm < gamma * (1 + 1e-6):
            raise VerificationError(f"Closed-loop norm {nrm:.6g} is not below gamma = {gamma:.6g}.")
    return CentralController(K=K, gamma=gamma, X=X, Y=Y, rho_XY=rho, closed_loop_norm=float(nrm))


def gamma_optimal(P: GeneralizedPlant, *, gamma_max: float = 1e6,
                  rtol: float = 1e-3) -> CentralController:
    """Smallest feasible gamma by bisection on Theorem 2.1, returning its central controller.

    The returned controller is for ``gamma = (1 + rtol) * gamma_opt``-ish (the
    smallest gamma tested feasible).
    """
    gamma_max = require_positive("gamma_max", gamma_max)
    hi = gamma_max
    best = None
    try:
        best = central_controller(P, gamma=hi)
    except (InfeasibleError, VerificationError) as exc:
        raise InfeasibleError(f"No H-infinity controller with gamma <= {gamma_max:.6g}: {exc}") from None
    hi = min(hi, best.closed_loop_norm * 1.0001) if np.isfinite(best.closed_loop_norm) else hi
    lo = 0.0
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        try:
            best = central_controller(P, gamma=mid)
            hi = mid
        except (InfeasibleError, VerificationError):
            lo = mid
    if best.gamma != hi:
        best = central_controller(P, gamma=hi)
    return best
