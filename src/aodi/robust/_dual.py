"""Forward-mode derivatives on balls: a value and its gradient, for the centred form.

A :class:`Dual` carries a value (a float or a python-flint ball) and its partial
derivatives with respect to the seeded parameters; the plain-arithmetic functions of a
:class:`~aodi.robust.family.Family` evaluate on duals as they do on floats and balls, so
that evaluated on the balls of a sub-box they enclose the gradient over all of it (the
mean value form of :meth:`~aodi.robust.family.Family.enclose_centred`).

>>> x, y = Dual(3.0, (1.0, 0.0)), Dual(2.0, (0.0, 1.0))
>>> f = x * x / y - 1
>>> f.value, f.grad               # x^2/y - 1; d/dx = 2x/y, d/dy = -x^2/y^2
(3.5, (3.0, -2.25))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["Dual", "gradient_of"]


@dataclass(frozen=True)
class Dual:
    """A value and its gradient.

    Parameters
    ----------
    value : float or flint ball
        The value.
    grad : tuple
        Its partial derivatives, one per seeded parameter.
    """

    value: Any
    grad: tuple[Any, ...]

    def _lift(self, other: Any) -> Dual:
        return other if isinstance(other, Dual) else Dual(other, tuple(0 * g for g in self.grad))

    def __add__(self, other: Any) -> Dual:
        o = self._lift(other)
        pairs = zip(self.grad, o.grad, strict=True)
        return Dual(self.value + o.value, tuple(a + b for a, b in pairs))

    __radd__ = __add__

    def __neg__(self) -> Dual:
        return Dual(-self.value, tuple(-g for g in self.grad))

    def __sub__(self, other: Any) -> Dual:
        return self + (-self._lift(other))

    def __rsub__(self, other: Any) -> Dual:
        return self._lift(other) - self

    def __mul__(self, other: Any) -> Dual:
        o = self._lift(other)
        pairs = zip(self.grad, o.grad, strict=True)
        return Dual(self.value * o.value, tuple(a * o.value + self.value * b for a, b in pairs))

    __rmul__ = __mul__

    def __truediv__(self, other: Any) -> Dual:
        o = self._lift(other)
        q = self.value / o.value
        pairs = zip(self.grad, o.grad, strict=True)
        return Dual(q, tuple((a - q * b) / o.value for a, b in pairs))

    def __rtruediv__(self, other: Any) -> Dual:
        return self._lift(other) / self

    def __pow__(self, k: int) -> Dual:
        if not isinstance(k, int) or k < 0:
            raise TypeError("a dual takes only non-negative integer powers")
        out = self._lift(1.0)
        for _ in range(k):
            out = out * self
        return out


def gradient_of(value: Any, n: int) -> tuple[Any, tuple[Any, ...]]:
    """``(value, gradient)`` of a result that may be a plain number (a constant: zero
    gradient).

    Parameters
    ----------
    value : Dual or number
        What a function returned on duals.
    n : int
        The number of seeded parameters.

    Returns
    -------
    tuple
        The value and its gradient.
    """
    if isinstance(value, Dual):
        return value.value, value.grad
    return value, (0.0,) * n
