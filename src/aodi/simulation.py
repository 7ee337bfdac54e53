"""Time responses of the AOD-DI loop, with an exact plant delay.

Method
------
The loop (observer-form controller plus plant, :attr:`ClosedLoop.open_state_space`)
is discretised exactly for inputs that are linear between samples
(first-order hold, FOH), using one matrix exponential of an augmented
matrix (:func:`scipy.linalg.expm`), as ``scipy.signal.lsim`` does:

* **Delay-free plant**: the closed loop is an LTI system driven by ``r`` and
  ``d``. The only error is the FOH interpolation of ``r`` and ``d`` between
  samples, ``<= dt^2/8 max|r''|`` per step: at the default step
  ``dt = 1e-3`` s and the paper's references, the response matches the
  analytic (matrix-exponential) solution to better than ``1e-6`` relative.
* **Delayed plant**, ``tau = m dt`` with ``m >= 1`` an integer: the plant input
  over each step is ``u(t - tau)``, a stretch of the already computed control
  history, taken as linear between its samples (method of steps with FOH
  interpolation). A jump of ``u`` at ``t[0]`` (a step reference through a
  biproper controller) is delayed exactly. The error is second order in
  ``dt`` for continuous ``r`` and ``d``; tests compare with a
  method-of-steps solution by ``scipy.integrate.solve_ivp`` at ``rtol=1e-11``.
  A delay that is not a whole number of steps is rejected with the nearest
  steps that represent it (:class:`~aodi.errors.DelayError`).

The plant input is taken at rest before ``t[0]`` (``u(t) = 0`` for
``t < t[0]``), and all states start at zero. A response whose magnitude
passes ``divergence_limit`` (or overflows) stops there and is flagged
``diverged``; no NaN reaches the result.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .errors import DelayError, SignalError
from .loop import ClosedLoop
from .statespace import StateSpace

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["SimulationResult", "foh_discretise", "simulate"]

FloatArray = NDArray[np.float64]
SignalLike = ArrayLike | Callable[[FloatArray], ArrayLike] | float | None

#: Relative tolerance for a grid to count as uniform and a delay as whole steps.
GRID_RTOL = 1e-9


@dataclass(frozen=True)
class SimulationResult:
    """A closed-loop time response. Arrays share the time axis ``t``."""

    t: FloatArray
    r: FloatArray
    d: FloatArray
    y: FloatArray
    u: FloatArray
    e: FloatArray
    d_l_hat: FloatArray
    diverged: bool
    dt: float
    delay: float

    def window(self, t_from: float) -> SimulationResult:
        """The part of the response with ``t >= t_from``."""
        keep = self.t >= t_from - 1e-12
        return SimulationResult(
            self.t[keep],
            self.r[keep],
            self.d[keep],
            self.y[keep],
            self.u[keep],
            self.e[keep],
            self.d_l_hat[keep],
            self.diverged,
            self.dt,
            self.delay,
        )

    def max_abs_error(self) -> float:
        """``max |e(t)|`` over the response."""
        return float(np.max(np.abs(self.e)))

    def final_abs_error(self) -> float:
        """``|e|`` at the last sample."""
        return float(abs(self.e[-1]))

    def amplitude(self, signal: str = "e", *, last: float) -> float:
        """Half the peak-to-peak value of a signal over the final *last* seconds."""
        part = self.window(float(self.t[-1]) - last)
        values = getattr(part, signal)
        return float((np.max(values) - np.min(values)) / 2)

    def plot(self, **kwargs: Any) -> Figure:
        """Plot r, y, u and e (see :func:`aodi.plotting.plot_response`)."""
        from .plotting import plot_response  # matplotlib is imported only when plotting

        return plot_response(self, **kwargs)


def foh_discretise(sys: StateSpace, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Exact discretisation for inputs linear between samples.

    Returns ``(Phi, B0, B1)`` with ``x[k+1] = Phi x[k] + B0 w[k] + B1 w[k+1]``.
    """
    n, m = sys.n_states, sys.n_inputs
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = sys.A * dt
    big[:n, n : n + m] = sys.B * dt
    big[n : n + m, n + m :] = np.eye(m)
    e = scipy.linalg.expm(big)
    phi = e[:n, :n]
    g1 = e[:n, n : n + m]  # int_0^dt e^{A s} ds B
    g2 = e[:n, n + m :]  # weights the slope (w1 - w0)
    return phi, g1 - g2, g2


def _sample(sig: SignalLike, t: FloatArray, name: str) -> FloatArray:
    if sig is None:
        return np.zeros_like(t)
    if callable(sig):
        values = np.asarray(sig(t), dtype=np.float64)
    else:
        values = np.asarray(sig, dtype=np.float64)
        if values.ndim == 0:
            values = np.full_like(t, float(values))
    if values.shape != t.shape:
        raise SignalError(
            f"{name} has shape {values.shape} but the time grid has {t.shape}; give one "
            "sample per time point, a constant, or a function of t"
        )
    if not np.all(np.isfinite(values)):
        raise SignalError(f"{name} has NaN or infinite samples")
    return values


def _check_grid(t: ArrayLike) -> tuple[FloatArray, float]:
    tt = np.asarray(t, dtype=np.float64)
    if tt.ndim != 1 or tt.size < 2:
        raise SignalError("the time grid must be a 1-D array of at least two points")
    if not np.all(np.isfinite(tt)):
        raise SignalError("the time grid has NaN or infinite entries")
    steps = np.diff(tt)
    dt = float(steps.mean())
    if np.any(steps <= 0):
        raise SignalError("the time grid must be strictly increasing")
    if np.max(np.abs(steps - dt)) > GRID_RTOL * max(dt, 1.0) * 1e3:
        raise SignalError(
            "the time grid must be uniform (the exact discretisation uses one step); "
            "use aodi.signals.time_grid(t_final, dt)"
        )
    return tt, dt


def _delay_steps(tau: float, dt: float) -> int:
    if tau == 0.0:
        return 0
    ratio = tau / dt
    m = round(ratio)
    if m < 1 or abs(ratio - m) > GRID_RTOL * max(1.0, ratio):
        lo = tau / max(1, int(np.ceil(ratio)))
        raise DelayError(
            f"the delay {tau} s is not a whole number of steps of {dt} s (ratio {ratio:.6g}); "
            f"use a step that divides it, e.g. dt = {lo:.6g} s"
        )
    return int(m)


def simulate(
    loop: ClosedLoop,
    t: ArrayLike,
    r: SignalLike,
    d: SignalLike = None,
    *,
    divergence_limit: float = 1e8,
) -> SimulationResult:
    """Simulate *loop* on the uniform grid *t* for reference *r* and output disturbance *d*.

    *r* and *d* are arrays of samples, constants, or functions of ``t``
    (``None`` means zero). See the module docstring for the method and its
    accuracy.

    >>> from aodi.models import TransferFunction
    >>> from aodi.controller import AODIDesign
    >>> from aodi.signals import time_grid
    >>> Gp = TransferFunction([1.0], [1.0, 1.0])
    >>> res = simulate(ClosedLoop(AODIDesign.from_eps(Gp, 0.1), Gp), time_grid(2.0), 1.0)
    >>> import numpy as np   # G = Gp: e = (1 - Q) r = e^{-t/0.1} for a unit step at t = 0
    >>> bool(np.max(np.abs(res.e - np.exp(-res.t / 0.1))) < 1e-12)
    True
    """
    tt, dt = _check_grid(t)
    rs = _sample(r, tt, "r")
    ds = _sample(d, tt, "d")
    m = _delay_steps(loop.delay, dt)
    # inputs [r, d] (delay-free) or [r, d, u_delayed]; outputs [e, u, y, d_l_hat]
    sys = loop.state_space if m == 0 else loop.open_state_space
    phi, b0, b1 = foh_discretise(sys, dt)
    n_t = tt.size
    rd = np.column_stack([rs, ds])
    limit = divergence_limit * max(1.0, float(np.max(np.abs(rs))), float(np.max(np.abs(ds))))
    xs = np.zeros((n_t, sys.n_states))
    with np.errstate(over="ignore", invalid="ignore"):
        if m == 0:
            # x[k+1] = Phi x[k] + v[k]; the forcing v is computed for all k at once
            v = rd[:-1] @ b0.T + rd[1:] @ b1.T
            x = np.zeros(sys.n_states)
            for k in range(n_t - 1):
                x = phi @ x + v[k]
                xs[k + 1] = x
            out = xs @ sys.C.T + rd @ sys.D.T
        else:
            # Over step k the plant sees u on [t_{k-m}, t_{k+1-m}]: it starts from the
            # right limit u[k-m] and ends at the left limit of u[k+1-m]. At t[0] the left
            # limit is the rest value 0, so a jump of u at t[0] (a step in r through a
            # biproper C) is delayed exactly instead of being smeared over a step.
            v = rd[:-1] @ b0[:, :2].T + rd[1:] @ b1[:, :2].T
            bu0, bu1 = b0[:, 2], b1[:, 2]
            cu = sys.C[1]
            du_rd = rd @ sys.D[1, :2]
            du_u = float(sys.D[1, 2])
            u_hist = np.zeros(n_t)
            x = np.zeros(sys.n_states)
            for k in range(n_t):
                u_start = u_hist[k - m] if k >= m else 0.0
                u_hist[k] = cu @ x + du_rd[k] + du_u * u_start
                if k + 1 < n_t:
                    u_end = u_hist[k + 1 - m] if k + 1 - m >= 1 else 0.0
                    x = phi @ x + v[k] + bu0 * u_start + bu1 * u_end
                    xs[k + 1] = x
            u_del = np.concatenate([np.zeros(m), u_hist[: n_t - m]])[:n_t]
            out = xs @ sys.C.T + np.column_stack([rd, u_del]) @ sys.D.T
    bad = np.flatnonzero(~np.isfinite(out).all(axis=1) | (np.abs(out).max(axis=1) > limit))
    diverged = bad.size > 0
    last = int(bad[0]) if diverged else n_t
    keep = slice(0, last)
    return SimulationResult(
        tt[keep],
        rs[keep],
        ds[keep],
        out[keep, 2],
        out[keep, 1],
        out[keep, 0],
        out[keep, 3],
        diverged,
        dt,
        loop.delay,
    )
