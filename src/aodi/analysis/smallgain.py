"""Theorem 2 and Corollary 1: the small-gain condition.

Theorem 2 (``Gp`` minimum phase, ``Q`` and ``G`` stable): the loop is stable
if ``sup_w |(1 - G Gp^-1) Q (j w)| < 1`` (16). Corollary 1 writes the same
quantity in relative form, ``G = (1 + Delta) Gp``, as ``sup |Delta Q|``.

The IMC generalisation (``Gp = Gp_i Gp_n``, :mod:`aodi.controller`): the
characteristic equation is ``1 + Q Gp_i^-1 (G - Gp) = 0``, and with ``G``,
``Gp`` and ``Q`` stable (so ``Q Gp_i^-1`` is stable too) the small-gain
theorem makes the loop stable if ``sup_w |(G - Gp) Gp_i^-1 Q (j w)| < 1``.
With ``Gp_n = 1`` this is (16); in general ``|(G - Gp) Gp_i^-1 Q| =
|Delta Q|`` still, because ``|Gp_n(j w)| = 1``. The curve is evaluated as
``|G Gp_i^-1 - Gp_n| |Q|``.

The supremum is computed by :func:`peak_magnitude`:

1. sample ``|H|`` on a grid that covers every pole and zero, resolves the
   delay and includes each resonance frequency (see :mod:`._grid`);
2. refine the largest ten local maxima of the samples (and the largest
   sample) on ``log w``, each in the bracket of its two neighbours, all at
   once by Chandrupatla's method (:func:`scipy.optimize.elementwise.find_minimum`,
   ``xatol = 1e-10``); at a smooth maximum the value error is quadratic in the
   abscissa error, so the peak value is accurate to far better than the
   stated relative accuracy of ``1e-6``;
3. compare with ``w = 0`` and with the value at the top of the grid, where a
   strictly proper ``Q`` has rolled ``|H|`` off.

A plant with a pole on the imaginary axis (an integrator, an undamped mode)
makes ``|H|`` unbounded there: the peak is reported as ``inf`` at that
frequency, and Theorem 2 as not applicable (it needs a stable ``G``), with
the reason; never NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar
from scipy.optimize.elementwise import find_minimum

from .._threads import single_threaded
from ..controller import AODIDesign
from ..delay import DelayedSystem
from ..errors import NumericalError
from ..loop import ClosedLoop
from ..system import System, freqresp_or_inf
from ._grid import Model, frequency_grid, rolloff_frequency
from .stability import plant_is_stable, rational_modes

__all__ = [
    "PeakResult",
    "SmallGainResult",
    "peak_magnitude",
    "relative_peak",
    "small_gain",
    "theorem2_curve",
]

FloatArray = NDArray[np.float64]

#: Relative accuracy promised for the peak value.
PEAK_RTOL = 1e-6
#: How many of the largest local maxima are refined.
REFINED_MAXIMA = 10
#: ... of those whose sample is at least this fraction of the largest sample: a maximum
#: sampled below half the largest sample would have to more than double between two grid
#: points (a resonance narrower than the grid's spacing, away from every corner of the
#: models, where the grid itself would not have seen it). On 1700 loops (1000 property-test
#: loops, 300 IMC ones, 200 samples of each shipped campaign) every peak is the same to the
#: last bit as with all ten refined.
REFINE_FRACTION = 0.5
#: Absolute tolerance of a refined maximum's abscissa on ``log w`` (relative to the sample's).
REFINE_XATOL = 1e-10
#: Up to this many brackets are refined one by one by Brent's bounded method, more all at
#: once by Chandrupatla's: the vectorised method's bookkeeping costs about 0.25 ms an
#: iteration, more than a few scalar evaluations (two-cart samples: 9.1 -> 6.6 ms a peak,
#: the same peaks to 2e-13).
SCALAR_BRACKETS = 2


@dataclass(frozen=True, kw_only=True)
class PeakResult:
    """``sup_w |H(j w)|`` and the frequency where it occurs (``0.0`` for DC).

    Attributes
    ----------
    peak : float
        The supremum of the magnitude.
    omega : float
        Where it occurs (rad/s).
    """

    peak: float
    omega: float


@dataclass(frozen=True, kw_only=True)
class SmallGainResult:
    """The verdict of Theorem 2 (or Corollary 1).

    ``holds`` is ``peak < 1``; ``applicable`` says whether the theorem's
    other hypotheses hold (``G`` stable: without it the condition proves
    nothing, whatever the peak). ``peak`` is ``inf`` when ``G`` has a pole on
    the imaginary axis (at ``omega``); ``reason`` says in one sentence what the
    result means.

    Attributes
    ----------
    peak : float
        ``sup_w |(1 - G Gp^-1) Q (j w)|`` (``inf`` at a plant pole on the axis).
    omega : float
        Where the supremum occurs (rad/s).
    holds : bool
        ``peak < 1``.
    applicable : bool
        Whether the theorem's other hypotheses hold.
    reason : str
        One sentence on what the result means.
    rtol : float
        Relative accuracy of *peak*.
    bounded : bool
        False if the peak is infinite (``G`` has a pole on the imaginary axis).
    proves_stability : bool
        True if Theorem 2 applies and its condition holds.
    """

    peak: float
    omega: float
    holds: bool
    applicable: bool
    reason: str
    rtol: float = PEAK_RTOL
    bounded: bool = field(init=False)
    proves_stability: bool = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "bounded", bool(np.isfinite(self.peak)))
        object.__setattr__(self, "proves_stability", self.holds and self.applicable)


def peak_magnitude(
    response: Callable[[NDArray[np.float64]], NDArray[np.complex128] | NDArray[np.float64]],
    grid: NDArray[np.float64],
) -> PeakResult:
    """The supremum of ``|response(w)|`` over ``w >= 0``, refined around every candidate peak.

    *grid* must be sorted, positive and fine enough to put at least one
    sample on the slope of every local maximum (see :mod:`._grid`).

    Parameters
    ----------
    response : callable
        ``w -> H(j w)`` (complex or magnitude), vectorised over ``w``.
    grid : ndarray
        Sorted, positive frequencies (rad/s) that resolve every local maximum.

    Returns
    -------
    PeakResult
        The supremum and where it occurs.

    Raises
    ------
    NumericalError
        If the response is not finite on the grid.

    Examples
    --------
    >>> import numpy as np
    >>> res = peak_magnitude(lambda w: 1 / (1 - w**2 + 0.2j * w), np.logspace(-3, 3, 1201))
    >>> # closed form for 1/(s^2 + 2 zeta s + 1), zeta = 0.1: w = sqrt(1 - 2 zeta^2) = 0.989949,
    >>> # peak = 1 / (2 zeta sqrt(1 - zeta^2)) = 5.025189
    >>> round(res.omega, 6), round(res.peak, 6)
    (0.989949, 5.025189)
    """
    w = np.asarray(grid, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        mag = np.abs(response(w))
        dc = float(np.abs(response(np.array([0.0])))[0])
    if np.isnan(dc) or np.any(np.isnan(mag)):
        bad = w[np.isnan(mag)] if np.any(np.isnan(mag)) else np.array([0.0])
        raise NumericalError(
            f"the response is undefined (0/0) at w = {bad[:3]} rad/s; cancel the common "
            "factor of its numerator and denominator"
        )
    if np.isinf(dc):
        return PeakResult(peak=np.inf, omega=0.0)
    if np.any(np.isinf(mag)):
        return PeakResult(peak=np.inf, omega=float(w[np.isinf(mag)][0]))
    best = PeakResult(peak=dc, omega=0.0)
    if mag.size < 3:
        return best
    inner = np.flatnonzero((mag[1:-1] >= mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1
    inner = inner[np.argsort(mag[inner])[::-1][:REFINED_MAXIMA]]
    inner = inner[mag[inner] >= REFINE_FRACTION * float(np.max(mag))]
    cands = np.union1d(inner, [int(np.argmax(mag))])
    values, where = mag[cands].copy(), w[cands].copy()  # never worse than the samples
    mid = (cands > 0) & (cands < w.size - 1)
    if np.any(mid):
        i = cands[mid]
        logw = np.log(w)
        refined = _refine_maxima(response, (logw[i - 1], logw[i], logw[i + 1]))
        better = np.isfinite(refined[0]) & (refined[0] > values[mid])
        values[mid] = np.where(better, refined[0], values[mid])
        where[mid] = np.where(better, refined[1], where[mid])
    k = int(np.argmax(values))
    if values[k] > best.peak:
        return PeakResult(peak=float(values[k]), omega=float(where[k]))
    return best


def _refine_maxima(
    response: Callable[[NDArray[np.float64]], NDArray[np.complex128] | NDArray[np.float64]],
    bracket: tuple[FloatArray, FloatArray, FloatArray],
) -> tuple[FloatArray, FloatArray]:
    """Every local maximum of ``|response|`` in its bracket on ``log w``.

    Up to :data:`SCALAR_BRACKETS` brackets are refined one by one by Brent's
    bounded method (:func:`scipy.optimize.minimize_scalar`); more all at once
    by Chandrupatla's bracketing minimiser
    (:func:`scipy.optimize.elementwise.find_minimum`), each of whose iterations
    is one vectorised call of *response*. Both work on ``x = log w - log w_k``
    (``w_k`` the bracket's sample) and stop within :data:`REFINE_XATOL` plus
    ``sqrt(eps) |x|``: on ``log w`` itself, the relative term ``sqrt(eps) |log w|``
    (1.4e-7 at 1e4 rad/s) lost 5.7e-5 of the height of a resonance narrower
    than 0.01 rad/s at 13 398 rad/s (seed 44 of ``tests/random_loops.py``, its
    modulus margin, checked on a dense grid). Returns the maxima and their
    frequencies (NaN where a bracket could not be refined: a flat or
    non-finite one).
    """

    def neg(lw: FloatArray) -> FloatArray:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return -np.abs(np.asarray(response(np.exp(lw))))

    lo, mid, hi = bracket
    if lo.size <= SCALAR_BRACKETS:
        peak, where = np.full(lo.size, np.nan), np.full(lo.size, np.nan)
        for k in range(lo.size):
            c = float(mid[k])
            res = minimize_scalar(lambda x, c=c: float(neg(np.array([c + x]))[0]),
                                  bounds=(float(lo[k]) - c, float(hi[k]) - c), method="bounded",
                                  options={"xatol": REFINE_XATOL})  # fmt: skip
            if res.success and np.isfinite(res.fun):
                peak[k], where[k] = -float(res.fun), math.exp(c + float(res.x))
        return peak, where
    with np.errstate(divide="ignore", invalid="ignore"):  # a flat bracket: 0/0 inside scipy
        res = find_minimum(lambda x, c: neg(c + x), (lo - mid, np.zeros_like(mid), hi - mid),
                           args=(mid,), tolerances={"xatol": REFINE_XATOL})  # fmt: skip
    ok = np.asarray(res.success, dtype=bool)
    peak = np.where(ok, -np.asarray(res.f_x, dtype=np.float64), np.nan)
    return peak, np.where(ok, np.exp(mid + np.asarray(res.x, dtype=np.float64)), np.nan)


#: Where ``|G Q / Gp|`` is below this, the delay grid of the small-gain curve ends.
ENVELOPE_LEVEL = 1e-9
#: How far beyond the last envelope sample above :data:`ENVELOPE_LEVEL` it goes (a factor).
ENVELOPE_FACTOR = 2.0


def _grid_for(
    design: AODIDesign, G: System, h: Callable[[FloatArray], FloatArray]
) -> NDArray[np.float64]:
    """The small-gain grid: the models' span, and the delay resolved where it can matter.

    The delay that makes the curve oscillate is the plant's relative to the
    internal model's dead time: for a plant with an input delay ``tau``,
    ``|G / Gp_i - Gp_n| = |G_r e^(-j w (tau - theta)) / Gp_i - A|`` turns with
    ``|tau - theta|``; otherwise every delay counts. The linear grid that
    resolves it ends at the lower of two frequencies:

    * where ``|G Q / Gp| < ENVELOPE_LEVEL`` for good: above it the curve is within
      that level of ``|Q|``, which is delay-free and resolved by the logarithmic
      grid. The envelope is sampled on 2001 logarithmic points over the span, so
      a factor of 2 beyond its last sample above the level puts the top past the
      true crossing;
    * for a plant with an input delay, where the delay-free bound
      ``(|G / Gp| + 1) |Q| >= |(G / Gp_i - Gp_n) Q|`` (``|Gp_n| = |A| = 1``) falls
      below the largest value of the curve on the logarithmic grid, with the same
      factor of 2: above it no value can reach the supremum. A long delay is then
      resolved only where the loop gain is still significant, however long it is.
    """
    models: list[Model] = [design.Gp, design.Q, G]

    def envelope(w: NDArray[np.float64]) -> NDArray[np.float64]:
        s = 1j * w
        with np.errstate(invalid="ignore", over="ignore"):
            g = freqresp_or_inf(G, w)[..., 0, 0]
            return np.asarray(np.abs(g / design.Gp(s) * design.Q(s)))

    top = rolloff_frequency(envelope, models, level=ENVELOPE_LEVEL, factor=ENVELOPE_FACTOR)
    delay = _relative_delay(design, G)
    if delay and DelayedSystem.of(G).input_delayed() is not None:
        base = frequency_grid(models)
        with np.errstate(invalid="ignore", over="ignore"):
            best = max(float(np.max(h(base))), float(h(np.zeros(1))[0]))
            bound = envelope(base) + np.abs(design.Q(1j * base))
        reach = base[bound >= best]
        if np.all(np.isfinite(bound)) and reach.size:
            top = min(top, ENVELOPE_FACTOR * float(reach[-1]))
    return frequency_grid(models, delay=delay, delay_until=top)


def _relative_delay(design: AODIDesign, G: System) -> float:
    """The delay the small-gain curve turns with: ``|tau - theta|`` for a plant with an input
    delay ``tau``, else the largest delay of the plant and the internal model."""
    form = DelayedSystem.of(G)
    single = form.input_delayed()
    theta = design.delay
    if single is not None:
        return abs(single[1] - theta)
    return max([*form.delays, theta])


def _axis_pole_frequency(G: System) -> float | None:
    """The lowest ``|Im p|`` of a pole of ``G`` on the imaginary axis, None if there is none.

    A pole counts as on the axis if its real part is within ``1e-10 |p|`` of zero
    (its own size, so the test does not depend on units); an exact integrator
    has ``p = 0``.
    """
    poles = rational_modes(G)
    if poles is None:
        return None  # a delay inside the plant: detected from the response on the grid instead
    on = np.abs(poles.real) <= 1e-10 * np.abs(poles)
    return float(np.min(np.abs(poles.imag[on]))) if np.any(on) else None


def _verdict(res: PeakResult, G: System, what: str) -> SmallGainResult:
    """The SmallGainResult for a peak *res* of *what*, with its reason."""
    stable = plant_is_stable(G)
    axis = _axis_pole_frequency(G)
    if axis is not None:
        return SmallGainResult(
            peak=np.inf, omega=axis, holds=False, applicable=False,
            reason=f"G has a pole on the imaginary axis at w = {axis:.6g} rad/s, where {what} is "
            "unbounded; Theorem 2 needs a stable G and does not apply (use the exact "
            "closed-loop verdict of Theorem 1)",
        )  # fmt: skip
    if not np.isfinite(res.peak):
        return SmallGainResult(
            peak=np.inf, omega=res.omega, holds=False, applicable=False,
            reason=f"{what} is unbounded at w = {res.omega:.6g} rad/s; Theorem 2 does not apply",
        )  # fmt: skip
    holds = res.peak < 1.0
    if not stable:
        reason = (
            f"G is unstable, so Theorem 2 does not apply whatever the peak (sup {what} = "
            f"{res.peak:.6g} at w = {res.omega:.6g} rad/s); use the exact verdict of Theorem 1"
        )
    elif holds:
        reason = f"sup {what} = {res.peak:.6g} < 1 at w = {res.omega:.6g} rad/s: the loop is stable"
    else:
        reason = (
            f"sup {what} = {res.peak:.6g} >= 1 at w = {res.omega:.6g} rad/s: the small-gain "
            "test is inconclusive (Theorem 1 decides)"
        )
    return SmallGainResult(peak=res.peak, omega=res.omega, holds=holds, applicable=stable,
                           reason=reason)  # fmt: skip


def theorem2_curve(loop: ClosedLoop, omega: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """``|G Gp_i^-1 - Gp_n|`` and ``|Q|`` at *omega*; their product is Theorem 2's curve.

    With ``Gp_n = 1`` (the paper's case) the first factor is ``|1 - G Gp^-1|``.

    Parameters
    ----------
    loop : ClosedLoop
        The loop (``Gp``, ``Q`` and the true plant ``G``, delays exact).
    omega : array_like
        Frequencies (rad/s).

    Returns
    -------
    (ndarray, ndarray)
        The two magnitudes; ``inf`` where ``G`` has a pole on the axis.
    """
    w = np.asarray(omega, dtype=np.float64)
    f = loop.design.factorisation
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        g = freqresp_or_inf(loop.G, w)[..., 0, 0]
        if f.is_trivial:
            unc = np.abs(1.0 - g / loop.design.Gp(1j * w))
        else:
            unc = np.abs(g / f.invertible(1j * w) - f.noninvertible(1j * w))
    return np.asarray(unc, dtype=np.float64), np.asarray(np.abs(loop.design.Q(1j * w)))


def _curve_name(loop: ClosedLoop) -> str:
    return "|(1 - G Gp^-1) Q|" if loop.design.factorisation.is_trivial else "|(G - Gp) Gp_i^-1 Q|"


@single_threaded
def small_gain(loop: ClosedLoop) -> SmallGainResult:
    """Theorem 2: ``sup_w |(1 - G Gp^-1) Q (j w)|`` and whether it is below one.

    For a ``Gp`` with a dead time or right-half-plane zeros, the IMC
    generalisation ``sup_w |(G - Gp) Gp_i^-1 Q (j w)|`` (see the module docstring).

    Parameters
    ----------
    loop : ClosedLoop
        The controller (``Gp``, ``Q``) around the true plant ``G`` (delay exact).

    Returns
    -------
    SmallGainResult
        The peak (``inf`` for a plant pole on the axis), where it occurs, whether
        it is below 1, whether the theorem applies (``G`` stable), and why.

    Raises
    ------
    ResourceLimitError
        If resolving a long delay needs more frequency points than the limit.

    Examples
    --------
    >>> from aodi.models import TransferFunction
    >>> Gp = TransferFunction([1.0], [1.0, 1.0])
    >>> G = TransferFunction([10.0], [1.0, 11.0, 10.0])   # Gp / (0.1 s + 1)
    >>> res = small_gain(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), G))
    >>> round(res.peak, 9), round(res.omega, 6)   # closed form: T/(T+eps) = 0.5 at 1/sqrt(T eps)
    (0.5, 10.0)
    """
    G = loop.G
    if _axis_pole_frequency(G) is not None:
        return _verdict(PeakResult(peak=np.inf, omega=0.0), G, _curve_name(loop))

    def h(w: NDArray[np.float64]) -> NDArray[np.float64]:
        unc, q = theorem2_curve(loop, w)
        return unc * q

    res = peak_magnitude(h, _grid_for(loop.design, G, h))
    return _verdict(res, G, _curve_name(loop))


def relative_peak(loop: ClosedLoop) -> SmallGainResult:
    """Corollary 1: ``sup_w |Delta Q (j w)|`` with ``Delta = (G - Gp) / Gp``.

    Mathematically equal to :func:`small_gain` (``(1 - G Gp^-1) Q = -Delta Q``, and
    ``|(G - Gp) Gp_i^-1 Q| = |Delta Q|`` on the axis in the IMC generalisation);
    evaluated through ``Delta`` so that a user can inspect the relative error.

    Parameters
    ----------
    loop : ClosedLoop
        The loop whose relative error ``Delta = (G - Gp)/Gp`` is formed.

    Returns
    -------
    SmallGainResult
        As :func:`small_gain`, evaluated through the relative error ``Delta``.
    """
    design, G = loop.design, loop.G
    if _axis_pole_frequency(G) is not None:
        return _verdict(PeakResult(peak=np.inf, omega=0.0), G, "|Delta Q|")

    def dq(w: NDArray[np.float64]) -> NDArray[np.complex128]:
        gp = design.Gp(1j * w)
        return (freqresp_or_inf(G, w)[..., 0, 0] - gp) / gp * design.Q(1j * w)

    def mag(w: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(np.abs(dq(w)), dtype=np.float64)

    res = peak_magnitude(dq, _grid_for(design, G, mag))
    return _verdict(res, G, "|Delta Q|")
