"""Upper bounds of mu (Namerikawa (2.37)-(2.42)): D-scaling by Osborne + BFGS, and the convex (D, G) LMI.

See :mod:`gantry.robustness.mu` for the bounds' definitions. :class:`DScaling`
is the bookkeeping of the scaling parameters: a scalar ``d`` for full and 1x1
scalar blocks, a full invertible ``T`` (``D = T^* T``, (2.37)) for repeated
scalar blocks.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize as so

from gantry.robustness.uncertainty import BlockStructure

__all__ = ["DScaling", "upper_bound_fast", "upper_bound_lmi"]


@dataclass
class DScaling:
    """Parameters of the D-scalings of a block structure: offsets into one real vector x, per block "d" or "T"."""

    structure: BlockStructure
    kinds: list[str] = field(default_factory=list)   # "d" (scalar) or "T" (full matrix)
    offsets: list[int] = field(default_factory=list)
    n_par: int = 0

    @classmethod
    def build(cls, st: BlockStructure) -> "DScaling":
        s = cls(st)
        k = 0
        for b in st.blocks:
            s.offsets.append(k)
            if b.is_scalar and b.size > 1:
                s.kinds.append("T")
                k += 2 * b.size * b.size
            else:
                s.kinds.append("d")
                k += 1
        s.n_par = k
        return s

    def x0(self) -> np.ndarray:
        x = np.zeros(self.n_par)
        for i, b in enumerate(self.structure.blocks):
            if self.kinds[i] == "T":
                r = b.size
                x[self.offsets[i]:self.offsets[i] + r * r] = np.eye(r).ravel()
        return x

    def blocks(self, x: np.ndarray) -> list[np.ndarray | float]:
        out: list[np.ndarray | float] = []
        for i, b in enumerate(self.structure.blocks):
            o = self.offsets[i]
            if self.kinds[i] == "d":
                out.append(float(np.exp(np.clip(x[o], -60, 60))))
            else:
                r = b.size
                out.append(x[o:o + r * r].reshape(r, r) + 1j * x[o + r * r:o + 2 * r * r].reshape(r, r))
        return out

    def apply(self, M: np.ndarray, parts: list) -> tuple[np.ndarray, list]:
        """Return A = T_L M T_R^{-1} and the block inverses."""
        st = self.structure
        A = M.copy()
        invs = []
        for i, p in enumerate(parts):
            zs, ws = st.z_slice(i), st.w_slice(i)
            if self.kinds[i] == "d":
                A[zs, :] *= p
                A[:, ws] /= p
                invs.append(1.0 / p)
            else:
                Ti = np.linalg.inv(p)
                A[zs, :] = p @ A[zs, :]
                A[:, ws] = A[:, ws] @ Ti
                invs.append(Ti)
        return A, invs

    def value_grad(self, M: np.ndarray, x: np.ndarray) -> tuple[float, np.ndarray]:
        parts = self.blocks(x)
        try:
            A, invs = self.apply(M, parts)
        except np.linalg.LinAlgError:
            return np.inf, np.zeros_like(x)
        U, s, Vh = np.linalg.svd(A)
        sig = s[0]
        u = U[:, 0]
        v = Vh[0].conj()
        g = np.zeros_like(x)
        st = self.structure
        for i, b in enumerate(st.blocks):
            o = self.offsets[i]
            uz = u[st.z_slice(i)]
            vw = v[st.w_slice(i)]
            if self.kinds[i] == "d":
                g[o] = sig * (np.vdot(uz, uz).real - np.vdot(vw, vw).real)
            else:
                r = b.size
                p = invs[i] @ uz
                q = invs[i] @ vw
                Gm = np.outer(uz.conj(), p) - np.outer(vw.conj(), q)
                g[o:o + r * r] = sig * Gm.real.ravel()
                g[o + r * r:o + 2 * r * r] = -sig * Gm.imag.ravel()
        return float(sig), g

    def magnitudes(self, x: np.ndarray) -> np.ndarray:
        parts = self.blocks(x)
        mags = []
        for i, p in enumerate(parts):
            if self.kinds[i] == "d":
                mags.append(float(p))
            else:
                sv = np.linalg.svd(p, compute_uv=False)
                mags.append(float(np.exp(np.mean(np.log(np.maximum(sv, 1e-300))))))
        mags = np.asarray(mags)
        return mags / mags[-1]


def _osborne(M: np.ndarray, sc: DScaling, x: np.ndarray, iters: int = 30) -> np.ndarray:
    """Osborne balancing of the scalar ("d") scales: equalize block row/column Frobenius norms."""
    st = sc.structure
    x = x.copy()
    for _ in range(iters):
        A, _ = sc.apply(M, sc.blocks(x))
        change = 0.0
        for i in range(len(st.blocks)):
            if sc.kinds[i] != "d":
                continue
            zs, ws = st.z_slice(i), st.w_slice(i)
            r = np.linalg.norm(A[zs, :]) ** 2 - np.linalg.norm(A[zs, ws]) ** 2
            c = np.linalg.norm(A[:, ws]) ** 2 - np.linalg.norm(A[zs, ws]) ** 2
            if r > 1e-300 and c > 1e-300:
                step = 0.25 * np.log(c / r)
                step = float(np.clip(step, -5, 5))
                x[sc.offsets[i]] += step
                change = max(change, abs(step))
        if change < 1e-6:
            break
    return x


def _init_T(M: np.ndarray, sc: DScaling, x: np.ndarray) -> np.ndarray:
    """Initialize repeated-scalar scales from the inverse eigenvector matrix of the diagonal block."""
    st = sc.structure
    x = x.copy()
    for i, b in enumerate(st.blocks):
        if sc.kinds[i] != "T":
            continue
        Mb = M[st.z_slice(i), st.w_slice(i)]
        try:
            lam, V = np.linalg.eig(Mb)
            if np.linalg.cond(V) < 1e6:
                T = np.linalg.inv(V)
                T = T / np.abs(np.linalg.det(T)) ** (1.0 / b.size)
                r = b.size
                o = sc.offsets[i]
                x[o:o + r * r] = T.real.ravel()
                x[o + r * r:o + 2 * r * r] = T.imag.ravel()
        except np.linalg.LinAlgError:
            pass
    return x


def upper_bound_fast(M: np.ndarray, st: BlockStructure, x_start: np.ndarray | None = None,
                     maxiter: int = 200) -> tuple[float, np.ndarray]:
    """D-scaling upper bound (2.42): Osborne start, then BFGS on sigma_max(T_L M T_R^-1) (real blocks as complex).

    Returns (bound, x): x are the scaling parameters of :class:`DScaling`
    (a warm start for the next frequency).
    """
    sc = DScaling.build(st)
    sig0 = float(np.linalg.norm(M, 2))
    if sig0 == 0.0:
        return 0.0, sc.x0()
    Mn = M / sig0
    candidates = [sc.x0()]
    if x_start is not None and x_start.shape == (sc.n_par,):
        candidates.append(x_start)
    xo = _osborne(Mn, sc, sc.x0())
    candidates.append(xo)
    if any(k == "T" for k in sc.kinds):
        candidates.append(_init_T(Mn, sc, xo))
    vals = [sc.value_grad(Mn, c)[0] for c in candidates]
    best_x = candidates[int(np.argmin(vals))]
    best = min(vals)
    if len(st.blocks) > 1 or any(k == "T" for k in sc.kinds):
        res = so.minimize(lambda z: sc.value_grad(Mn, z), best_x, jac=True, method="BFGS",
                          options={"maxiter": maxiter, "gtol": 1e-10})
        if np.isfinite(res.fun) and res.fun < best:
            best, best_x = float(res.fun), res.x
    return best * sig0, best_x


def upper_bound_lmi(M: np.ndarray, st: BlockStructure, lo: float, hi: float, *, tol: float = 1e-5,
                    max_bisect: int = 40) -> float:
    """Convex (D, G) upper bound by bisection on beta (Fan-Tits-Doyle)."""
    import cvxpy as cp

    nz, nw = st.n_z, st.n_w
    scale = float(np.linalg.norm(M, 2))
    if scale == 0.0:
        return 0.0
    Mn = M / scale
    Dz_blocks, Dw_blocks, G_blocks, cons = [], [], [], []
    for i, b in enumerate(st.blocks):
        if b.is_scalar and b.size > 1:
            Db = cp.Variable((b.size, b.size), hermitian=True)
            cons.append(Db >> 0)
            Dz_blocks.append(Db)
            Dw_blocks.append(Db)
        elif b.is_scalar:
            d = cp.Variable()
            cons.append(d >= 0)
            Dz_blocks.append(cp.reshape(d, (1, 1), order="F"))
            Dw_blocks.append(cp.reshape(d, (1, 1), order="F"))
        else:
            d = cp.Variable()
            cons.append(d >= 0)
            Dz_blocks.append(d * np.eye(b.n_z))
            Dw_blocks.append(d * np.eye(b.n_w))
        if b.is_real:
            if b.size > 1:
                Gb = cp.Variable((b.size, b.size), hermitian=True)
            else:
                g = cp.Variable()
                Gb = cp.reshape(g, (1, 1), order="F")
            G_blocks.append(Gb)
        else:
            G_blocks.append(None)

    def blkdiag(parts, rows, cols, slices_r, slices_c):
        rowsl = []
        for i in range(len(parts)):
            row = []
            for j in range(len(parts)):
                ri = slices_r[i].stop - slices_r[i].start
                cj = slices_c[j].stop - slices_c[j].start
                if i == j and parts[i] is not None:
                    row.append(parts[i])
                else:
                    row.append(np.zeros((ri, cj)))
            rowsl.append(row)
        return cp.bmat(rowsl)

    zsl = [st.z_slice(i) for i in range(len(st.blocks))]
    wsl = [st.w_slice(i) for i in range(len(st.blocks))]
    Dz = blkdiag(Dz_blocks, nz, nz, zsl, zsl)
    Dw = blkdiag(Dw_blocks, nw, nw, wsl, wsl)
    beta2 = cp.Parameter(nonneg=True)
    t = cp.Variable()
    LMI = Mn.conj().T @ Dz @ Mn - beta2 * Dw
    if st.has_real:
        G = blkdiag(G_blocks, nw, nz, wsl, zsl)
        LMI = LMI + 1j * (G @ Mn - Mn.conj().T @ G.H)
        for Gb in G_blocks:
            if Gb is not None:
                if Gb.shape == (1, 1):
                    cons.append(cp.abs(Gb) <= 100.0)
                else:
                    cons += [Gb << 100.0 * np.eye(Gb.shape[0]), Gb >> -100.0 * np.eye(Gb.shape[0])]
    # normalization trace(D_w) = n_w keeps t bounded; beta is proven an upper bound iff t < 0
    cons = cons + [(LMI + LMI.H) / 2 << t * np.eye(nw), cp.real(cp.trace(Dw)) == nw]
    prob = cp.Problem(cp.Minimize(t), cons)

    def feasible(beta: float) -> bool:
        # Only a solve that reports "optimal" with t < 0 proves beta is an upper
        # bound; a failed or inaccurate solve is treated as "not proven", which
        # keeps the returned bound valid (it can only stay higher).
        beta2.value = beta * beta
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return False
        if prob.status != "optimal" or t.value is None:
            return False
        return float(t.value) <= -1e-7

    lo_n, hi_n = lo / scale, hi / scale
    if hi_n - lo_n <= tol * max(hi_n, 1e-12):
        return hi
    for _ in range(max_bisect):
        if hi_n - lo_n <= tol * max(hi_n, 1e-12):
            break
        mid = 0.5 * (lo_n + hi_n)
        if feasible(mid):
            hi_n = mid
        else:
            lo_n = mid
    return hi_n * scale
