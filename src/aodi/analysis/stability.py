"""Theorem 1: an exact closed-loop stability verdict, delay included.

Theorem 1 of the paper asks that ``(1 - Q (1 - G Gp^-1))^-1`` be stable. With
``Gp`` stable and minimum phase (checked by :class:`~aodi.controller.AODIDesign`)
this is exactly closed-loop (internal) stability of ``u = C (r - y)``,
``y = G u + d``. Two methods give the verdict:

* **Rational loop** (``G`` without delay): the eigenvalues of the balanced
  closed-loop state matrix (observer realisation), computed by LAPACK, each
  with its own rounding-error bound ``n eps_mach ||A||_1 / s_i``, where
  ``s_i = |y_i^H x_i| / (||y_i|| ||x_i||)`` is the eigenvalue's reciprocal
  condition number from its left and right eigenvectors (the first-order
  bound of the LAPACK Users' Guide, section 4.8, with a factor ``n``). A
  pole is decided by comparing its own real part with its own bound, never
  with a threshold scaled by the largest eigenvalue: a very fast pole does
  not make a slow, clearly stable one look marginal, and the verdict does not
  change with units (gains or time scaled). The loop is *stable* if every
  pole is left of the axis by more than its bound, *unstable* if one is right
  of it by more, and otherwise *marginal* (a pole on the imaginary axis
  within rounding), reported as not stable.
* **Delayed loop**: the argument principle on the characteristic function
  ``chi(s)`` of the loop's exact delayed representation
  (:meth:`aodi.delay.DelayedSystem.characteristic`: a determinant in which
  ``exp(-s tau)`` appears, of degree ``n`` in ``s``, ``n`` the number of
  states), normalised as ``Phi = chi / (s + w0)^n`` (``w0 > 0``) so that
  ``Phi`` tends to one on the right half-plane's boundary at infinity. The
  number of closed-loop poles in the open right half-plane is
  ``Z = -(arg Phi(j inf) - arg Phi(0)) / pi``. The phase is unwrapped on a
  grid that resolves the delay up to where the gain around the delay has
  rolled off (however high that is) and is bisected until every step turns
  the phase by less than ``pi / 8``; the count is therefore exact unless
  ``Phi`` passes within ``min_abs`` of the origin (a pole on, or within
  rounding of, the imaginary axis), which is reported. Beside the count, the
  rightmost modes are located by Newton's method on the exact ``chi``,
  started from the eigenvalues of a Pade approximation
  (:func:`delayed_modes`). A strongly unstable loop whose count would need a
  grid beyond :attr:`aodi.limits.Limits.max_frequency_points` is still
  called unstable: the modes found by Newton in the right half-plane are
  then a lower bound on the count (``count_exact = False``).

The poles of ``Gp`` are fixed modes of the observer realisation; they are
stable by assumption and listed in the verdict.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .._threads import single_threaded
from ..delay import DelayedSystem
from ..errors import NumericalError, ResourceLimitError
from ..loop import ClosedLoop, Plant
from ..models import TransferFunction
from ..statespace import StateSpace
from ._grid import Model, frequency_grid, frequency_span, rolloff_frequency

__all__ = [
    "DelayedModes",
    "StabilityVerdict",
    "closed_loop_stability",
    "count_rhp_zeros",
    "delayed_modes",
    "eigenvalue_bounds",
    "plant_is_stable",
]

#: Largest phase step (rad) accepted between neighbouring samples.
MAX_PHASE_STEP = np.pi / 8
#: Bisection depth limit when refining the phase.
MAX_REFINE_ROUNDS = 40
#: The delay is resolved on a linear grid up to ten times the frequency where the gain
#: around the delay, |H_zz|, falls below this. Above it the delayed term changes the
#: phase of Phi by at most asin(0.1) = 0.1 rad and cannot encircle the origin, so the
#: logarithmic grid and the pi/8 bisection rule suffice there.
DELAY_GRID_LEVEL = 0.1
#: Order of the Pade approximation whose eigenvalues start Newton's method.
PADE_START_ORDER = 8
#: How many of the rightmost Pade eigenvalues (upper half-plane) start Newton's method.
NEWTON_STARTS = 12
#: Newton's method on chi stops when the step is below this, relative to max(1, |s|).
NEWTON_TOL = 1e-11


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
        Number of closed-loop poles in the closed right half-plane (including
        poles on the axis within rounding); a lower bound if ``count_exact``
        is False, ``-1`` where there are infinitely many.
    poles
        Closed-loop poles (rational loop only; ``None`` with a delay).
    max_real_part
        Largest real part of the closed-loop poles: exact (to
        ``max_real_part_error``) for a rational loop; for a delayed loop, of the
        modes located by :func:`delayed_modes` (``None`` if none was found).
    fixed_modes
        Poles of ``Gp``: modes of the observer realisation that every loop keeps.
    min_abs
        Smallest ``|Phi(j w)|`` on the final grid (argument principle only):
        a small value means a pole close to the imaginary axis.
    reason
        One sentence saying why the loop is or is not stable.
    max_real_part_error
        Bound on the error of ``max_real_part``: the rounding bound of that
        eigenvalue (rational loop) or the last Newton step (delayed loop).
    rightmost
        The pole (mode) with the largest real part, where known.
    marginal
        True if no pole is clearly right of the axis but one lies on it within
        its rounding bound: the loop is at best marginally stable.
    count_exact
        False if ``unstable_poles`` is only a lower bound (a strongly unstable
        delayed loop whose count would need too fine a grid).
    """

    stable: bool
    method: str
    unstable_poles: int
    poles: NDArray[np.complex128] | None
    max_real_part: float | None
    fixed_modes: NDArray[np.complex128]
    min_abs: float | None
    reason: str
    max_real_part_error: float | None = None
    rightmost: complex | None = None
    marginal: bool = False
    count_exact: bool = True

    @property
    def decay_rate(self) -> float | None:
        """``-max_real_part``: how fast the slowest mode decays (negative if unstable)."""
        return None if self.max_real_part is None else -self.max_real_part


def eigenvalue_bounds(A: NDArray[np.float64]) -> tuple[NDArray[np.complex128], NDArray[np.float64]]:
    """Eigenvalues of *A* and a bound on the rounding error of each.

    *A* is balanced first (:func:`scipy.linalg.matrix_balance`, which only
    permutes and scales by powers of two, so the eigenvalues are unchanged).
    The bound on ``|lambda_i - computed|`` is ``n eps_mach ||A_bal||_1 / s_i``
    with ``s_i`` the reciprocal condition number of ``lambda_i`` (LAPACK Users'
    Guide, section 4.8, times the dimension ``n`` for safety). It is the
    eigenvalue's own: a well-conditioned slow eigenvalue keeps a small bound
    beside a fast one.

    Parameters
    ----------
    A : ndarray
        A real square matrix.

    Returns
    -------
    lam : ndarray
        The eigenvalues.
    err : ndarray
        A bound on the rounding error of each.

    Examples
    --------
    >>> lam, err = eigenvalue_bounds(np.array([[-5e10, 0.0], [1.0, -4.0]]))
    >>> sorted(lam.real.tolist())
    [-50000000000.0, -4.0]
    >>> bool(np.all(err < 1e-3))
    True
    """
    a = np.asarray(A, dtype=np.float64)
    n = a.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.complex128), np.zeros(0)
    ab, _ = scipy.linalg.matrix_balance(a, permute=True, scale=True)
    lam, vl, vr = scipy.linalg.eig(ab, left=True, right=True)
    dots = np.abs(np.sum(np.conj(vl) * vr, axis=0))
    norms = np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0)
    s = dots / np.maximum(norms, np.finfo(float).tiny)
    with np.errstate(divide="ignore"):
        err = n * np.finfo(float).eps * float(np.linalg.norm(ab, 1)) / s
    return np.asarray(lam, dtype=np.complex128), np.asarray(err, dtype=np.float64)


@single_threaded
def closed_loop_stability(loop: ClosedLoop) -> StabilityVerdict:
    """Exact stability verdict for *loop* (Theorem 1; see the module docstring for the methods).

    Parameters
    ----------
    loop : ClosedLoop
        The AOD-DI loop around its true plant (a delay is handled exactly).

    Returns
    -------
    StabilityVerdict
        Stable or not, the number of unstable poles, the rightmost pole with its
        rounding bound, and the reason in one sentence.

    Raises
    ------
    NumericalError
        If the argument principle cannot resolve the phase of a delayed loop and
        no unstable mode is found either.
    ResourceLimitError
        If such a count would need more frequency points than the limit allows
        and no unstable mode is found.

    Examples
    --------
    >>> from aodi.controller import AODIDesign
    >>> G = TransferFunction([1e10], [1.0, 1.0])          # a plant in other units
    >>> design = AODIDesign.from_eps(TransferFunction([2.0], [1.0, 4.0]), 0.1)
    >>> v = closed_loop_stability(ClosedLoop(design, G))  # s^2 + (1 + 5e10) s + 2e11 (x (s + 4))
    >>> v.stable, round(v.max_real_part, 6)
    (True, -4.0)
    """
    fixed = loop.design.Gp.poles()
    if isinstance(loop.system, DelayedSystem):
        return _delayed_verdict(loop, fixed)
    return _rational_verdict(loop, fixed)


def _rational_characteristic(
    loop: ClosedLoop,
) -> tuple[
    Callable[[NDArray[np.complex128]], NDArray[np.complex128]],
    Callable[[NDArray[np.complex128]], NDArray[np.float64]],
    int,
]:
    """``chi = den_C den_G + num_C num_G`` (factors evaluated apart), its term size, its degree."""
    nc, dc, ng, dg = loop.feedback_polynomials

    def chi(s: NDArray[np.complex128]) -> NDArray[np.complex128]:
        return np.asarray(
            np.polyval(dc, s) * np.polyval(dg, s) + np.polyval(nc, s) * np.polyval(ng, s),
            dtype=np.complex128,
        )

    def size(s: NDArray[np.complex128]) -> NDArray[np.float64]:
        return np.asarray(
            np.abs(np.polyval(dc, s) * np.polyval(dg, s))
            + np.abs(np.polyval(nc, s) * np.polyval(ng, s)),
            dtype=np.float64,
        )

    return chi, size, dc.size - 1 + dg.size - 1


#: ``min |chi| / (size of its terms)`` on the axis below which a zero counts as on the axis.
AXIS_ROUNDING = 1e-11


def _rational_verdict(loop: ClosedLoop, fixed: NDArray[np.complex128]) -> StabilityVerdict:
    """Eigenvalues of the C-G loop, each against its own rounding bound, else argument principle.

    The fixed modes (poles of ``Gp``) are added as they are: they are the roots
    of ``Gp``'s own denominator, stable by assumption.
    """
    lam, err = eigenvalue_bounds(loop.feedback_state_space.A)
    fixed_err = 4 * np.finfo(float).eps * np.maximum(np.abs(fixed), 1.0) * max(1, fixed.size)
    poles = np.concatenate([lam, fixed])
    err = np.concatenate([err, fixed_err])
    if poles.size == 0:
        return StabilityVerdict(True, "eigenvalues", 0, poles, None, fixed, None, "no states")
    i = int(np.argmax(poles.real))
    base = StabilityVerdict(
        False, "eigenvalues", 0, poles, float(poles.real[i]), fixed, None, "",
        float(err[i]), complex(poles[i]),
    )  # fmt: skip
    if np.any(np.abs(poles.real) <= err):
        return _rational_fallback(loop, base, err)
    right = int(np.sum(poles.real > err))
    max_re, max_err = base.max_real_part, base.max_real_part_error
    if right == 0:
        margin = float(np.min(-poles.real - err))
        reason = (
            f"all {poles.size} closed-loop poles have negative real parts (max {max_re:.6g} "
            f"+- {max_err:.1e}; every pole is left of the axis by at least {margin:.3g})"
        )
    else:
        reason = (
            f"{right} closed-loop pole(s) in the right half-plane (max real part "
            f"{max_re:.6g} +- {max_err:.1e})"
        )
    return replace(base, stable=right == 0, unstable_poles=right, reason=reason)


def _rational_fallback(
    loop: ClosedLoop, base: StabilityVerdict, err: NDArray[np.float64]
) -> StabilityVerdict:
    """Some pole is too ill-conditioned to be placed by its own bound: count the zeros of
    ``chi`` in the right half-plane from its factors (a different algorithm)."""
    poles = base.poles
    assert poles is not None
    chi, size, n = _rational_characteristic(loop)
    # the closed-loop poles' own frequencies, so that the grid reaches past the fastest
    models: list[Model] = [loop.design.Gp, loop.design.Q, loop.G, loop.feedback_state_space]
    where = f"the eigenvalues put the rightmost pole at {base.max_real_part:.6g} (+- " + (
        f"{base.max_real_part_error:.1e})"
    )
    try:
        count, min_abs, rel = argument_principle(chi, n, models, scale=size)
    except NumericalError as exc:
        if "vanishes" not in str(exc):
            raise
        count, min_abs, rel = 0, 0.0, 0.0
    method = "argument-principle"
    if count > 0:
        return replace(
            base, method=method, unstable_poles=count, min_abs=min_abs,
            reason=f"argument principle on den_C den_G + num_C num_G: {count} closed-loop "
            f"pole(s) in the right half-plane ({where})",
        )  # fmt: skip
    if rel <= AXIS_ROUNDING:
        unsure = np.abs(poles.real) <= err
        j = int(np.flatnonzero(unsure)[0])
        return replace(
            base, unstable_poles=int(np.sum(unsure | (poles.real > err))), min_abs=min_abs,
            marginal=True,
            reason=f"marginal: a closed-loop pole on the imaginary axis within rounding (e.g. "
            f"{complex(poles[j]):.6g}); the loop is at best marginally stable",
        )  # fmt: skip
    return replace(
        base, stable=True, method=method, min_abs=min_abs,
        reason=f"argument principle on den_C den_G + num_C num_G: no closed-loop pole in the "
        f"right half-plane, and none within rounding of the axis (|chi| >= {rel:.1e} of its "
        f"terms there); {where}",
    )  # fmt: skip


@dataclass(frozen=True)
class DelayedModes:
    """Modes of a delayed system located by Newton's method on its exact ``chi``.

    ``roots`` are distinct (conjugates included), sorted by decreasing real
    part; ``errors`` the size of the last Newton step of each.

    Attributes
    ----------
    roots : ndarray
        The modes, by decreasing real part.
    errors : ndarray
        The last Newton step of each.
    """

    roots: NDArray[np.complex128]
    errors: NDArray[np.float64]

    @property
    def rightmost(self) -> complex | None:
        """The located mode with the largest real part (None if none converged)."""
        return complex(self.roots[0]) if self.roots.size else None

    def right_half_plane(self) -> int:
        """How many located modes lie right of the axis by more than their error."""
        return int(np.sum(self.roots.real > self.errors))


def _newton(
    sys: DelayedSystem, starts: NDArray[np.complex128], max_iter: int = 60
) -> list[tuple[complex, float] | None]:
    """Newton's method on ``chi`` via its logarithmic derivative, from every start at once.

    Each start iterates on its own (the batch only shares the evaluations);
    its entry is ``(root, last step)``, or None if it did not converge.
    """
    s = np.asarray(starts, dtype=np.complex128).copy()
    out: list[tuple[complex, float] | None] = [None] * s.size
    active = np.ones(s.size, dtype=bool)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        with np.errstate(all="ignore"):
            ld = np.asarray(sys.characteristic_log_derivative(s[idx]), dtype=np.complex128)
        for i, d in zip(idx, ld, strict=True):
            if not np.isfinite(d) or d == 0:  # chi vanishes exactly at s, or no direction
                out[i] = (complex(s[i]), 0.0) if np.isinf(d) else None
                active[i] = False
                continue
            step = 1.0 / d
            s[i] -= step
            if not np.isfinite(s[i]):
                active[i] = False
            elif abs(step) <= NEWTON_TOL * max(1.0, abs(s[i])):
                out[i] = (complex(s[i]), float(abs(step)))
                active[i] = False
    return out


def delayed_modes(sys: DelayedSystem, *, starts: int = NEWTON_STARTS) -> DelayedModes:
    """The rightmost modes of a delayed system, by Newton's method on the exact ``chi``.

    Started from the *starts* rightmost eigenvalues (upper half-plane and real
    axis) of a Pade approximation of order :data:`PADE_START_ORDER`. Every
    returned root is a zero of the exact characteristic function to the
    Newton step reported; the set need not contain every mode, so the largest
    real part is a lower bound on the spectral abscissa (equal to it in every
    test against high-order Pade models).

    Parameters
    ----------
    sys : DelayedSystem
        The system.
    starts : int, optional
        How many Pade eigenvalues start a Newton iteration.

    Returns
    -------
    DelayedModes
        The roots found and their last Newton steps.
    """
    approx = sys.pade(PADE_START_ORDER).poles()
    approx = approx[approx.imag >= 0]
    order = np.argsort(-approx.real)[:starts]
    found: list[complex] = []
    errs: list[float] = []
    for res in _newton(sys, approx[order]):
        if res is None:
            continue
        root, err = res
        for cand in (root, root.conjugate()) if abs(root.imag) > err else (complex(root.real),):
            scale = max(1.0, abs(cand))
            if all(abs(cand - f) > 1e-7 * scale for f in found):
                found.append(cand)
                errs.append(max(err, 1e-14 * scale))
    if not found:
        return DelayedModes(np.zeros(0, dtype=np.complex128), np.zeros(0))
    roots = np.asarray(found, dtype=np.complex128)
    idx = np.argsort(-roots.real, kind="stable")
    return DelayedModes(roots[idx], np.asarray(errs)[idx])


def _delayed_verdict(loop: ClosedLoop, fixed: NDArray[np.complex128]) -> StabilityVerdict:
    """Argument-principle count, with Newton-located modes for the rightmost pole."""
    sys = loop.system
    assert isinstance(sys, DelayedSystem)
    method = "argument-principle"
    if sys.is_neutral and sys.neutral_radius >= 1.0:
        return StabilityVerdict(
            False,
            method,
            -1,
            None,
            None,
            fixed,
            None,
            f"neutral delay loop whose delayed signal feeds through to itself with gain "
            f"{sys.neutral_radius:.4g} >= 1: infinitely many poles on or to the right of the "
            "imaginary axis",
            count_exact=False,
        )
    modes = delayed_modes(sys)
    rm = modes.rightmost
    max_re = None if rm is None else rm.real
    max_err = None if rm is None else float(modes.errors[0])
    where = "" if rm is None else f"; rightmost mode located at {rm:.6g}"
    try:
        count, min_abs = count_rhp_zeros(loop)
    except (ResourceLimitError, NumericalError) as exc:
        lower = modes.right_half_plane()
        if lower == 0:
            raise
        return StabilityVerdict(
            False,
            method,
            lower,
            None,
            max_re,
            fixed,
            None,
            f"unstable: at least {lower} closed-loop mode(s) in the right half-plane, located by "
            f"Newton's method on the exact characteristic function{where} (the exact count was "
            f"not attempted: {exc})",
            max_err,
            rm,
            count_exact=False,
        )
    if count == 0 and modes.right_half_plane() > 0:
        raise NumericalError(
            f"the argument principle found no unstable pole but Newton's method located "
            f"{modes.right_half_plane()} mode(s) right of the axis{where}; the verdict is "
            "unresolved"
        )
    stable = count == 0
    reason = (
        f"argument principle: no closed-loop pole in the right half-plane{where}"
        if stable
        else f"argument principle: {count} closed-loop pole(s) in the right half-plane{where}"
    )
    return StabilityVerdict(
        stable, method, count, None, max_re, fixed, min_abs, reason, max_err, rm
    )


def plant_is_stable(G: Plant) -> bool:
    """Stability of a plant on its own: poles for a rational one, argument principle with a delay.

    An input delay does not change stability; a delay inside a feedback
    loop (a :class:`~aodi.delay.DelayedSystem`) does.

    Parameters
    ----------
    G : TransferFunction, StateSpace or DelayedSystem
        The plant.

    Returns
    -------
    bool
        True if every mode of *G* has a negative real part.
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
    h_zz = sys.H.select(range(p, sys.H.n_outputs), range(m, sys.H.n_inputs))

    def gain(w: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(np.max(np.abs(h_zz.freqresp(w)), axis=(1, 2)), dtype=np.float64)

    return gain


def count_rhp_zeros(system: ClosedLoop | DelayedSystem) -> tuple[int, float]:
    """Number of modes in Re s > 0 of a loop or delayed system, and ``min |Phi|``.

    Raises NumericalError if the count is not an integer to within 0.45 (the
    phase could not be resolved) or ``Phi`` vanishes on the grid, and
    ResourceLimitError if resolving the delay needs more frequency points than
    :attr:`aodi.limits.Limits.max_frequency_points`.

    Parameters
    ----------
    system : ClosedLoop or DelayedSystem
        The loop or system whose modes are counted.

    Returns
    -------
    count : int
        Modes in the open right half-plane.
    min_abs : float
        The smallest ``|Phi|`` met on the contour (how far it stayed from a zero).

    Raises
    ------
    NumericalError
        If the phase could not be resolved.
    ResourceLimitError
        If the delay needs more than ``max_frequency_points`` points.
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
        top = rolloff_frequency(
            _delay_channel_gain(sys), models, level=DELAY_GRID_LEVEL, extend=True
        )
    else:
        n, delay, top = sys.n_states, 0.0, None
    count, min_abs, _ = argument_principle(chi, n, models, delay=delay, delay_until=top)
    return count, min_abs


def argument_principle(
    chi: Callable[[NDArray[np.complex128]], NDArray[np.complex128]],
    n: int,
    models: list[Model],
    *,
    delay: float = 0.0,
    delay_until: float | None = None,
    scale: Callable[[NDArray[np.complex128]], NDArray[np.float64]] | None = None,
) -> tuple[int, float, float]:
    """Zeros in Re s > 0 of an entire function *chi* of degree *n* in ``s``, from its phase on jR.

    Returns the count, ``min |Phi|`` on the final grid, and ``min |chi| / scale``
    (``scale(s)`` the size of the terms that add up to ``chi(s)``; ``inf``
    without *scale*): below about ``1e-12`` the axis passes within rounding
    of a zero. See the module docstring for the method.
    """
    lo, hi = frequency_span(models)
    w0 = max(float(np.sqrt(lo * hi)) * 1e-2, 1e-3)

    def phi(w: NDArray[np.float64]) -> NDArray[np.complex128]:
        s = (1j * w).astype(np.complex128)
        return np.asarray(chi(s) / (s + w0) ** n, dtype=np.complex128)

    w = np.concatenate([[0.0], frequency_grid(models, delay=delay, delay_until=delay_until)])
    values = phi(w)
    for _ in range(MAX_REFINE_ROUNDS):
        if not np.all(values != 0):
            raise NumericalError("the characteristic function vanishes on the imaginary axis")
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
    rel = np.inf
    if scale is not None:
        s_all = (1j * w).astype(np.complex128)
        rel = float(np.min(np.abs(chi(s_all)) / np.maximum(scale(s_all), np.finfo(float).tiny)))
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
    return int(count), min_abs, rel
