"""Exceptions raised by :mod:`aodi`.

Every exception subclasses a built-in (``ValueError`` or ``RuntimeError``) so
that generic handlers keep working, and every message says what was wrong and
how to fix it. The command-line interface turns any :class:`AodiError` into
one line on stderr and exit code 2.
"""

from __future__ import annotations

__all__ = [
    "AodiError",
    "AssumptionError",
    "AxisZeroError",
    "CompilerError",
    "ConfigError",
    "ConvergenceWarning",
    "DelayError",
    "DocumentError",
    "IdentificationError",
    "ModelError",
    "NumericalError",
    "ResourceLimitError",
    "SignalError",
]


class AodiError(Exception):
    """Base class of every error that :mod:`aodi` raises on purpose."""


class ModelError(AodiError, ValueError):
    """A transfer function or state-space model is malformed.

    Examples: an improper transfer function, a zero denominator, NaN or
    infinite coefficients, a negative delay.
    """


class AssumptionError(AodiError, ValueError):
    """A design violates an assumption of Quan & Cai (2012).

    The message names the assumption (for example "Gp must be minimum
    phase") and says how to satisfy it.
    """


class ConfigError(AodiError, ValueError):
    """A configuration file is missing, malformed or holds unknown keys."""


class SignalError(AodiError, ValueError):
    """A time grid or signal passed to a simulation is unusable."""


class DelayError(AodiError, ValueError):
    """A time delay cannot be represented by the chosen method or step."""


class NumericalError(AodiError, RuntimeError):
    """A numerical computation failed to reach its stated accuracy."""


class AxisZeroError(NumericalError):
    """A characteristic function vanishes on the imaginary axis: a pole on it (within rounding).

    Raised by the argument principle; the stability verdict turns it into "marginal".
    """


class CompilerError(AodiError, RuntimeError):
    """No working C compiler was found, or it refused the generated code.

    The message says which compiler was tried and how to name another (``CC``).
    """


class ResourceLimitError(AodiError, ValueError):
    """A request would exceed a documented limit of :mod:`aodi.limits` (time, memory, size).

    The message names the limit, the estimate and how to raise the limit.
    """


class DocumentError(AodiError, ValueError):
    """A JSON document or Parquet table that cannot be read: not aodi's, of another
    version, or not of its schema (the message names the field and the version)."""


class IdentificationError(AodiError, ValueError):
    """The data cannot support the requested identification (too short, bad orders...)."""


class ConvergenceWarning(UserWarning):
    """An iterative estimate (SRIVC) stopped before it converged; the message says why."""
