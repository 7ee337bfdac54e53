"""The paper's benchmarks, reproduced.

``EXAMPLES`` maps each example name to its ``reproduce(out: Path, *, dt)``
function, which writes figures, ``metrics.json`` and ``report.md``.
"""

from collections.abc import Callable
from pathlib import Path
from typing import Any

from . import rohrs, two_cart

EXAMPLES: dict[str, Callable[..., dict[str, Any]]] = {
    "rohrs": rohrs.reproduce,
    "two-cart": two_cart.reproduce,
}

__all__ = ["EXAMPLES", "rohrs", "two_cart"]


def example_names() -> list[str]:
    """Names accepted by ``aodi reproduce`` (besides ``all``)."""
    return sorted(EXAMPLES)


def reproduce(name: str, out: Path, **kwargs: Any) -> dict[str, Any]:
    """Run one example by name."""
    return EXAMPLES[name](out, **kwargs)
