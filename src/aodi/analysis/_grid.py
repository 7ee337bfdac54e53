"""Frequency grids that resolve a loop's dynamics and its delay.

A grid is the union of

* a logarithmic grid, ``points_per_decade`` wide, from well below the
  slowest to well above the fastest pole or zero,
* the natural and damped frequencies of every pole and zero (so that a
  light resonance is never stepped over), and
* where there is a delay ``tau``, a linear grid with spacing
  ``pi / (16 tau)`` up to the frequency where the loop has rolled off, so
  that the rotation ``exp(-j omega tau)`` is sampled at least 32 times per turn.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
from numpy.typing import NDArray

from ..delay import DelayedSystem
from ..models import TransferFunction
from ..statespace import StateSpace

Model = TransferFunction | StateSpace | DelayedSystem

#: Upper bound on the number of linear points added to resolve a delay.
MAX_DELAY_POINTS = 400_000


def characteristic_frequencies(models: Iterable[Model]) -> NDArray[np.float64]:
    """Moduli and imaginary parts of all poles and zeros (zeros at the origin dropped).

    For a :class:`~aodi.delay.DelayedSystem`, its
    :meth:`~aodi.delay.DelayedSystem.corner_frequencies`.
    """
    values: list[float] = []
    for m in models:
        if isinstance(m, DelayedSystem):
            values.extend(float(v) for v in m.corner_frequencies() if np.isfinite(v))
            continue
        roots = m.poles() if isinstance(m, StateSpace) else np.concatenate([m.poles(), m.zeros()])
        for r in roots:
            for v in (abs(r), abs(r.imag)):
                if v > 0 and np.isfinite(v):
                    values.append(float(v))
    return np.asarray(sorted(values), dtype=np.float64)


def frequency_span(models: Iterable[Model]) -> tuple[float, float]:
    """``(w_lo, w_hi)``: three decades below the slowest, four above the fastest corner."""
    freqs = characteristic_frequencies(models)
    if freqs.size == 0:
        return 1e-3, 1e3
    return float(freqs[0]) * 1e-3, float(freqs[-1]) * 1e4


def frequency_grid(
    models: Iterable[Model],
    *,
    delay: float = 0.0,
    points_per_decade: int = 200,
    delay_until: float | None = None,
) -> NDArray[np.float64]:
    """A sorted grid of positive frequencies for *models*, resolving *delay*.

    *delay_until* caps the linear delay grid (default: the top of the span).
    """
    models = list(models)
    lo, hi = frequency_span(models)
    decades = np.log10(hi / lo)
    grid = [np.logspace(np.log10(lo), np.log10(hi), int(decades * points_per_decade) + 1)]
    corners = characteristic_frequencies(models)
    grid.append(corners)
    grid.append(corners * (1 + 1e-3))
    grid.append(corners * (1 - 1e-3))
    if delay > 0:
        top = hi if delay_until is None else min(hi, delay_until)
        step = np.pi / (16.0 * delay)
        count = min(int(top / step) + 1, MAX_DELAY_POINTS)
        grid.append(np.linspace(step, count * step, count))
    w = np.unique(np.concatenate(grid))
    return w[w > 0]


def rolloff_frequency(
    magnitude: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    models: Iterable[Model],
    *,
    level: float = 1e-6,
    factor: float = 10.0,
) -> float:
    """*factor* times the highest frequency of the span where ``magnitude(w) >= level``.

    Above it a delay can no longer change the value by more than *level*, so
    a delay grid need not go further.
    """
    lo, hi = frequency_span(models)
    w = np.logspace(np.log10(lo), np.log10(hi), 2001)
    above = np.flatnonzero(magnitude(w) >= level)
    if above.size == 0:
        return lo
    return float(min(hi, factor * w[above[-1]]))
