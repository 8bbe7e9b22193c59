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

Beside it, a variance-based first-order index from the same members
(:func:`first_order_indices`, a given-data estimator): S_i = Var(E[R | X_i]) /
Var(R) of the members' ranks R, E[R | X_i] estimated by the mean rank in
M = floor(sqrt(N)) bins of equal count along X_i (the correlation ratio eta^2),
minus its value (M - 1) / (N - 1) for a parameter without effect, so that 0
means "no effect resolved"; a non-monotone effect (a settling time that is
shortest in the middle of a range) shows in S_i and not in rho. Its interval
comes from subsamples of half the members drawn without replacement (a
bootstrap's repeated members share a bin and inflate eta^2). A Saltelli
design (N (d + 2) runs per cell) would give total indices too; with N = 32
Latin-hypercube members the given-data first-order index and rho, each with
a bootstrap interval, are what the data support. A parameter whose interval
contains 0 has no effect the ensemble can resolve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from gantry.analysis.distribution import settling_array

__all__ = ["Sensitivity", "rank_sensitivities", "first_order_indices"]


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
    y = settling_array(times_ms)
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


def _eta2(x: np.ndarray, r: np.ndarray, bins: int) -> np.ndarray:
    """Correlation ratio of ``r`` on ``x`` along the last axis: between-bin variance of the bin means of r
    over the total variance, with ``bins`` bins of equal count along x (rows: independent samples)."""
    order = np.argsort(x, axis=-1, kind="stable")
    rs = np.take_along_axis(r, order, axis=-1)
    n = rs.shape[-1]
    edges = np.linspace(0, n, bins + 1).round().astype(int)
    mean = rs.mean(axis=-1, keepdims=True)
    total = ((rs - mean) ** 2).sum(axis=-1)
    between = np.zeros(rs.shape[:-1])
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        seg = rs[..., a:b]
        between += (b - a) * (seg.mean(axis=-1) - mean[..., 0]) ** 2
    return np.divide(between, total, out=np.zeros_like(between), where=total > 0)


def first_order_indices(samples: Mapping[str, Sequence[float]], times_ms: Sequence[float | None], *,
                        bins: int | None = None, n_boot: int = 2000, seed: int = 0,
                        level: float = 0.9) -> list[Sensitivity]:
    """First-order variance-based index of each parameter on the members' settling-time ranks (module
    docstring), bias-corrected, with a subsampling interval (half the members, without replacement);
    strongest first. The ``rho`` field of
    each :class:`Sensitivity` holds the index S_i (0: no effect, 1: all of the rank variance).

    ``bins``: bins of equal count along each parameter (default floor(sqrt(N))); unsettled members (None)
    rank after every settled one.

    Raises
    ------
    ValueError
        Fewer than 8 members, fewer than 2 bins, or a parameter with another number of values than times.
    """
    from scipy.stats import rankdata

    y = settling_array(times_ms)
    n = y.size
    if n < 8:
        raise ValueError(f"first_order_indices: at least 8 members are needed; got {n}.")
    m = int(math.isqrt(n)) if bins is None else int(bins)
    if not 2 <= m <= n // 2:
        raise ValueError(f"first_order_indices: bins must lie in [2, {n // 2}]; got {m}.")
    # the interval: subsamples of half the members without replacement (a bootstrap's repeated members
    # would fall into one bin and inflate eta^2), their spread scaled by sqrt(h / n) to the full ensemble
    h = n // 2
    mh = max(2, int(math.isqrt(h)))
    rng = np.random.default_rng(seed)
    sub = np.argsort(rng.random((n_boot, n)), axis=-1)[:, :h]
    out = []
    for name, values in samples.items():
        x = np.asarray(values, dtype=float)
        if x.size != n:
            raise ValueError(f"first_order_indices: {name} has {x.size} values for {n} members.")
        est = float(_corrected(_eta2(x, rankdata(y), m), m, n))
        s_h = _corrected(_eta2(x[sub], rankdata(y[sub], axis=-1), mh), mh, h)
        dev = (s_h - np.median(s_h)) * math.sqrt(h / n)
        lo, hi = est + np.quantile(dev, [(1 - level) / 2, (1 + level) / 2])
        out.append(Sensitivity(name, est, float(lo), float(hi)))
    return sorted(out, key=lambda s: -s.rho)


def _corrected(eta2: np.ndarray | float, bins: int, n: int) -> np.ndarray | float:
    """eta^2 minus its expectation (bins - 1) / (n - 1) for a parameter without effect, rescaled to [., 1]."""
    null = (bins - 1) / (n - 1)
    return (eta2 - null) / (1 - null)
