"""Arbitrary-precision reference values (tests/test_resolvent.py, benchmarks/bench_analysis.py)."""

from __future__ import annotations

import mpmath
import numpy as np


def mp_transfer(A, B, C, D, w: float, digits: int = 50) -> np.ndarray:
    """``D + C (j w I - A)^-1 B`` in *digits*-digit arithmetic (mpmath), rounded to complex."""
    with mpmath.workdps(digits):
        n = A.shape[0]
        M = mpmath.mpc(0, w) * mpmath.eye(n) - mpmath.matrix(A.tolist())
        X = [mpmath.lu_solve(M, mpmath.matrix(B[:, j].tolist())) for j in range(B.shape[1])]
        p, m = C.shape[0], B.shape[1]
        entry = [[D[i, j] + sum(C[i, q] * X[j][q] for q in range(n)) for j in range(m)]
                 for i in range(p)]  # fmt: skip
        return np.array([[complex(v) for v in row] for row in entry])


def mp_characteristic(
    A, B_z, C_z, D_zz, taus, s: complex, digits: int = 50
) -> tuple[complex, complex]:
    """``det M(s)`` and ``trace(M^-1 M')`` for ``M = [[s I - A, -B_z E], [-C_z, I - D_zz E]]``,
    ``E = diag(exp(-s tau))``, in *digits*-digit arithmetic (mpmath), rounded to complex."""
    with mpmath.workdps(digits):
        n, k = A.shape[0], B_z.shape[1]
        z = mpmath.mpc(s.real, s.imag)
        e = [mpmath.exp(-z * mpmath.mpf(float(t))) for t in taus]
        M = mpmath.matrix(n + k, n + k)
        dM = mpmath.matrix(n + k, n + k)
        for i in range(n):
            M[i, i] = z
            dM[i, i] = 1
            for j in range(n):
                M[i, j] -= mpmath.mpf(float(A[i, j]))
            for j in range(k):
                M[i, n + j] = -mpmath.mpf(float(B_z[i, j])) * e[j]
                dM[i, n + j] = mpmath.mpf(float(B_z[i, j])) * mpmath.mpf(float(taus[j])) * e[j]
        for i in range(k):
            for j in range(n):
                M[n + i, j] = -mpmath.mpf(float(C_z[i, j]))
            for j in range(k):
                M[n + i, n + j] = (1 if i == j else 0) - mpmath.mpf(float(D_zz[i, j])) * e[j]
                dM[n + i, n + j] = mpmath.mpf(float(D_zz[i, j])) * mpmath.mpf(float(taus[j])) * e[j]
        det = mpmath.det(M)
        trace = sum((mpmath.lu_solve(M, dM[:, j])[j] for j in range(n + k)), mpmath.mpc(0))
        return complex(det), complex(trace)
