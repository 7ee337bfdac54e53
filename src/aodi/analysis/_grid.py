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

from ..limits import check_limit
from ..loop import Loop
from ..system import System

#: Anything a grid is placed for: a system of any type (the System protocol).
Model = System

#: How far above the span's top :func:`rolloff_frequency` may look (a factor).
MAX_EXTENSION = 1e8
#: Density of the logarithmic part of every grid.
POINTS_PER_DECADE = 200


def characteristic_frequencies(models: Iterable[Model]) -> NDArray[np.float64]:
    """Every model's :meth:`~aodi.system.System.corner_frequencies`, sorted."""
    values: list[float] = []
    for m in models:
        values.extend(float(v) for v in m.corner_frequencies() if v > 0 and np.isfinite(v))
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
    points_per_decade: int = POINTS_PER_DECADE,
    delay_until: float | None = None,
) -> NDArray[np.float64]:
    """A sorted grid of positive frequencies for *models*, resolving *delay*.

    *delay_until* ends the linear delay grid (default: the top of the span);
    it may lie above the span, which then extends to it. Raises
    ResourceLimitError if the delay grid needs more than
    :attr:`aodi.limits.Limits.max_frequency_points` points.
    """
    models = list(models)
    lo, hi = frequency_span(models)
    top = hi if delay_until is None else float(delay_until)
    hi = max(hi, top)
    decades = np.log10(hi / lo)
    grid = [np.logspace(np.log10(lo), np.log10(hi), int(decades * points_per_decade) + 1)]
    corners = characteristic_frequencies(models)
    grid.append(corners)
    grid.append(corners * (1 + 1e-3))
    grid.append(corners * (1 - 1e-3))
    if delay > 0:
        step = np.pi / (16.0 * delay)
        needed = top / step + 1
        check_limit(
            "max_frequency_points",
            needed,
            f"resolving the {delay:g} s delay up to {top:.3g} rad/s "
            f"(a point every {step:.3g} rad/s)",
        )
        count = int(needed)
        grid.append(np.linspace(step, count * step, count))
    w = np.unique(np.concatenate(grid))
    return w[w > 0]


def rolloff_frequency(
    magnitude: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    models: Iterable[Model],
    *,
    level: float = 1e-6,
    factor: float = 10.0,
    extend: bool = False,
    points: int = 2001,
    at_corners: bool = False,
    samples: NDArray[np.float64] | None = None,
) -> float:
    """*factor* times the highest frequency where ``magnitude(w) >= level``.

    Above it a delay can no longer change the value by more than *level*, so
    a delay grid need not go further. The search covers the span of
    :func:`frequency_span`; with *extend*, while the magnitude is still above
    *level* and falling at the top, it goes on decade by decade (up to
    :data:`MAX_EXTENSION` times the span's top): a loop with a large gain rolls
    off late, and a count of its unstable modes must look that far. The span is sampled on
    *points* logarithmic points, with *at_corners* at the models' corner frequencies too
    (where a resonance peaks, however narrow); or on *samples* (sorted, spanning it) instead.
    """
    models = list(models)
    lo, hi = frequency_span(models)
    if samples is not None:
        w = np.asarray(samples, dtype=np.float64)
    else:
        w = np.logspace(np.log10(lo), np.log10(hi), points)
        if at_corners:
            w = np.unique(np.concatenate([w, characteristic_frequencies(models)]))
    mag = magnitude(w)
    ceiling = hi * MAX_EXTENSION
    while extend and mag[-1] >= level and w[-1] < ceiling:
        ext = np.logspace(np.log10(w[-1]), np.log10(w[-1]) + 2, max(41, points // 10))[1:]
        more = magnitude(ext)
        w, mag = np.concatenate([w, ext]), np.concatenate([mag, more])
        if not more[-1] < 0.5 * more[0]:  # not rolling off (a biproper or neutral channel)
            break
    above = np.flatnonzero(mag >= level)
    if above.size == 0:
        return lo
    return float(min(w[-1], factor * w[above[-1]]))


def loop_grid(
    loop: Loop,
    *,
    level: float,
    factor: float = 10.0,
    points_per_decade: int = POINTS_PER_DECADE,
) -> tuple[NDArray[np.float64], float]:
    """The grid of *loop* (its models and its delay) up to where ``|L| = |C G|`` rolls off.

    Returns the grid and the frequency ``top`` where the delay grid ends:
    *factor* times the highest frequency with ``|L| >= level``.
    """
    models = loop.grid_models()
    top = rolloff_frequency(lambda x: np.abs(loop.loop_gain(x)), models, level=level, factor=factor)
    grid = frequency_grid(
        models, delay=loop.max_delay, points_per_decade=points_per_decade, delay_until=top
    )
    return grid, top
