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

__all__ = ["characteristic_log_derivative", "characteristic_values"]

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
def _log_derivative_points(
    a: FloatArray,
    b_z: FloatArray,
    c_z: FloatArray,
    d_zz: FloatArray,
    taus: FloatArray,
    s: ComplexArray,
    out: ComplexArray,
) -> None:  # pragma: no cover - compiled; covered through characteristic_values
    """``out[k] = trace(M^-1 M')`` (``chi'/chi``) with ``M`` of :func:`_characteristic_points`
    and ``M' = [[I, b_z T E], [0, d_zz T E]]``, ``T = diag(taus)``; ``inf`` where ``M`` is
    singular."""
    n, k = b_z.shape
    size = n + k
    mat = np.empty((size, size), dtype=np.complex128)
    e = np.empty(k, dtype=np.complex128)
    pivots = np.empty(size, dtype=np.int64)
    y = np.empty(size, dtype=np.complex128)
    for idx in range(s.size):
        _fill_characteristic(mat, e, a, b_z, c_z, d_zz, taus, s[idx])
        if _dense_lu(mat, pivots) == 0:
            out[idx] = np.inf
            continue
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
        out[idx] = acc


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


def _on_points(
    kernel: object, a: FloatArray, b_z: FloatArray, c_z: FloatArray, d_zz: FloatArray,
    taus: FloatArray, s: ComplexArray,
) -> ComplexArray:  # fmt: skip
    pts = np.ascontiguousarray(s, dtype=np.complex128).reshape(-1)
    out = np.zeros(pts.size, dtype=np.complex128)
    arrays = (np.ascontiguousarray(x, dtype=np.float64) for x in (a, b_z, c_z, d_zz, taus))
    kernel(*arrays, pts, out)  # type: ignore[operator]
    return out
