"""Pieces of a box for branch and bound: sub-boxes, their balls, their centres, their halves.

Shared by :mod:`aodi.robust.margin`, :mod:`aodi.robust.delay` and :mod:`aodi.robust.gain`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

#: A sub-box: each parameter's (low, high).
Ranges = dict[str, tuple[float, float]]


def balls(ranges: Mapping[str, tuple[float, float]]) -> dict[str, Any]:
    """Each parameter's range as a python-flint ball that holds both ends exactly (the union
    of the two ends' balls: no rounding of a centre or a radius can leave an end out)."""
    from flint import arb

    return {n: arb(lo).union(arb(hi)) for n, (lo, hi) in ranges.items()}


def centre(ranges: Mapping[str, tuple[float, float]]) -> dict[str, float]:
    """The centre of a sub-box."""
    return {n: 0.5 * (lo + hi) for n, (lo, hi) in ranges.items()}


def halves(ranges: Ranges, name: str) -> list[Ranges]:
    """The two halves of a sub-box across the parameter *name*."""
    lo, hi = ranges[name]
    m = 0.5 * (lo + hi)
    return [{**ranges, name: (lo, m)}, {**ranges, name: (m, hi)}]


def widest(ranges: Ranges, scale: Mapping[str, float]) -> tuple[str, float]:
    """The parameter widest relative to its *scale*, and that relative width."""
    name = max(ranges, key=lambda n: (ranges[n][1] - ranges[n][0]) / scale[n])
    return name, (ranges[name][1] - ranges[name][0]) / scale[name]


def horner(coefficients: Sequence[Any], s: Any) -> Any:
    """The polynomial with *coefficients* (highest power first) at *s* (floats or balls)."""
    out = s * 0
    for c in coefficients:
        out = out * s + c
    return out
