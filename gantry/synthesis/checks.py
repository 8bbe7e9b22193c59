"""One check record for every result: :class:`Check` (name, passed, value, limit, detail).

An LMI solution is not a controller until it is checked (closed-loop
eigenvalues, an independent H-inf norm, the sampled-data loop, the pole
region, ...). Each check of the LTI design
(:attr:`gantry.designs.lti.LTIDesign.checks`, from
:attr:`gantry.synthesis.verify.VerificationReport.checks`) and of the GS
designs (:func:`gantry.designs.gs.checks.design_checks`) is reported as the
same record: the computed ``value``, the ``limit`` it was held against, the
comparison and where it was evaluated in ``detail``, and whether it ``passed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["Check", "failed_checks"]


def _json_float(x: float) -> float | str:
    x = float(x)
    return x if math.isfinite(x) else str(x)


@dataclass(frozen=True)
class Check:
    """The outcome of one check of a result.

    Attributes
    ----------
    name : str
        What is checked, e.g. ``"closed_loop_stable"``, ``"hinf_norm"``, ``"sampled_stability"``.
    passed : bool
    value : float
        The computed quantity (the worst one over a grid).
    limit : float
        The bound it is held against.
    detail : str
        The comparison and where it was evaluated (e.g. ``"max Re(pole) < 0"``, ``"worst at x_H = 0.6 m"``).
    """

    name: str
    passed: bool
    value: float
    limit: float
    detail: str = ""

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict (non-finite numbers as strings)."""
        return {"name": self.name, "passed": bool(self.passed), "value": _json_float(self.value),
                "limit": _json_float(self.limit), "detail": self.detail}


def failed_checks(checks: Iterable[Check]) -> list[Check]:
    """The checks that did not pass."""
    return [c for c in checks if not c.passed]
