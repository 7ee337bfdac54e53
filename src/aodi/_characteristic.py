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
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "characteristic_log_derivative",
    "characteristic_values",
    "newton_roots",
    "refined_phase",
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
        for i in range(size):  # P, then L (unit lower)
            p = pivots[i]
            if p != i:
                y[i], y[p] = y[p], y[i]
        for i in range(size):
            v = y[i]
            for q in range(i):
                v -= mat[i, q] * y[q]
            y[i] = v
        for i in range(size - 1, col - 1, -1):  # U, as far up as row col
            v = y[i]
            for q in range(i + 1, size):
                v -= mat[i, q] * y[q]
            y[i] = v / mat[i, i]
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
    a, b_z, c_z, d_zz : ndarray
        The blocks of :func:`characteristic_values`.
    taus : ndarray
        The channels' delays.
    s : ndarray
        Complex points, one-dimensional.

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
    a, b_z, c_z, d_zz : ndarray
        The blocks of :func:`characteristic_values`.
    taus : ndarray
        The channels' delays.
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
    kernel: object, a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray,
    taus: FloatArray, s: ComplexArray,
) -> ComplexArray:  # fmt: skip
    pts = np.ascontiguousarray(s, dtype=np.complex128).reshape(-1)
    out = np.zeros(pts.size, dtype=np.complex128)
    arrays = (np.ascontiguousarray(x, dtype=np.float64) for x in (a, b_z, c_z, d_zz, taus))
    kernel(*arrays, pts, out)  # type: ignore[operator]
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


@numba.njit(cache=True, nogil=True)
def _refined_phase(
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    grid: FloatArray,
    w0: float,
    n: int,
    max_step: float,
    noise_width: float,
    lo: float,
    max_depth: int,
    out_w: FloatArray,
    out_v: ComplexArray,
) -> tuple[int, int, float]:  # pragma: no cover - compiled; covered through refined_phase
    """``Phi`` on *grid*, every interval bisected until ``Phi``'s phase turns by at most
    *max_step* across it (see :func:`refined_phase`); returns the status, the number of
    points written and, for a failure, the frequency where it happened."""
    nn, k = b_z.shape
    mat = np.empty((nn + k, nn + k), dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(nn + k, dtype=np.int64)
    cap = out_w.size
    stack_w = np.empty((max_depth + 2, 2))
    stack_v = np.empty((max_depth + 2, 2), dtype=np.complex128)
    stack_d = np.empty(max_depth + 2, dtype=np.int64)
    left_v = _phi_at(mat, e, pivots, a, b_z, c_z, d_zz, taus, grid[0], w0, n)
    if left_v == 0:
        return AXIS_ZERO, 0, grid[0]
    out_w[0], out_v[0] = grid[0], left_v
    count = 1
    for i in range(1, grid.size):
        right_v = _phi_at(mat, e, pivots, a, b_z, c_z, d_zz, taus, grid[i], w0, n)
        top = 0
        stack_w[0, 0], stack_w[0, 1] = grid[i - 1], grid[i]
        stack_v[0, 0], stack_v[0, 1] = left_v, right_v
        stack_d[0] = 0
        top = 1
        while top > 0:  # depth first, left half first: points come out sorted
            top -= 1
            wl, wr = stack_w[top, 0], stack_w[top, 1]
            vl, vr = stack_v[top, 0], stack_v[top, 1]
            depth = stack_d[top]
            if vr == 0:
                return AXIS_ZERO, count, wr
            q = vr / vl
            turn = abs(np.arctan2(q.imag, q.real))
            if not turn > max_step:  # resolved (or not finite: reported by the caller)
                if count >= cap:
                    return TOO_MANY, count, wr
                out_w[count], out_v[count] = wr, vr
                count += 1
                continue
            if wr - wl < noise_width * max(wr, lo):
                return TOO_NARROW, count, wr
            if depth >= max_depth:
                return TOO_DEEP, count, wr
            wm = 0.5 * (wl + wr)
            vm = _phi_at(mat, e, pivots, a, b_z, c_z, d_zz, taus, wm, w0, n)
            stack_w[top, 0], stack_w[top, 1] = wm, wr  # the right half, done second
            stack_v[top, 0], stack_v[top, 1] = vm, vr
            stack_d[top] = depth + 1
            top += 1
            stack_w[top, 0], stack_w[top, 1] = wl, wm
            stack_v[top, 0], stack_v[top, 1] = vl, vm
            stack_d[top] = depth + 1
            top += 1
        left_v = right_v
    return REFINED, count, 0.0


def refined_phase(
    a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray, taus: FloatArray,
    grid: FloatArray, *, w0: float, n: int, max_step: float, noise_width: float, lo: float,
    max_depth: int, max_points: int,
) -> tuple[int, FloatArray, ComplexArray, float]:  # fmt: skip
    """``Phi(j w) = chi(j w) / (j w + w0)^n`` on *grid*, each interval bisected in compiled
    code until the phase of ``Phi`` turns by at most *max_step* across it.

    The refinement of :func:`aodi.analysis._argument.argument_principle`, done interval by
    interval (depth first) instead of in rounds over the whole grid: the same final points.

    Parameters
    ----------
    a, b_z, c_z, d_zz : ndarray
        The blocks of :func:`characteristic_values`.
    taus : ndarray
        The channels' delays.
    grid : ndarray
        Sorted frequencies (rad/s).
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
        :data:`TOO_DEEP` or :data:`TOO_MANY`.
    omega, phi : ndarray
        The refined grid and ``Phi`` on it (as far as it got).
    where : float
        The frequency of a failure.

    Examples
    --------
    >>> a, b, c = np.array([[-1.0]]), np.array([[0.5]]), np.array([[1.0]])
    >>> status, w, phi, _ = refined_phase(a, b, c, np.zeros((1, 1)), np.ones(1),
    ...     np.array([0.0, 10.0]), w0=1.0, n=1, max_step=np.pi / 8, noise_width=1e-9,
    ...     lo=1e-3, max_depth=40, max_points=1000)
    >>> status, bool(np.all(np.abs(np.angle(phi[1:] / phi[:-1])) <= np.pi / 8))
    (0, True)
    """
    out_w = np.empty(int(max_points))
    out_v = np.empty(int(max_points), dtype=np.complex128)
    a_, b_, c_, d_, t_ = (np.ascontiguousarray(x, dtype=np.float64)
                          for x in (a, b_z, c_z, d_zz, taus))  # fmt: skip
    status, count, where = _refined_phase(
        a_, b_, c_, d_, t_, np.ascontiguousarray(grid, dtype=np.float64), float(w0), int(n),
        float(max_step), float(noise_width), float(lo), int(max_depth), out_w, out_v,
    )  # fmt: skip
    return int(status), out_w[:count].copy(), out_v[:count].copy(), float(where)
