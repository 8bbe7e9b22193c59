"""The field types of the experiment schema: strict records, bounded numbers, safe names.

Every record of :mod:`gantry.io.experiment` derives from :class:`StrictRecord`
(unknown keys, wrong types and inf/nan are errors); names that become folders
are :data:`SafeName`; :func:`within` states the allowed range and why.
"""

from __future__ import annotations

import re
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field

from gantry.io import limits as L

__all__ = ["StrictRecord", "PositiveFloat", "NonNegFloat", "Pair", "SafeName", "SamplingT", "RESERVED_NAMES",
           "safe_name_error", "within", "increasing", "unique_values", "move_length"]


def _as_tuple(v: Any) -> Any:
    """YAML has no tuples: accept a list where the schema has a fixed-length pair."""
    return tuple(v) if isinstance(v, list) else v


def within(lo: float, hi: float, why: str, unit: str = ""):
    """An AfterValidator: the value must lie in [lo, hi] (the error states the bound and why)."""
    def check(v: float) -> float:
        if not lo <= v <= hi:
            raise ValueError(f"must lie in [{lo:g}, {hi:g}]{unit} ({why}); got {v!r}")
        return v
    return AfterValidator(check)


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
#: Folders of the results root that are not experiments (an experiment of that name would mix into them).
RESERVED_NAMES = frozenset({"cache", "baseline", "bench"})


def safe_name_error(v: str, max_len: int = L.NAME_MAX) -> str | None:
    """Why ``v`` is not a safe path component (None if it is one)."""
    if not isinstance(v, str) or not (1 <= len(v) <= max_len) or not _NAME.fullmatch(v):
        return (f"must be 1-{max_len} characters from A-Z a-z 0-9 _ . - starting with a letter or digit "
                f"(it becomes a folder or file name); got {v!r}")
    return None


def _safe_name(v: str) -> str:
    msg = safe_name_error(v)
    if msg:
        raise ValueError(msg)
    return v


PositiveFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]
Pair = Annotated[tuple[float, float], BeforeValidator(_as_tuple)]
SafeName = Annotated[str, AfterValidator(_safe_name)]
SamplingT = Annotated[float, within(L.T_MIN, L.T_MAX, "sampling time", " s")]


class StrictRecord(BaseModel):
    """Strict records: unknown keys, wrong types (a bool for a number) and inf/nan are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, strict=True,
                              allow_inf_nan=False)


def increasing(v: list[float] | None) -> list[float] | None:
    """An AfterValidator body: the list (if given) must be strictly increasing."""
    if v is not None and any(b <= a for a, b in zip(v, v[1:])):
        raise ValueError(f"must be strictly increasing; got {v}")
    return v


def unique_values(v: list[Any] | None) -> list[Any] | None:
    """An AfterValidator body: the list (if given) must not repeat a value."""
    if v is not None and len(set(v)) != len(v):
        raise ValueError(f"must not repeat a value; got {v}")
    return v


def move_length(v: float) -> float:
    """A move length [m]: nonzero and within the travel of the y-axis."""
    if v == 0:
        raise ValueError("distance must be != 0")
    if abs(v) > L.DISTANCE_MAX:
        raise ValueError(f"must lie in [-{L.DISTANCE_MAX:g}, {L.DISTANCE_MAX:g}] m (the y-axis travels about 1 m); "
                         f"got {v!r}")
    return v
