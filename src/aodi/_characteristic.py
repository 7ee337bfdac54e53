"""The characteristic function of a delayed system and its logarithmic derivative, compiled.

The modes of a canonical form (:class:`aodi.delay.DelayedSystem`) are the zeros of
``chi(s) = det M(s)``, ``M = [[s I - A, -B_z E], [-C_z, I - D_zz E]]`` with
``E = diag(exp(-s tau_i))``. The argument principle evaluates ``chi`` on thousands of
points, Newton's method ``chi'/chi = trace(M^-1 M')`` on a few. Both are computed here
point by point in code compiled by numba (``njit``, ``cache=True``), with the algorithm of
LAPACK's ``getrf`` (Gaussian elimination with partial pivoting, the pivot the largest
``|re| + |im|`` as in its ``izamax``) on the same matrix as :func:`numpy.linalg.det`, so
with the same backward stability: a reduction of ``A`` to Hessenberg form first would save
work, but its orthogonal similarity is a norm-wise perturbation of ``A``, and near a
mode (the certificate line of :mod:`aodi.analysis._modes` passes within ``1e-8`` of one)
it lost four digits of ``chi`` against the entry-wise backward error of elimination on
the balanced matrix itself (``tests/test_resolvent.py`` holds both to 50 digits).

*Bands* (:func:`refined_turn`, one delay channel). With one channel
``chi = det(s I - A) (1 - h e)``, ``h = H_zz``, ``e = exp(-s tau)``:

* where ``|h| > 1`` (a :data:`HIGH` band), ``1 - h e = -h e F`` with ``F = 1 - 1/(h e)``
  in the disc of radius ``1/|h|`` around 1, so ``|arg F| < pi/2`` and ``F`` never turns
  around the origin: the turn of ``Phi`` is that of the rational ``R = -det(s I - A) h
  / (s + w0)^n``, plus ``-tau dw`` from ``e``, plus the change of ``arg F`` between the
  ends;
* where ``|h| < 1`` (a :data:`LOW` band), ``1 - h e`` stays in the disc of radius ``|h|``
  around 1: the turn of ``Phi`` is that of ``R0 = det(s I - A) / (s + w0)^n`` plus the
  change of ``arg(1 - h e)`` between the ends.

``R`` and ``R0`` are bisected until each step turns at most *max_step*, as ``Phi``
elsewhere; only where ``|h|`` is near 1 must the delay's rotation be sampled. A loop
whose gain around the delay stays high up to frequencies where the delay turns
thousands of times is then counted without sampling every turn. Every point evaluated
in a band must have ``|h|`` above :data:`BAND_MIN_GAIN` (high) or below
:data:`BAND_MAX_GAIN` (low), else the status is :data:`BAND_BROKEN` (the caller counts
again without bands).
"""

from __future__ import annotations

from collections.abc import Callable

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "characteristic_log_derivative",
    "characteristic_values",
    "newton_roots",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@numba.njit(cache=True, nogil=True)
def _fill_characteristic(
    mat: ComplexArray,
    e: ComplexArray,
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    z: complex,
) -> None:  # pragma: no cover - compiled
    """``mat = [[z I - a, -b_z E], [-c_z, I - d_zz E]]`` and ``e = exp(-z taus)``."""
    n, k = b_z.shape
    for j in range(k):
        e[j] = np.exp(-z * taus[j])
    for i in range(n):
        for j in range(n):
            mat[i, j] = -a[i, j]
        mat[i, i] += z
        for j in range(k):
            mat[i, n + j] = -b_z[i, j] * e[j]
    for i in range(k):
        for j in range(n):
            mat[n + i, j] = -c_z[i, j]
        for j in range(k):
            mat[n + i, n + j] = -d_zz[i, j] * e[j]
        mat[n + i, n + i] += 1.0


@numba.njit(cache=True, nogil=True)
def _dense_lu(mat: ComplexArray, pivots: NDArray[np.int64]) -> complex:  # pragma: no cover
    """LU with partial pivoting of *mat* in place (``L`` below the diagonal, unit diagonal;
    row ``i`` swapped with ``pivots[i]``); returns the determinant (0 if singular).

    LAPACK's ``getrf`` algorithm (the pivot is the largest ``|re| + |im|``, as its
    ``izamax``), so the same backward stability as :func:`numpy.linalg.det` on the
    same matrix.
    """
    size = mat.shape[0]
    det = 1.0 + 0j
    for i in range(size):
        p = i
        best = abs(mat[i, i].real) + abs(mat[i, i].imag)
        for r in range(i + 1, size):
            v = abs(mat[r, i].real) + abs(mat[r, i].imag)
            if v > best:
                p, best = r, v
        pivots[i] = p
        if p != i:
            for j in range(size):
                mat[i, j], mat[p, j] = mat[p, j], mat[i, j]
            det = -det
        piv = mat[i, i]
        det *= piv
        if piv == 0:
            return 0.0 + 0j
        inv = 1.0 / piv
        for r in range(i + 1, size):
            f = mat[r, i] * inv
            mat[r, i] = f
            if f != 0:
                for j in range(i + 1, size):
                    mat[r, j] -= f * mat[i, j]
    return det


@numba.njit(cache=True, nogil=True)
def _lu_solve(
    mat: ComplexArray, pivots: NDArray[np.int64], y: ComplexArray
) -> None:  # pragma: no cover - compiled
    """``y = A^-1 y`` in place, ``A`` factored by :func:`_dense_lu` into *mat*, *pivots*."""
    size = y.size
    for i in range(size):  # P, then L (unit lower), then U
        p = pivots[i]
        if p != i:
            y[i], y[p] = y[p], y[i]
    for i in range(size):
        v = y[i]
        for q in range(i):
            v -= mat[i, q] * y[q]
        y[i] = v
    for i in range(size - 1, -1, -1):
        v = y[i]
        for q in range(i + 1, size):
            v -= mat[i, q] * y[q]
        y[i] = v / mat[i, i]


@numba.njit(cache=True, nogil=True)
def _characteristic_points(
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    s: ComplexArray,
    out: ComplexArray,
) -> None:  # pragma: no cover - compiled; covered through characteristic_values
    """``out[k] = det [[s I - a, -b_z E], [-c_z, I - d_zz E]]``, ``E = diag(exp(-s taus))``."""
    n, k = b_z.shape
    mat = np.empty((n + k, n + k), dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(n + k, dtype=np.int64)
    for idx in range(s.size):
        _fill_characteristic(mat, e, a, b_z, c_z, d_zz, taus, s[idx])
        out[idx] = _dense_lu(mat, pivots)


@numba.njit(cache=True, nogil=True)
def _log_derivative_at(
    mat: ComplexArray,
    e: ComplexArray,
    pivots: NDArray[np.int64],
    y: ComplexArray,
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    z: complex,
) -> complex:  # pragma: no cover - compiled
    """``trace(M^-1 M')`` at *z* (``chi'/chi``), ``M' = [[I, b_z T E], [0, d_zz T E]]``,
    ``T = diag(taus)``; ``inf`` where ``M`` is singular. The other arguments are work
    space."""
    n, k = b_z.shape
    size = n + k
    _fill_characteristic(mat, e, a, b_z, c_z, d_zz, taus, z)
    if _dense_lu(mat, pivots) == 0:
        return complex(np.inf)
    acc = 0j
    for col in range(size):  # column col of M', then (M^-1 M')[col, col]
        for i in range(size):
            y[i] = 0.0
        if col < n:
            y[col] = 1.0
        else:
            j = col - n
            te = taus[j] * e[j]
            for i in range(n):
                y[i] = b_z[i, j] * te
            for i in range(k):
                y[n + i] = d_zz[i, j] * te
        _lu_solve(mat, pivots, y)
        acc += y[col]
    return acc


@numba.njit(cache=True, nogil=True)
def _log_derivative_points(
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    s: ComplexArray,
    out: ComplexArray,
) -> None:  # pragma: no cover - compiled; covered through characteristic_log_derivative
    """``out[k] = chi'(s[k]) / chi(s[k])`` (:func:`_log_derivative_at`)."""
    n, k = b_z.shape
    mat = np.empty((n + k, n + k), dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(n + k, dtype=np.int64)
    y = np.empty(n + k, dtype=np.complex128)
    for idx in range(s.size):
        out[idx] = _log_derivative_at(mat, e, pivots, y, a, b_z, c_z, d_zz, taus, s[idx])


@numba.njit(cache=True, nogil=True)
def _newton_points(
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    starts: ComplexArray,
    max_iter: int,
    tol: float,
    stall_tol: float,
    stall_steps: int,
    roots: ComplexArray,
    errors: FloatArray,
) -> NDArray[np.bool_]:  # pragma: no cover - compiled; covered through newton_roots
    """Newton's method on ``chi`` from each start (see :func:`newton_roots`); True where it
    converged, the root and its error in *roots* and *errors*."""
    n, k = b_z.shape
    mat = np.empty((n + k, n + k), dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(n + k, dtype=np.int64)
    y = np.empty(n + k, dtype=np.complex128)
    recent = np.empty(max(stall_steps, 1))
    ok = np.zeros(starts.size, dtype=np.bool_)
    for idx in range(starts.size):
        z = starts[idx]
        steps = 0
        for _ in range(max_iter):
            d = _log_derivative_at(mat, e, pivots, y, a, b_z, c_z, d_zz, taus, z)
            if not (np.isfinite(d.real) and np.isfinite(d.imag)) or d == 0:
                if np.isinf(d.real) or np.isinf(d.imag):  # chi vanishes exactly at z
                    roots[idx], errors[idx], ok[idx] = z, 0.0, True
                break
            step = 1.0 / d
            z = z - step
            size = abs(step)
            for q in range(stall_steps - 1):  # the last stall_steps step sizes, oldest first
                recent[q] = recent[q + 1]
            recent[stall_steps - 1] = size
            steps += 1
            scale = max(1.0, abs(z))
            stalled = False
            if steps >= stall_steps:
                largest = 0.0
                for q in range(stall_steps):
                    largest = max(largest, recent[q])
                stalled = (
                    largest <= stall_tol * scale and recent[stall_steps - 1] >= 0.5 * recent[0]
                )
            if not (np.isfinite(z.real) and np.isfinite(z.imag)):
                break
            if size / scale <= tol or stalled:
                if stalled:
                    largest = 0.0
                    for q in range(stall_steps):
                        largest = max(largest, recent[q])
                    errors[idx] = largest
                else:
                    errors[idx] = size
                roots[idx], ok[idx] = z, True
                break
    return ok


def characteristic_values(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    s: ComplexArray,
) -> ComplexArray:  # fmt: skip
    """``det [[s I - A, -B_z E], [-C_z, I - D_zz E]]``, ``E = diag(exp(-s taus))``, at the flat
    points *s*.

    Parameters
    ----------
    a, b_z, c_z, d_zz : ndarray
        The blocks of a canonical form's rational part that close its delay channels.
    taus : ndarray
        The channels' delays.
    s : ndarray
        Complex points, one-dimensional.

    Returns
    -------
    ndarray
        ``chi(s)``.

    Examples
    --------
    >>> a, b, c = np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]])
    >>> s = np.array([0.5 + 0.25j])        # x' = -x + x(t - 1): chi = s + 1 - exp(-s)
    >>> chi = characteristic_values(a, b, c, np.zeros((1, 1)), np.ones(1), s)
    >>> bool(abs(chi[0] - (s[0] + 1 - np.exp(-s[0]))) < 1e-15)
    True
    """
    return _on_points(_characteristic_points, a, b_z, c_z, d_zz, taus, s)


def characteristic_log_derivative(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    s: ComplexArray,
) -> ComplexArray:  # fmt: skip
    """``chi'(s) / chi(s) = trace(M^-1 M')`` at the flat points *s* (``inf`` where ``chi``
    vanishes), with ``chi = det M`` and the arguments of :func:`characteristic_values`,
    ``M' = [[I, B_z T E], [0, D_zz T E]]``, ``T = diag(taus)``, from one factorisation.

    Parameters
    ----------
    a, b_z, c_z, d_zz, taus : ndarray
        The blocks and the delays, as :func:`characteristic_values` takes them.
    s : ndarray
        One-dimensional complex points (Newton's iterates, a contour's samples).

    Returns
    -------
    ndarray
        ``chi'(s) / chi(s)``.

    Examples
    --------
    >>> a, b, c = np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]])
    >>> s = np.array([0.5 + 0.25j])        # chi = s + 1 - exp(-s)
    >>> ld = characteristic_log_derivative(a, b, c, np.zeros((1, 1)), np.ones(1), s)
    >>> exact = (1 + np.exp(-s[0])) / (s[0] + 1 - np.exp(-s[0]))
    >>> bool(abs(ld[0] - exact) < 1e-14)
    True
    """
    return _on_points(_log_derivative_points, a, b_z, c_z, d_zz, taus, s)


def newton_roots(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    starts: ComplexArray, *, max_iter: int, tol: float, stall_tol: float, stall_steps: int,
) -> tuple[ComplexArray, FloatArray, NDArray[np.bool_]]:  # fmt: skip
    """Newton's method on ``chi`` (the arguments of :func:`characteristic_values`) from each
    start, in compiled code.

    An iterate ``z - 1/(chi'/chi)(z)`` converges when its step falls below *tol* relative to
    ``max(1, |z|)``, or, for an ill-conditioned root (where rounding keeps the steps from
    shrinking that far), when its last *stall_steps* steps are all below *stall_tol*
    (relative) and no longer shrink by half: the largest of them is then its error. Where
    ``chi`` vanishes exactly, the iterate is a root with error 0.

    Parameters
    ----------
    a, b_z, c_z, d_zz, taus : ndarray
        The loop's canonical form (:func:`characteristic_values`' blocks and delays).
    starts : ndarray
        Where the iterations start.
    max_iter : int
        Steps allowed per start.
    tol, stall_tol : float
        The relative step sizes of convergence and of a stalled iteration.
    stall_steps : int
        How many steps a stall looks back.

    Returns
    -------
    roots, errors : ndarray
        Per start; set where *converged*.
    converged : ndarray of bool
        True where the iteration converged within *max_iter* steps.

    Examples
    --------
    >>> a, b, c = np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]])
    >>> r, err, ok = newton_roots(a, b, c, np.zeros((1, 1)), np.ones(1), np.array([0.3 + 0j]),
    ...                           max_iter=60, tol=1e-12, stall_tol=1e-7, stall_steps=4)
    >>> ok.tolist(), bool(abs(r[0]) < 1e-12)        # s + 1 - exp(-s) = 0 at s = 0
    ([True], True)
    """
    pts = np.ascontiguousarray(starts, dtype=np.complex128).reshape(-1)
    roots = np.zeros(pts.size, dtype=np.complex128)
    errors = np.zeros(pts.size)
    a_, b_, c_, d_, t_ = (np.ascontiguousarray(x, dtype=np.float64)
                          for x in (a, b_z, c_z, d_zz, taus))  # fmt: skip
    ok = _newton_points(a_, b_, c_, d_, t_, pts, int(max_iter), float(tol), float(stall_tol),
                        int(stall_steps), roots, errors)  # fmt: skip
    return roots, errors, ok


def _on_points(
    kernel: Callable[..., None], a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray,
    taus: FloatArray, s: ComplexArray,
) -> ComplexArray:  # fmt: skip
    pts = np.ascontiguousarray(s, dtype=np.complex128).reshape(-1)
    out = np.zeros(pts.size, dtype=np.complex128)
    arrays = (np.ascontiguousarray(x, dtype=np.float64) for x in (a, b_z, c_z, d_zz, taus))
    kernel(*arrays, pts, out)
    return out


#: Status codes of :func:`_refined_phase`.
REFINED, AXIS_ZERO, TOO_NARROW, TOO_DEEP, TOO_MANY = 0, 1, 2, 3, 4


@numba.njit(cache=True, nogil=True)
def _phi_at(
    mat: ComplexArray,
    e: ComplexArray,
    pivots: NDArray[np.int64],
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    w: float,
    w0: float,
    n: int,
) -> complex:  # pragma: no cover - compiled
    """``chi(j w) / (j w + w0)^n``."""
    s = 1j * w
    _fill_characteristic(mat, e, a, b_z, c_z, d_zz, taus, s)
    value = _dense_lu(mat, pivots)
    r = s + w0
    for _ in range(n):  # chi / (s + w0)^n, one factor at a time (as numpy's power of it)
        value /= r
    return value


#: A band point where ``|h e|`` is not above this breaks the band's premise (see
#: :func:`refined_turn`); the caller then counts without bands.
BAND_BROKEN = 5
#: The premise of a high band: ``|h|`` above this at every point evaluated in it.
BAND_MIN_GAIN = 1.25
#: The premise of a low band: ``|h|`` below this at every point evaluated in it.
BAND_MAX_GAIN = 0.8
#: Interval modes of :func:`refined_turn`: ``Phi`` itself, or through a high or a low band.
DIRECT, HIGH, LOW = 0, 1, 2


@numba.njit(cache=True, nogil=True)
def _band_at(
    mat: ComplexArray,
    x: ComplexArray,
    pivots: NDArray[np.int64],
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    tau: float,
    w: float,
    w0: float,
    n: int,
    high: bool,
) -> tuple[complex, complex, complex, float]:  # pragma: no cover - compiled
    """For one delay channel at ``s = j w`` (``chi = det(s I - a) (1 - h e)``, ``h = d_zz +
    c_z (s I - a)^-1 b_z``, ``e = exp(-s tau)``): in a *high* band ``R = -det(s I - a) h /
    (s + w0)^n`` and ``F = (1 - h e)/(-h e)`` (``Phi = R e F``), in a low one ``R0 = det(s I
    - a) / (s + w0)^n`` and ``1 - h e`` (``Phi = R0 (1 - h e)``); then ``Phi`` and ``|h|``."""
    nn = a.shape[0]
    s = 1j * w
    for i in range(nn):
        for j in range(nn):
            mat[i, j] = -a[i, j]
        mat[i, i] += s
        x[i] = b_z[i, 0]
    det_a = _dense_lu(mat, pivots)
    if det_a == 0:
        return 0j, 0j, 0j, np.nan
    _lu_solve(mat, pivots, x)  # x = (s I - a)^-1 b_z
    h = d_zz[0, 0] + 0j
    for q in range(nn):
        h += c_z[0, q] * x[q]
    e = np.exp(-s * tau)
    r0 = det_a + 0j
    base = s + w0
    for _ in range(n):
        r0 /= base
    he = h * e
    g1 = 1.0 - he
    if high:  # R = -det(s I - a) h / (s + w0)^n and F = (1 - h e) / (-h e)
        f = g1 / (-he) if he != 0 else 0j
        return -r0 * h, f, r0 * g1, abs(h)
    return r0, g1, r0 * g1, abs(h)  # R0 = det(s I - a) / (s + w0)^n and 1 - h e


@numba.njit(cache=True, nogil=True)
def _premise(gain: float, high: bool) -> bool:  # pragma: no cover - compiled
    """``|h|`` above :data:`BAND_MIN_GAIN` in a high band, below :data:`BAND_MAX_GAIN` in a
    low one (False for NaN)."""
    return gain > BAND_MIN_GAIN if high else gain < BAND_MAX_GAIN


@numba.njit(cache=True, nogil=True)
def _sample(
    mode: int,
    mat: ComplexArray,
    mat_a: ComplexArray,
    x: ComplexArray,
    e: ComplexArray,
    pivots: NDArray[np.int64],
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    w: float,
    w0: float,
    n: int,
) -> tuple[complex, complex, complex, bool]:  # pragma: no cover - compiled
    """At ``j w``, for an interval of *mode*: the function bisected (``Phi``, ``R`` or
    ``R0``), the band's bounded factor (``F`` or ``1 - h e``; 0 for :data:`DIRECT`), ``Phi``,
    and whether the band's premise holds there (:func:`_band_at`)."""
    if mode == DIRECT:
        phi = _phi_at(mat, e, pivots, a, b_z, c_z, d_zz, taus, w, w0, n)
        return phi, 0j, phi, True
    high = mode == HIGH
    v, f, phi, gain = _band_at(mat_a, x, pivots, a, b_z, c_z, d_zz, taus[0], w, w0, n, high)
    return v, f, phi, _premise(gain, high)


@numba.njit(cache=True, nogil=True)
def _accepted(
    mode: int, turn: float, tau: float, wa: float, wb: float, fa: complex, fb: complex,
    vb: complex,
) -> tuple[float, complex]:  # pragma: no cover - compiled  # fmt: skip
    """The turn of ``Phi`` across a resolved interval ``[wa, wb]`` whose bisected function
    turned by *turn*, and ``Phi(j wb)``: in a high band ``R``'s turn, the delay's
    ``-tau dw`` and ``F``'s change (``|arg F| < pi/2``); in a low band ``R0``'s turn and the
    change of ``arg(1 - h e)`` (below ``pi/2`` too)."""
    if mode == DIRECT:
        return turn, vb
    bounded = np.arctan2(fb.imag, fb.real) - np.arctan2(fa.imag, fa.real)
    if mode == HIGH:
        return turn - tau * (wb - wa) + bounded, vb * np.exp(-1j * wb * tau) * fb
    return turn + bounded, vb * fb


@numba.njit(cache=True, nogil=True, inline="always")
def _push(
    stack_w: FloatArray, stack_v: ComplexArray, stack_f: ComplexArray, stack_d: NDArray[np.int64],
    top: int, ends: tuple[float, float], values: tuple[complex, complex],
    factors: tuple[complex, complex], depth: int,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """Push an interval (its ends, ``Phi`` or ``R`` there, ``F`` there, its depth); the new top."""
    stack_w[top, 0], stack_w[top, 1] = ends
    stack_v[top, 0], stack_v[top, 1] = values
    stack_f[top, 0], stack_f[top, 1] = factors
    stack_d[top] = depth
    return top + 1


@numba.njit(cache=True, nogil=True)
def _refined_turn(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    grid: FloatArray, band: NDArray[np.int8], w0: float, n: int, max_step: float,
    noise_width: float, lo: float, max_depth: int, out_w: FloatArray, out_v: ComplexArray,
) -> tuple[int, int, float, float]:  # fmt: skip  # pragma: no cover - compiled
    """``Phi`` on *grid*, every interval bisected until the phase turns by at most *max_step*
    across it, and the total turn, the intervals flagged in *band* counted through ``R``
    (see :func:`refined_turn`); returns the status, the number of points written, the
    frequency of a failure and the turn. The bisection stays in this loop on purpose: as a
    compiled function of its own (a call per interval) it cost 4 % of a delayed verdict."""
    nn, k = b_z.shape
    mat = np.empty((nn + k, nn + k), dtype=np.complex128)
    mat_a = np.empty((nn, nn), dtype=np.complex128)
    x = np.empty(nn, dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(nn + k, dtype=np.int64)
    tau = taus[0] if k else 0.0
    stack_w = np.empty((max_depth + 2, 2))
    stack_v = np.empty((max_depth + 2, 2), dtype=np.complex128)  # Phi or R
    stack_f = np.empty((max_depth + 2, 2), dtype=np.complex128)  # F (bands)
    stack_d = np.empty(max_depth + 2, dtype=np.int64)
    total, count = 0.0, 0
    vr, fr, pr = 0j, 0j, 0j
    for i in range(grid.size - 1):
        wl, wr, mode = grid[i], grid[i + 1], band[i]
        if i > 0 and band[i - 1] == mode:  # the last interval's right end is this left
            vl, fl, pl = vr, fr, pr
        else:
            vl, fl, pl, ok = _sample(mode, mat, mat_a, x, e, pivots, a, b_z, c_z, d_zz, taus,
                                     wl, w0, n)  # fmt: skip
            if not ok:
                return BAND_BROKEN, count, wl, total
        vr, fr, pr, ok = _sample(mode, mat, mat_a, x, e, pivots, a, b_z, c_z, d_zz, taus, wr,
                                 w0, n)  # fmt: skip
        if not ok:
            return BAND_BROKEN, count, wr, total
        if i == 0:
            if pl == 0:
                return AXIS_ZERO, 0, wl, total
            out_w[0], out_v[0], count = wl, pl, 1
        top = _push(stack_w, stack_v, stack_f, stack_d, 0, (wl, wr), (vl, vr), (fl, fr), 0)
        while top > 0:  # depth first, left half first: points come out sorted
            top -= 1
            a_w, b_w = stack_w[top, 0], stack_w[top, 1]
            va, vb = stack_v[top, 0], stack_v[top, 1]
            fa, fb = stack_f[top, 0], stack_f[top, 1]
            depth = stack_d[top]
            if vb == 0:
                return AXIS_ZERO, count, b_w, total
            q = vb / va
            turn = np.arctan2(q.imag, q.real)
            if not abs(turn) > max_step:  # resolved (or not finite: reported by the caller)
                if count >= out_w.size:
                    return TOO_MANY, count, b_w, total
                step, phi_b = _accepted(mode, turn, tau, a_w, b_w, fa, fb, vb)
                total += step
                out_w[count], out_v[count] = b_w, phi_b
                count += 1
                continue
            if b_w - a_w < noise_width * max(b_w, lo):
                return TOO_NARROW, count, b_w, total
            if depth >= max_depth:
                return TOO_DEEP, count, b_w, total
            wm = 0.5 * (a_w + b_w)
            vm, fm, _, ok = _sample(mode, mat, mat_a, x, e, pivots, a, b_z, c_z, d_zz, taus,
                                    wm, w0, n)  # fmt: skip
            if not ok:
                return BAND_BROKEN, count, wm, total
            # the right half is done second
            top = _push(stack_w, stack_v, stack_f, stack_d, top, (wm, b_w), (vm, vb), (fm, fb),
                        depth + 1)  # fmt: skip
            top = _push(stack_w, stack_v, stack_f, stack_d, top, (a_w, wm), (va, vm), (fa, fm),
                        depth + 1)  # fmt: skip
    return REFINED, count, 0.0, total


def refined_turn(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    grid: FloatArray, band: NDArray[np.int8], *, w0: float, n: int, max_step: float,
    noise_width: float, lo: float, max_depth: int, max_points: int,
) -> tuple[int, FloatArray, ComplexArray, float, float]:  # fmt: skip
    """``Phi(j w) = chi(j w) / (j w + w0)^n`` on *grid*, each interval bisected in compiled
    code until the phase of ``Phi`` turns by at most *max_step* across it (depth first, left
    half first: the points come out sorted), and the total continuous turn of ``Phi``;
    the intervals flagged in *band* (one delay channel only) are counted without resolving
    the delay.

    How a band is counted is in the module docstring (*Bands*).

    Parameters
    ----------
    a, b_z, c_z, d_zz, taus : ndarray
        The characteristic function's matrices and delays (:func:`characteristic_values`).
    grid : ndarray
        Sorted frequencies (rad/s).
    band : ndarray of int
        Per interval of *grid* (``grid.size - 1``): :data:`DIRECT`, :data:`HIGH` or
        :data:`LOW`.
    w0 : float
        The normalisation's corner.
    n : int
        Its power (the number of states).
    max_step : float
        The largest phase turn (rad) accepted across an interval.
    noise_width : float
        An interval narrower than this (relative to its frequency, at least *lo*) that still
        turns too fast is rounding noise.
    lo : float
        The lowest frequency that scales *noise_width*.
    max_depth : int
        How many times one interval may be halved.
    max_points : int
        How many points the refined grid may hold.

    Returns
    -------
    status : int
        :data:`REFINED`, or why not: :data:`AXIS_ZERO` (``Phi`` vanished), :data:`TOO_NARROW`,
        :data:`TOO_DEEP`, :data:`TOO_MANY` or :data:`BAND_BROKEN`.
    omega, phi : ndarray
        The refined grid and ``Phi`` on it.
    where : float
        The frequency of a failure.
    total : float
        The continuous turn of ``Phi`` from the first to the last point (rad).

    Examples
    --------
    >>> a, b, c = np.array([[-1.0]]), np.array([[20.0]]), np.array([[1.0]])
    >>> grid = np.linspace(0.0, 10.0, 2001)             # chi = s + 1 - 20 exp(-s)
    >>> kw = dict(w0=1.0, n=1, max_step=np.pi / 8, noise_width=1e-9, lo=1e-3, max_depth=40,
    ...           max_points=10**5)
    >>> *_, full = refined_turn(a, b, c, np.zeros((1, 1)), np.ones(1), grid,
    ...                         np.zeros(2000, dtype=np.int8), **kw)
    >>> band = np.zeros(2000, dtype=np.int8)     # |h| = 20/|jw + 1|: above 4 up to w = 4.9
    >>> band[:900] = HIGH
    >>> *_, banded = refined_turn(a, b, c, np.zeros((1, 1)), np.ones(1), grid, band, **kw)
    >>> bool(abs(full - banded) < 1e-9)
    True
    """
    out_w = np.empty(int(max_points))
    out_v = np.empty(int(max_points), dtype=np.complex128)
    a_, b_, c_, d_, t_ = (np.ascontiguousarray(x, dtype=np.float64)
                          for x in (a, b_z, c_z, d_zz, taus))  # fmt: skip
    status, count, where, total = _refined_turn(
        a_, b_, c_, d_, t_, np.ascontiguousarray(grid, dtype=np.float64),
        np.ascontiguousarray(band, dtype=np.int8), float(w0), int(n), float(max_step),
        float(noise_width), float(lo), int(max_depth), out_w, out_v,
    )  # fmt: skip
    return int(status), out_w[:count].copy(), out_v[:count].copy(), float(where), float(total)
