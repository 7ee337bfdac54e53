"""Theorem 3 and Corollary 2: the L1 norm of ``P`` and the tracking-error bound.

Corollary 2's operator ``(1 - Q)(1 + Delta Q)^-1`` with ``G = (1 + Delta) Gp`` is
``P`` itself (``1 + Delta Q = 1 - (1 - G Gp^-1) Q``), so one norm serves both.

Definition 1 of the paper: ``||H||_L1 = integral_0^inf |h(t)| dt`` with ``h``
the impulse response. A proper ``H`` with feed-through ``D`` has
``h = D delta(t) + C exp(A t) B``, so ``||H||_L1 = |D| + int |C e^{At} B| dt``.

:func:`l1_norm` evaluates it without an ODE solver:

* ``x_k = e^{A t_k} B`` is propagated exactly with ``Phi = expm(A h)``
  (:func:`scipy.linalg.expm`), in vectorised blocks of precomputed powers;
* the integral over each step is exact, ``C Gamma x_k`` with
  ``Gamma = int_0^h e^{A s} ds`` from one augmented matrix exponential;
* where ``h(t)`` changes sign inside a step the root is found by
  :func:`scipy.optimize.brentq` and the two parts are integrated exactly;
* the step ``h`` puts at least 16 samples on the fastest oscillation and
  five on the fastest decay, so that sign changes are not stepped over;
* the integration stops when a rigorous bound on the tail, from Carlson's
  inequality ``int |f| <= sqrt(pi) (int f^2)^{1/4} (int t^2 f^2)^{1/4}`` with
  both integrals from Lyapunov equations, is below ``rtol`` times the value.
  The reported ``tail_bound`` is that bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from ..errors import AssumptionError, DelayError, NumericalError
from ..loop import ClosedLoop
from ..signals import time_grid
from ..simulation import simulate
from ..statespace import StateSpace
from ._grid import characteristic_frequencies

__all__ = ["L1Result", "TrackingBound", "l1_norm", "l1_norm_delayed", "tracking_error_bound"]

#: Number of steps propagated per vectorised block.
BLOCK = 512
#: Upper limit on the number of steps before giving up.
MAX_STEPS = 4_000_000


@dataclass(frozen=True)
class L1Result:
    """``||H||_L1`` with a bound on the neglected tail and the grid used."""

    value: float
    tail_bound: float
    horizon: float
    step: float


def _carlson(x: NDArray[np.float64], w0: NDArray[np.float64], w2: NDArray[np.float64]) -> float:
    e0 = max(float(x @ w0 @ x), 0.0)
    e2 = max(float(x @ w2 @ x), 0.0)
    return float(np.sqrt(np.pi) * (e0 * e2) ** 0.25)


def l1_norm(sys: StateSpace, *, rtol: float = 1e-9) -> L1Result:
    """``||H||_L1`` of a stable, delay-free SISO state-space model, to relative accuracy *rtol*.

    >>> sys = StateSpace([[-2.0]], [[1.0]], [[3.0]], [[0.5]])   # 0.5 + 3/(s+2)
    >>> round(l1_norm(sys).value, 9)                            # 0.5 + 3/2
    2.0
    """
    if sys.n_inputs != 1 or sys.n_outputs != 1:
        raise ValueError("l1_norm takes a SISO system; select one channel first")
    if sys.delay:
        raise DelayError("l1_norm takes a delay-free system")
    sys = sys.balanced()
    d = abs(float(sys.D[0, 0]))
    n = sys.n_states
    if n == 0:
        return L1Result(d, 0.0, 0.0, 0.0)
    a = np.asarray(sys.A)
    b = np.asarray(sys.B)[:, 0]
    c = np.asarray(sys.C)[0]
    lam = sys.poles()
    if np.max(lam.real) >= 0:
        raise AssumptionError(
            f"the system is not stable (a pole has real part {np.max(lam.real):.4g} >= 0); "
            "its L1 norm is infinite"
        )
    fastest = float(np.max(np.abs(lam)))
    osc = float(np.max(np.abs(lam.imag)))
    h = 0.2 / fastest
    if osc > 0:
        h = min(h, np.pi / (8.0 * osc))

    w0 = scipy.linalg.solve_continuous_lyapunov(a.T, -np.outer(c, c))
    w1 = scipy.linalg.solve_continuous_lyapunov(a.T, -w0)
    w2 = scipy.linalg.solve_continuous_lyapunov(a.T, -2.0 * w1)

    aug = np.zeros((2 * n, 2 * n))
    aug[:n, :n] = a
    aug[:n, n:] = np.eye(n)

    def phi_gamma(tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        e = scipy.linalg.expm(aug * tau)
        return e[:n, :n], e[:n, n:]

    phi, gamma = phi_gamma(h)
    cg = c @ gamma
    powers = np.empty((BLOCK, n, n))
    powers[0] = phi
    for j in range(1, BLOCK):
        powers[j] = phi @ powers[j - 1]

    total = d
    x = b.copy()
    steps = 0
    while True:
        xs = np.vstack([x, powers @ x])  # x_k, ..., x_{k+BLOCK}
        p = xs @ c
        seg = xs[:-1] @ cg  # exact integral of h(t) over each step
        change = np.flatnonzero(p[:-1] * p[1:] < 0)
        contrib = np.abs(seg)
        for k in change:
            xk = xs[k]
            f0, f1 = float(c @ xk), float(c @ phi_gamma(h)[0] @ xk)
            if f0 * f1 >= 0:  # a rounding-level "change" (h(t) at the 1e-17 level): no split
                continue
            root = brentq(lambda s, xk=xk: float(c @ phi_gamma(s)[0] @ xk), 0.0, h, xtol=1e-15)
            part = float(c @ phi_gamma(root)[1] @ xk)
            contrib[k] = abs(part) + abs(seg[k] - part)
        total += float(np.sum(contrib))
        x = xs[-1]
        steps += BLOCK
        tail = _carlson(x, w0, w2)
        if tail <= rtol * max(total, np.finfo(float).tiny):
            return L1Result(total, tail, steps * h, h)
        if steps >= MAX_STEPS:
            raise NumericalError(
                f"L1 norm did not converge within {MAX_STEPS} steps of {h:.3g} s "
                f"(tail bound {tail:.3g}); the system may be nearly unstable"
            )


@dataclass(frozen=True)
class TrackingBound:
    """Theorem 3: ``||e||_inf <= P_L1 ||r - d||_inf``; ``e -> 0`` for constant ``r - d``."""

    P_L1: float
    tail_bound: float
    P_dc: float

    def bound(self, r_minus_d_inf: float) -> float:
        """The bound on ``||e||_inf`` for a given ``||r - d||_inf``."""
        return self.P_L1 * float(r_minus_d_inf)

    def bound_for_signals(self, r: ArrayLike, d: ArrayLike | None = None) -> float:
        """The bound for sampled signals: ``P_L1 * max |r - d|`` over the samples.

        The sampled maximum can only be below the true supremum; sample finely.
        """
        rr = np.asarray(r, dtype=np.float64)
        dd = np.zeros_like(rr) if d is None else np.asarray(d, dtype=np.float64)
        diff = rr - dd
        if diff.size == 0 or not np.all(np.isfinite(diff)):
            raise ValueError("r - d must be a non-empty array of finite samples")
        return self.bound(float(np.max(np.abs(diff))))

    @property
    def constant_error_vanishes(self) -> bool:
        """True if a constant ``r - d`` leaves no steady-state error (``P(0) = 0``)."""
        return self.P_dc <= 1e-9


def l1_norm_delayed(loop: ClosedLoop, *, rtol: float = 1e-6) -> L1Result:
    """``||P||_L1`` of a loop with a delayed plant, from the step response of ``P``.

    The L1 norm of a system is the total variation of its step response
    (the jump at ``t = 0`` is the weight of the impulse). The step response
    is simulated with the exact delay (:func:`aodi.simulation.simulate`) at a
    step ``dt`` that divides the delay and resolves the fastest dynamics,
    and again at ``dt / 2``; the horizon doubles until the last quarter adds
    less than ``rtol`` of the total. The value at ``dt / 2`` is returned and
    ``tail_bound`` holds the estimated error: the difference between the two
    step sizes plus the last quarter's contribution.

    The loop must be stable (check with :func:`closed_loop_stability` first);
    a response that diverges raises AssumptionError.
    """
    fastest = float(np.max(characteristic_frequencies([loop.design.Gp, loop.design.Q, loop.G])))
    dt0 = min(1e-3, 0.02 / max(fastest, 1e-12))
    dt = loop.delay / int(np.ceil(loop.delay / dt0)) if loop.delay else dt0
    horizon = max(20.0, 200.0 * loop.delay)
    while True:
        values = []
        for h in (dt, dt / 2):
            res = simulate(loop, time_grid(horizon, h), 1.0)
            if res.diverged:
                raise AssumptionError(
                    "the closed loop's step response diverges: the loop is unstable and "
                    "||P||_L1 is infinite"
                )
            variation = np.abs(np.diff(np.concatenate([[0.0], res.e])))
            total = float(np.sum(variation))
            last = float(np.sum(variation[int(0.75 * variation.size) :]))
            values.append((total, last))
        (coarse, _), (fine, last) = values
        if last <= rtol * fine or horizon * 2 / (dt / 2) > MAX_STEPS:
            if last > rtol * fine:
                raise NumericalError(
                    f"L1 norm of the delayed loop did not settle within {horizon:g} s; "
                    "the loop may be nearly unstable"
                )
            return L1Result(fine, abs(fine - coarse) + last, horizon, dt / 2)
        horizon *= 2


def tracking_error_bound(loop: ClosedLoop, *, rtol: float = 1e-9) -> TrackingBound:
    """``||P||_L1`` (Definition 1, feed-through included) and ``P(0)`` for a stable loop.

    A delay-free loop uses :func:`l1_norm` (relative accuracy *rtol*); a
    delayed one :func:`l1_norm_delayed`, whose error estimate is returned as
    ``tail_bound``. Raises AssumptionError if the loop is unstable (Theorem 3
    presupposes Theorem 1 or 2).
    """
    p_dc = float(abs(loop.sensitivity(np.array([0.0]))[0]))
    if loop.delay:
        res = l1_norm_delayed(loop, rtol=max(rtol, 1e-6))
        return TrackingBound(res.value, res.tail_bound, p_dc)
    p = loop.state_space.select([0], [0])
    if not p.is_stable:
        raise AssumptionError(
            "the closed loop is unstable, so ||P||_L1 is infinite and Theorem 3 gives no bound"
        )
    res = l1_norm(p, rtol=rtol)
    return TrackingBound(res.value, res.tail_bound, p_dc)
