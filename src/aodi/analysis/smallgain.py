"""Theorem 2 and Corollary 1: the small-gain condition.

Theorem 2 (``Gp`` minimum phase, ``Q`` and ``G`` stable): the loop is stable
if ``sup_w |(1 - G Gp^-1) Q (j w)| < 1`` (16). Corollary 1 writes the same
quantity in relative form, ``G = (1 + Delta) Gp``, as ``sup |Delta Q|``.

The supremum is computed by :func:`peak_magnitude`:

1. sample ``|H|`` on a grid that covers every pole and zero, resolves the
   delay and includes each resonance frequency (see :mod:`._grid`);
2. refine every local maximum of the samples (and the largest ten) with
   Brent's bounded method on ``log w`` (:func:`scipy.optimize.minimize_scalar`,
   ``xatol = 1e-10``); at a smooth maximum the value error is quadratic in the
   abscissa error, so the peak value is accurate to far better than the
   stated relative accuracy of ``1e-6``;
3. compare with ``w = 0`` and with the value at the top of the grid, where a
   strictly proper ``Q`` has rolled ``|H|`` off.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from ..controller import AODIDesign
from ..loop import Plant, plant_response
from ._grid import Model, frequency_grid, rolloff_frequency
from .stability import plant_is_stable

__all__ = ["PeakResult", "SmallGainResult", "peak_magnitude", "relative_peak", "small_gain"]

#: Relative accuracy promised for the peak value.
PEAK_RTOL = 1e-6
#: How many of the largest local maxima are refined.
REFINED_MAXIMA = 10


@dataclass(frozen=True)
class PeakResult:
    """``sup_w |H(j w)|`` and the frequency where it occurs (``0.0`` for DC)."""

    peak: float
    omega: float


@dataclass(frozen=True)
class SmallGainResult:
    """The verdict of Theorem 2 (or Corollary 1).

    ``holds`` is ``peak < 1``; ``applicable`` says whether the theorem's
    other hypotheses hold (``G`` stable: without it the condition proves
    nothing, whatever the peak).
    """

    peak: float
    omega: float
    holds: bool
    applicable: bool
    rtol: float = PEAK_RTOL

    @property
    def proves_stability(self) -> bool:
        """True if Theorem 2 applies and its condition holds."""
        return self.holds and self.applicable


def peak_magnitude(
    response: Callable[[NDArray[np.float64]], NDArray[np.complex128]],
    grid: NDArray[np.float64],
) -> PeakResult:
    """The supremum of ``|response(w)|`` over ``w >= 0``, refined around every candidate peak.

    *grid* must be sorted, positive and fine enough to put at least one
    sample on the slope of every local maximum (see :mod:`._grid`).

    >>> import numpy as np
    >>> res = peak_magnitude(lambda w: 1 / (1 - w**2 + 0.2j * w), np.logspace(-3, 3, 1201))
    >>> # closed form for 1/(s^2 + 2 zeta s + 1), zeta = 0.1: w = sqrt(1 - 2 zeta^2) = 0.989949,
    >>> # peak = 1 / (2 zeta sqrt(1 - zeta^2)) = 5.025189
    >>> round(res.omega, 6), round(res.peak, 6)
    (0.989949, 5.025189)
    """
    w = np.asarray(grid, dtype=np.float64)
    mag = np.abs(response(w))
    if not np.all(np.isfinite(mag)):
        bad = w[~np.isfinite(mag)]
        raise ValueError(f"response is not finite at w = {bad[:3]} rad/s")
    dc = float(np.abs(response(np.array([0.0])))[0])
    best = PeakResult(dc, 0.0)
    if mag.size < 3:
        return best
    inner = np.flatnonzero((mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1
    inner = inner[np.argsort(mag[inner])[::-1][:REFINED_MAXIMA]]
    top = int(np.argmax(mag))
    cands = set(inner.tolist()) | {top}
    logw = np.log(w)

    def neg(lw: float) -> float:
        return -float(np.abs(response(np.array([np.exp(lw)])))[0])

    for i in cands:
        if 0 < i < w.size - 1:
            res = minimize_scalar(
                neg,
                bounds=(logw[i - 1], logw[i + 1]),
                method="bounded",
                options={"xatol": 1e-10},
            )
            value, where = -float(res.fun), float(np.exp(res.x))
            if mag[i] > value:  # never worse than the sample itself
                value, where = float(mag[i]), float(w[i])
        else:
            value, where = float(mag[i]), float(w[i])
        if value > best.peak:
            best = PeakResult(value, where)
    return best


def _grid_for(design: AODIDesign, G: Plant) -> NDArray[np.float64]:
    models: list[Model] = [design.Gp, design.Q, G]

    def envelope(w: NDArray[np.float64]) -> NDArray[np.float64]:
        # beyond where |G Q / Gp| is negligible the delay in G cannot matter
        g = plant_response(G, w)
        return np.asarray(np.abs(g / design.Gp.freqresp(w) * design.Q.freqresp(w)))

    top = rolloff_frequency(envelope, models, level=1e-9)
    return frequency_grid(models, delay=G.delay, delay_until=top)


def small_gain(design: AODIDesign, G: Plant) -> SmallGainResult:
    """Theorem 2: ``sup_w |(1 - G Gp^-1) Q (j w)|`` and whether it is below one.

    >>> from aodi.models import TransferFunction
    >>> Gp = TransferFunction([1.0], [1.0, 1.0])
    >>> G = TransferFunction([10.0], [1.0, 11.0, 10.0])   # Gp / (0.1 s + 1)
    >>> res = small_gain(AODIDesign.from_eps(Gp, 0.1), G)
    >>> round(res.peak, 9), round(res.omega, 6)   # closed form: T/(T+eps) = 0.5 at 1/sqrt(T eps)
    (0.5, 10.0)
    """

    def h(w: NDArray[np.float64]) -> NDArray[np.complex128]:
        return (1.0 - plant_response(G, w) / design.Gp.freqresp(w)) * design.Q.freqresp(w)

    res = peak_magnitude(h, _grid_for(design, G))
    return SmallGainResult(res.peak, res.omega, res.peak < 1.0, plant_is_stable(G))


def relative_peak(design: AODIDesign, G: Plant) -> SmallGainResult:
    """Corollary 1: ``sup_w |Delta Q (j w)|`` with ``Delta = (G - Gp) / Gp``.

    Mathematically equal to :func:`small_gain` (``(1 - G Gp^-1) Q = -Delta Q``);
    evaluated through ``Delta`` so that a user can inspect the relative error.
    """

    def dq(w: NDArray[np.float64]) -> NDArray[np.complex128]:
        gp = design.Gp.freqresp(w)
        return (plant_response(G, w) - gp) / gp * design.Q.freqresp(w)

    res = peak_magnitude(dq, _grid_for(design, G))
    return SmallGainResult(res.peak, res.omega, res.peak < 1.0, plant_is_stable(G))
