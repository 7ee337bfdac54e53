"""What a frequency plot shows of a loop: its band, its envelopes and its phase, decided once.

The curves of :func:`aodi.analysis.curves.loop_curves` run as far as the
numbers need (a delay's grid to 1e4 rad/s and beyond); a figure shows what a
reader needs. The reports' figures (:mod:`aodi.report.plotting`) and the
studio's plots (:mod:`aodi.studio`) both draw these views, so that they show
the same band, the same wrapped phase and the same envelopes:

* the band: :data:`DISPLAY_DECADES` either side of the frequencies of interest
  (crossovers, the modulus and Theorem 2 peaks, the filter's corner), one
  decade above them for a loop with a dead time, whose phase only turns faster
  beyond (:func:`band`);
* a magnitude that oscillates faster than the axis resolves (a delay's ripple)
  as its upper envelope over :data:`ENVELOPE_LOG_BINS` logarithmic bins
  (:func:`log_upper_envelope`): exact where the curve is smooth;
* the phase unwrapped, or wrapped into ``(-360, 0]`` with a break (NaN) at each
  wrap where a dead time turns it more than three times over the band, as
  MATLAB's ``bode`` with phase wrapping (:func:`display_phase`).

>>> w = np.logspace(-3, 4, 701)
>>> keep = band(w, [1.0], delayed=True)       # two decades below, one above
>>> float(w[keep][0]), float(w[keep][-1])
(0.01, 10.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..analysis import Margins, SmallGainResult
from ..analysis.curves import LoopCurves

__all__ = [
    "DISPLAY_DECADES",
    "ENVELOPE_LOG_BINS",
    "NYQUIST_FLOOR",
    "NYQUIST_STEP",
    "BodeView",
    "NyquistView",
    "Theorem2View",
    "band",
    "bode_view",
    "display_phase",
    "log_upper_envelope",
    "nyquist_view",
    "theorem2_view",
]

FloatArray = NDArray[np.float64]

#: A frequency plot shows this many decades either side of its frequencies of interest
#: (crossovers, the modulus and Theorem 2 peaks, the filter's corner; one decade above
#: them for a loop with a dead time, whose phase only turns faster beyond); the grid that
#: certifies a number runs as far as it must, the figure only as far as a reader needs.
DISPLAY_DECADES = 2.0
#: A curve that oscillates faster than the axis can show is drawn as its upper envelope
#: over this many logarithmic bins of the shown band (about two pixels each).
ENVELOPE_LOG_BINS = 300


def band(
    omega: FloatArray, points: Sequence[float | None], *, delayed: bool = False
) -> NDArray[np.bool_]:
    """The samples of *omega* within DISPLAY_DECADES of the finite, positive *points*.

    Parameters
    ----------
    omega : ndarray
        The grid (increasing).
    points : sequence of float or None
        The frequencies of interest (None and non-positive ones are ignored).
    delayed : bool, optional
        One decade above the points instead of DISPLAY_DECADES (a dead time).

    Returns
    -------
    ndarray of bool
        The samples shown (all of them where fewer than two would be).
    """
    pts = [float(p) for p in points if p is not None and np.isfinite(p) and p > 0]
    if not pts:
        return np.ones(omega.shape, dtype=bool)
    below = 10.0**DISPLAY_DECADES
    above = 10.0 if delayed else below
    keep = (omega >= min(pts) / below) & (omega <= max(pts) * above)
    return keep if np.count_nonzero(keep) >= 2 else np.ones(omega.shape, dtype=bool)


def log_upper_envelope(
    w: FloatArray, y: FloatArray, bins: int = ENVELOPE_LOG_BINS
) -> tuple[FloatArray, FloatArray]:
    """The largest sample of *y* in each of *bins* logarithmic bins of *w*, at its own frequency.

    Exact where the curve is smooth, its upper envelope where it oscillates (the dips
    of ``|1 - G/Gp|`` to 1e-20 between delay-phase wraps say nothing about a supremum,
    and hide the curve).

    Parameters
    ----------
    w, y : ndarray
        Frequencies (positive, increasing) and values.
    bins : int, optional
        Logarithmic bins over ``w``'s span.

    Returns
    -------
    tuple of ndarray
        The kept frequencies and values (at most *bins* of each).

    Examples
    --------
    >>> w = np.logspace(0, 2, 2001)
    >>> ww, yy = log_upper_envelope(w, np.cos(100 * w) ** 2, bins=50)
    >>> ww.size, bool(yy.min() > 0.99)              # the ripple's tops only
    (50, True)
    """
    if w.size <= bins:
        return w, y
    edges = np.linspace(np.log(w[0]), np.log(w[-1]), bins + 1)
    which = np.clip(np.searchsorted(edges, np.log(w), side="right") - 1, 0, bins - 1)
    order = np.lexsort((-y, which))  # by bin, the largest first within each
    first = order[np.r_[True, which[order][1:] != which[order][:-1]]]
    k = np.sort(first)
    return w[k], y[k]


def display_phase(L: NDArray[np.complex128]) -> tuple[FloatArray, bool]:
    """The phase of *L* in degrees as a plot shows it, and whether it is wrapped.

    Parameters
    ----------
    L : ndarray of complex
        The loop gain on the shown band.

    Returns
    -------
    phase : ndarray
        Unwrapped; or, where it spans more than three turns, wrapped into
        ``(-360, 0]`` with NaN at each wrap (a break, not a vertical line).
    wrapped : bool
        Whether it was wrapped.

    Examples
    --------
    >>> w = np.linspace(0.1, 10.0, 1000)
    >>> phase, wrapped = display_phase(np.exp(-2j * w))   # a 2 s dead time: 3.2 turns
    >>> wrapped, bool(np.nanmin(phase) > -360.0), bool(np.isnan(phase).any())
    (True, True, True)
    """
    phase = np.degrees(np.unwrap(np.angle(L)))
    if phase.size == 0 or np.ptp(phase) <= 1080.0:
        return phase, False
    wrapped = -np.mod(-phase, 360.0)
    jumps = np.flatnonzero(np.abs(np.diff(wrapped)) > 180.0)
    wrapped[jumps] = np.nan  # no vertical line where the phase wraps
    return wrapped, True


def _db(z: NDArray[np.complex128]) -> FloatArray:
    return 20 * np.log10(np.maximum(np.abs(z), 1e-300))


@dataclass(frozen=True, kw_only=True)
class BodeView:
    """What a Bode plot of ``L``, ``S`` and ``T`` shows.

    Attributes
    ----------
    magnitudes : dict of str to (ndarray, ndarray)
        ``"L"``, ``"S"``, ``"T"``: frequencies and magnitudes in dB, each its own upper
        envelope on the band.
    omega : ndarray
        The band's frequencies (those of the phase).
    phase : ndarray
        The phase of ``L`` in degrees (:func:`display_phase`; NaN at a wrap).
    wrapped : bool
        Whether the phase is wrapped into ``(-360, 0]``.
    """

    magnitudes: dict[str, tuple[FloatArray, FloatArray]]
    omega: FloatArray
    phase: FloatArray
    wrapped: bool


def _loop_band(curves: LoopCurves, margins: Margins) -> NDArray[np.bool_]:
    points = [margins.gain_crossover, margins.phase_crossover, margins.modulus_frequency]
    return band(curves.omega, points, delayed=curves.delay > 0)


def bode_view(curves: LoopCurves, margins: Margins) -> BodeView:
    """The Bode view of a loop: the band around its crossovers and modulus peak.

    Parameters
    ----------
    curves : LoopCurves
        The loop's curves.
    margins : Margins
        Its margins (their frequencies place the band).

    Returns
    -------
    BodeView
        The magnitudes' envelopes and the displayed phase.
    """
    keep = _loop_band(curves, margins)
    w = curves.omega[keep]
    mags = {name: log_upper_envelope(w, _db(z[keep]))
            for name, z in (("L", curves.L), ("S", curves.S), ("T", curves.T))}  # fmt: skip
    phase, wrapped = display_phase(curves.L[keep])
    return BodeView(magnitudes=mags, omega=w, phase=phase, wrapped=wrapped)


#: The Nyquist view follows ``L`` down to this radius (the spiral of a delayed loop into the
#: origin, a few pixels of a view 5 units wide, is not drawn further) ...
NYQUIST_FLOOR = 0.02
#: ... through vertices at least this far apart (view units, about a pixel).
NYQUIST_STEP = 0.005
#: The region of the complex plane whose path is drawn point by point (beyond it, ``L``
#: is far outside the view near -1 and one vertex per crossing of it suffices).
NYQUIST_BOX = (-6.0, 5.0, -5.0, 5.0)


@dataclass(frozen=True, kw_only=True)
class NyquistView:
    """What a Nyquist plot near ``-1`` shows of ``L(j w)``.

    Attributes
    ----------
    L : ndarray of complex
        ``L(j w)`` from the Bode band's lowest frequency down to radius
        :data:`NYQUIST_FLOOR`, through vertices :data:`NYQUIST_STEP` apart along the path
        (the path within :data:`NYQUIST_BOX`: far outside the view it is not resolved).
    """

    L: NDArray[np.complex128]


def nyquist_view(curves: LoopCurves, margins: Margins) -> NyquistView:
    """The Nyquist view of a loop: ``L`` near ``-1`` (see :class:`NyquistView`).

    Parameters
    ----------
    curves : LoopCurves
        The loop's curves.
    margins : Margins
        Its margins (the Bode band's lower edge starts the path).

    Returns
    -------
    NyquistView
        The vertices of ``L`` shown.
    """
    L = curves.L
    start = int(np.argmax(_loop_band(curves, margins)))
    big = np.flatnonzero(np.abs(L) >= NYQUIST_FLOOR)
    stop = max(int(big[-1]) + 2 if big.size else L.size, start + 2)
    z = L[start:stop]
    x0, x1, y0, y1 = NYQUIST_BOX
    clipped = np.clip(z.real, x0, x1) + 1j * np.clip(z.imag, y0, y1)
    arc = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(clipped)))])
    bins = np.floor(arc / NYQUIST_STEP)
    keep = np.r_[True, bins[1:] != bins[:-1]]
    keep[-1] = True
    return NyquistView(L=z[keep])


@dataclass(frozen=True, kw_only=True)
class Theorem2View:
    """What the Theorem 2 plot shows: its three magnitudes on one band, as upper envelopes.

    Attributes
    ----------
    omega : ndarray
        The shown frequencies.
    curves : dict of str to ndarray
        ``|1 - G/Gp|``, ``|Q|`` and ``|(1 - G/Gp) Q|`` on *omega* (each curve's envelope,
        interpolated onto one axis).
    peak : tuple of float or None
        ``(omega, peak)`` of the refined supremum, where it is finite and at ``w > 0``.
    """

    omega: FloatArray
    curves: dict[str, FloatArray]
    peak: tuple[float, float] | None


def theorem2_view(curves: LoopCurves, small_gain: SmallGainResult) -> Theorem2View:
    """The Theorem 2 view: the band around the filter's corner and the refined peak.

    Parameters
    ----------
    curves : LoopCurves
        The loop's curves.
    small_gain : SmallGainResult
        The refined peak (it places the band and is marked).

    Returns
    -------
    Theorem2View
        The envelopes of the three curves on one axis.
    """
    ok = small_gain.bounded and small_gain.omega > 0
    peak = (small_gain.omega, small_gain.peak) if ok else None
    below = np.flatnonzero(curves.Q < 0.5**0.5)  # the filter's corner
    corner = float(curves.omega[below[0]]) if below.size else None
    keep = band(curves.omega, [corner, peak[0] if peak else None], delayed=curves.delay > 0)
    w = curves.omega[keep]
    shown = {}
    for name, y in (("|1 - G/Gp|", curves.uncertainty), ("|Q|", curves.Q),
                    ("|(1 - G/Gp) Q|", np.maximum(curves.theorem2, 1e-300))):  # fmt: skip
        shown[name] = log_upper_envelope(w, y[keep])
    axis = shown["|(1 - G/Gp) Q|"][0]
    on_axis = {n: np.interp(np.log(axis), np.log(ww), yy) for n, (ww, yy) in shown.items()}
    return Theorem2View(omega=axis, curves=on_axis, peak=peak)
