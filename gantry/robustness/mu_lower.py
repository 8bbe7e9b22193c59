"""Validated lower bounds of mu: the power iteration of Packard and Doyle (1988), real blocks by projection.

See :mod:`gantry.robustness.mu`. Every value returned comes with a Delta in
the structure for which ``rho(M Delta) / sigma_max(Delta)`` was checked.
"""

from __future__ import annotations

import itertools

import numpy as np

from gantry.robustness.uncertainty import BlockStructure

__all__ = ["lower_bound"]


def _delta_from_vectors(st: BlockStructure, a: np.ndarray, w: np.ndarray) -> list:
    parts = []
    for i, b in enumerate(st.blocks):
        ai = a[st.z_slice(i)]
        wi = w[st.w_slice(i)]
        if b.is_scalar:
            c = np.vdot(ai, wi)  # a_i^* w_i
            parts.append(c / abs(c) if abs(c) > 1e-300 else 1.0)
        else:
            na, nw_ = np.linalg.norm(ai), np.linalg.norm(wi)
            if na > 1e-300 and nw_ > 1e-300:
                parts.append(np.outer(wi, ai.conj()) / (na * nw_))
            else:
                parts.append(np.zeros((b.n_w, b.n_z)))
    return parts


def _align(own: np.ndarray, other: np.ndarray, scalar: bool):
    """One block of the power-iteration update: a scalar block takes ``other`` with the phase of
    ``other^H own``; a full block takes ``own`` scaled to the length of ``other``."""
    if scalar:
        c = np.vdot(other, own)
        return (c / abs(c) if abs(c) > 1e-300 else 1.0) * other
    n = np.linalg.norm(own)
    return (np.linalg.norm(other) / n) * own if n > 1e-300 else 0.0


def _power_iteration(M: np.ndarray, st: BlockStructure, b: np.ndarray, w: np.ndarray,
                     iters: int = 300, tol: float = 1e-10) -> tuple[list, np.ndarray, np.ndarray]:
    beta_old = -1.0
    a = M @ b
    for _ in range(iters):
        a = M @ b
        beta = np.linalg.norm(a)
        if beta == 0:
            break
        a = a / beta
        z = np.zeros(st.n_z, dtype=complex)
        for i, blk in enumerate(st.blocks):
            z[st.z_slice(i)] = _align(a[st.z_slice(i)], w[st.w_slice(i)], blk.is_scalar)
        w = M.conj().T @ z
        alpha = np.linalg.norm(w)
        if alpha == 0:
            break
        w = w / alpha
        b = np.zeros(st.n_w, dtype=complex)
        for i, blk in enumerate(st.blocks):
            b[st.w_slice(i)] = _align(w[st.w_slice(i)], a[st.z_slice(i)], blk.is_scalar)
        if abs(beta - beta_old) <= tol * beta:
            break
        beta_old = beta
    return _delta_from_vectors(st, a, w), b, w


def _validated_lower(M: np.ndarray, st: BlockStructure, parts: list) -> tuple[float, np.ndarray]:
    """mu >= max |lambda(M Delta)| / sigma_max(Delta) (real lambda only if real blocks exist)."""
    Delta = st.assemble(parts)
    nrm = np.linalg.norm(Delta, 2)
    if nrm == 0:
        return 0.0, Delta
    lam = np.linalg.eigvals(M @ Delta)
    if st.has_real:
        ok = np.abs(lam.imag) <= 1e-9 * np.maximum(np.abs(lam), 1e-300)
        lam = lam[ok]
        if lam.size == 0:
            return 0.0, np.zeros_like(Delta)
        k = int(np.argmax(np.abs(lam)))
        lr = float(lam[k].real)
        if lr == 0:
            return 0.0, np.zeros_like(Delta)
        return abs(lr) / nrm, Delta / lr
    k = int(np.argmax(np.abs(lam)))
    if abs(lam[k]) == 0:
        return 0.0, np.zeros_like(Delta)
    return float(abs(lam[k])) / nrm, Delta / lam[k]


def _phase_search(M: np.ndarray, st: BlockStructure, parts: list, n_theta: int = 64) -> tuple[float, np.ndarray]:
    """Mixed structures: rotate all complex blocks by a common phase until an eigenvalue of M Delta is real.

    Real blocks stay fixed (at +-1); along theta the eigenvalues move continuously,
    a sign change of Im(lambda) of a tracked eigenvalue is refined by bisection and
    gives a real eigenvalue, hence a certified lower bound |lambda| / sigma_max(Delta).
    """
    cplx = [i for i, b in enumerate(st.blocks) if not b.is_real]
    if not cplx:
        return 0.0, np.zeros((st.n_w, st.n_z), dtype=complex)

    def delta(theta: float) -> np.ndarray:
        q = list(parts)
        for i in cplx:
            q[i] = np.exp(1j * theta) * np.asarray(q[i])
        return st.assemble(q)

    def eig(theta: float) -> np.ndarray:
        return np.linalg.eigvals(M @ delta(theta))

    thetas = np.linspace(0.0, 2 * np.pi, n_theta + 1)
    lam_prev = eig(thetas[0])
    best, best_delta = 0.0, np.zeros((st.n_w, st.n_z), dtype=complex)
    for k in range(1, thetas.size):
        lam = eig(thetas[k])
        for j, lp in enumerate(lam_prev):
            if abs(lp) < 1e-12 * max(1.0, np.max(np.abs(lam_prev))):
                continue
            jn = int(np.argmin(np.abs(lam - lp)))
            ln = lam[jn]
            if np.sign(lp.imag) != np.sign(ln.imag) and lp.real * ln.real > 0:
                a, b, fa, target = thetas[k - 1], thetas[k], lp.imag, lp
                for _ in range(50):
                    mid = 0.5 * (a + b)
                    lm = eig(mid)
                    cur = lm[int(np.argmin(np.abs(lm - target)))]
                    if np.sign(cur.imag) == np.sign(fa):
                        a, fa, target = mid, cur.imag, cur
                    else:
                        b = mid
                    if abs(cur.imag) <= 1e-12 * abs(cur):
                        break
                Dm = delta(0.5 * (a + b))
                val, Dc = _validated_lower_tol(M, st, Dm, tol=1e-7)
                if val > best:
                    best, best_delta = val, Dc
        lam_prev = lam
    return best, best_delta


def _validated_lower_tol(M: np.ndarray, st: BlockStructure, Delta: np.ndarray, tol: float) -> tuple[float, np.ndarray]:
    """Certified value from a Delta with a (nearly) real eigenvalue; the small imaginary part is
    removed by scaling the complex blocks (exact: the returned Delta makes I - M Delta singular)."""
    nrm = np.linalg.norm(Delta, 2)
    lam, V = np.linalg.eig(M @ Delta)
    ok = np.abs(lam.imag) <= tol * np.maximum(np.abs(lam), 1e-300)
    if not np.any(ok) or nrm == 0:
        return 0.0, np.zeros_like(Delta)
    k = int(np.argmax(np.where(ok, np.abs(lam), -1)))
    lr = float(lam[k].real)
    # exact correction: Delta' = Delta / lambda (complex blocks absorb the residual phase, real blocks get
    # Delta/|lambda| sign(lambda)); accept only if det(I - M Delta') is numerically zero
    Dc = Delta / lr
    if abs(np.linalg.det(np.eye(M.shape[0]) - M @ Dc)) > 1e-6 * max(1.0, np.linalg.norm(M @ Dc, 2)) ** M.shape[0]:
        return 0.0, np.zeros_like(Delta)
    return abs(lr) / nrm, Dc


def lower_bound(M: np.ndarray, st: BlockStructure, rng: np.random.Generator, n_starts: int,
                warm: tuple[np.ndarray, np.ndarray] | None) -> tuple[float, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Validated lower bound of mu: power iteration from the SVD, ``warm`` and ``n_starts`` random starts.

    Returns (bound, Delta, vectors): Delta in the structure attains the bound,
    vectors warm-start the next frequency.
    """
    starts = []
    if warm is not None:
        starts.append(warm)
    U, s, Vh = np.linalg.svd(M)
    starts.append((Vh[0].conj(), U[:, 0]))
    # w lives in the w-space (n_w), b as well.
    fixed = []
    for bvec, uvec in starts:
        wv = M.conj().T @ uvec
        if np.linalg.norm(wv) == 0:
            wv = np.ones(st.n_w, dtype=complex)
        fixed.append((bvec, wv / np.linalg.norm(wv)))
    starts = fixed
    for _ in range(n_starts):
        bv = rng.standard_normal(st.n_w) + 1j * rng.standard_normal(st.n_w)
        wv = rng.standard_normal(st.n_w) + 1j * rng.standard_normal(st.n_w)
        starts.append((bv / np.linalg.norm(bv), wv / np.linalg.norm(wv)))
    best, best_delta, best_vec = 0.0, np.zeros((st.n_w, st.n_z), dtype=complex), starts[0]
    real_idx = [i for i, b in enumerate(st.blocks) if b.is_real]
    for bv, wv in starts:
        parts, bn, wn = _power_iteration(M, st, bv, wv)
        cands = [parts]
        if real_idx:
            proj = list(parts)
            for i in real_idx:
                proj[i] = float(np.sign(np.real(parts[i])) or 1.0)
            cands = [proj]
            if len(real_idx) <= 6:
                for signs in itertools.product([-1.0, 1.0], repeat=len(real_idx)):
                    c = list(parts)
                    for i, sgn in zip(real_idx, signs):
                        c[i] = sgn
                    cands.append(c)
        for c in cands:
            val, D = _validated_lower(M, st, c)
            if val > best:
                best, best_delta, best_vec = val, D, (bn, wn)
            if real_idx and len(real_idx) < len(st.blocks):
                val, D = _phase_search(M, st, c)
                if val > best:
                    best, best_delta, best_vec = val, D, (bn, wn)
    return best, best_delta, best_vec
