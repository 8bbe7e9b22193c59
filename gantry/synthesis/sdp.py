"""CVXOPT's cone LP solver with a KKT solver that exploits the structure of the synthesis LMIs.

Why CVXOPT and not Clarabel for the gain-scheduled LMIs (docs/gs_design.md, "Solver"): on the
GS2 problems Clarabel reports "Solved" at points that are far from optimal -- the fixed-gamma
pole-region problem at gamma = 4.7 with objective 7.39e-3 where CVXOPT finds a feasible point with
2.47e-5 (both checked by our own eigenvalues), the min-gamma problem at gamma = 13.14 where the
optimum is 4.58 -- also at tolerances 1e-10 and without equilibration. That was the source of the
previous engine's min-gamma values far above the optimum, of its solver errors and of much of
its search. CVXOPT's ``conelp`` (a primal-dual method on the Nesterov-Todd scaling, Vandenberghe
2010) solves the same problems to their optimum.

CVXOPT's default KKT solver forms the Schur complement ``H = G^T (W^T W)^{-1} G`` densely, which
costs as much as Clarabel's sparse LDL (about 0.27 s per iteration on a GS2 region problem). Here
every constraint is stored in local coordinates (:class:`~gantry.synthesis.conic.Cone`:
``F(x) = F_0 + sum_l (L x)_l F_l``) and each local coefficient matrix is split into a few
*pivot terms* ``F_l = sum_t (e_{p_t} g_t^T + g_t e_{p_t}^T)`` (a variable X_pq only fills rows and
columns p and q). With ``V = R^{-T} R^{-1}`` the scaling of a PSD block,

.. math::

    \\operatorname{tr}(A_s V A_t V) = 2\\left[(V g_t)_{p_s} (V g_s)_{p_t} + (g_s^T V g_t)\\, V_{p_s p_t}\\right],

so a block's share of H costs two matrix products of size d x T and T x T (T: its pivot terms),
instead of products with its d^2 x m coefficient matrix. Measured on the GS1/GS2 problems in
docs/performance.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from gantry.synthesis.conic import ConicData, ConicSolve

__all__ = ["solve_cvxopt", "pivot_terms"]


def pivot_terms(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split symmetric matrices F (m, d, d) into terms e_p g^T + g e_p^T.

    Returns (owner, pivot, g): for each term the index of its matrix, its pivot row and its vector g
    (d,), with ``F[j] = sum_{t: owner_t = j} (e_{p_t} g_t^T + g_t e_{p_t}^T)`` exactly. Pivots are
    chosen greedily (the row with the most nonzeros first), so the structured matrices of the LMIs
    give one or two terms per variable; terms are sorted by owner.
    """
    F = np.array(F, dtype=float, copy=True)
    m, d = F.shape[0], F.shape[1]
    owners, pivots, gs = [], [], []
    active = np.flatnonzero(np.any(F != 0, axis=(1, 2)))
    while active.size:
        W = F[active]
        r = np.argmax(np.count_nonzero(W, axis=2), axis=1)
        g = W[np.arange(active.size), :, r].copy()
        g[np.arange(active.size), r] *= 0.5
        owners.append(active)
        pivots.append(r)
        gs.append(g)
        F[active, r, :] = 0.0
        F[active, :, r] = 0.0
        active = active[np.any(F[active] != 0, axis=(1, 2))]
    if not owners:
        return np.zeros(0, int), np.zeros(0, int), np.zeros((0, d))
    owner, pivot, g = np.concatenate(owners), np.concatenate(pivots), np.concatenate(gs)
    order = np.argsort(owner, kind="stable")
    return owner[order], pivot[order], g[order]


@dataclass
class _PSDBlock:
    """One PSD cone in the structured KKT: its pivot terms and their map to the used variables."""

    d: int
    P: sp.csr_matrix          # (T, m): pivot term -> global variables (E^T L)
    PT: sp.csr_matrix         # its transpose, stored
    Gm: np.ndarray            # (d, T)
    p: np.ndarray             # (T,)


def _psd_block(F: np.ndarray, L: sp.csr_matrix) -> _PSDBlock:
    owner, pivot, g = pivot_terms(F)
    P = L[owner].tocsr()
    return _PSDBlock(d=F.shape[1], P=P, PT=P.T.tocsr(), Gm=np.ascontiguousarray(g.T), p=pivot)


class _StructuredKKT:
    """KKT solver of ``conelp`` (cvxopt docs, 'Exploiting structure') for 'l' and 's' cones, no equalities.

    Solves [0 G^T; G -W^T W] [ux; uz] = [bx; bz] through H ux = bx + G^T (W^T W)^{-1} bz,
    H = G^T (W^T W)^{-1} G, and returns z := W uz = W^{-T} (G ux - bz). CVXOPT stores a PSD block as a
    full matrix in column-major order of which only the lower triangle is meaningful.
    """

    def __init__(self, m: int, G_l: np.ndarray, blocks: list[_PSDBlock], G_s: sp.csr_matrix) -> None:
        self.m, self.G_l, self.blocks = m, G_l, blocks
        self.n_l = G_l.shape[0]
        self.G_s, self.G_sT = G_s, G_s.T.tocsr()
        # cones grouped by size: their index into the 's' part of z (column-major), for batched products
        self.groups: list[tuple[int, np.ndarray, np.ndarray]] = []
        offsets = np.cumsum([0] + [b.d * b.d for b in blocks])
        for d in sorted({b.d for b in blocks}):
            members = np.array([k for k, b in enumerate(blocks) if b.d == d])
            idx = np.concatenate([offsets[k] + np.arange(d * d) for k in members])
            self.groups.append((d, members, idx))
        self._lower = {d: np.tril(np.ones((d, d), bool)) for d in {b.d for b in blocks}}

    def __call__(self, W: Mapping[str, Any]):
        m = self.m
        H = np.zeros((m, m))
        dl = np.asarray(W["d"])[:, 0] if self.n_l else np.zeros(0)
        if self.n_l:
            Gs = self.G_l / dl[:, None]
            H += Gs.T @ Gs
        Rti = [np.asarray(r) for r in W["rti"]]
        Vs = [R @ R.T for R in Rti]
        for blk, V in zip(self.blocks, Vs):
            if blk.p.size == 0:
                continue
            VG = V @ blk.Gm
            K = blk.Gm.T @ VG
            Q = VG[blk.p, :]
            Ht = Q * Q.T
            Ht += K * V[np.ix_(blk.p, blk.p)]
            M1 = blk.PT @ Ht                                  # (m, T)
            H += 2.0 * (blk.PT @ M1.T)
        scale = max(float(np.max(np.abs(np.diag(H)))), 1e-300)
        cho = None
        for reg in (0.0, 1e-13, 1e-10):
            try:
                cho = scipy.linalg.cho_factor(H + reg * scale * np.eye(m) if reg else H, lower=True,
                                              check_finite=False)
                break
            except np.linalg.LinAlgError:
                continue
        if cho is None:
            raise ArithmeticError("singular KKT system")
        Vg = [(d, np.stack([Vs[k] for k in members]), np.stack([Rti[k] for k in members]), idx)
              for d, members, idx in self.groups]
        n_l = self.n_l

        def solve(x, y, z) -> None:
            bx = np.asarray(x)[:, 0]
            zv = np.asarray(z)[:, 0]
            bz = zv.copy()
            rhs = bx.copy()
            if n_l:
                rhs += self.G_l.T @ (bz[:n_l] / dl ** 2)
            bs = bz[n_l:]
            U = np.empty_like(bs)
            Bs = []
            for d, V, R, idx in Vg:
                B = bs[idx].reshape(-1, d, d).swapaxes(1, 2)          # column-major blocks
                B = np.where(self._lower[d], B, B.swapaxes(1, 2))     # the lower triangle is the matrix
                Bs.append(B)
                U[idx] = (V @ B @ V).reshape(-1)                      # symmetric: storage order irrelevant
            rhs += self.G_sT @ U
            ux = scipy.linalg.cho_solve(cho, rhs, check_finite=False)
            Fx = self.G_s @ ux
            out = np.empty_like(bz)
            if n_l:
                out[:n_l] = (self.G_l @ ux - bz[:n_l]) / dl
            outs = out[n_l:]
            for (d, V, R, idx), B in zip(Vg, Bs):
                Zm = np.swapaxes(R, 1, 2) @ (Fx[idx].reshape(-1, d, d) - B) @ R
                outs[idx] = Zm.swapaxes(1, 2).reshape(-1)
            np.asarray(x)[:, 0] = ux
            zv[:] = out

        return solve


def solve_cvxopt(data: ConicData, c: np.ndarray, *, gamma: float | None, settings: Mapping[str, Any],
                 minimize_gamma: bool = False, gamma_cost: float = 1.0, structured: bool = True) -> ConicSolve:
    """One ``cvxopt.solvers.conelp`` solve of ``data``; gamma minimized (an extra variable) or fixed.

    ``settings``: conelp options (``abstol``, ``reltol``, ``feastol``, ``maxiters``, ``refinement``).
    ``structured=False`` uses CVXOPT's own dense KKT solver (the reference the structured one is tested
    against). Status: "optimal", "infeasible", "unbounded" or "unknown" (CVXOPT stopped without
    convergence: iteration limit or numerical trouble).
    """
    import cvxopt
    from cvxopt import solvers

    m_all = data.n_variables + (1 if minimize_gamma else 0)
    q = np.concatenate([np.asarray(c, float), [gamma_cost]]) if minimize_gamma else np.asarray(c, float)
    # the objective's scale does not change the solution, but CVXOPT's infeasibility test compares ||G^T z||
    # with ||c||: with the cost (r_X + r_Y) / 2R of a fixed-gamma solve (||c|| ~ 1e-8) it took the dual
    # solution for a certificate of infeasibility (GS2 at gamma 4.67, feasible). Unit norm.
    qn = float(np.linalg.norm(q))
    if qn > 0:
        q = q / qn

    def cone_L(cn) -> sp.csr_matrix:
        if not minimize_gamma:
            return cn.L
        return sp.bmat([[cn.L, None], [None, sp.csr_matrix(np.ones((1, 1)))]], format="csr")

    def cone_F(cn) -> np.ndarray:
        return np.concatenate([cn.F, cn.Fg[None]], axis=0) if minimize_gamma else cn.F

    def cone_h(cn) -> np.ndarray:
        h = -cn.F0 if minimize_gamma else -cn.F0 - float(gamma) * cn.Fg
        return h

    kinds = [cn.kind for cn in data.cones]
    if "soc" in kinds:
        structured = False
    # global columns that enter a constraint or the cost
    used = q != 0
    for cn in data.cones:
        Lc = cone_L(cn)
        if Lc.shape[0] == 0:        # a constraint on gamma alone, gamma fixed
            continue
        nz = np.flatnonzero(np.any(cone_F(cn).reshape(Lc.shape[0], -1) != 0, axis=1))
        used[np.unique(Lc[nz].indices)] = True
    idx = np.flatnonzero(used)
    sel = sp.csr_matrix((np.ones(idx.size), (idx, np.arange(idx.size))), shape=(m_all, idx.size))
    m = idx.size
    # cvxopt's order: 'l' cones, then 'q', then 's' (full matrices, column-major)
    G_l, h_l, G_q, h_q, q_dims, blocks, G_s, h_s, s_dims = [], [], [], [], [], [], [], [], []
    for cn in data.cones:
        L = (cone_L(cn) @ sel).tocsr()
        F = cone_F(cn)
        if cn.kind == "psd":
            d = cn.dim
            G_s.append(sp.csr_matrix(F.reshape(F.shape[0], d * d).T) @ L)
            h_s.append(cone_h(cn).T.ravel())
            s_dims.append(d)
            if structured:
                blocks.append(_psd_block(F, L))
        elif cn.kind == "nonneg":
            G_l.append(sp.csr_matrix(F.T) @ L)
            h_l.append(cone_h(cn))
        else:
            G_q.append(sp.csr_matrix(F.T) @ L)
            h_q.append(cone_h(cn))
            q_dims.append(cn.dim)
    G = sp.vstack(G_l + G_q + G_s, format="coo")
    h = np.concatenate(h_l + h_q + h_s)
    dims = {"l": int(sum(g.shape[0] for g in G_l)), "q": q_dims, "s": s_dims}
    Gc = cvxopt.spmatrix(G.data, G.row.tolist(), G.col.tolist(), G.shape)
    opts = {"show_progress": False}
    opts.update(settings)
    kkt = None
    if structured:
        Gl_dense = sp.vstack(G_l, format="csr").toarray() if G_l else np.zeros((0, m))
        G_s_all = sp.vstack(G_s, format="csr") if G_s else sp.csr_matrix((0, m))
        kkt = _StructuredKKT(m, Gl_dense, blocks, G_s_all)
    t0 = time.perf_counter()
    args = (cvxopt.matrix(q[idx]), Gc, cvxopt.matrix(h), dims)
    kkt_used = "structured" if structured else "cvxopt default"
    try:
        res = solvers.conelp(*args, kktsolver=kkt, options=opts)
    except (ArithmeticError, ValueError):
        if kkt is None:
            raise
        res = None
    if kkt is not None and (res is None or str(res["status"]) == "unknown"):
        # the normal equations lose accuracy faster than CVXOPT's own (refined) KKT solve as the NT scaling
        # grows ill-conditioned near the optimum (a 4-state bounded-real problem: tests/test_sdp.py): fall back
        res = solvers.conelp(*args, options=opts)
        kkt_used = "cvxopt default (the structured KKT solve failed)"
    elapsed = time.perf_counter() - t0
    x = np.zeros(m_all)
    if res.get("x") is not None:
        x[idx] = np.asarray(res["x"])[:, 0]
    status = {"optimal": "optimal", "primal infeasible": "infeasible", "dual infeasible": "unbounded"}.get(
        str(res["status"]), "unknown")
    g = float(x[-1]) if minimize_gamma else float(gamma)
    return ConicSolve(status=status, x=x[:data.n_variables], gamma=g, iterations=int(res.get("iterations") or 0),
                      solve_seconds=elapsed, solver="CVXOPT",
                      settings={**dict(settings), "kkt": kkt_used})
