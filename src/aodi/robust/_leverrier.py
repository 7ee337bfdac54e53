"""A state feedback through a delayed actuator as polynomials, in plain arithmetic.

The plant ``x' = A x + b v(t - tau)``, ``v = K x + u``, ``y = c x`` (the two carts) has

    G(s) = n(s) e^(-s tau) / (a(s) - q(s) e^(-s tau)),
    a = det(sI - A),  n = c adj(sI - A) b,  q = K adj(sI - A) b,

by the matrix determinant lemma (``K`` and ``b`` make a rank-one update of ``sI - A``,
and ``c adj(sI - A - e b K) b = c adj(sI - A) b``). The Faddeev-LeVerrier recursion gives
``a`` and ``adj(sI - A) = sum_k s^(n-1-k) B_k`` with matrix products, traces and
divisions by integers only, so that it runs on floats, on python-flint's balls (every
plant of a sub-box at once) and on the duals of :mod:`aodi.robust._dual` alike.

>>> A = [[0.0, 1.0], [-2.0, -3.0]]                      # det(sI - A) = s^2 + 3 s + 2
>>> a, adj = leverrier(A)
>>> a, adj[1]                                           # adj = s I + (A + 3 I)
([1.0, 3.0, 2.0], [[3.0, 1.0], [-2.0, 0.0]])
>>> state_feedback_polynomials(A, [0.0, 1.0], [1.0, 0.0], [0.5, 0.0])
([1.0, 3.0, 2.0], [0.0, 1.0], [0.0, 0.5])
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["leverrier", "state_feedback_polynomials"]

Matrix = list[list[Any]]


def _product(x: Sequence[Sequence[Any]], y: Sequence[Sequence[Any]]) -> Matrix:
    n = len(y)
    return [[sum((row[k] * y[k][j] for k in range(1, n)), row[0] * y[0][j])
             for j in range(len(y[0]))] for row in x]  # fmt: skip


def leverrier(A: Sequence[Sequence[Any]]) -> tuple[list[Any], list[Matrix]]:
    """``det(sI - A)`` and ``adj(sI - A)``'s matrix coefficients, by Faddeev-LeVerrier.

    Parameters
    ----------
    A : sequence of sequences
        A square matrix of floats, balls or duals.

    Returns
    -------
    a : list
        ``det(sI - A)``, highest power first (``a[0] = 1``).
    adj : list of matrices
        ``B_0 = I, B_1, ..., B_(n-1)`` with ``adj(sI - A) = sum_k s^(n-1-k) B_k``.
    """
    n = len(A)
    if any(len(row) != n for row in A):
        raise ValueError(f"A must be square, got {n} rows of lengths {[len(r) for r in A]}")
    eye: Matrix = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    a: list[Any] = [1.0]
    adj = [eye]
    B = eye
    for k in range(1, n + 1):
        AB = _product(A, B)
        c_k = -sum((AB[i][i] for i in range(1, n)), AB[0][0]) / k
        a.append(c_k)
        if k < n:
            B = [[AB[i][j] + c_k if i == j else AB[i][j] for j in range(n)] for i in range(n)]
            adj.append(B)
    return a, adj


def state_feedback_polynomials(
    A: Sequence[Sequence[Any]], b: Sequence[Any], c: Sequence[Any], K: Sequence[Any]
) -> tuple[list[Any], list[Any], list[Any]]:
    """``(a, n, q)`` of the module docstring: ``G = n E / (a - q E)``, ``E = e^(-s tau)``.

    Parameters
    ----------
    A : sequence of sequences
        The ``n x n`` state matrix.
    b, c, K : sequence
        The actuator, output and feedback vectors (length ``n`` each).

    Returns
    -------
    a, n, q : list
        Polynomials in ``s``, highest power first: ``a`` of degree ``n``, ``n`` and ``q`` of
        degree ``n - 1`` (leading zeros kept).
    """
    size = len(A)
    if not len(b) == len(c) == len(K) == size:
        raise ValueError(f"b, c and K must have {size} entries each, as A has rows")
    k = _partials(A, b, c, K)
    if k is not None:
        return _on_matrices(A, b, c, K, k)
    a, adj = leverrier(A)

    def form(left: Sequence[Any]) -> list[Any]:
        out = []
        for B in adj:
            Bb = [sum((B[i][j] * b[j] for j in range(1, size)), B[i][0] * b[0])
                  for i in range(size)]  # fmt: skip
            out.append(sum((left[i] * Bb[i] for i in range(1, size)), left[0] * Bb[0]))
        return out

    return a, form(c), form(K)


def _partials(*parts: Any) -> int | None:
    """None if every entry is a float (the lists' own arithmetic then), else how many
    partials the duals among them carry (0 for balls only: flint's matrices then)."""
    from ._dual import Dual

    k: int | None = None
    stack = list(parts)
    while stack:
        x = stack.pop()
        if isinstance(x, list | tuple):
            stack.extend(x)
        elif isinstance(x, Dual):
            return len(x.grad)
        elif not isinstance(x, int | float):
            k = 0
    return k


def _split(rows: Sequence[Sequence[Any]], k: int) -> tuple[Any, list[Any]]:
    """Nested lists of floats, balls or duals (*k* partials) as flint matrices: the values
    and one matrix of partial derivatives per parameter."""
    from flint import arb, arb_mat

    from ._dual import Dual

    def parts(x: Any) -> tuple[Any, tuple[Any, ...]]:
        if isinstance(x, Dual):
            return arb(x.value), tuple(arb(g) for g in x.grad)
        return arb(x), (arb(0),) * k

    table = [[parts(x) for x in row] for row in rows]
    values = arb_mat([[v for v, _ in row] for row in table])
    return values, [arb_mat([[g[i] for _, g in row] for row in table]) for i in range(k)]


def _on_matrices(
    A: Sequence[Sequence[Any]], b: Sequence[Any], c: Sequence[Any], K: Sequence[Any], k: int
) -> tuple[list[Any], list[Any], list[Any]]:
    """:func:`state_feedback_polynomials` in flint's ball matrices (products in C), with
    the *k* forward-mode partials of duals carried as matrices."""
    a_val, a_grad = _split(A, k)
    b_val, b_grad = _split([[x] for x in b], k)
    rows_val, rows_grad = _split([list(c), list(K)], k)  # c and K as the rows of one matrix
    n = len(A)
    eye = _identity(n)
    B, dB = eye, [eye * 0 for _ in range(k)]
    coefficients, dcoefficients = [], []
    adj, dadj = [B], [dB]
    for step in range(1, n + 1):
        AB = a_val * B
        dAB = [a_grad[i] * B + a_val * dB[i] for i in range(k)]
        c_k = -AB.trace() / step
        dc_k = [-m.trace() / step for m in dAB]
        coefficients.append(c_k)
        dcoefficients.append(dc_k)
        if step < n:
            B = AB + eye * c_k
            dB = [dAB[i] + eye * dc_k[i] for i in range(k)]
            adj.append(B)
            dadj.append(dB)
    num, q = [], []
    for Bk, dBk in zip(adj, dadj, strict=True):
        Bb = Bk * b_val
        both = rows_val * Bb  # [c B_k b; K B_k b]
        grads = [rows_grad[i] * Bb + rows_val * (dBk[i] * b_val + Bk * b_grad[i]) for i in range(k)]
        num.append(_dual(both[0, 0], [g[0, 0] for g in grads], k))
        q.append(_dual(both[1, 0], [g[1, 0] for g in grads], k))
    a = [1.0] + [_dual(v, g, k) for v, g in zip(coefficients, dcoefficients, strict=True)]
    return a, num, q


def _identity(n: int) -> Any:
    from flint import arb_mat

    return arb_mat([[1 if i == j else 0 for j in range(n)] for i in range(n)])


def _dual(value: Any, grad: Sequence[Any], k: int) -> Any:
    """A ball, or a dual of balls where there are partials."""
    from ._dual import Dual

    return Dual(value, tuple(grad)) if k else value
