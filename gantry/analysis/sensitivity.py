"""Which uncertain parameter moves a settling time most: rank correlations over an ensemble (issue 27).

The ensemble's members are a Latin hypercube over the uncertain parameters
(:mod:`gantry.simulation.ensemble`), so each parameter is spread evenly over
its range and independent of the others. The sensitivity of a settling time T
to a parameter X is measured by Spearman's rank correlation rho(X, T): +1 if T
grows monotonically with X, -1 if it falls, 0 if X does not move it
monotonically. Ranks make it insensitive to the size of a knife-edge jump and
let a member that did not settle take part (it ranks after every settled
one). The 90 % interval of each rho is a percentile bootstrap over the
members (seeded: the same numbers on every run).

This is not a variance-based (Sobol) index: with N = 32 Latin-hypercube
members the data support a monotone measure with an honest interval; a Sobol
estimate needs a Saltelli design of N (d + 2) runs per cell. A parameter whose
interval contains 0 has no effect the ensemble can resolve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

__all__ = ["Sensitivity", "rank_sensitivities"]


@dataclass(frozen=True)
class Sensitivity:
    """Spearman's rho of one parameter against a settling time, with its bootstrap interval."""

    parameter: str
    rho: float
    low: float
    high: float

    @property
    def resolved(self) -> bool:
        """The interval excludes 0: the ensemble resolves an effect."""
        return self.low > 0.0 or self.high < 0.0


def _spearman(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Spearman's rho along the last axis (ties get average ranks, +inf ranks last; a constant side: 0)."""
    from scipy.stats import rankdata

    rx, ry = rankdata(x, axis=-1), rankdata(y, axis=-1)
    rx -= rx.mean(axis=-1, keepdims=True)
    ry -= ry.mean(axis=-1, keepdims=True)
    den = np.sqrt((rx * rx).sum(axis=-1) * (ry * ry).sum(axis=-1))
    num = (rx * ry).sum(axis=-1)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


def rank_sensitivities(samples: Mapping[str, Sequence[float]], times_ms: Sequence[float | None], *,
                       n_boot: int = 2000, seed: int = 0, level: float = 0.9) -> list[Sensitivity]:
    """Spearman's rho of each sampled parameter against the settling times, strongest first.

    ``samples`` maps each parameter to its value in every member (in member order); ``times_ms`` are the
    members' settling times (None: not settled, ranked last).

    Raises
    ------
    ValueError
        Fewer than 4 members, or a parameter with another number of values than there are times.
    """
    y = np.array([math.inf if t is None else float(t) for t in times_ms])
    n = y.size
    if n < 4:
        raise ValueError(f"rank_sensitivities: at least 4 members are needed; got {n}.")
    rng = np.random.default_rng(seed)
    boot = rng.integers(0, n, size=(n_boot, n))
    out = []
    for name, values in samples.items():
        x = np.asarray(values, dtype=float)
        if x.size != n:
            raise ValueError(f"rank_sensitivities: {name} has {x.size} values for {n} members.")
        rho = float(_spearman(x, y))
        lo, hi = np.quantile(_spearman(x[boot], y[boot]), [(1 - level) / 2, (1 + level) / 2])
        out.append(Sensitivity(name, rho, float(lo), float(hi)))
    return sorted(out, key=lambda s: -abs(s.rho))
