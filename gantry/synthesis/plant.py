"""The generalized plant (4.1)/(4.12) with named signals.

.. math::

    \\dot x = A x + B_1 w + B_2 u, \\quad
    z = C_1 x + D_{11} w + D_{12} u, \\quad
    y = C_2 x + D_{21} w + D_{22} u

A :class:`GeneralizedPlant` knows which signals are exogenous inputs ``w``,
control inputs ``u``, performance outputs ``z`` and measurements ``y``, so no
caller passes ``nmeas, ncon`` by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from gantry.errors import DimensionError, StabilizabilityError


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


@dataclass(frozen=True)
class GeneralizedPlant:
    """A generalized plant (4.1) with named w, u, z, y signals.

    Empty blocks may be given as ``None`` (zero of the right size), except
    ``A``, ``B1``, ``B2``, ``C1``, ``C2`` which fix the dimensions.
    """

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    C1: np.ndarray
    C2: np.ndarray
    D11: np.ndarray | None = None
    D12: np.ndarray | None = None
    D21: np.ndarray | None = None
    D22: np.ndarray | None = None
    w_names: tuple[str, ...] | None = None
    u_names: tuple[str, ...] | None = None
    z_names: tuple[str, ...] | None = None
    y_names: tuple[str, ...] | None = None
    state_names: tuple[str, ...] | None = None
    name: str = "P"
    _checked: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        A = _as2d("A", self.A)
        n = A.shape[0]
        if A.shape != (n, n):
            raise DimensionError(f"A must be square; got shape {A.shape}.")
        B1 = _as2d("B1", self.B1, rows=n)
        B2 = _as2d("B2", self.B2, rows=n)
        C1 = _as2d("C1", self.C1, cols=n)
        C2 = _as2d("C2", self.C2, cols=n)
        nw, nu, nz, ny = B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
        zero = lambda r, c: np.zeros((r, c))  # noqa: E731
        D11 = zero(nz, nw) if self.D11 is None else _as2d("D11", self.D11, nz, nw)
        D12 = zero(nz, nu) if self.D12 is None else _as2d("D12", self.D12, nz, nu)
        D21 = zero(ny, nw) if self.D21 is None else _as2d("D21", self.D21, ny, nw)
        D22 = zero(ny, nu) if self.D22 is None else _as2d("D22", self.D22, ny, nu)
        for label, M in (("A", A), ("B1", B1), ("B2", B2), ("C1", C1), ("C2", C2),
                         ("D11", D11), ("D12", D12), ("D21", D21), ("D22", D22)):
            if not np.all(np.isfinite(M)):
                raise DimensionError(f"{label} contains non-finite entries.")
        set_ = object.__setattr__
        for label, M in (("A", A), ("B1", B1), ("B2", B2), ("C1", C1), ("C2", C2),
                         ("D11", D11), ("D12", D12), ("D21", D21), ("D22", D22)):
            M.setflags(write=False)
            set_(self, label, M)
        set_(self, "w_names", _names("w", self.w_names, nw, "w_names"))
        set_(self, "u_names", _names("u", self.u_names, nu, "u_names"))
        set_(self, "z_names", _names("z", self.z_names, nz, "z_names"))
        set_(self, "y_names", _names("y", self.y_names, ny, "y_names"))
        set_(self, "state_names", _names("x", self.state_names, n, "state_names"))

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

    def to_statespace(self):
        """Return a ``control.StateSpace`` with inputs [w; u] and outputs [z; y]."""
        import control

        A, B, C, D = self.packed()
        return control.ss(A, B, C, D, inputs=list(self.w_names + self.u_names),
                          outputs=list(self.z_names + self.y_names),
                          states=list(self.state_names), name=self.name)

    @classmethod
    def from_statespace(cls, sys, *, nw: int | None = None, nu: int | None = None,
                        nz: int | None = None, ny: int | None = None,
                        w: Sequence[str] | None = None, u: Sequence[str] | None = None,
                        z: Sequence[str] | None = None, y: Sequence[str] | None = None,
                        name: str = "P", states: Sequence[str] | None = None) -> "GeneralizedPlant":
        """Split a state-space system with inputs [w; u], outputs [z; y].

        Either counts (``nw``, ``nu``, ``nz``, ``ny``) or signal-name lists that
        match ``sys.input_labels`` / ``sys.output_labels`` select the partition.
        """
        A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
        in_labels = list(getattr(sys, "input_labels", [f"in{i}" for i in range(B.shape[1])]))
        out_labels = list(getattr(sys, "output_labels", [f"out{i}" for i in range(C.shape[0])]))

        def pick(labels: list[str], first: Sequence[str] | None, second: Sequence[str] | None,
                 n_first: int | None, n_second: int | None, what: str) -> tuple[list[int], list[int]]:
            if first is not None or second is not None:
                first = list(first or [])
                second = list(second or [])
                missing = [s for s in first + second if s not in labels]
                if missing:
                    raise DimensionError(f"{what}: unknown signals {missing}; available: {labels}.")
                return [labels.index(s) for s in first], [labels.index(s) for s in second]
            if n_first is None and n_second is None:
                raise DimensionError(f"{what}: give signal names or counts.")
            total = len(labels)
            n_first = total - n_second if n_first is None else n_first
            return list(range(n_first)), list(range(n_first, total))

        iw, iu = pick(in_labels, w, u, nw, nu, "inputs")
        iz, iy = pick(out_labels, z, y, nz, ny, "outputs")
        return cls(A=A, B1=B[:, iw], B2=B[:, iu], C1=C[iz, :], C2=C[iy, :],
                   D11=D[np.ix_(iz, iw)], D12=D[np.ix_(iz, iu)],
                   D21=D[np.ix_(iy, iw)], D22=D[np.ix_(iy, iu)],
                   w_names=tuple(in_labels[i] for i in iw), u_names=tuple(in_labels[i] for i in iu),
                   z_names=tuple(out_labels[i] for i in iz), y_names=tuple(out_labels[i] for i in iy),
                   state_names=None if states is None else tuple(states), name=name)

    # structure checks ---------------------------------------------------------
    def without_D22(self) -> "GeneralizedPlant":
        """The same plant with ``D22 = 0`` (synthesis is done for it, and the
        controller is then corrected with :func:`gantry.synthesis.verify.absorb_D22`)."""
        import dataclasses

        return dataclasses.replace(self, D22=np.zeros((self.ny, self.nu)))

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
        from gantry.synthesis.scaling import balance_states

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
                **{k: getattr(self, k).tolist() for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")}}


def _fmt_modes(modes: list[complex]) -> str:
    return "[" + ", ".join(f"{m.real:.4g}{m.imag:+.4g}j" if m.imag else f"{m.real:.4g}" for m in modes) + "]"
