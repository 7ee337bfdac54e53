"""Gain, phase and delay margins of the equivalent unity-feedback loop ``L = C G``.

Computed from the exact frequency response (delay included) with the
conventions of MATLAB's ``allmargin`` / python-control's
``stability_margins``:

* gain crossovers ``|L(j w_c)| = 1``; phase margin ``PM = 180 + arg L`` in
  degrees, wrapped to (-180, 180];
* phase crossovers ``arg L(j w_p) = -180 (mod 360)``; gain margin
  ``GM = 1 / |L(j w_p)|``, the one closest to 0 dB reported; crossovers
  where ``|L| < 1e-3`` (above 60 dB of margin; a delay makes infinitely
  many) are not listed;
* delay margin: the least extra input delay that destabilises the loop,
  ``min over w_c of PM_rad / w_c`` with ``PM_rad`` wrapped to [0, 2 pi);
* modulus margin: the distance from ``L`` to ``-1``, ``min |1 + L| = 1 / sup |S|``
  (``S = P``, the sensitivity), its supremum refined as in Theorem 2's peak.

Crossings are bracketed on a grid that resolves the delay and refined, all
at once, by Chandrupatla's method (:func:`scipy.optimize.elementwise.find_root`)
to a relative accuracy of ``1e-12`` (Brent's method for one or two brackets).
Margins describe robustness of a stable loop; for an unstable loop they are
still returned but mean little.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq
from scipy.optimize.elementwise import find_root

from .._threads import single_threaded
from ..loop import Loop
from ._grid import loop_grid
from .smallgain import peak_magnitude

#: Phase crossovers where |L| is below this (gain margin above 60 dB) are not listed.
MIN_LOOP_GAIN = 1e-3
#: Relative accuracy of a refined crossing.
CROSSING_XRTOL = 1e-12
#: Up to this many brackets are refined one by one by Brent's method, more all at once by
#: Chandrupatla's (whose vectorised bookkeeping costs more than a few scalar evaluations:
#: two-cart samples, 5.8 -> 3.3 ms a delay margin, the same margins to 1e-12).
SCALAR_BRACKETS = 2

__all__ = ["Margins", "delay_margin", "stability_margins"]


@dataclass(frozen=True, kw_only=True)
class Margins:
    """Stability margins of ``L = C G``.

    A margin is ``inf`` and its crossover frequency ``None`` where the crossing
    does not exist (no phase crossover: infinite gain margin; no gain
    crossover: infinite phase and delay margins). Never NaN.

    Attributes
    ----------
    gain_margin, gain_margin_db : float
        Gain margin as a factor and in dB, at the phase crossover.
    phase_crossover : float or None
        The phase-crossover frequency (rad/s) that sets the gain margin.
    phase_margin : float
        Phase margin (degrees), at the gain crossover.
    gain_crossover : float or None
        The gain-crossover frequency (rad/s) that sets the phase margin.
    delay_margin : float
        Smallest extra input delay (s) that makes a crossing reach -1.
    gain_crossovers, phase_crossovers : tuple of float
        Every crossing found.
    modulus_margin : float
        ``min |1 + L(j w)|``, the distance of the Nyquist curve from -1.
    modulus_frequency : float or None
        Where the modulus margin occurs (rad/s).
    """

    gain_margin: float
    gain_margin_db: float
    phase_crossover: float | None
    phase_margin: float
    gain_crossover: float | None
    delay_margin: float
    gain_crossovers: tuple[float, ...]
    phase_crossovers: tuple[float, ...]
    modulus_margin: float
    modulus_frequency: float | None


def _crossings(
    fun: NDArray[np.float64],
    w: NDArray[np.float64],
    f: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    keep: NDArray[np.bool_] | None = None,
) -> list[float]:
    """Refined roots of the vectorised function *f* at sign changes of *fun* on grid *w*.

    *keep* (per grid point) restricts the search to intervals where it holds
    at either end. Each bracket is refined to a relative accuracy of
    :data:`CROSSING_XRTOL`: up to :data:`SCALAR_BRACKETS` of them one by one by
    Brent's method (:func:`scipy.optimize.brentq`), more all at once by
    Chandrupatla's (:func:`scipy.optimize.elementwise.find_root`): a long delay
    makes hundreds of phase crossovers, and each of its iterations is one
    vectorised evaluation of the loop gain.
    """
    hit = fun == 0.0
    if keep is not None:
        hit &= keep
    out: list[float] = [float(x) for x in w[hit]]  # exact hits on the grid
    change = np.sign(fun[:-1]) * np.sign(fun[1:]) < 0
    if keep is not None:
        change &= keep[:-1] | keep[1:]
    idx = np.flatnonzero(change)
    if 0 < idx.size <= SCALAR_BRACKETS:
        for a, b in zip(w[idx], w[idx + 1], strict=True):
            try:
                out.append(brentq(lambda x: float(f(np.array([x]))[0]), float(a), float(b),
                                  xtol=1e-300, rtol=CROSSING_XRTOL))  # fmt: skip
            except (ValueError, RuntimeError):  # a non-finite value inside: the midpoint
                out.append(0.5 * float(a + b))
    elif idx.size:
        res = find_root(f, (w[idx], w[idx + 1]),
                        tolerances={"xrtol": CROSSING_XRTOL, "xatol": 0.0})  # fmt: skip
        ok = np.asarray(res.success, dtype=bool)
        x = np.asarray(res.x, dtype=np.float64)
        # a bracket the method could not close (a non-finite value inside): its midpoint
        out.extend(float(v) for v in np.where(ok, x, 0.5 * (w[idx] + w[idx + 1])))
    return sorted(out)


@single_threaded
def stability_margins(loop: Loop) -> Margins:
    """Gain, phase, delay and modulus margins of *loop* (see the module docstring).

    Parameters
    ----------
    loop : Loop
        A SISO loop; ``L = -K_y G`` (``C G`` for ``u = C (r - y)``) with its delays exact.

    Returns
    -------
    Margins
        The margins and crossover frequencies (``inf`` and ``None`` where a
        crossing does not exist).

    Examples
    --------
    >>> from aodi.models import TransferFunction
    >>> from aodi.controller import AODIDesign
    >>> from aodi.loop import ClosedLoop
    >>> Gp = TransferFunction([1.0], [1.0, 1.0])
    >>> m = stability_margins(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), Gp))
    >>> round(m.gain_crossover, 9), round(m.phase_margin, 6)  # L = 1/(0.1 s): w_c = 10, PM = 90
    (10.0, 90.0)
    """
    loop.require_siso("stability margins")
    grid, w, L = _loop_gain_samples(loop)

    def imag_part(x: NDArray[np.float64]) -> NDArray[np.float64]:
        v = loop.loop_gain(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(v.imag / np.abs(v), dtype=np.float64)

    wc = _gain_crossovers(loop, w, L)
    # Phase crossovers: Im L changes sign while Re L < 0.
    near = (L.real < 0) & (np.abs(L) >= 0.5 * MIN_LOOP_GAIN)
    cand = np.asarray(_crossings(L.imag / np.abs(L), w, imag_part, keep=near))
    at = loop.loop_gain(cand)
    wp = [float(x) for x, v in zip(cand, at, strict=True)
          if v.real < 0 and abs(v) >= MIN_LOOP_GAIN]  # fmt: skip

    pm, w_c, dm = _phase_and_delay_margins(loop, wc)
    if wp:
        gm_all = 1.0 / np.abs(loop.loop_gain(np.array(wp)))
        j = int(np.argmin(np.abs(np.log(gm_all))))
        gm, w_p = float(gm_all[j]), float(wp[j])
    else:
        gm, w_p = math.inf, None
    gm_db = 20 * math.log10(gm) if math.isfinite(gm) else math.inf
    # above where |L| < MIN_LOOP_GAIN the delay moves |S| by under 1e-3 of its size
    s_peak = peak_magnitude(_sensitivity(loop, float(grid[0])), grid)
    return Margins(
        gain_margin=gm, gain_margin_db=gm_db, phase_crossover=w_p, phase_margin=pm,
        gain_crossover=w_c, delay_margin=dm, gain_crossovers=tuple(wc),
        phase_crossovers=tuple(wp), modulus_margin=1.0 / s_peak.peak,
        modulus_frequency=s_peak.omega,
    )  # fmt: skip


@single_threaded
def delay_margin(loop: Loop) -> float:
    """The delay margin of :func:`stability_margins` alone: the least extra input delay (s)
    that destabilises *loop*, ``min over w_c of PM_rad / w_c`` (``inf`` without a gain
    crossover), without the phase crossovers and the modulus margin.

    Parameters
    ----------
    loop : Loop
        A SISO loop.

    Returns
    -------
    float
        The delay margin, the same number as ``stability_margins(loop).delay_margin``.

    Examples
    --------
    >>> from aodi.models import TransferFunction
    >>> from aodi.controller import AODIDesign
    >>> from aodi.loop import ClosedLoop
    >>> Gp = TransferFunction([2.0], [1.0, 2.0])  # G = Gp: L = 1/(eps s) whatever Gp is
    >>> round(delay_margin(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), Gp)), 9)  # (pi/2) / 10
    0.157079633
    """
    loop.require_siso("the delay margin")
    _, w, L = _loop_gain_samples(loop)
    return _phase_and_delay_margins(loop, _gain_crossovers(loop, w, L))[2]


def _loop_gain_samples(
    loop: Loop,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """The margins' grid, and ``L`` where it is finite and nonzero (with its frequencies)."""
    # crossings with |L| < MIN_LOOP_GAIN are not reported, so the delay grid stops there
    grid, _ = loop_grid(loop, level=MIN_LOOP_GAIN, factor=1.5)
    L = loop.loop_gain(grid)
    finite = np.isfinite(L) & (L != 0)  # L = 0 everywhere (a zero plant): no crossing at all
    return grid, grid[finite], L[finite]


def _gain_crossovers(loop: Loop, w: NDArray[np.float64], L: NDArray[np.complex128]) -> list[float]:
    """Every ``|L(j w_c)| = 1``, refined from the samples *L* on *w*."""

    def log_mag(x: NDArray[np.float64]) -> NDArray[np.float64]:
        with np.errstate(divide="ignore"):
            return np.asarray(np.log(np.abs(loop.loop_gain(x))), dtype=np.float64)

    return _crossings(np.log(np.abs(L)), w, log_mag)


def _phase_and_delay_margins(loop: Loop, wc: list[float]) -> tuple[float, float | None, float]:
    """The phase margin (degrees) nearest zero and its crossover, and the delay margin."""
    if not wc:
        return math.inf, None, math.inf
    lc = loop.loop_gain(np.array(wc))
    pm_all = np.degrees(np.angle(-lc))  # 180 + arg L, wrapped to (-180, 180]
    i = int(np.argmin(np.abs(pm_all)))
    dm_all = np.mod(np.radians(pm_all), 2 * np.pi) / np.asarray(wc)
    return float(pm_all[i]), float(wc[i]), float(np.min(dm_all))


def _sensitivity(
    loop: Loop, w_low: float
) -> Callable[[NDArray[np.float64]], NDArray[np.complex128]]:
    """``S = 1 / (1 + L)``: 0 where ``L`` is infinite (a pole on the axis); where ``L`` is
    undefined at ``w = 0`` (a factor ``s`` of ``K`` against one of ``G``, cancelled in no
    polynomial form), its limit from the grid's lowest frequency *w_low* (three decades
    below the slowest corner)."""

    def s_of(x: NDArray[np.float64]) -> NDArray[np.complex128]:
        L = loop.loop_gain(x)
        with np.errstate(invalid="ignore"):
            infinite = np.isinf(np.abs(L))
        undefined = np.isnan(L) & ~infinite & (x == 0.0)
        if np.any(undefined):
            L = np.where(undefined, loop.loop_gain(np.array([w_low]))[0], L)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            out = 1.0 / (1.0 + np.where(infinite, 0.0, L))
        return np.asarray(np.where(infinite, 0.0, out), dtype=np.complex128)

    return s_of
