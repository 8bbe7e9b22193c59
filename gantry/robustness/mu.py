"""Structured singular value bounds (Namerikawa Section 2.3.1, (2.32)-(2.42)).

.. math::

    \\max_{Q \\in \\mathbf{Q}} \\rho(QM) \\le \\mu_{\\mathbf{\\Delta}}(M)
    \\le \\inf_{D \\in \\mathbf{D}} \\bar\\sigma(DMD^{-1})            \\qquad (2.42)

Upper bound
    ``method="fast"``: Osborne balancing of the block-norm matrix, then BFGS on
    :math:`\\bar\\sigma(T_L M T_R^{-1})` with the analytic gradient (scalar
    scales ``d I`` for full and 1x1 scalar blocks, a full invertible ``T`` for
    repeated scalar blocks, whose Hermitian ``D = T^* T`` is the scaling of
    (2.37)). Real blocks are treated as complex here (a valid but more
    conservative bound).

    ``method="lmi"``: the convex (D, G) bound of Fan, Tits and Doyle (1991),
    :math:`M^* D M + j(GM - M^* G) - \\beta^2 D \\preceq 0`, with G-scalings on
    the real blocks, solved by bisection on beta with cvxpy/Clarabel. It is
    exact for the convex bound and lower than the fast bound when real blocks
    are present; it is slower (about 0.3-1 s per matrix).

Lower bound
    The power iteration of Packard and Doyle (1988) for complex blocks, from
    several starts. Every lower bound returned is *validated*: a Delta in the
    structure is built and ``rho(M Delta) / sigma_max(Delta)`` is reported
    (for real blocks only real eigenvalues count), so it is always a true lower
    bound. For real blocks the iteration is run as if complex and projected to
    the vertices (sign of the real part, or all sign patterns when there are
    few real blocks); with complex blocks present, these are then rotated by a
    common phase until an eigenvalue crosses the real axis. The real lower
    bound can be loose (real mu is discontinuous in frequency, and is zero
    wherever no real eigenvalue exists).
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field
from typing import Literal, Sequence

import numpy as np
import scipy.optimize as so

from gantry._validate import require_int_at_least, require_one_of
from gantry.errors import DimensionError, SolverError
from gantry.systems.freqresp import freqresp
from gantry.robustness.uncertainty import BlockStructure

UpperMethod = Literal["fast", "lmi"]


@dataclass(frozen=True)
class MuBounds:
    """Bounds on mu of one constant matrix (2.42).

    Attributes
    ----------
    upper, lower : float
        Upper and lower bounds, ``lower <= mu <= upper``.
    d_scales : ndarray
        Per-block scale magnitudes |d_i| of the optimal ``T_L M T_R^{-1}`` (the
        scalar, or for a repeated block the geometric mean of the singular
        values of ``T``), normalized so the last block is 1. Used by D-K.
    delta : ndarray
        The perturbation that certifies the lower bound (``det(I - M delta) = 0``,
        ``sigma_max(delta) = 1/lower``); zeros if lower = 0.
    method : str
        Upper-bound method used.
    """

    upper: float
    lower: float
    d_scales: np.ndarray
    delta: np.ndarray
    method: str


@dataclass(frozen=True)
class MuSweep:
    """mu bounds over a frequency grid (Theorem 2.6, (2.50)).

    Attributes
    ----------
    omega : ndarray
        Frequencies [rad/s].
    upper, lower : ndarray
        Bounds at each frequency.
    d_scales : ndarray
        (len(omega), n_blocks) scale magnitudes for D-fitting.
    peak_upper, omega_peak : float
        sup over the grid of the upper bound and its frequency.
    peak_lower, omega_peak_lower : float
        sup over the grid of the lower bound and its frequency.
    margin : float
        Robust stability margin 1/peak_upper (guaranteed): every structured
        perturbation with ||Delta||_inf < margin is tolerated.
    margin_upper : float
        1/peak_lower: some perturbation of this size destabilizes (inf if 0).
    method : str
        Upper-bound method.
    """

    omega: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    d_scales: np.ndarray
    peak_upper: float
    omega_peak: float
    peak_lower: float
    omega_peak_lower: float
    margin: float
    margin_upper: float
    method: str


# --------------------------------------------------------------------------- scaling bookkeeping
@dataclass
class _Scaling:
    structure: BlockStructure
    kinds: list[str] = field(default_factory=list)   # "d" (scalar) or "T" (full matrix)
    offsets: list[int] = field(default_factory=list)
    n_par: int = 0

    @classmethod
    def build(cls, st: BlockStructure) -> "_Scaling":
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


def _osborne(M: np.ndarray, sc: _Scaling, x: np.ndarray, iters: int = 30) -> np.ndarray:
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


def _init_T(M: np.ndarray, sc: _Scaling, x: np.ndarray) -> np.ndarray:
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


def _upper_fast(M: np.ndarray, st: BlockStructure, x_start: np.ndarray | None = None,
                maxiter: int = 200) -> tuple[float, np.ndarray]:
    sc = _Scaling.build(st)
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


def _lmi_upper(M: np.ndarray, st: BlockStructure, lo: float, hi: float, *, tol: float = 1e-5,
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


# --------------------------------------------------------------------------- lower bound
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


def _lower(M: np.ndarray, st: BlockStructure, rng: np.random.Generator, n_starts: int,
           warm: tuple[np.ndarray, np.ndarray] | None) -> tuple[float, np.ndarray, tuple[np.ndarray, np.ndarray]]:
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


# --------------------------------------------------------------------------- public API
def mu_bounds(M: np.ndarray, structure: BlockStructure, *, method: UpperMethod = "fast",
              n_starts: int = 4, seed: int = 0, tol: float = 1e-5) -> MuBounds:
    """Upper and lower bounds of mu_Delta(M) (2.32), (2.41)-(2.42).

    Parameters
    ----------
    M : (n_z, n_w) complex array
        The matrix seen by the perturbation (w = Delta z).
    structure : BlockStructure
        The block structure (2.29).
    method : {"fast", "lmi"}
        Upper bound: D-scaling by Osborne + BFGS (real blocks as complex), or the
        convex D,G-scaling LMI (G-scalings on real blocks) by bisection.
    n_starts : int
        Random starts of the power iteration (in addition to the SVD start).
    seed : int
        Seed of the random starts (results are reproducible).
    tol : float
        Relative bisection tolerance of the LMI bound.

    Returns
    -------
    MuBounds
    """
    require_one_of("method", method, ("fast", "lmi"))
    require_int_at_least("n_starts", n_starts, 0)
    M = structure.check_matrix(M)
    rng = np.random.default_rng(seed)
    lower, delta, _ = _lower(M, structure, rng, n_starts, None)
    upper, x = _upper_fast(M, structure)
    sc = _Scaling.build(structure)
    if method == "lmi":
        upper = _lmi_upper(M, structure, lower, upper, tol=tol)
    upper = max(upper, lower)
    return MuBounds(upper=float(upper), lower=float(lower), d_scales=sc.magnitudes(x),
                    delta=delta, method=method)


def mu_sweep(sys_or_response, structure: BlockStructure, omega: Sequence[float] | np.ndarray, *,
             method: UpperMethod = "fast", n_starts: int = 1, seed: int = 0,
             lower: bool = True, refine: int = 3) -> MuSweep:
    """mu bounds of a stable system's frequency response over ``omega`` (Theorem 2.6, (2.50)).

    Parameters
    ----------
    sys_or_response : control.StateSpace or ndarray
        The closed loop M(s) seen by Delta (inputs w, outputs z), or a
        precomputed response of shape (len(omega), n_z, n_w).
    structure : BlockStructure
        Block structure of Delta.
    omega : array
        Frequencies [rad/s], > 0 recommended (0 is allowed).
    method : {"fast", "lmi"}
        Upper-bound method at each frequency (see :func:`mu_bounds`).
    n_starts : int
        Extra random starts of the power iteration per frequency (the previous
        frequency's vectors are always used as a warm start).
    lower : bool
        Compute the lower bound (power iteration) too.
    refine : int
        Number of the highest local maxima of the upper bound refined by a bounded
        scalar search between their grid neighbours (only when a system, not a
        response array, is given). Sharp peaks of lightly damped modes are
        otherwise missed by a grid. ``peak_upper``/``omega_peak`` then come from
        the refined values; the arrays stay on the grid.

    Returns
    -------
    MuSweep
    """
    require_one_of("method", method, ("fast", "lmi"))
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0:
        raise DimensionError(f"omega must be a non-empty 1-D array; got shape {w.shape}.")
    R = sys_or_response if isinstance(sys_or_response, np.ndarray) else freqresp(sys_or_response, w)
    if R.shape[0] != w.size:
        raise DimensionError(f"Response has {R.shape[0]} frequencies, omega has {w.size}.")
    rng = np.random.default_rng(seed)
    sc = _Scaling.build(structure)
    up = np.zeros(w.size)
    lo = np.zeros(w.size)
    ds = np.zeros((w.size, len(structure.blocks)))
    x_prev = None
    warm = None
    for k in range(w.size):
        M = structure.check_matrix(R[k])
        if lower:
            lo[k], _, warm = _lower(M, structure, rng, n_starts, warm)
        u, x_prev = _upper_fast(M, structure, x_prev)
        if method == "lmi":
            u = _lmi_upper(M, structure, lo[k], u)
        up[k] = max(u, lo[k])
        ds[k] = sc.magnitudes(x_prev)
    ku = int(np.argmax(up))
    kl = int(np.argmax(lo))
    pu, pl = float(up[ku]), float(lo[kl])
    wpk = float(w[ku])
    if refine > 0 and not isinstance(sys_or_response, np.ndarray) and w.size >= 3:
        import scipy.optimize as so_

        interior = [k for k in range(1, w.size - 1) if up[k] >= up[k - 1] and up[k] >= up[k + 1]]
        interior.sort(key=lambda k: -up[k])

        def neg_upper(x: float) -> float:
            Mx = structure.check_matrix(freqresp(sys_or_response, [x])[0])
            return -_upper_fast(Mx, structure)[0]

        for k in interior[:refine]:
            a, b = float(w[k - 1]), float(w[k + 1])
            r = so_.minimize_scalar(neg_upper, bounds=(a, b), method="bounded", options={"xatol": 1e-6 * b})
            if -r.fun > pu:
                pu, wpk = float(-r.fun), float(r.x)
    return MuSweep(omega=w, upper=up, lower=lo, d_scales=ds, peak_upper=pu, omega_peak=wpk,
                   peak_lower=pl, omega_peak_lower=float(w[kl]),
                   margin=(1.0 / pu if pu > 0 else np.inf), margin_upper=(1.0 / pl if pl > 0 else np.inf),
                   method=method)
