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
  rounding of, the imaginary axis), which is reported. The rightmost modes
  are located by Newton's method on the exact ``chi``, started from the
  eigenvalues of a Pade approximation (:func:`delayed_modes`), and certified
  (:func:`~aodi.analysis._modes.certify_rightmost`): the same count on the
  shifted line ``Re s = sigma`` just right of the rightmost located mode must
  be zero, else the search goes on until it is. That count also decides
  stability when the line lies left of the axis; otherwise the modes in
  ``Re s > 0`` are counted. A strongly unstable loop whose count would need a
  grid beyond :attr:`aodi.limits.Limits.max_frequency_points` is still
  called unstable: the modes found by Newton in the right half-plane are
  then a lower bound on the count (``count_exact = False``).

The poles of ``Gp`` are fixed modes of the observer realisation; they are
stable by assumption and listed in the verdict.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .._threads import single_threaded
from ..delay import DelayedSystem
from ..errors import AxisZeroError, NumericalError, ResourceLimitError
from ..loop import Loop
from ..system import System
from ._argument import argument_principle, count_rhp_zeros
from ._grid import Model
from ._modes import DelayedModes, certify_rightmost, delayed_modes

__all__ = [
    "DelayedModes",
    "StabilityVerdict",
    "closed_loop_stability",
    "count_rhp_zeros",
    "delayed_modes",
    "eigenvalue_bounds",
    "plant_is_stable",
    "rational_modes",
]


#: How a verdict was reached.
Method = Literal["eigenvalues", "polynomial-roots", "argument-principle", "none"]


@dataclass(frozen=True, kw_only=True)
class StabilityVerdict:
    """The closed-loop stability verdict (Theorem 1, for any loop).

    Attributes
    ----------
    stable
        True if the closed loop is (internally, exponentially) stable.
    method
        ``"eigenvalues"`` (delay-free loop), ``"argument-principle"`` (delays, or
        the fallback for ill-conditioned poles) or ``"none"`` (no states).
    unstable_poles
        Number of closed-loop poles in the closed right half-plane (including
        poles on the axis within rounding); a lower bound if ``count_exact``
        is False; None where there are infinitely many (``infinitely_many``).
    infinitely_many
        True for a neutral loop whose delayed signals feed through to
        themselves with gain at least one: infinitely many poles on or right of
        the axis.
    poles
        Closed-loop poles (delay-free loop only; None with a delay).
    max_real_part
        Largest real part of the closed-loop poles: exact (to
        ``max_real_part_error``) for a delay-free loop; for a delayed loop, of the
        modes located and certified (None if none was found).
    max_real_part_error
        Bound on the error of ``max_real_part``: the rounding bound of that
        eigenvalue (delay-free loop); for a delayed loop, the larger of the last
        Newton step and the distance to the certificate line right of which no
        mode lies.
    rightmost
        The pole (mode) with the largest real part, where known.
    rightmost_certified
        True if no pole lies right of ``rightmost`` by more than
        ``max_real_part_error`` (always for a delay-free loop, whose eigenvalues
        are all known; for a delayed loop, by a count of the modes right of it).
    fixed_modes
        Modes of the controller's realisation that every loop keeps (the poles of
        ``Gp`` for AOD-DI).
    min_abs
        Smallest ``|Phi(j w)|`` on the final grid where the argument principle
        counted on the axis: a small value means a pole close to it.
    reason
        One sentence saying why the loop is or is not stable.
    marginal
        True if no pole is clearly right of the axis but one lies on it within
        its rounding bound: the loop is at best marginally stable.
    count_exact
        False if ``unstable_poles`` is only a lower bound (a strongly unstable
        delayed loop whose count would need too fine a grid).
    """

    stable: bool
    method: Method
    unstable_poles: int | None
    poles: NDArray[np.complex128] | None
    max_real_part: float | None
    max_real_part_error: float | None
    rightmost: complex | None
    fixed_modes: NDArray[np.complex128]
    reason: str
    min_abs: float | None = None
    marginal: bool = False
    count_exact: bool = True
    rightmost_certified: bool = True
    infinitely_many: bool = False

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
def closed_loop_stability(loop: Loop) -> StabilityVerdict:
    """Exact stability verdict for *loop* (Theorem 1; see the module docstring for the methods).

    Parameters
    ----------
    loop : Loop
        Any loop (the AOD-DI :class:`~aodi.loop.ClosedLoop` among them); its delays
        are handled exactly.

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
    >>> from aodi.loop import ClosedLoop
    >>> from aodi.models import TransferFunction
    >>> G = TransferFunction([1e10], [1.0, 1.0])          # a plant in other units
    >>> design = AODIDesign.from_eps(TransferFunction([2.0], [1.0, 4.0]), 0.1)
    >>> v = closed_loop_stability(ClosedLoop(design, G))  # s^2 + (1 + 5e10) s + 2e11 (x (s + 4))
    >>> v.stable, round(v.max_real_part, 6)
    (True, -4.0)
    """
    fixed = np.asarray(loop.controller.fixed_modes, dtype=np.complex128)
    if not loop.is_rational:
        return _delayed_verdict(loop, fixed)
    return _rational_verdict(loop, fixed)


def _rational_characteristic(
    loop: Loop,
) -> tuple[
    Callable[[NDArray[np.complex128]], NDArray[np.complex128]],
    Callable[[NDArray[np.complex128]], NDArray[np.float64]],
    int,
]:
    """``chi = den_K den_G + num_K num_G`` (factors evaluated apart), its term size, its degree."""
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


def _scaled(p: NDArray[np.float64]) -> tuple[NDArray[np.float64], int]:
    """*p* divided by a power of two near its largest coefficient (exactly), and that power."""
    top = float(np.max(np.abs(p))) if p.size else 0.0
    if top == 0.0:
        return np.zeros_like(p), 0
    e = int(np.frexp(top)[1])
    return np.ldexp(p, -e), e


def characteristic_coefficients(loop: Loop) -> NDArray[np.float64]:
    """``den_K den_G + num_K num_G`` of a delay-free SISO loop, scaled to a largest
    coefficient of 1.

    Each factor is scaled by a power of two before the products, so that coefficients
    near the ends of the float64 range (a plant gain of ``1e300``) neither overflow nor
    lose the other term.

    Parameters
    ----------
    loop : Loop
        A delay-free SISO loop.

    Returns
    -------
    ndarray
        Highest power first, the leading coefficient nonzero.

    Examples
    --------
    >>> from aodi.controller import AODIDesign
    >>> from aodi.loop import ClosedLoop
    >>> from aodi.models import TransferFunction
    >>> d = AODIDesign.from_eps(TransferFunction([2.0], [1.0, 4.0]), 0.1)
    >>> c = characteristic_coefficients(ClosedLoop(d, TransferFunction([1e300], [1.0, 1.0])))
    >>> c * 2e301 / c[-1]      # s^2 + (1 + 5e300) s + 2e301, written from its last term
    array([1.e+000, 5.e+300, 2.e+301])
    """
    nc, dc, ng, dg = loop.feedback_polynomials
    (dc_, e1), (dg_, e2), (nc_, e3), (ng_, e4) = (_scaled(np.asarray(x, dtype=np.float64))
                                                  for x in (dc, dg, nc, ng))  # fmt: skip
    a, ea = np.polymul(dc_, dg_), e1 + e2
    b, eb = np.polymul(nc_, ng_), e3 + e4
    top = max(ea, eb)
    chi = np.polyadd(np.ldexp(a, ea - top), np.ldexp(b, eb - top))
    nonzero = np.flatnonzero(chi)
    chi = chi[nonzero[0] :] if nonzero.size else chi
    return np.asarray(chi / np.max(np.abs(chi)), dtype=np.float64)


#: Newton steps that polish each companion eigenvalue in :func:`certified_roots`.
NEWTON_POLISH = 4


def certified_roots(
    c: NDArray[np.float64],
) -> tuple[NDArray[np.complex128], NDArray[np.float64]] | None:
    """The roots of the polynomial *c*, each with a radius that provably holds one root, or
    None where the discs cannot certify the count on each side of the imaginary axis.

    The roots are the balanced companion eigenvalues (:func:`numpy.roots`), each polished
    by up to :data:`NEWTON_POLISH` Newton steps while its radius shrinks. For a
    polynomial of degree ``n`` a root lies within ``n |p(z)/p'(z)|`` of any ``z`` (some
    ``1/|z - r_i|`` is at least ``|p'/p|/n``); ``|p(z)|`` is taken with its rounding
    bound ``2 n u sum |c_k| |z|^k``, and evaluated in ``1/z`` beyond the unit circle, so
    that nothing overflows. If the ``n`` discs are disjoint each holds exactly one root,
    and none may touch the axis.

    Parameters
    ----------
    c : ndarray
        Coefficients, highest power first.

    Returns
    -------
    (ndarray, ndarray) or None
        The roots and their radii.

    Examples
    --------
    >>> r, rad = certified_roots(np.array([1.0, 3.0, 2.0]))    # (s + 1)(s + 2)
    >>> np.sort(r.real).tolist(), bool(np.all(rad < 1e-13))  # a few rounding units
    ([-2.0, -1.0], True)
    >>> certified_roots(np.array([1.0, 0.0, 1.0])) is None      # s^2 + 1: roots on the axis
    True
    """
    n = c.size - 1
    if n < 1:
        return None
    dc = np.polyder(c)
    u = np.finfo(float).eps / 2

    def step(z: complex) -> tuple[complex, float]:
        """``p(z)/p'(z)`` and the radius ``n (|p| + rounding)/|p'|`` at *z*."""
        scale: complex = 1.0
        if abs(z) <= 1.0:
            p, dp = np.polyval(c, z), np.polyval(dc, z)
            size = np.polyval(np.abs(c), abs(z))
        else:
            w = 1.0 / z  # p(z)/z^n and p'(z)/z^(n-1) as polynomials in w
            p, dp = np.polyval(c[::-1], w), np.polyval(dc[::-1], w)
            size, scale = np.polyval(np.abs(c[::-1]), abs(w)), z
        return complex(scale * p / dp), float(n * abs(scale) * (abs(p) + 2 * n * u * size)
                                              / abs(dp))  # fmt: skip

    with np.errstate(all="ignore"):
        r = np.roots(c).astype(np.complex128)
        radius = np.empty(n)
        for k in range(n):  # Newton polishes what the eigenvalues place only absolutely
            z = complex(r[k])
            delta, radius[k] = step(z)
            for _ in range(NEWTON_POLISH):
                if not np.isfinite(delta) or delta == 0:
                    break
                z_new = z - delta
                d_new, rad_new = step(z_new)
                if not rad_new < radius[k]:
                    break
                z, delta, radius[k] = z_new, d_new, rad_new
            r[k] = z
    if not np.all(np.isfinite(radius)) or np.any(np.abs(r.real) <= radius):
        return None
    gaps = np.abs(r[:, None] - r[None, :]) - (radius[:, None] + radius[None, :])
    np.fill_diagonal(gaps, np.inf)
    if np.any(gaps <= 0):
        return None
    return r, radius


#: ``min |chi| / (size of its terms)`` on the axis below which a zero counts as on the axis.
AXIS_ROUNDING = 1e-11


def _rational_verdict(loop: Loop, fixed: NDArray[np.complex128]) -> StabilityVerdict:
    """Eigenvalues of the loop's verdict realisation, each against its own rounding bound,
    else the argument principle.

    The fixed modes are added as they are (for AOD-DI the roots of ``Gp``'s own
    denominator, stable by assumption).
    """
    lam, err = eigenvalue_bounds(loop.feedback_state_space.A)
    fixed_err = 4 * np.finfo(float).eps * np.maximum(np.abs(fixed), 1.0) * max(1, fixed.size)
    poles = np.concatenate([lam, fixed])
    err = np.concatenate([err, fixed_err])
    if poles.size == 0:
        return StabilityVerdict(
            stable=True, method="none", unstable_poles=0, poles=poles, max_real_part=None,
            max_real_part_error=None, rightmost=None, fixed_modes=fixed, reason="no states",
        )  # fmt: skip
    i = int(np.argmax(poles.real))
    base = StabilityVerdict(
        stable=False, method="eigenvalues", unstable_poles=0, poles=poles,
        max_real_part=float(poles.real[i]), max_real_part_error=float(err[i]),
        rightmost=complex(poles[i]), fixed_modes=fixed, reason="",
    )  # fmt: skip
    if np.any(np.abs(poles.real) <= err):
        return _rational_fallback(loop, base, err)
    right = int(np.sum(poles.real > err))
    max_re, max_err = float(poles.real[i]), float(err[i])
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
    loop: Loop, base: StabilityVerdict, err: NDArray[np.float64]
) -> StabilityVerdict:
    """Some pole is too ill-conditioned to be placed by its own bound: count the zeros of
    ``chi`` in the right half-plane from its factors (a different algorithm)."""
    poles = base.poles
    assert poles is not None
    where = f"the eigenvalues put the rightmost pole at {base.max_real_part:.6g} (+- " + (
        f"{base.max_real_part_error:.1e})"
    )
    if loop.n_y != 1 or loop.n_u != 1:  # no polynomial form: the eigenvalues' bounds decide
        return _marginal(loop, base, err, None)
    roots = certified_roots(characteristic_coefficients(loop))
    if roots is not None:
        r, bound = roots
        right = int(np.sum(r.real > 0))
        poles_all = np.concatenate([r, base.fixed_modes])
        i = int(np.argmax(poles_all.real))
        bounds = np.concatenate([bound, err[poles.size - base.fixed_modes.size :]])
        return replace(
            base, stable=right == 0, method="polynomial-roots", unstable_poles=right,
            poles=poles_all, max_real_part=float(poles_all.real[i]),
            max_real_part_error=float(bounds[i]), rightmost=complex(poles_all[i]),
            reason=f"roots of den_K den_G + num_K num_G (scaled, balanced companion "
            f"eigenvalues), each in a certified disc off the axis: {right} in the right "
            f"half-plane ({where})",
        )  # fmt: skip
    chi, size, n = _rational_characteristic(loop)
    # the closed-loop poles' own frequencies, so that the grid reaches past the fastest
    models: list[Model] = [*loop.grid_models(), loop.feedback_state_space]
    try:
        count, min_abs, rel = argument_principle(chi, n, models, scale=size)
    except AxisZeroError:
        count, min_abs, rel = 0, 0.0, 0.0
    method: Method = "argument-principle"
    if count > 0:
        return replace(
            base, method=method, unstable_poles=count, min_abs=min_abs,
            reason=f"argument principle on den_K den_G + num_K num_G: {count} closed-loop "
            f"pole(s) in the right half-plane ({where})",
        )  # fmt: skip
    if rel <= AXIS_ROUNDING:
        return _marginal(loop, base, err, min_abs)
    return replace(
        base, stable=True, method=method, min_abs=min_abs,
        reason=f"argument principle on den_K den_G + num_K num_G: no closed-loop pole in the "
        f"right half-plane, and none within rounding of the axis (|chi| >= {rel:.1e} of its "
        f"terms there); {where}",
    )  # fmt: skip


def _marginal(
    loop: Loop, base: StabilityVerdict, err: NDArray[np.float64], min_abs: float | None
) -> StabilityVerdict:
    """A pole on the imaginary axis within rounding: at best marginally stable."""
    poles = base.poles
    assert poles is not None
    unsure = np.abs(poles.real) <= err
    j = int(np.flatnonzero(unsure)[0])
    at_origin = abs(poles[j]) <= err[j]
    return replace(
        base, unstable_poles=int(np.sum(unsure | (poles.real > err))), min_abs=min_abs,
        marginal=True,
        reason=f"marginal: a closed-loop pole on the imaginary axis within rounding (e.g. "
        f"{complex(poles[j]):.6g}); the loop is at best marginally stable"
        + (_origin_hint(loop) if at_origin else ""),
    )  # fmt: skip


def _origin_hint(loop: Loop) -> str:
    """Why a delay-free SISO loop keeps a pole at ``s = 0``, where the plant says so."""
    if loop.n_y != 1 or loop.n_u != 1:
        return ""
    form = DelayedSystem.of(loop.G).select([0], [0])
    H = form.H
    if not np.any(H.D) and (H.n_states == 0 or not np.any(H.C) or not np.any(H.B)):
        return (
            ": the plant is identically zero, so nothing closes the loop and the "
            "controller's own poles (its integrator at s = 0 among them) stay where they are"
        )
    if abs(complex(form.evaluate(np.zeros(1))[0, 0, 0])) == 0.0:
        return (
            ": the plant has a zero at s = 0, which cancels the controller's integrator; "
            "that mode stays at s = 0 whatever the gains (the loop gain L = C G is still "
            "well defined, and so are its margins)"
        )
    return ""


def _delayed_verdict(loop: Loop, fixed: NDArray[np.complex128]) -> StabilityVerdict:
    """Newton-located modes, certified rightmost by a count right of it; the count in
    ``Re s > 0`` when that line does not already decide it."""
    sys = loop.system
    method: Method = "argument-principle"
    if sys.is_neutral and sys.neutral_radius >= 1.0:
        return StabilityVerdict(
            stable=False, method=method, unstable_poles=None, poles=None, max_real_part=None,
            max_real_part_error=None, rightmost=None, fixed_modes=fixed,
            reason=f"neutral delay loop whose delayed signal feeds through to itself with gain "
            f"{sys.neutral_radius:.4g} >= 1: infinitely many poles on or to the right of the "
            "imaginary axis",
            count_exact=False, rightmost_certified=False, infinitely_many=True,
        )  # fmt: skip
    cert = certify_rightmost(sys, delayed_modes(sys))
    modes = cert.modes
    rm = modes.rightmost
    max_re = None if rm is None else rm.real
    where = "" if rm is None else f"; rightmost mode located at {rm:.6g}"
    if cert.line is not None:
        where += f", certified: no mode right of Re s = {cert.line:.6g}"
    else:
        where += f" (not certified as the rightmost: {cert.reason})"
    base = StabilityVerdict(
        stable=False, method=method, unstable_poles=0, poles=None, max_real_part=max_re,
        max_real_part_error=cert.error, rightmost=rm, fixed_modes=fixed, reason="",
        rightmost_certified=cert.certified,
    )  # fmt: skip
    if cert.line is not None and cert.line < 0.0:  # no mode right of a line left of the axis
        return replace(
            base, stable=True,
            reason=f"argument principle: no closed-loop pole in the right half-plane{where}",
        )  # fmt: skip
    return _counted_verdict(loop, base, modes, where)


def _counted_verdict(
    loop: Loop, base: StabilityVerdict, modes: DelayedModes, where: str
) -> StabilityVerdict:
    """The verdict from the count in ``Re s > 0`` (a lower bound if it cannot be made)."""
    try:
        count, min_abs = count_rhp_zeros(loop)
    except (ResourceLimitError, NumericalError) as exc:
        lower = modes.right_half_plane()
        if lower == 0:
            raise
        return replace(
            base, unstable_poles=lower, count_exact=False,
            reason=f"unstable: at least {lower} closed-loop mode(s) in the right half-plane, "
            f"located by Newton's method on the exact characteristic function{where} (the "
            f"exact count was not attempted: {exc})",
        )  # fmt: skip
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
    return replace(base, stable=stable, unstable_poles=count, min_abs=min_abs, reason=reason)


def rational_modes(G: System) -> NDArray[np.complex128] | None:
    """The modes of a system whose delays do not feed back (an input delay, or none): the
    eigenvalues of its rational part; None where a delay lies inside a feedback loop.

    Parameters
    ----------
    G : System
        The system.

    Returns
    -------
    ndarray or None
        The modes, or None if they depend on a delay.
    """
    form = DelayedSystem.of(G)
    if np.any(form.H.C[form.n_outputs :] != 0) or form.is_neutral:
        return None  # a state feeds a delay channel: chi is not det(s I - A)
    return form.H.poles()


def plant_is_stable(G: System) -> bool:
    """Stability of a plant on its own: eigenvalues where no delay feeds back, else the
    argument principle.

    An input delay does not change stability; a delay inside a feedback
    loop (a :class:`~aodi.delay.DelayedSystem` whose state feeds a delay
    channel) does.

    Parameters
    ----------
    G : System
        The plant.

    Returns
    -------
    bool
        True if every mode of *G* has a negative real part.
    """
    modes = rational_modes(G)
    if modes is not None:
        return bool(np.all(modes.real < 0.0))
    form = DelayedSystem.of(G)
    if form.is_neutral and form.neutral_radius >= 1.0:
        return False
    return count_rhp_zeros(form)[0] == 0
