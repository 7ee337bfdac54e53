"""Theorem 1: an exact closed-loop stability verdict, delay included.

Theorem 1 of the paper asks that ``(1 - Q (1 - G Gp^-1))^-1`` be stable. With
``Gp`` stable and minimum phase (checked by :class:`~aodi.controller.AODIDesign`)
this is exactly closed-loop (internal) stability of ``u = C (r - y)``,
``y = G u + d``. Two methods give the verdict:

* **Rational loop** (``G`` without delay): the eigenvalues of the closed-loop
  state matrix (observer realisation), computed by LAPACK. The loop is
  called stable if every eigenvalue has real part below
  ``-1e-9 * max(1, max|lambda|)``, so that a pole on the imaginary axis
  blurred by rounding is never called stable.
* **Delayed loop**: the argument principle on the characteristic function
  ``chi(s)`` of the loop's exact delayed representation
  (:meth:`aodi.delay.DelayedSystem.characteristic`: a determinant in which
  ``exp(-s tau)`` appears, of degree ``n`` in ``s``, ``n`` the number of
  states), normalised as ``Phi = chi / (s + w0)^n`` (``w0 > 0``) so that
  ``Phi`` tends to one on the right half-plane's boundary at infinity. The
  number of closed-loop poles in the open right half-plane is
  ``Z = -(arg Phi(j inf) - arg Phi(0)) / pi``. The phase is unwrapped on a
  grid that resolves the delay and is bisected until every step turns the
  phase by less than ``pi / 8``; the count is therefore exact unless
  ``Phi`` passes within ``min_abs`` of the origin (a pole on, or within
  rounding of, the imaginary axis), which is reported.

The poles of ``Gp`` are fixed modes of the observer realisation; they are
stable by assumption and listed in the verdict.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..delay import DelayedSystem
from ..errors import NumericalError
from ..loop import ClosedLoop, Plant
from ..models import TransferFunction
from ..statespace import StateSpace
from ._grid import Model, frequency_grid, frequency_span, rolloff_frequency

__all__ = ["StabilityVerdict", "closed_loop_stability", "count_rhp_zeros", "plant_is_stable"]

#: Largest phase step (rad) accepted between neighbouring samples.
MAX_PHASE_STEP = np.pi / 8
#: Bisection depth limit when refining the phase.
MAX_REFINE_ROUNDS = 40
#: The delay is resolved on a linear grid up to ten times the frequency where the gain
#: around the delay, |H_zz|, falls below this. Above it the delayed term changes the
#: phase of Phi by at most asin(0.1) = 0.1 rad and cannot encircle the origin, so the
#: logarithmic grid and the pi/8 bisection rule suffice there.
DELAY_GRID_LEVEL = 0.1


@dataclass(frozen=True)
class StabilityVerdict:
    """The closed-loop stability verdict of Theorem 1.

    Attributes
    ----------
    stable
        True if the closed loop is (internally, exponentially) stable.
    method
        ``"eigenvalues"`` (rational loop) or ``"argument-principle"`` (delay).
    unstable_poles
        Number of closed-loop poles in the closed right half-plane.
    poles
        Closed-loop poles (rational loop only; ``None`` with a delay).
    max_real_part
        Largest real part of the closed-loop poles (rational loop only).
    fixed_modes
        Poles of ``Gp``: modes of the observer realisation that every loop keeps.
    min_abs
        Smallest ``|Phi(j w)|`` on the final grid (argument principle only):
        a small value means a pole close to the imaginary axis.
    reason
        One sentence saying why the loop is or is not stable.
    """

    stable: bool
    method: str
    unstable_poles: int
    poles: NDArray[np.complex128] | None
    max_real_part: float | None
    fixed_modes: NDArray[np.complex128]
    min_abs: float | None
    reason: str


def closed_loop_stability(loop: ClosedLoop) -> StabilityVerdict:
    """Exact stability verdict for *loop* (see the module docstring for the methods)."""
    fixed = loop.design.Gp.poles()
    sys = loop.system
    if not isinstance(sys, DelayedSystem):
        poles = loop.poles()
        scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
        threshold = -1e-9 * scale
        max_re = float(np.max(poles.real)) if poles.size else -np.inf
        n_bad = int(np.sum(poles.real >= threshold))
        stable = n_bad == 0
        reason = (
            f"all {poles.size} closed-loop poles have negative real parts (max {max_re:.6g})"
            if stable
            else f"{n_bad} closed-loop pole(s) with real part >= {threshold:.1e} (max {max_re:.6g})"
        )
        return StabilityVerdict(stable, "eigenvalues", n_bad, poles, max_re, fixed, None, reason)

    if sys.is_neutral and sys.neutral_radius >= 1.0:
        return StabilityVerdict(
            False,
            "argument-principle",
            -1,
            None,
            None,
            fixed,
            None,
            f"neutral delay loop whose delayed signal feeds through to itself with gain "
            f"{sys.neutral_radius:.4g} >= 1: infinitely many poles on or to the right of the "
            "imaginary axis",
        )
    count, min_abs = count_rhp_zeros(loop)
    stable = count == 0
    reason = (
        "argument principle: no closed-loop pole in the right half-plane"
        if stable
        else f"argument principle: {count} closed-loop pole(s) in the right half-plane"
    )
    return StabilityVerdict(stable, "argument-principle", count, None, None, fixed, min_abs, reason)


def plant_is_stable(G: Plant) -> bool:
    """Stability of a plant on its own: poles for a rational one, argument principle with a delay.

    An input delay does not change stability; a delay inside a feedback
    loop (a :class:`~aodi.delay.DelayedSystem`) does.
    """
    if isinstance(G, TransferFunction):
        return G.rational().is_stable
    if isinstance(G, StateSpace):
        return G.is_stable
    if G.is_neutral and G.neutral_radius >= 1.0:
        return False
    return count_rhp_zeros(G)[0] == 0


def _delay_channel_gain(sys: DelayedSystem) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """``|H_zz(j w)|``: the gain around the delay; where it is negligible the delay is too."""
    p, m = sys.n_outputs, sys.n_inputs

    def gain(w: NDArray[np.float64]) -> NDArray[np.float64]:
        h = sys.H.freqresp(w)[:, p:, m:]
        return np.asarray(np.max(np.abs(h), axis=(1, 2)), dtype=np.float64)

    return gain


def count_rhp_zeros(system: ClosedLoop | DelayedSystem) -> tuple[int, float]:
    """Number of modes in Re s > 0 of a loop or delayed system, and ``min |Phi|``.

    Raises NumericalError if the count is not an integer to within 0.45 (the
    phase could not be resolved) or ``Phi`` vanishes on the grid.
    """
    if isinstance(system, ClosedLoop):
        sys = system.system
        models: list[Model] = [system.design.Gp, system.design.Q, system.G]
        chi: Callable[[NDArray[np.complex128]], NDArray[np.complex128]] = system.characteristic
    else:
        sys = system
        models = [system]
        chi = system.characteristic
    if isinstance(sys, DelayedSystem):
        n, delay = sys.H.n_states, sys.tau
        top = rolloff_frequency(_delay_channel_gain(sys), models, level=DELAY_GRID_LEVEL)
    else:
        n, delay, top = sys.n_states, 0.0, None
    lo, hi = frequency_span(models)
    w0 = max(float(np.sqrt(lo * hi)) * 1e-2, 1e-3)

    def phi(w: NDArray[np.float64]) -> NDArray[np.complex128]:
        s = 1j * w
        return np.asarray(chi(s.astype(np.complex128)) / (s + w0) ** n, dtype=np.complex128)

    w = np.concatenate([[0.0], frequency_grid(models, delay=delay, delay_until=top)])
    values = phi(w)
    for _ in range(MAX_REFINE_ROUNDS):
        steps = np.angle(values[1:] / values[:-1])
        bad = np.flatnonzero(np.abs(steps) > MAX_PHASE_STEP)
        if bad.size == 0:
            break
        mids = 0.5 * (w[bad] + w[bad + 1])
        w = np.concatenate([w, mids])
        order = np.argsort(w)
        w = w[order]
        values = np.concatenate([values, phi(mids)])[order]
    else:
        raise NumericalError(
            "argument principle: the phase of the characteristic function could not be "
            "resolved; a closed-loop pole lies on or extremely near the imaginary axis"
        )
    min_abs = float(np.min(np.abs(values)))
    if min_abs == 0.0 or not np.all(np.isfinite(values)):
        raise NumericalError("the characteristic function vanishes on the imaginary axis")
    total = float(np.sum(np.angle(values[1:] / values[:-1])))
    # Beyond the grid, Phi stays within a half-plane around its limit (checked on a
    # tail grid); the remaining turn is below pi/2, so rounding is exact.
    tail = phi(np.logspace(np.log10(w[-1]), np.log10(w[-1]) + 3, 400))
    tail_turn = np.angle(tail / tail[0])
    if np.max(np.abs(tail_turn)) >= np.pi / 2:
        raise NumericalError(
            "argument principle: the characteristic function has not settled at the top "
            f"of the grid ({w[-1]:.3g} rad/s)"
        )
    z = -total / np.pi
    count = round(z)
    if abs(z - count) > 0.45:
        raise NumericalError(
            f"argument principle gave a non-integer count {z:.3f}; the grid did not settle"
        )
    return int(count), min_abs
