"""Settling time into a +-tol corridor (Section 4.3: +-10 um settling times).

The thesis reports "+-10 um settling times" measured from the start of the
motion (Tables 4.1-4.4). It does not define the measure further; gantry uses:

* the settling instant is the first time after which ``|error|`` never again
  exceeds ``tol`` within the recorded horizon (the last exit from the
  corridor), interpolated linearly between samples;
* the time is counted from ``t0`` (the start of the motion);
* a trace that is outside the corridor at its last sample has *not* settled:
  the result says so and carries no number. A trace that is still inside at
  the end but was inside only for a short final stretch does count as settled
  -- callers choose horizons that leave a margin after the motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantry._validate import require_finite, require_positive
from gantry.errors import DimensionError, SimulationError


@dataclass(frozen=True)
class SettlingResult:
    """Outcome of a settling-time measurement.

    Attributes
    ----------
    settled : bool
        True if the signal stays inside the corridor from some instant on
        until the end of the horizon.
    time_ms : float or None
        Settling time counted from ``t0`` [ms]; None if not settled.
    reason : str
        Human-readable explanation ("settled", "outside corridor at end of
        horizon", "never left corridor", ...).
    tol : float
        Corridor half-width used [same unit as the error, normally m].
    margin_ms : float or None
        Time the signal spent inside the corridor after settling until the end
        of the horizon [ms] -- a short margin means the horizon may be too short.
    """

    settled: bool
    time_ms: float | None
    reason: str
    tol: float
    margin_ms: float | None = None


def settling_time(t: np.ndarray, error: np.ndarray, *, tol: float = 10e-6,
                  t0: float = 0.0, min_margin: float = 0.05) -> SettlingResult:
    """Settling time of ``error`` into the corridor ``|error| <= tol``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Strictly increasing sample times [s].
    error : ndarray, shape (n,)
        Position error samples (e.g. ``r - y_J``) [m].
    tol : float, keyword-only
        Corridor half-width; the thesis uses +-10 um (Section 4.3).
    t0 : float, keyword-only
        Start of the motion [s]; the settling time is counted from here.
    min_margin : float, keyword-only
        The error must stay inside the corridor for at least this long before
        the end of the horizon [s] (default 50 ms); a signal that enters the
        corridor only just before the end has not been shown to stay there,
        and is reported as not settled ("entered the corridor only ... ms
        before the end of the horizon").

    Returns
    -------
    SettlingResult
        ``settled`` is False (and ``time_ms`` None) if the error is outside the
        corridor at the last sample.

    Notes
    -----
    The settling instant ``t_s`` is the last crossing of ``|e| = tol`` from
    outside to inside, interpolated linearly between the two samples around
    it; ``time_ms = 1000 (t_s - t0)``. If the error never leaves the corridor
    after ``t0``, the settling time is 0.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(error, dtype=float)
    if t.ndim != 1 or e.shape != t.shape:
        raise DimensionError(f"settling_time: t and error must be 1-D of equal length; got shapes {t.shape} and {e.shape}.")
    if t.size < 2:
        raise DimensionError(f"settling_time: need at least 2 samples; got {t.size}.")
    tol = require_positive("tol", tol)
    t0 = require_finite("t0", t0)
    if not np.all(np.diff(t) > 0):
        raise DimensionError("settling_time: t must be strictly increasing.")
    if not np.all(np.isfinite(e)):
        raise SimulationError("settling_time: the error trace contains NaN or inf (diverged simulation?).")
    if t0 > t[-1]:
        raise SimulationError(f"settling_time: t0 = {t0} s lies after the end of the trace ({t[-1]} s).")
    mask = t >= t0
    ts, es = t[mask], np.abs(e[mask])
    outside = es > tol
    if outside[-1]:
        return SettlingResult(False, None, "outside corridor at end of horizon", tol, None)
    if not outside.any():
        return SettlingResult(True, 0.0, "never left corridor", tol, 1000.0 * (ts[-1] - t0))
    k = int(np.flatnonzero(outside)[-1])  # last sample outside; k+1 is inside
    # interpolate |e| between samples k (outside) and k+1 (inside)
    e1, e2 = es[k], es[k + 1]
    frac = (e1 - tol) / (e1 - e2) if e1 != e2 else 1.0
    t_s = ts[k] + frac * (ts[k + 1] - ts[k])
    margin = ts[-1] - t_s
    if margin < min_margin:
        return SettlingResult(False, None, f"entered the corridor only {1000.0 * margin:.1f} ms before the end of "
                              f"the horizon (at least {1000.0 * min_margin:.0f} ms required)", tol, 1000.0 * margin)
    return SettlingResult(True, 1000.0 * (t_s - t0), "settled", tol, 1000.0 * margin)
