"""The beam's deflection line along a simulated run: w(x, t_k) = W(x)^T q(t_k) (2.8), (2.17).

The simulator records the modal coordinates q(t_k) of every control sample
(:attr:`gantry.simulation.simulator.SimulationResult.deflection`), with the mode
shapes W(x) at a few stations along the beam, so that the deflection line can
be drawn afterwards (the 3-D view of the MCAP logs, :mod:`gantry.io.foxglove`)
without the plant model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: stations along the beam at which W(x) is tabulated (the first 5 bending modes have at most 5 nodes:
#: 33 stations draw each half-wave with at least 3 points)
N_STATIONS = 33


@dataclass(frozen=True)
class BeamDeflection:
    """Modal coordinates of a run and the mode shapes at stations along the beam.

    Attributes
    ----------
    x : ndarray, shape (n_x,)
        Stations along the beam, 0 (joint) ... l (tip) [m].
    W : ndarray, shape (n_x, N+1)
        Mode shapes W(x) (2.8) at the stations [1/sqrt(kg)].
    q : ndarray, shape (N+1, n_steps)
        Modal coordinates q(t_k) of (2.17) at the control samples [sqrt(kg) m].
    """

    x: np.ndarray
    W: np.ndarray
    q: np.ndarray = field(repr=False)

    @property
    def length(self) -> float:
        """Beam length l [m] (the last station)."""
        return float(self.x[-1])

    def line(self, samples: np.ndarray | slice | None = None) -> np.ndarray:
        """Deflection line w(x_j, t_k) = W(x_j)^T q(t_k) (2.8) at the stations [m].

        Parameters
        ----------
        samples : index array or slice, optional
            Control samples k; default all.

        Returns
        -------
        ndarray, shape (n_samples, n_x)
        """
        q = self.q if samples is None else self.q[:, samples]
        return (self.W @ q).T


def beam_deflection(W_of_x, length: float, q: np.ndarray, *, n_stations: int = N_STATIONS) -> BeamDeflection:
    """Tabulate the mode shapes at ``n_stations`` equidistant stations and pair them with ``q``.

    Parameters
    ----------
    W_of_x : callable
        x (array) -> W(x), shape (len(x), N+1) (e.g. :meth:`gantry.simulation.plant.PlantArrays.W`).
    length : float
        Beam length l [m].
    q : ndarray, shape (N+1, n_steps)
        Modal coordinates [sqrt(kg) m].
    n_stations : int, keyword-only
        Number of stations, >= 2.
    """
    x = np.linspace(0.0, float(length), max(2, int(n_stations)))
    W = np.asarray(W_of_x(x), dtype=float).reshape(x.size, -1)
    return BeamDeflection(x=x, W=W, q=np.asarray(q, dtype=float))
