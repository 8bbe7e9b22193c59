"""Settling times as distributions: the summary of an ensemble of runs of one cell (issue 27).

A settling time of this loop is a knife-edge number (the joint sticks just
inside or just outside the +-10 um band), so one run says little. An ensemble
of runs over the model's uncertainty (:mod:`gantry.simulation.ensemble`) gives
each cell a distribution; :func:`summarize` reduces it to what the tables show:
the nominal run, the median and the 10th/90th percentiles, the fraction of
members that settled, and the percentile at which the thesis's measurement
lies among the members.

A member that does not settle within the horizon counts as settling *later
than every settled member* (its time is +inf): percentiles are taken with
the "inverted CDF" rule (no interpolation, every percentile is the time of
one member), so a median is "not settled" exactly when half the members or
more did not settle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

__all__ = ["CellDistribution", "summarize", "thesis_percentile", "median_interval"]


@dataclass(frozen=True)
class CellDistribution:
    """The distribution of one settling time over an ensemble's members.

    Attributes
    ----------
    members : int
        Number of members (the nominal run is member 0).
    nominal_ms : float or None
        Member 0's settling time (None: not settled).
    median_ms, p10_ms, p90_ms : float or None
        Percentiles over the members, each the time of one member (None: not settled).
    settled_fraction : float
        Share of members that settled within the horizon, in [0, 1].
    thesis_percentile : float or None
        Where the thesis's measured time lies among the members, in [0, 100]: the share of members
        settling earlier, ties counted half (None: no thesis value).
    """

    members: int
    nominal_ms: float | None
    median_ms: float | None
    p10_ms: float | None
    p90_ms: float | None
    settled_fraction: float
    thesis_percentile: float | None

    def _range(self) -> str:
        ms = lambda v: "n.s." if v is None else f"{v:.0f}"  # noqa: E731
        return f"{ms(self.median_ms)} [{ms(self.p10_ms)}-{ms(self.p90_ms)}]"

    def text(self) -> str:
        """``median [p10-p90], N% settled, thesis at pNN`` (``n.s.``: not settled), as report.md shows a cell."""
        out = f"{self._range()}, {100 * self.settled_fraction:.0f}% settled"
        if self.thesis_percentile is not None:
            out += f", thesis at p{self.thesis_percentile:.0f}"
        return out

    def short_text(self) -> str:
        """``median [p10-p90] settled%`` for one terminal line."""
        return f"{self._range()} {100 * self.settled_fraction:.0f}%"

    def as_dict(self) -> dict[str, float | int | None]:
        return {"members": self.members, "nominal_ms": self.nominal_ms, "median_ms": self.median_ms,
                "p10_ms": self.p10_ms, "p90_ms": self.p90_ms, "settled_fraction": self.settled_fraction,
                "thesis_percentile": self.thesis_percentile}


def settling_array(times_ms: Sequence[float | None]) -> np.ndarray:
    """Settling times with None (not settled) as +inf."""
    return np.array([math.inf if t is None else float(t) for t in times_ms], dtype=float)


def worst_of(times_ms: Iterable[float | None]) -> float | None:
    """The latest of several settling times (a cell's joint and tip, a member's signals); None (not settled)
    when any of them did not settle, or there are none."""
    vals = list(times_ms)
    return None if not vals or any(v is None for v in vals) else max(vals)


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def thesis_percentile(times_ms: Sequence[float | None], thesis_ms: float | None) -> float | None:
    """Percentile of ``thesis_ms`` among the members' times: 100 * (#earlier + #equal / 2) / #members."""
    if thesis_ms is None or len(times_ms) == 0:
        return None
    t = settling_array(times_ms)
    below = float(np.count_nonzero(t < thesis_ms))
    equal = float(np.count_nonzero(t == thesis_ms))
    return 100.0 * (below + 0.5 * equal) / t.size


def median_interval(times_ms: Sequence[float | None], confidence: float = 0.999) -> tuple[float, float]:
    """Distribution-free confidence interval of the median: the order statistics x_(k) and x_(N+1-k).

    ``k`` is the largest rank with P(B < k) <= (1 - confidence) / 2 for B ~ Binomial(N, 1/2), so that
    [x_(k), x_(N+1-k)] holds the median with at least ``confidence`` whatever the distribution (a bimodal
    cell, whose median jumps between the modes, gets an interval spanning both). An unsettled member is
    +inf; with too few members for the confidence (N < 11 at 99.9 %) the interval is (-inf, +inf).
    """
    from scipy.stats import binom

    t = np.sort(settling_array(times_ms))
    n = t.size
    if n == 0:
        raise ValueError("median_interval: no members.")
    k = 0
    while k + 1 <= n // 2 and binom.cdf(k, n, 0.5) <= (1.0 - confidence) / 2:   # P(B < k + 1) = cdf(k)
        k += 1
    return (float(t[k - 1]), float(t[n - k])) if k >= 1 else (-math.inf, math.inf)


def summarize(times_ms: Sequence[float | None], thesis_ms: float | None = None) -> CellDistribution:
    """Summarize the members' settling times of one cell (member 0 is the nominal run).

    Raises
    ------
    ValueError
        If there are no members.
    """
    if len(times_ms) == 0:
        raise ValueError("summarize: an ensemble has at least one member (the nominal run).")
    t = settling_array(times_ms)
    p10, p50, p90 = np.quantile(t, [0.1, 0.5, 0.9], method="inverted_cdf")
    return CellDistribution(members=int(t.size), nominal_ms=_finite(t[0]), median_ms=_finite(p50),
                            p10_ms=_finite(p10), p90_ms=_finite(p90),
                            settled_fraction=float(np.count_nonzero(np.isfinite(t))) / t.size,
                            thesis_percentile=thesis_percentile(times_ms, thesis_ms))
