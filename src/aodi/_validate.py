"""Checks of user-given numbers, one tolerance each, with messages that name the value.

>>> as_int(3.0, "the filter order N", minimum=1)
3
>>> as_float("0.1", "eps", positive=True)
Traceback (most recent call last):
...
aodi.errors.ModelError: eps must be a real number, got '0.1'
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ModelError

__all__ = ["as_float", "as_int"]


def as_int(value: object, what: str, *, minimum: int | None = None) -> int:
    """*value* as an int (an integral float such as ``2.0`` is accepted; ``True`` is not)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ModelError(f"{what} must be an integer, got {value!r}")
    if not math.isfinite(float(value)) or int(value) != value:
        raise ModelError(f"{what} must be an integer, got {value!r}")
    out = int(value)
    if minimum is not None and out < minimum:
        raise ModelError(f"{what} must be an integer >= {minimum}, got {value!r}")
    return out


def as_float(value: object, what: str, *, positive: bool = False) -> float:
    """*value* as a finite float (``> 0`` with *positive*); strings and booleans are refused."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ModelError(f"{what} must be a real number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ModelError(f"{what} must be finite, got {value!r}")
    if positive and not out > 0.0:
        raise ModelError(f"{what} must be > 0, got {value!r}")
    return out
