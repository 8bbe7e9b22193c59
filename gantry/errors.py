"""The one exceptions module of gantry.

Every error a user can cause derives from :class:`GantryError`, and also from
the built-in exception that fits it, so ``except ValueError`` keeps working.
The CLI prints these without a traceback; anything else is a bug.
"""

from __future__ import annotations


class GantryError(Exception):
    """Base class of all errors raised deliberately by gantry."""


class ConfigError(GantryError, ValueError):
    """An experiment file or a parameter value is invalid.

    The message names the file (when there is one), the field and what is
    allowed.
    """


class CorruptDesignError(ConfigError):
    """A stored design is unreadable, incomplete or fails its content hash.

    The design stage reports it and redesigns; anywhere else it is bad input.
    ``path`` is the design folder, ``reason`` what is wrong.
    """

    def __init__(self, path: object, reason: str) -> None:
        super().__init__(path, reason)
        self.path, self.reason = path, reason

    def __str__(self) -> str:
        return f"{self.path}: stored design is corrupt: {self.reason}"


class MissingDesignError(CorruptDesignError):
    """No stored design where one was asked for: the folder does not exist (nothing is corrupt)."""

    def __str__(self) -> str:
        return f"no stored design at {self.path}: {self.reason}"


class ParameterError(ConfigError):
    """A physical or numerical parameter lies outside its allowed range."""


class DimensionError(GantryError, ValueError):
    """Matrices or signals have incompatible dimensions."""


class InfeasibleError(GantryError, RuntimeError):
    """An LMI problem is infeasible (e.g. a fixed gamma that cannot be met)."""


class SolverError(GantryError, RuntimeError):
    """The numerical solver failed (NumericalError, max iterations, ...)."""


class VerificationError(GantryError, RuntimeError):
    """A synthesized controller failed an independent check.

    A controller that fails verification is never returned.
    """


class StabilizabilityError(GantryError, ValueError):
    """The plant is not stabilizable by u or not detectable from y."""


class SimulationError(GantryError, RuntimeError):
    """A simulation could not be carried out (bad trajectory, divergence)."""


class SolverAccuracyWarning(UserWarning):
    """The solver reported reduced accuracy; the result passed its own checks."""


class GantryWarning(UserWarning):
    """It worked, but look: e.g. an experiment outside the design envelope."""
