"""Uncertainty blocks and block structures for mu analysis (Namerikawa (2.29), (2.53), (4.19)).

A block structure is a named, ordered list of blocks

.. math::

    \\mathbf{\\Delta} = \\{\\mathrm{diag}[\\delta_1 I_{r_1}, \\dots, \\delta_S I_{r_S},
    \\Delta_1, \\dots, \\Delta_F]\\}

with three kinds of block:

``complex_scalar``
    :math:`\\delta I_r`, :math:`\\delta \\in \\mathbb{C}` (repeated ``r`` times).
``real_scalar``
    :math:`\\delta I_r`, :math:`\\delta \\in [-1, 1]` real (parametric uncertainty (2.59), (4.22)).
``complex_full``
    :math:`\\Delta_j \\in \\mathbb{C}^{p \\times q}` (unmodelled dynamics, the performance block (2.54)).

Convention (signal sizes): the perturbation closes ``w = Delta z``. A block of
``rows`` x ``cols`` maps ``cols`` z-channels to ``rows`` w-channels, so the
matrix ``M`` seen by Delta (from w to z) has ``sum(cols)`` rows and
``sum(rows)`` columns, and ``M @ Delta`` is square.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Literal, Sequence

import numpy as np

from gantry._validate import require_int_at_least
from gantry.errors import ConfigError, DimensionError

BlockKind = Literal["complex_scalar", "real_scalar", "complex_full"]
_KINDS = ("complex_scalar", "real_scalar", "complex_full")


@dataclass(frozen=True)
class UncertainBlock:
    """One block of a structure (2.29).

    Attributes
    ----------
    name : str
        Identifier used in reports (e.g. ``"k"``, ``"perf"``).
    kind : {"complex_scalar", "real_scalar", "complex_full"}
        Block type.
    size : int
        Repetition ``r`` of a scalar block, or the number of rows ``p`` (w side)
        of a full block.
    cols : int or None
        Columns ``q`` (z side) of a full block; ``None`` means square. Must be
        ``None`` for scalar blocks.
    """

    name: str
    kind: BlockKind
    size: int = 1
    cols: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"The 'name' of an uncertainty block must be a non-empty string. Got {self.name!r} instead.")
        if self.kind not in _KINDS:
            raise ConfigError(f"The 'kind' of block {self.name!r} must be one of {list(_KINDS)}. Got {self.kind!r} instead.")
        require_int_at_least(f"{self.name}.size", self.size, 1)
        if self.cols is not None:
            if self.kind != "complex_full":
                raise ConfigError(
                    f"The 'cols' of block {self.name!r} must be None for a scalar block. Got {self.cols!r} instead.")
            require_int_at_least(f"{self.name}.cols", self.cols, 1)

    @property
    def is_scalar(self) -> bool:
        """True for (repeated) scalar blocks."""
        return self.kind != "complex_full"

    @property
    def is_real(self) -> bool:
        """True for real scalar blocks."""
        return self.kind == "real_scalar"

    @property
    def n_w(self) -> int:
        """Rows of the block (channels of w it drives)."""
        return self.size

    @property
    def n_z(self) -> int:
        """Columns of the block (channels of z it reads)."""
        if self.kind == "complex_full" and self.cols is not None:
            return self.cols
        return self.size


def complex_scalar(name: str, repeat: int = 1) -> UncertainBlock:
    """A repeated complex scalar block :math:`\\delta I_r` (2.29)."""
    return UncertainBlock(name, "complex_scalar", repeat)


def real_scalar(name: str, repeat: int = 1) -> UncertainBlock:
    """A repeated real scalar block :math:`\\delta I_r`, :math:`\\delta \\in [-1,1]` (4.19), (4.22)."""
    return UncertainBlock(name, "real_scalar", repeat)


def complex_full(name: str, rows: int = 1, cols: int | None = None) -> UncertainBlock:
    """A full complex block :math:`\\Delta \\in \\mathbb{C}^{p\\times q}` (2.29)."""
    return UncertainBlock(name, "complex_full", rows, cols)


@dataclass(frozen=True)
class BlockStructure:
    """An ordered block-diagonal uncertainty structure (2.29), blocks named.

    Attributes
    ----------
    blocks : tuple of UncertainBlock
        The blocks, in the order of the w/z channels.
    """

    blocks: tuple[UncertainBlock, ...]
    _z_slices: tuple[slice, ...] = field(default=(), repr=False, compare=False)
    _w_slices: tuple[slice, ...] = field(default=(), repr=False, compare=False)

    def __post_init__(self) -> None:
        blocks = tuple(self.blocks)
        if not blocks:
            raise ConfigError("A BlockStructure needs at least one block. Got none.")
        for b in blocks:
            if not isinstance(b, UncertainBlock):
                raise ConfigError(f"BlockStructure blocks must be UncertainBlock instances. Got {b!r} instead.")
        names = [b.name for b in blocks]
        if len(set(names)) != len(names):
            raise ConfigError(f"Block names must be unique. Got {names}.")
        zs, ws, iz, iw = [], [], 0, 0
        for b in blocks:
            zs.append(slice(iz, iz + b.n_z))
            ws.append(slice(iw, iw + b.n_w))
            iz += b.n_z
            iw += b.n_w
        object.__setattr__(self, "blocks", blocks)
        object.__setattr__(self, "_z_slices", tuple(zs))
        object.__setattr__(self, "_w_slices", tuple(ws))

    @classmethod
    def of(cls, *blocks: UncertainBlock) -> "BlockStructure":
        """Build a structure from blocks given as arguments."""
        return cls(tuple(blocks))

    # sizes ------------------------------------------------------------------
    @property
    def n_z(self) -> int:
        """Total z channels (rows of M)."""
        return sum(b.n_z for b in self.blocks)

    @property
    def n_w(self) -> int:
        """Total w channels (columns of M)."""
        return sum(b.n_w for b in self.blocks)

    @property
    def names(self) -> tuple[str, ...]:
        """Block names in order."""
        return tuple(b.name for b in self.blocks)

    @property
    def has_real(self) -> bool:
        """True if any block is real."""
        return any(b.is_real for b in self.blocks)

    @property
    def is_square(self) -> bool:
        """True if every block is square (then D_left = D_right)."""
        return all(b.n_z == b.n_w for b in self.blocks)

    def z_slice(self, i: int) -> slice:
        """Rows of M (z channels) read by block ``i``."""
        return self._z_slices[i]

    def w_slice(self, i: int) -> slice:
        """Columns of M (w channels) driven by block ``i``."""
        return self._w_slices[i]

    def index(self, name: str) -> int:
        """Position of the block called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ConfigError(f"No uncertainty block named {name!r}; available: {list(self.names)}.") from None

    def check_matrix(self, M: np.ndarray) -> np.ndarray:
        """Return M as a complex 2-D array, raising if its shape does not fit."""
        M = np.asarray(M, dtype=complex)
        if M.ndim != 2 or M.shape != (self.n_z, self.n_w):
            raise DimensionError(
                f"M must have shape (n_z, n_w) = ({self.n_z}, {self.n_w}) for blocks {list(self.names)}; "
                f"got shape {M.shape}.")
        return M

    # perturbations ----------------------------------------------------------
    def assemble(self, parts: Sequence[object]) -> np.ndarray:
        """Block-diagonal Delta (n_w x n_z) from per-block values.

        ``parts[i]`` is a scalar for scalar blocks and a (rows x cols) matrix for full blocks.
        """
        if len(parts) != len(self.blocks):
            raise DimensionError(f"Expected {len(self.blocks)} block values, got {len(parts)}.")
        Delta = np.zeros((self.n_w, self.n_z), dtype=complex)
        for i, (b, p) in enumerate(zip(self.blocks, parts)):
            ws, zs = self.w_slice(i), self.z_slice(i)
            if b.is_scalar:
                Delta[ws, zs] = complex(p) * np.eye(b.size)
            else:
                P = np.asarray(p, dtype=complex)
                if P.shape != (b.n_w, b.n_z):
                    raise DimensionError(f"Block {b.name!r} needs a {b.n_w}x{b.n_z} matrix; got shape {P.shape}.")
                Delta[ws, zs] = P
        return Delta

    def random_delta(self, rng: np.random.Generator) -> np.ndarray:
        """A random Delta in the structure with sigma_max = 1 (boundary of B Delta (2.31))."""
        parts: list[object] = []
        for b in self.blocks:
            if b.is_real:
                parts.append(rng.choice([-1.0, 1.0]))
            elif b.kind == "complex_scalar":
                parts.append(np.exp(1j * rng.uniform(0, 2 * np.pi)))
            else:
                X = rng.standard_normal((b.n_w, b.n_z)) + 1j * rng.standard_normal((b.n_w, b.n_z))
                parts.append(X / np.linalg.norm(X, 2))
        return self.assemble(parts)


def structure_from_spec(spec: Iterable[tuple[str, str, int]]) -> BlockStructure:
    """Build a structure from ``(name, kind, size)`` triples (e.g. from YAML)."""
    return BlockStructure(tuple(UncertainBlock(n, k, s) for n, k, s in spec))  # type: ignore[arg-type]
