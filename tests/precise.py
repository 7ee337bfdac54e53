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
