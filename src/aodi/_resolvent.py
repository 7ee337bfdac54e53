"""Transfer matrices ``D + C (s I - A)^-1 B`` at many points, through the Hessenberg form.

The frequency-domain verdicts evaluate one small system at thousands of
points (a delay grid, an argument-principle contour, a peak refinement).
Following Laub ("Efficient multivariable frequency response computations",
IEEE TAC 26(2), 1981; the method of SLICOT's ``TB05AD``), ``A`` is reduced
once to upper Hessenberg form ``A = U H U^T`` (:func:`scipy.linalg.hessenberg`,
orthogonal ``U``), so that at each point only the Hessenberg system
``(s I - H) X = U^T B`` is solved: ``O(n^2)`` work per right-hand side instead
of a new ``O(n^3)`` LU factorisation. The elimination uses partial pivoting
between the two rows that hold each sub-diagonal entry; for a Hessenberg
matrix this is Gaussian elimination with partial pivoting (LAPACK's ``getrf``
would pick the same pivots), backward stable with a growth factor at most
``n``. The accuracy is norm-wise: an entry rolled off far below the largest
one is accurate relative to the largest (the orthogonal reduction mixes the
states), as with MATLAB's and SLICOT's implementations of the method. On the
two-cart loop it is within 1.5e-12 of a 50-digit evaluation at every tested
frequency, where a dense LU per point is off by 8e-7 at 1e-3 rad/s
(``tests/test_resolvent.py``, ``benchmarks/bench_analysis.py``).

The loop over points is compiled by numba (``njit``, ``cache=True``). A point
where a pivot is exactly zero (``s`` an eigenvalue of ``A`` to the last bit)
is flagged, and the caller decides (:meth:`aodi.statespace.StateSpace.evaluate`
hands such points to :func:`numpy.linalg.solve`, which raises as it always
did).

>>> import numpy as np
>>> form = HessenbergForm.of(np.array([[-1.0, 0.0], [1.0, -2.0]]), np.array([[1.0], [0.0]]),
...                          np.array([[0.0, 1.0]]))
>>> g, bad = form.evaluate(np.array([0.0j, 1.0j]))   # 1 / ((s + 1)(s + 2))
>>> np.round(g[:, 0, 0], 12).tolist(), bad.tolist()
([(0.5+0j), (0.1-0.3j)], [False, False])
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import scipy.linalg
from numpy.typing import NDArray

__all__ = ["HessenbergForm"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@numba.njit(cache=True, nogil=True)
def _solve_points(
    h: FloatArray, b: FloatArray, c: FloatArray, s: ComplexArray, out: ComplexArray
) -> NDArray[np.bool_]:  # pragma: no cover - compiled; covered through HessenbergForm
    """``out[k] = c (s[k] I - h)^-1 b`` for upper Hessenberg *h*; True where a pivot is 0."""
    n, m = b.shape
    p = c.shape[0]
    bad = np.zeros(s.size, dtype=np.bool_)
    mat = np.empty((n, n), dtype=np.complex128)
    x = np.empty((n, m), dtype=np.complex128)
    for k in range(s.size):
        for i in range(n):
            for j in range(n):
                mat[i, j] = -h[i, j]
            mat[i, i] += s[k]
            for j in range(m):
                x[i, j] = b[i, j]
        singular = False
        for i in range(n - 1):  # eliminate the sub-diagonal entry of column i
            if abs(mat[i + 1, i]) > abs(mat[i, i]):  # partial pivoting: swap rows i, i+1
                for j in range(i, n):
                    mat[i, j], mat[i + 1, j] = mat[i + 1, j], mat[i, j]
                for j in range(m):
                    x[i, j], x[i + 1, j] = x[i + 1, j], x[i, j]
            piv = mat[i, i]
            if piv == 0:
                singular = True
                break
            f = mat[i + 1, i] / piv
            if f != 0:
                for j in range(i + 1, n):
                    mat[i + 1, j] -= f * mat[i, j]
                for j in range(m):
                    x[i + 1, j] -= f * x[i, j]
        if singular or mat[n - 1, n - 1] == 0:
            bad[k] = True
            continue
        for i in range(n - 1, -1, -1):  # back substitution
            for j in range(m):
                acc = x[i, j]
                for q in range(i + 1, n):
                    acc -= mat[i, q] * x[q, j]
                x[i, j] = acc / mat[i, i]
        for i in range(p):
            for j in range(m):
                acc = 0j
                for q in range(n):
                    acc += c[i, q] * x[q, j]
                out[k, i, j] = acc
    return bad


@dataclass(frozen=True, eq=False)
class HessenbergForm:
    """``A = U H U^T`` with ``B`` and ``C`` carried along: ``C (sI - A)^-1 B = Ct (sI - H)^-1 Bt``.

    Attributes
    ----------
    H : ndarray
        Upper Hessenberg matrix orthogonally similar to ``A``.
    B : ndarray
        ``U^T B``.
    C : ndarray
        ``C U``.
    """

    H: FloatArray
    B: FloatArray
    C: FloatArray

    @classmethod
    def of(cls, A: FloatArray, B: FloatArray, C: FloatArray) -> HessenbergForm:
        """The form of ``(A, B, C)`` (``A`` square with at least one state).

        Parameters
        ----------
        A, B, C : ndarray
            The state, input and output matrices.

        Returns
        -------
        HessenbergForm
            The reduced matrices.
        """
        h, u = scipy.linalg.hessenberg(A, calc_q=True)
        h = np.triu(h, -1)  # exact zeros below the sub-diagonal
        return cls(
            np.ascontiguousarray(h, dtype=np.float64),
            np.ascontiguousarray(u.T @ B, dtype=np.float64),
            np.ascontiguousarray(C @ u, dtype=np.float64),
        )

    def evaluate(self, s: ComplexArray) -> tuple[ComplexArray, NDArray[np.bool_]]:
        """``C (s I - A)^-1 B`` at the flat points *s*, and where a pivot was exactly zero.

        Parameters
        ----------
        s : ndarray
            Complex points, one-dimensional.

        Returns
        -------
        values : ndarray
            Shape ``(s.size, p, m)``; rows flagged in *singular* are not set.
        singular : ndarray of bool
            True where ``s I - A`` was singular in the elimination.
        """
        pts = np.ascontiguousarray(s, dtype=np.complex128).reshape(-1)
        out = np.zeros((pts.size, self.C.shape[0], self.B.shape[1]), dtype=np.complex128)
        bad = _solve_points(self.H, self.B, self.C, pts, out)
        return out, bad
