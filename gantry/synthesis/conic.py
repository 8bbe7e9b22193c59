"""Affine LMIs as conic data, assembled with numpy by probing (no modelling layer).

An LMI of the synthesis is an affine matrix function of the decision variables, written once as
numpy code (:mod:`gantry.synthesis.lpv.lmis`, :mod:`gantry.synthesis.pole_region`). Each LMI of a
gridded problem depends on the variables only through a few *local* values -- X(theta_i) =
sum_k f_k(theta_i) X_k, X_dot at a rate vertex, A_hat(theta_i), ... -- so
:class:`AffineLMIProgram` evaluates it on a batch of probes of its local values (zero, gamma = 1 and
every unit vector) and obtains its exact coefficient matrices,

.. math::

    F(x, \\gamma) = F_0 + \\gamma F_\\gamma + \\sum_l (L x)_l F_l ,

with L the sparse map from the global decision vector x to the local values. The probes are exact:
every coefficient is a product of one plant entry with a basis value, so zero coefficients are
exact zeros. ``F(x, gamma) <= -eps I`` becomes ``G x + s = h``, s in the PSD cone, with
``h = -F_0 - eps I - gamma F_gamma``: at a fixed gamma only h changes, so one assembly serves every
gamma of a search.

The data is handed to CVXOPT's ``conelp`` with a KKT solver that exploits the local structure
(:mod:`gantry.synthesis.sdp`), or to Clarabel (``solver="CLARABEL"``, the form
``A x + s = b`` with Clarabel's scaled upper-triangle vectors). Building the cvxpy expressions of
a GS problem and canonicalizing them took 27 % of a GS2 design (``../shared/measurements/gs_profile``,
2-5 s per problem); the assembly here takes tens of milliseconds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from gantry.errors import DimensionError

__all__ = ["AffineLMIProgram", "ConicData", "Cone", "ConicSolve", "svec", "solve_clarabel"]

_SQRT2 = math.sqrt(2.0)


def _svec_index(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns and scale of Clarabel's svec: the upper triangle in column-major order, off-diagonal
    entries times sqrt(2) (for a symmetric matrix the same entries as numpy's lower triangle row by row)."""
    r, c = np.tril_indices(m)
    return c, r, np.where(r == c, 1.0, _SQRT2)


def svec(M: np.ndarray) -> np.ndarray:
    """Clarabel's scaled upper-triangle vector of the symmetric matrices M (..., m, m) -> (..., m(m+1)/2)."""
    r, c, s = _svec_index(M.shape[-1])
    return M[..., r, c] * s


@dataclass(frozen=True)
class _Block:
    name: str
    shape: tuple[int, ...]      # leading (basis) axes, then the matrix shape
    symmetric: bool
    offset: int

    @property
    def size(self) -> int:
        if self.symmetric:
            n = self.shape[-1]
            return int(np.prod(self.shape[:-2], dtype=int)) * n * (n + 1) // 2
        return int(np.prod(self.shape, dtype=int))


def _unpack_entries(seg: np.ndarray, shape: tuple[int, ...], symmetric: bool) -> np.ndarray:
    """Decision-vector segments (B, size) -> arrays (B, *shape) (symmetric: from the upper triangle)."""
    B = seg.shape[0]
    if not symmetric:
        return seg.reshape((B,) + shape)
    n = shape[-1]
    lead = shape[:-2]
    iu = np.triu_indices(n)
    seg = seg.reshape((B,) + lead + (iu[0].size,))
    M = np.zeros((B,) + lead + (n, n))
    M[..., iu[0], iu[1]] = seg
    M[..., iu[1], iu[0]] = seg
    return M


@dataclass(frozen=True)
class Cone:
    """One constraint in local coordinates: ``F_0 + gamma F_gamma + sum_l u_l F_l``, u = L x.

    Attributes
    ----------
    kind : {"psd", "nonneg", "soc"}
    dim : int
        Matrix size (psd) or vector length.
    F : ndarray
        (m_local, dim, dim) for psd, (m_local, dim) otherwise: the coefficients of the local values
        (symmetric for psd). For nonneg/soc the constraint reads ``-F(x) in cone``.
    F0, Fg : ndarray
        Constant term (the margin included: psd ``F0 + margin I``) and coefficient of gamma.
    L : scipy.sparse.csr_matrix
        (m_local, n_variables): local values of the decision vector.
    label : str
    """

    kind: str
    dim: int
    F: np.ndarray
    F0: np.ndarray
    Fg: np.ndarray
    L: sp.csr_matrix
    label: str


@dataclass(frozen=True)
class ConicData:
    """All constraints of one program; ``cones`` in the order they were added."""

    cones: tuple[Cone, ...]
    n_variables: int

    @property
    def n_lmis(self) -> int:
        return sum(1 for c in self.cones if c.kind == "psd")

    def clarabel_form(self) -> tuple[sp.csc_matrix, np.ndarray, np.ndarray, list[tuple[str, int]]]:
        """Clarabel's A, b0, b_gamma (b = b0 - gamma b_gamma) and cones [(kind, dim)]: A x + s = b."""
        rows_A, b0, bg, kinds = [], [], [], []
        for c in self.cones:
            if c.kind == "psd":
                A_loc, f0, fg = svec(c.F), svec(c.F0), svec(c.Fg)
            else:
                A_loc, f0, fg = c.F, c.F0, c.Fg
            rows_A.append(sp.csr_matrix(A_loc.T) @ c.L)
            b0.append(-f0)
            bg.append(fg)
            kinds.append((c.kind, c.dim))
        A = sp.vstack(rows_A, format="csc") if rows_A else sp.csc_matrix((0, self.n_variables))
        return A, np.concatenate(b0), np.concatenate(bg), kinds


@dataclass(frozen=True)
class ConicSolve:
    """What one solve returned: status in the solver's words, the decision vector, gamma, effort."""

    status: str
    x: np.ndarray
    gamma: float
    iterations: int
    solve_seconds: float
    solver: str
    settings: dict[str, Any]


#: A local value of a constraint: (global block, coefficients over its leading axis), or (block, None) for a
#: block used as it is (no leading axis).
LocalMap = tuple[str, Any]


class AffineLMIProgram:
    """Decision variables and affine constraints, turned into conic data by probing local values.

    Use::

        prog = AffineLMIProgram()
        prog.variable("X", (3, n, n), symmetric=True)          # X(theta) = sum_k f_k(theta) X_k
        prog.lmi(lambda v, g: F(v["X"], g), local={"X": ("X", f_at_theta_i)}, margin=1e-8,
                 label="(4.15) at theta_i")
        data = prog.assemble()

    A constraint function receives its local values as arrays with a leading batch axis B and gamma as
    a (B, 1, 1) array; it returns (B, m, m) for an LMI ``F <= -margin I``, (B, k) for ``f >= 0``
    (``nonneg``) and (B, k + 1) for ``f_0 >= ||f_1..k||`` (``second_order``).
    """

    def __init__(self) -> None:
        self._blocks: list[_Block] = []
        self._constraints: list[tuple[str, Callable[..., np.ndarray], float, str, dict[str, LocalMap]]] = []
        self._objective: dict[str, np.ndarray] = {}

    # ---------------------------------------------------------------- variables
    @property
    def n_variables(self) -> int:
        return sum(b.size for b in self._blocks)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self._blocks)

    def variable(self, name: str, shape: Sequence[int], *, symmetric: bool = False) -> None:
        """Register a stack of matrix variables (leading axis: the basis) or a plain array; symmetric
        matrices are stored by their upper triangle."""
        if name in self.names:
            raise DimensionError(f"variable {name!r} registered twice")
        shape = tuple(int(s) for s in shape)
        if symmetric and (len(shape) != 3 or shape[-1] != shape[-2]):
            raise DimensionError(f"symmetric variable {name!r} needs the shape (K, n, n); got {shape}")
        self._blocks.append(_Block(name, shape, symmetric, self.n_variables))

    def _block(self, name: str) -> _Block:
        for b in self._blocks:
            if b.name == name:
                return b
        raise DimensionError(f"unknown variable {name!r}; registered: {list(self.names)}")

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Variables of the decision vectors x (B, n_variables) -> {name: (B, *shape)}."""
        x = np.atleast_2d(x)
        return {b.name: _unpack_entries(x[:, b.offset:b.offset + b.size], b.shape, b.symmetric)
                for b in self._blocks}

    def objective(self, name: str, coefficients: Any) -> None:
        """Set the (minimized) objective term sum(coefficients * variable) of a variable; for a symmetric
        stack (K, n, n) the coefficients are matrices C_k and the term is sum_k tr(C_k X_k)."""
        blk = self._block(name)
        C = np.broadcast_to(np.asarray(coefficients, float), blk.shape)
        if blk.symmetric:
            n = blk.shape[-1]
            iu = np.triu_indices(n)
            C = (C + np.swapaxes(C, -1, -2)) * np.where(np.eye(n, dtype=bool), 0.5, 1.0)
            C = C[..., iu[0], iu[1]]
        self._objective[name] = np.ascontiguousarray(C).ravel()

    def cost_vector(self) -> np.ndarray:
        c = np.zeros(self.n_variables)
        for blk in self._blocks:
            if blk.name in self._objective:
                c[blk.offset:blk.offset + blk.size] = self._objective[blk.name]
        return c

    # -------------------------------------------------------------- constraints
    def lmi(self, fn: Callable[[Mapping[str, np.ndarray], np.ndarray], np.ndarray], *,
            local: Mapping[str, LocalMap], margin: float = 0.0, label: str = "") -> None:
        """F(local values, gamma) <= -margin I (its symmetric part)."""
        self._constraints.append(("psd", fn, float(margin), label, dict(local)))

    def nonneg(self, fn: Callable[[Mapping[str, np.ndarray], np.ndarray], np.ndarray], *,
               local: Mapping[str, LocalMap], label: str = "") -> None:
        """f(local values, gamma) >= 0 elementwise."""
        self._constraints.append(("nonneg", fn, 0.0, label, dict(local)))

    def second_order(self, fn: Callable[[Mapping[str, np.ndarray], np.ndarray], np.ndarray], *,
                     local: Mapping[str, LocalMap], label: str = "") -> None:
        """f_0 >= ||(f_1, ..., f_k)||_2."""
        self._constraints.append(("soc", fn, 0.0, label, dict(local)))

    # ----------------------------------------------------------------- assembly
    def _local_layout(self, local: Mapping[str, LocalMap]
                      ) -> tuple[list[tuple[str, tuple[int, ...], bool, int, int]], sp.csr_matrix]:
        """The local values' layout [(name, shape, symmetric, offset, size)] and the map L (m_local x n_variables)."""
        layout, rows, cols, vals = [], [], [], []
        off = 0
        for lname, (gname, coeff) in local.items():
            blk = self._block(gname)
            if coeff is None:
                shape, size = blk.shape, blk.size
                idx = np.arange(size)
                rows.append(off + idx)
                cols.append(blk.offset + idx)
                vals.append(np.ones(size))
            else:
                shape = blk.shape[1:]
                per = blk.size // blk.shape[0]
                f = np.asarray(coeff, float).ravel()
                if f.size != blk.shape[0]:
                    raise DimensionError(f"local {lname!r} of {gname!r} needs {blk.shape[0]} coefficients; "
                                         f"got {f.size}")
                size = per
                for k in np.flatnonzero(f):
                    idx = np.arange(per)
                    rows.append(off + idx)
                    cols.append(blk.offset + k * per + idx)
                    vals.append(np.full(per, f[k]))
            layout.append((lname, shape, blk.symmetric, off, size))
            off += size
        L = sp.csr_matrix((np.concatenate(vals) if vals else np.zeros(0),
                           (np.concatenate(rows) if rows else np.zeros(0, int),
                            np.concatenate(cols) if cols else np.zeros(0, int))), shape=(off, self.n_variables))
        return layout, L

    def assemble(self) -> ConicData:
        """Probe every constraint in its local values; exact coefficients."""
        cones = []
        for kind, fn, margin, label, local in self._constraints:
            layout, L = self._local_layout(local)
            ml = L.shape[0]
            # probes: row 0 zero, row 1 gamma = 1, rows 2.. the unit vectors of the local values
            U = np.zeros((ml + 2, ml))
            U[np.arange(2, ml + 2), np.arange(ml)] = 1.0
            v = {name: _unpack_entries(U[:, off:off + size], shape, sym) for name, shape, sym, off, size in layout}
            g = np.zeros((ml + 2, 1, 1))
            g[1] = 1.0
            M = np.asarray(fn(v, g), dtype=float)
            if kind == "psd":
                if M.ndim != 3 or M.shape[1] != M.shape[2] or M.shape[0] != ml + 2:
                    raise DimensionError(f"LMI {label!r} returned shape {M.shape}; expected ({ml + 2}, m, m)")
                M = 0.5 * (M + np.swapaxes(M, 1, 2))
                F0 = M[0] + margin * np.eye(M.shape[1])
            else:
                if M.ndim != 2 or M.shape[0] != ml + 2:
                    raise DimensionError(f"constraint {label!r} returned shape {M.shape}; expected ({ml + 2}, k)")
                M = -M
                F0 = M[0]
            cones.append(Cone(kind=kind, dim=M.shape[1], F=M[2:] - M[0], F0=F0, Fg=M[1] - M[0], L=L, label=label))
        return ConicData(cones=tuple(cones), n_variables=self.n_variables)


def solve_clarabel(data: ConicData, c: np.ndarray, *, gamma: float | None, settings: Mapping[str, Any],
                   minimize_gamma: bool = False, gamma_cost: float = 1.0) -> ConicSolve:
    """One Clarabel solve: with ``minimize_gamma`` gamma is an extra variable (cost ``gamma_cost``),
    otherwise fixed at ``gamma``. The status is Clarabel's own; the caller decides what to accept."""
    import clarabel

    A, b0, bg, kinds = data.clarabel_form()
    s = clarabel.DefaultSettings()
    s.verbose = False
    for k, val in settings.items():
        setattr(s, k, val)
    if minimize_gamma:
        A = sp.hstack([A, sp.csc_matrix(bg[:, None])], format="csc")
        b, q = b0, np.concatenate([c, [gamma_cost]])
    else:
        b, q = b0 - float(gamma) * bg, np.asarray(c, float)
    # a variable that enters no constraint and no cost (a basis term that vanishes on the grid) is 0
    used = (A.getnnz(axis=0) > 0) | (q != 0)
    A_used = A[:, used] if not used.all() else A
    make = {"psd": clarabel.PSDTriangleConeT, "nonneg": clarabel.NonnegativeConeT, "soc": clarabel.SecondOrderConeT}
    t0 = time.perf_counter()
    sol = clarabel.DefaultSolver(sp.csc_matrix((A_used.shape[1], A_used.shape[1])),
                                 np.ascontiguousarray(q[used], float), A_used, np.ascontiguousarray(b, float),
                                 [make[k](m) for k, m in kinds], s).solve()
    elapsed = time.perf_counter() - t0
    x = np.zeros(A.shape[1])
    x[used] = np.asarray(sol.x, dtype=float)
    g = float(x[-1]) if minimize_gamma else float(gamma)
    status = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate", "PrimalInfeasible": "infeasible",
              "AlmostPrimalInfeasible": "infeasible_inaccurate"}.get(str(sol.status), str(sol.status))
    return ConicSolve(status=status, x=x[:data.n_variables], gamma=g, iterations=int(sol.iterations),
                      solve_seconds=elapsed, solver="CLARABEL", settings=dict(settings))
