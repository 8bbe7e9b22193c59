"""The generalized plant (4.1)/(4.12): a ``control.StateSpace`` whose signals are grouped into w, u, z, y.

.. math::

    \\dot x = A x + B_1 w + B_2 u, \\quad
    z = C_1 x + D_{11} w + D_{12} u, \\quad
    y = C_2 x + D_{21} w + D_{22} u

A :class:`GeneralizedPlant` is a partitioned view of one python-control
state-space system (like MATLAB's InputGroup / OutputGroup): it knows which
inputs are exogenous (``w``) and which are control inputs (``u``), which outputs
are performance outputs (``z``) and which are measurements (``y``), so no caller
passes ``nmeas, ncon`` by hand. The nine blocks ``A, B1, ..., D22`` are
read-only views of that system's matrices.
"""

from __future__ import annotations

from typing import Sequence

import control
import numpy as np

from gantry.errors import DimensionError, StabilizabilityError
from gantry.systems.balance import balance_states

__all__ = ["GeneralizedPlant", "BLOCKS"]

#: The nine blocks of (4.1), in the order of :meth:`GeneralizedPlant.from_matrices`.
BLOCKS = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")


def _as2d(name: str, M: object, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    a = np.atleast_2d(np.asarray(M, dtype=float))
    if a.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix; got an array of shape {a.shape}.")
    if rows is not None and a.shape[0] != rows:
        raise DimensionError(f"{name} must have {rows} rows; got shape {a.shape}.")
    if cols is not None and a.shape[1] != cols:
        raise DimensionError(f"{name} must have {cols} columns; got shape {a.shape}.")
    return a


def _names(prefix: str, given: Sequence[str] | None, count: int, what: str) -> tuple[str, ...]:
    if given is None:
        return tuple(f"{prefix}{i + 1}" for i in range(count))
    given = tuple(given)
    if len(given) != count:
        raise DimensionError(f"{what}: expected {count} names, got {len(given)}: {list(given)}.")
    if len(set(given)) != len(given):
        raise DimensionError(f"{what}: names must be unique, got {list(given)}.")
    return given


def _readonly(M: np.ndarray) -> np.ndarray:
    out = np.array(M, dtype=float)
    out.setflags(write=False)
    return out


class GeneralizedPlant:
    """A generalized plant (4.1): one ``control.StateSpace`` with named w, u, z, y groups.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system with named inputs and outputs.
    w, u : sequence of str
        Input names of the exogenous inputs and of the control inputs; together
        they must be all inputs of ``sys`` (any order: the view is ordered [w; u]).
    z, y : sequence of str
        Output names of the performance outputs and of the measurements (all
        outputs of ``sys``; the view is ordered [z; y]).
    name : str, optional
        Default: the name of ``sys``.

    Attributes
    ----------
    sys : control.StateSpace
        Inputs [w; u], outputs [z; y], named.
    A, B1, B2, C1, C2, D11, D12, D21, D22 : ndarray
        The blocks of (4.1) (read-only).
    w_names, u_names, z_names, y_names, state_names : tuple of str
    name : str

    Raises
    ------
    DimensionError
        Unknown or repeated signal names, a partition that misses a signal, non-finite matrices.
    """

    def __init__(self, sys: control.StateSpace, *, w: Sequence[str], u: Sequence[str], z: Sequence[str],
                 y: Sequence[str], name: str | None = None) -> None:
        ins, outs = list(sys.input_labels), list(sys.output_labels)
        w, u, z, y = (list(s) for s in (w, u, z, y))
        for what, part, labels in (("inputs", w + u, ins), ("outputs", z + y, outs)):
            unknown = [s for s in part if s not in labels]
            if unknown:
                raise DimensionError(f"{what}: unknown signals {unknown}; available: {labels}.")
            if len(set(part)) != len(part):
                raise DimensionError(f"{what}: signals appear more than once: {part}.")
            if len(part) != len(labels):
                raise DimensionError(f"{what}: the groups {part} must cover all signals {labels}.")
        A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
        n = A.shape[0]
        iu = [ins.index(s) for s in w + u]
        iy = [outs.index(s) for s in z + y]
        B, D = B.reshape(n, len(ins))[:, iu], D[np.ix_(iy, iu)]
        C = C.reshape(len(outs), n)[iy, :]
        for label, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise DimensionError(f"{label} contains non-finite entries.")
        nw, nz = len(w), len(z)
        self.name = sys.name if name is None else name
        states = list(sys.state_labels) if n else []
        self.sys = sys if (iu == list(range(len(ins))) and iy == list(range(len(outs)))) else control.ss(
            A, B, C, D, inputs=w + u, outputs=z + y, states=states, name=self.name)
        self.w_names, self.u_names, self.z_names, self.y_names = (tuple(s) for s in (w, u, z, y))
        self.state_names = tuple(states)
        self.A = _readonly(A)
        self.B1, self.B2 = _readonly(B[:, :nw]), _readonly(B[:, nw:])
        self.C1, self.C2 = _readonly(C[:nz, :]), _readonly(C[nz:, :])
        self.D11, self.D12 = _readonly(D[:nz, :nw]), _readonly(D[:nz, nw:])
        self.D21, self.D22 = _readonly(D[nz:, :nw]), _readonly(D[nz:, nw:])

    def __repr__(self) -> str:
        return (f"GeneralizedPlant({self.name!r}, n={self.n}, w={list(self.w_names)}, u={list(self.u_names)}, "
                f"z={list(self.z_names)}, y={list(self.y_names)})")

    # construction -----------------------------------------------------------
    @classmethod
    def from_matrices(cls, A: object, B1: object, B2: object, C1: object, C2: object, D11: object = None,
                      D12: object = None, D21: object = None, D22: object = None, *,
                      w: Sequence[str] | None = None, u: Sequence[str] | None = None,
                      z: Sequence[str] | None = None, y: Sequence[str] | None = None,
                      states: Sequence[str] | None = None, name: str = "P") -> "GeneralizedPlant":
        """A plant from the nine blocks of (4.1); empty D blocks may be ``None`` (zero).

        ``A, B1, B2, C1, C2`` fix the dimensions; signal names default to
        ``w1.., u1.., z1.., y1..`` and state names to ``x1..``.
        """
        A = _as2d("A", A)
        n = A.shape[0]
        if A.shape != (n, n):
            raise DimensionError(f"A must be square; got shape {A.shape}.")
        B1, B2 = _as2d("B1", B1, rows=n), _as2d("B2", B2, rows=n)
        C1, C2 = _as2d("C1", C1, cols=n), _as2d("C2", C2, cols=n)
        nw, nu, nz, ny = B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
        blocks = {}
        for label, M, r, c in (("D11", D11, nz, nw), ("D12", D12, nz, nu), ("D21", D21, ny, nw),
                               ("D22", D22, ny, nu)):
            blocks[label] = np.zeros((r, c)) if M is None else _as2d(label, M, r, c)
        for label, M in (("A", A), ("B1", B1), ("B2", B2), ("C1", C1), ("C2", C2), *blocks.items()):
            if not np.all(np.isfinite(M)):
                raise DimensionError(f"{label} contains non-finite entries.")
        w = _names("w", w, nw, "w")
        u = _names("u", u, nu, "u")
        z = _names("z", z, nz, "z")
        y = _names("y", y, ny, "y")
        for what, part in (("inputs", w + u), ("outputs", z + y)):
            if len(set(part)) != len(part):
                raise DimensionError(f"{what}: names must be unique across groups, got {list(part)}.")
        states = _names("x", states, n, "states")
        sys = control.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]),
                         np.block([[blocks["D11"], blocks["D12"]], [blocks["D21"], blocks["D22"]]]),
                         inputs=list(w + u), outputs=list(z + y), states=list(states), name=name)
        return cls(sys, w=w, u=u, z=z, y=y, name=name)

    @classmethod
    def from_counts(cls, sys: control.StateSpace, *, nu: int, ny: int, name: str | None = None) -> "GeneralizedPlant":
        """The view of a system whose last ``nu`` inputs are u and last ``ny`` outputs are y.

        The convention of ``control.hinfsyn`` and MATLAB's ``hinfsyn(P, nmeas, ncon)``, for systems
        built elsewhere; gantry's own plants are built with named groups.
        """
        ins, outs = list(sys.input_labels), list(sys.output_labels)
        if not (0 <= nu <= len(ins) and 0 <= ny <= len(outs)):
            raise DimensionError(f"from_counts: nu={nu}, ny={ny} do not fit a system with {len(ins)} inputs and "
                                 f"{len(outs)} outputs.")
        return cls(sys, w=ins[:len(ins) - nu], u=ins[len(ins) - nu:], z=outs[:len(outs) - ny],
                   y=outs[len(outs) - ny:], name=name)

    def with_matrices(self, **blocks: object) -> "GeneralizedPlant":
        """The same signals and states with some of the nine blocks replaced (e.g. ``D22=0``)."""
        unknown = sorted(set(blocks) - set(BLOCKS))
        if unknown:
            raise DimensionError(f"with_matrices: unknown blocks {unknown}; allowed: {list(BLOCKS)}.")
        mats = {k: blocks.get(k, getattr(self, k)) for k in BLOCKS}
        return GeneralizedPlant.from_matrices(**mats, w=self.w_names, u=self.u_names, z=self.z_names,
                                              y=self.y_names, states=self.state_names, name=self.name)

    # dimensions -------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    @property
    def nw(self) -> int:
        """Number of exogenous inputs w."""
        return self.B1.shape[1]

    @property
    def nu(self) -> int:
        """Number of control inputs u."""
        return self.B2.shape[1]

    @property
    def nz(self) -> int:
        """Number of performance outputs z."""
        return self.C1.shape[0]

    @property
    def ny(self) -> int:
        """Number of measurements y."""
        return self.C2.shape[0]

    # views ------------------------------------------------------------------
    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return (A, B, C, D) with B = [B1 B2], C = [C1; C2], D = [[D11 D12]; [D21 D22]]."""
        B = np.hstack([self.B1, self.B2])
        C = np.vstack([self.C1, self.C2])
        D = np.block([[self.D11, self.D12], [self.D21, self.D22]])
        return self.A, B, C, D

    def to_statespace(self) -> control.StateSpace:
        """The ``control.StateSpace`` with inputs [w; u] and outputs [z; y] (this view's system)."""
        return self.sys

    def without_D22(self) -> "GeneralizedPlant":
        """The same plant with ``D22 = 0`` (synthesis is done for it, and the controller is then corrected with
        :func:`gantry.synthesis.verify.absorb_D22`)."""
        return self.with_matrices(D22=np.zeros((self.ny, self.nu)))

    # structure checks ---------------------------------------------------------
    def unstable_hidden_modes(self, *, tol: float = 1e-9) -> tuple[list[complex], list[complex]]:
        """Eigenvalues of A with Re >= 0 that u cannot control / y cannot see.

        Popov-Belevitch-Hautus test on a state-balanced copy: an eigenvalue
        ``lam`` with ``Re lam >= -tol * max(1, |lam|)`` is uncontrollable from u
        if ``sigma_min([A - lam I, B2]) <= tol * ||[A B2]||`` (unobservable
        from y likewise with ``[A - lam I; C2]``).

        Returns
        -------
        uncontrollable, unobservable : list of complex
        """
        n = self.n
        if n == 0:
            return [], []
        _, B, C, _ = self.packed()
        t = balance_states(self.A, B, C)
        ti = 1.0 / t
        A = ti[:, None] * self.A * t[None, :]
        B2 = ti[:, None] * self.B2
        C2 = self.C2 * t[None, :]
        lams = np.linalg.eigvals(A)
        bad_c: list[complex] = []
        bad_o: list[complex] = []
        nb = max(float(np.linalg.norm(np.hstack([A, B2]), 2)), 1e-300)
        no = max(float(np.linalg.norm(np.vstack([A, C2]), 2)), 1e-300)
        for lam in lams:
            if lam.real < -tol * max(1.0, abs(lam)):
                continue
            if lam.imag < 0:
                continue
            Ml = A - lam * np.eye(n)
            sc = np.linalg.svd(np.hstack([Ml, B2]), compute_uv=False)
            so = np.linalg.svd(np.vstack([Ml, C2]), compute_uv=False)
            if sc.size < n or sc[n - 1] <= tol * nb:
                bad_c.append(complex(lam))
            if so.size < n or so[n - 1] <= tol * no:
                bad_o.append(complex(lam))
        return bad_c, bad_o

    def check_stabilizable_detectable(self, *, tol: float = 1e-9) -> None:
        """Raise StabilizabilityError unless (A, B2) is stabilizable and (C2, A) detectable.

        A necessary condition for Theorems 4.1/4.2 to have a solution.
        """
        bad_c, bad_o = self.unstable_hidden_modes(tol=tol)
        msgs = []
        if bad_c:
            msgs.append(f"(A, B2) is not stabilizable: the modes {_fmt_modes(bad_c)} with Re >= 0 "
                        f"cannot be moved by the control inputs u = {list(self.u_names)}")
        if bad_o:
            msgs.append(f"(C2, A) is not detectable: the modes {_fmt_modes(bad_o)} with Re >= 0 "
                        f"are not seen by the measurements y = {list(self.y_names)}")
        if msgs:
            raise StabilizabilityError(f"{self.name}: " + "; ".join(msgs) + ".")

    def rank_D12_D21(self) -> tuple[float, float]:
        """Relative smallest singular values of D12 (column rank) and D21 (row rank).

        ``sigma_min(D12) / max(1, ||[C1 D12]||)`` and likewise for D21 with
        ``[B1; D21]``; 0 when the matrix is rank deficient by shape.
        """
        def rel(M: np.ndarray, ref: np.ndarray, k: int) -> float:
            if k == 0:
                return 1.0
            s = np.linalg.svd(M, compute_uv=False)
            if s.size < k:
                return 0.0
            return float(s[k - 1] / max(1.0, float(np.linalg.norm(ref, 2))))
        r12 = rel(self.D12, np.hstack([self.C1, self.D12]), self.nu)
        r21 = rel(self.D21.T, np.vstack([self.B1, self.D21]), self.ny)
        return r12, r21

    def is_regular(self, *, tol: float = 1e-8) -> bool:
        """True if D12 has full column rank and D21 full row rank (relative ``tol``)."""
        r12, r21 = self.rank_D12_D21()
        return r12 > tol and r21 > tol

    def to_record(self) -> dict:
        """JSON-able dict: sizes, signal names and matrices."""
        return {"name": self.name, "n": self.n, "nw": self.nw, "nu": self.nu, "nz": self.nz, "ny": self.ny,
                "w": list(self.w_names), "u": list(self.u_names), "z": list(self.z_names),
                "y": list(self.y_names), "states": list(self.state_names),
                **{k: getattr(self, k).tolist() for k in BLOCKS}}


def _fmt_modes(modes: list[complex]) -> str:
    return "[" + ", ".join(f"{m.real:.4g}{m.imag:+.4g}j" if m.imag else f"{m.real:.4g}" for m in modes) + "]"
