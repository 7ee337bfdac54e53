"""Plant factories for tests (importable as ``plant_factories:NAME``: tests/ is on the path)."""

from __future__ import annotations

from aodi.models import TransferFunction


def first_order(gain: float = 1.0, delay: float = 0.0) -> TransferFunction:
    """``gain/(s + 1) e^(-delay s)``, without a plain-arithmetic form of its own."""
    return TransferFunction([gain], [1.0, 1.0], delay=delay)
