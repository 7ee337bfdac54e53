"""Reference signals of the paper, in closed form.

The paper filters its desired signals: ``r = yd / (s + 1)``. Both references
below are the exact solutions of that filter (zero initial state), so that a
simulation samples the true ``r`` rather than a numerically filtered one.

>>> r = filtered_step(start=1.0)
>>> float(r(1.0)), round(float(r(2.0)), 12)   # 1 - e^{-(t - 1)}
(0.0, 0.632120558829)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import SignalError
from .limits import check_limit

__all__ = ["Signal", "constant", "filtered_sine", "filtered_step", "sinusoid", "time_grid"]

Signal = Callable[[NDArray[np.float64]], NDArray[np.float64]]

#: Default simulation step (s). See :mod:`aodi.simulation` for the accuracy it gives.
DEFAULT_DT = 1e-3


def time_grid(t_final: float, dt: float = DEFAULT_DT, t0: float = 0.0) -> NDArray[np.float64]:
    """A uniform grid ``t0, t0 + dt, ..., t_final`` (``t_final`` included when reachable).

    Raises SignalError for a step that is not finite and positive or an end not after
    the start, and ResourceLimitError (before allocating) for more points than
    :attr:`aodi.limits.Limits.max_samples`.

    Parameters
    ----------
    t_final : float
        The end (s).
    dt : float, optional
        The step (s).
    t0 : float, optional
        The start (s).

    Returns
    -------
    ndarray
        The grid.

    Raises
    ------
    SignalError
        For a bad step or end.
    ResourceLimitError
        For more points than ``max_samples``.

    Examples
    --------
    >>> time_grid(1.0, 0.25).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    try:
        tf, h, start = float(t_final), float(dt), float(t0)
    except (TypeError, ValueError) as exc:
        raise SignalError(
            f"t_final, dt and t0 must be numbers, got {t_final!r}, {dt!r}, {t0!r}"
        ) from exc
    if not (np.isfinite(tf) and np.isfinite(start)):
        raise SignalError(f"t_final and t0 must be finite, got {t_final!r} and {t0!r}")
    if not (np.isfinite(h) and h > 0.0):
        raise SignalError(f"the time step dt must be finite and > 0, got {dt!r}")
    if not tf > start:
        raise SignalError(f"t_final ({tf}) must be after t0 ({start})")
    count = (tf - start) / h + 1
    check_limit("max_samples", count, f"a time grid from {start:g} to {tf:g} s at dt = {h:g} s")
    n = round((tf - start) / h)
    if n < 1:
        raise SignalError(f"dt = {h:g} s is longer than the span {tf - start:g} s")
    return start + h * np.arange(n + 1, dtype=np.float64)


def filtered_step(start: float = 1.0, amplitude: float = 1.0) -> Signal:
    """``r = yd / (s + 1)`` with ``yd = amplitude * 1(t - start)``: ``1 - e^{-(t - start)}``.

    Parameters
    ----------
    start : float, optional
        When the step starts (s).
    amplitude : float, optional
        Its height.

    Returns
    -------
    Signal
        ``r(t)``, vectorised over *t*, 0 before *start*.
    """

    def r(t: ArrayLike) -> NDArray[np.float64]:
        tt = np.asarray(t, dtype=np.float64)
        tau = np.maximum(tt - start, 0.0)
        return np.asarray(amplitude * -np.expm1(-tau), dtype=np.float64)

    return r


def filtered_sine(start: float = 1.0, omega: float = 1.0, amplitude: float = 1.0) -> Signal:
    """``r = yd / (s + 1)`` with ``yd(t) = amplitude * sin(omega t)`` for ``t >= start``, else 0.

    Closed form (convolution with ``e^{-t}``), for ``t >= start``::

        r = A [ (sin wt - w cos wt) - e^{-(t - t0)} (sin wt0 - w cos wt0) ] / (1 + w^2)

    Parameters
    ----------
    start : float, optional
        When ``yd`` starts (s).
    omega : float, optional
        Frequency (rad/s).
    amplitude : float, optional
        Amplitude of ``yd``.

    Returns
    -------
    Signal
        ``r = yd/(s+1)`` in closed form.
    """

    def r(t: ArrayLike) -> NDArray[np.float64]:
        tt = np.asarray(t, dtype=np.float64)
        w = omega
        steady = np.sin(w * tt) - w * np.cos(w * tt)
        at_start = np.sin(w * start) - w * np.cos(w * start)
        value = (steady - np.exp(-np.maximum(tt - start, 0.0)) * at_start) / (1.0 + w * w)
        return np.asarray(np.where(tt >= start, amplitude * value, 0.0), dtype=np.float64)

    return r


def constant(value: float) -> Signal:
    """The constant signal *value* (vectorised: one value per time point).

    Parameters
    ----------
    value : float
        The level.

    Returns
    -------
    Signal
        ``t -> value``.

    Examples
    --------
    >>> constant(2.0)(np.array([0.0, 1.0])).tolist()
    [2.0, 2.0]
    """
    v = float(value)

    def c(t: ArrayLike) -> NDArray[np.float64]:
        return np.full(np.shape(t), v, dtype=np.float64)

    return c


def sinusoid(amplitude: float, omega: float, offset: float = 0.0) -> Signal:
    """``offset + amplitude sin(omega t)`` (vectorised), from ``t = 0``.

    Parameters
    ----------
    amplitude : float
        Amplitude.
    omega : float
        Frequency (rad/s).
    offset : float, optional
        Mean value.

    Returns
    -------
    Signal
        The sinusoid.

    Examples
    --------
    >>> round(float(sinusoid(1.85, 16.1, 0.3)(np.pi / 32.2)), 12)   # Rohrs' reference at a peak
    2.15
    """
    a, w, c = float(amplitude), float(omega), float(offset)

    def s(t: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(c + a * np.sin(w * np.asarray(t, dtype=np.float64)), dtype=np.float64)

    return s
