"""Declarative parameter checks with messages that name the quantity.

>>> require_positive("distance", 0.5)
0.5
"""

from __future__ import annotations

import math
from typing import Iterable

from gantry.errors import ParameterError


def _fmt(value: object) -> str:
    return repr(value)


def require_finite(name: str, value: float) -> float:
    """Return ``value`` as float, or raise if it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"The '{name}' parameter must be a number. Got {_fmt(value)} instead.") from None
    if not math.isfinite(v):
        raise ParameterError(f"The '{name}' parameter must be finite. Got {_fmt(value)} instead.")
    return v


def require_positive(name: str, value: float) -> float:
    """Return ``value`` if it is a finite number > 0, else raise ParameterError."""
    v = require_finite(name, value)
    if not v > 0:
        raise ParameterError(f"The '{name}' parameter must be > 0. Got {_fmt(value)} instead.")
    return v


def require_nonnegative(name: str, value: float) -> float:
    """Return ``value`` if it is a finite number >= 0, else raise ParameterError."""
    v = require_finite(name, value)
    if v < 0:
        raise ParameterError(f"The '{name}' parameter must be >= 0. Got {_fmt(value)} instead.")
    return v


def require_in_range(name: str, value: float, low: float, high: float, *,
                     low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` if it lies in the interval, else raise ParameterError."""
    v = require_finite(name, value)
    ok_low = v > low if low_open else v >= low
    ok_high = v < high if high_open else v <= high
    if not (ok_low and ok_high):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ParameterError(
            f"The '{name}' parameter must lie in {lb}{low}, {high}{rb}. Got {_fmt(value)} instead.")
    return v


def require_int_at_least(name: str, value: int, minimum: int) -> int:
    """Return ``value`` if it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(f"The '{name}' parameter must be an integer. Got {_fmt(value)} instead.")
    if value < minimum:
        raise ParameterError(f"The '{name}' parameter must be >= {minimum}. Got {value} instead.")
    return value


def require_one_of(name: str, value: object, allowed: Iterable[object]) -> object:
    """Return ``value`` if it is one of ``allowed``."""
    allowed = list(allowed)
    if value not in allowed:
        raise ParameterError(f"The '{name}' parameter must be one of {allowed}. Got {_fmt(value)} instead.")
    return value
