"""SISO continuous-time transfer functions with an exact input delay.

:class:`TransferFunction` is immutable and validated once, at construction.
Its delay is exact everywhere: ``G(s)`` and :meth:`TransferFunction.freqresp` multiply by
``exp(-1j * omega * delay)``, simulations delay the signal, and a Pade
approximation exists only through the explicit :meth:`TransferFunction.pade`.

Coefficients are in descending powers of ``s`` (the convention of
``scipy.signal`` and python-control). The denominator is normalised to be
monic.

>>> G = TransferFunction([2.0], [1.0, 1.0], delay=0.05)
>>> G.dcgain()
2.0
>>> G.relative_degree
1
>>> float(abs(G(1j)))  # |2 / (j + 1)| = sqrt(2); the delay has modulus 1
1.4142135623730951
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from .errors import ModelError
from .limits import check_limit
from .statespace import Canonical, StateSpace

__all__ = ["TransferFunction", "as_coefficients", "poly_text"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def as_coefficients(values: ArrayLike, what: str) -> FloatArray:
    """Return *values* as a read-only 1-D float array with leading zeros removed.

    Raises :class:`~aodi.errors.ModelError` for complex, non-finite, empty or
    multi-dimensional input. An all-zero array becomes ``[0.0]``.

    Parameters
    ----------
    values : array_like
        Polynomial coefficients, descending powers.
    what : str
        Their name in the message.

    Returns
    -------
    ndarray
        Read-only float coefficients.

    Raises
    ------
    ModelError
        For complex, non-finite, empty or multi-dimensional input.
    """
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError) as exc:  # ragged lists and the like
        raise ModelError(f"{what} must be a list of real numbers, got {values!r}") from exc
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise ModelError(f"{what} must be a list of real numbers, got {values!r}")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise ModelError(f"{what} must be real, got complex values {values!r}")
        arr = arr.real
    arr = np.atleast_1d(arr.astype(np.float64))
    if arr.ndim != 1:
        raise ModelError(f"{what} must be one-dimensional, got shape {arr.shape}")
    if arr.size == 0:
        raise ModelError(f"{what} is empty; give at least one coefficient")
    if not np.all(np.isfinite(arr)):
        raise ModelError(
            f"{what} has NaN or infinite entries ({values!r}); every coefficient must be finite"
        )
    nonzero = np.flatnonzero(arr)
    arr = arr[nonzero[0] :] if nonzero.size else np.zeros(1)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def poly_text(coeffs: Sequence[float], digits: int = 4) -> str:
    """A polynomial in ``s`` from descending coefficients, e.g. ``s^2 + 0.8 s + 4``.

    Parameters
    ----------
    coeffs : sequence of float
        Descending coefficients.
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
        The polynomial.

    Examples
    --------
    >>> poly_text([1.0, -0.5, 2.0])
    's^2 - 0.5 s + 2'
    """
    n = len(coeffs) - 1
    terms: list[str] = []
    for k, c in enumerate(coeffs):
        c = float(c)
        if c == 0.0:
            continue
        power = n - k
        mag = abs(c)
        coef = "" if (mag == 1.0 and power > 0) else f"{mag:.{digits}g}"
        var = "" if power == 0 else ("s" if power == 1 else f"s^{power}")
        body = (coef + " " + var).strip() if coef and var else (coef or var)
        sign = "-" if c < 0 else "+"
        terms.append(
            body if not terms and sign == "+" else f"{sign} {body}" if terms else f"-{body}"
        )
    return " ".join(terms) or "0"


def _check_delay(delay: float) -> float:
    try:
        tau = float(delay)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"delay must be a real number of seconds, got {delay!r}") from exc
    if not np.isfinite(tau):
        raise ModelError(f"delay must be finite, got {delay!r}")
    if tau < 0:
        raise ModelError(
            f"delay must be >= 0 (a negative delay is a prediction, not causal), got {tau}"
        )
    return tau


class TransferFunction:
    """A proper SISO transfer function ``num(s) / den(s) * exp(-s * delay)``.

    Parameters
    ----------
    num, den
        Polynomial coefficients in descending powers of ``s``.
    delay
        Input time delay in seconds (``>= 0``), kept exact.

    Raises
    ------
    ModelError
        If a coefficient is NaN or infinite, the denominator is zero, the
        transfer function is improper (numerator degree above denominator
        degree), or the delay is negative or not finite.
    """

    __slots__ = ("_canonical", "_corners", "_delay", "_den", "_num")

    _canonical: Canonical
    _corners: FloatArray

    def __init__(self, num: ArrayLike, den: ArrayLike, delay: float = 0.0) -> None:
        n = as_coefficients(num, "numerator")
        d = as_coefficients(den, "denominator")
        if d.size == 1 and d[0] == 0.0:
            raise ModelError("denominator is zero; a transfer function needs a nonzero denominator")
        check_limit("max_model_order", d.size - 1, "a transfer function's denominator degree")
        if n.size > d.size and not (n.size == 1 or np.all(n == 0)):
            raise ModelError(
                f"transfer function is improper: numerator degree {n.size - 1} exceeds "
                f"denominator degree {d.size - 1}; a physical model (and every model aodi "
                "handles) must be proper. Add poles or drop high-order numerator terms."
            )
        lead = d[0]
        with np.errstate(over="ignore", divide="ignore"):
            n = n / lead
            d = d / lead
        if not (np.all(np.isfinite(n)) and np.all(np.isfinite(d))):
            raise ModelError(
                f"dividing by the leading denominator coefficient {lead:.3g} overflows; the "
                "coefficients span too many orders of magnitude for float64. Rescale s (time "
                "units) or the gain"
            )
        n.setflags(write=False)
        d.setflags(write=False)
        self._num: FloatArray = n
        self._den: FloatArray = d
        self._delay = _check_delay(delay)

    # -- construction -----------------------------------------------------
    @classmethod
    def from_zpk(
        cls,
        zeros: Sequence[complex] | ArrayLike,
        poles: Sequence[complex] | ArrayLike,
        gain: float,
        delay: float = 0.0,
    ) -> TransferFunction:
        """Build from zeros, poles and the leading gain ``k`` of ``k prod(s - z) / prod(s - p)``.

        Complex roots must come in conjugate pairs.

        >>> TransferFunction.from_zpk([], [-1.0, -2.0], 2.0).den.tolist()
        [1.0, 3.0, 2.0]
        """
        num = _real_poly(zeros, "zeros") * float(gain)
        den = _real_poly(poles, "poles")
        return cls(num, den, delay)

    def with_delay(self, delay: float) -> TransferFunction:
        """Return a copy with the delay replaced."""
        return TransferFunction(self._num, self._den, delay)

    def rational(self) -> TransferFunction:
        """Return the delay-free (rational) part ``num / den``."""
        return TransferFunction(self._num, self._den, 0.0)

    # -- attributes -------------------------------------------------------
    @property
    def num(self) -> FloatArray:
        """Numerator coefficients, descending powers of ``s`` (read-only)."""
        return self._num

    @property
    def den(self) -> FloatArray:
        """Monic denominator coefficients, descending powers of ``s`` (read-only)."""
        return self._den

    @property
    def delay(self) -> float:
        """Input delay in seconds."""
        return self._delay

    @property
    def order(self) -> int:
        """Degree of the denominator."""
        return self._den.size - 1

    @property
    def is_zero(self) -> bool:
        """True if the numerator is identically zero."""
        return bool(np.all(self._num == 0.0))

    @property
    def relative_degree(self) -> int:
        """Denominator degree minus numerator degree (``>= 0``)."""
        if self.is_zero:
            return self.order
        return self._den.size - self._num.size

    @property
    def is_proper(self) -> bool:
        """Always True: improper transfer functions are rejected at construction."""
        return self.relative_degree >= 0

    @property
    def is_strictly_proper(self) -> bool:
        """True if the relative degree is at least one (no direct feed-through)."""
        return self.relative_degree >= 1

    def poles(self) -> ComplexArray:
        """Roots of the denominator."""
        return np.roots(self._den).astype(np.complex128)

    def zeros(self) -> ComplexArray:
        """Roots of the numerator (finite zeros)."""
        if self.is_zero:
            return np.zeros(0, dtype=np.complex128)
        return np.roots(self._num).astype(np.complex128)

    @property
    def is_stable(self) -> bool:
        """True if every pole has a strictly negative real part."""
        p = self.poles()
        return bool(np.all(p.real < 0.0))

    @property
    def is_minimum_phase(self) -> bool:
        """True if every finite zero has a strictly negative real part and there is no delay.

        A delay is non-minimum-phase: its inverse would be a prediction.
        """
        if self._delay > 0.0 or self.is_zero:
            return False
        z = self.zeros()
        return bool(np.all(z.real < 0.0))

    def dcgain(self) -> float:
        """Steady-state gain ``num(0) / den(0)``; ``inf`` (signed) for a pole at the origin.

        Raises ModelError if numerator and denominator both vanish at ``s = 0``
        (a cancelling factor ``s``); remove it first.
        """
        n0 = float(self._num[-1])
        d0 = float(self._den[-1])
        if d0 == 0.0:
            if n0 == 0.0:
                raise ModelError(
                    "numerator and denominator share a factor s; cancel it before asking for "
                    "the DC gain"
                )
            return float(np.copysign(np.inf, n0 * self._lowest_den_coefficient()))
        return n0 / d0

    def _lowest_den_coefficient(self) -> float:
        nz = np.flatnonzero(self._den)
        return float(self._den[nz[-1]])

    # -- evaluation (the System protocol, aodi.system) ------------------------
    @property
    def n_inputs(self) -> int:
        """1: a transfer function is SISO."""
        return 1

    @property
    def n_outputs(self) -> int:
        """1: a transfer function is SISO."""
        return 1

    def __call__(self, s: ArrayLike) -> ComplexArray:
        """``G(s)`` at complex points *s* (any shape, same shape out), delay included."""
        s_arr = np.asarray(s, dtype=np.complex128)
        value = np.polyval(self._num, s_arr) / np.polyval(self._den, s_arr)
        if self._delay:
            value = value * np.exp(-s_arr * self._delay)
        return np.asarray(value, dtype=np.complex128)

    def evaluate(self, s: ArrayLike) -> ComplexArray:
        """``G(s)`` as a 1 x 1 transfer matrix: shape ``s.shape + (1, 1)`` (the System protocol)."""
        return self(s)[..., None, None]

    def freqresp(self, omega: ArrayLike) -> ComplexArray:
        """Frequency response at *omega* (rad/s), exact delay: shape ``omega.shape + (1, 1)``.

        The shape is the one every system type returns (MATLAB's ``freqresp``);
        ``G(1j * omega)`` gives the same values with the shape of *omega*.
        """
        return self.evaluate(1j * np.asarray(omega, dtype=np.float64))

    def corner_frequencies(self) -> FloatArray:
        """Moduli and imaginary parts of the poles and zeros, zeros at the origin dropped
        (computed on first use and kept: every frequency grid asks for them)."""
        try:
            return self._corners
        except AttributeError:
            roots = np.concatenate([self.poles(), self.zeros()])
            vals = np.concatenate([np.abs(roots), np.abs(roots.imag)])
            out = np.sort(vals[(vals > 0) & np.isfinite(vals)]).astype(np.float64)
            out.setflags(write=False)
            object.__setattr__(self, "_corners", out)
            return out

    def canonical(self) -> Canonical:
        """The rational part and delay channels (the System protocol): those of :meth:`to_ss`.

        Returns
        -------
        Canonical
            ``(H, delays)``: no channel without a delay, one with. Computed on first use
            and kept (a loop realises its parts from it).
        """
        try:
            return self._canonical
        except AttributeError:
            form = self.to_ss().canonical()
            object.__setattr__(self, "_canonical", form)
            return form

    # -- conversions ------------------------------------------------------
    def to_ss(self) -> StateSpace:
        """A balanced state-space realisation of the rational part, delay carried along."""
        if self.order == 0:  # a static gain has no states (tf2ss would invent one at s = 0)
            return StateSpace(
                np.zeros((0, 0)),
                np.zeros((0, 1)),
                np.zeros((1, 0)),
                [[float(self._num[-1])]],
                delay=self._delay,
            )
        if self.is_zero:
            return StateSpace(
                np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[0.0]], delay=self._delay
            )
        a, b, c, d = scipy.signal.tf2ss(self._num, self._den)
        return StateSpace(a, b, c, d, delay=self._delay).balanced()

    @classmethod
    def from_ss(cls, sys: StateSpace) -> TransferFunction:
        """Transfer function of a SISO :class:`~aodi.statespace.StateSpace` (delay kept)."""
        if sys.n_inputs != 1 or sys.n_outputs != 1:
            raise ModelError(
                f"only SISO systems convert to a TransferFunction; this one has "
                f"{sys.n_inputs} inputs and {sys.n_outputs} outputs. Select one channel first."
            )
        if sys.n_states == 0:
            return cls([float(sys.D[0, 0])], [1.0], sys.delay)
        with warnings.catch_warnings():
            # scipy warns of tiny leading numerator terms; they are removed below
            warnings.simplefilter("ignore", scipy.signal.BadCoefficients)
            num, den = scipy.signal.ss2tf(sys.A, sys.B, sys.C, sys.D)
        r = _relative_degree(sys)
        n = den.size - 1
        numerator = num[0][r:] if r <= n else np.zeros(1)
        return cls(numerator, den, sys.delay)

    def pade(self, order: int) -> TransferFunction:
        """Explicit rational approximation: the delay replaced by a Pade approximant.

        Uses :func:`control.pade` of the given *order* (numerator and
        denominator of equal degree). The result has ``delay == 0``.
        """
        if int(order) != order or order < 1:
            raise ModelError(f"Pade order must be a positive integer, got {order!r}")
        if self._delay == 0.0:
            return self
        import control  # python-control is imported only where it is used (it is slow to load)

        pn, pd = control.pade(self._delay, int(order))
        return TransferFunction(np.polymul(self._num, pn), np.polymul(self._den, pd))

    def text(self, digits: int = 4) -> str:
        """``num(s)/(den(s))`` with its delay as text, e.g. ``2/(s + 1) e^(-0.05 s)``.

        Parameters
        ----------
        digits : int, optional
            Significant digits of the coefficients.

        Returns
        -------
        str
            The transfer function.

        Examples
        --------
        >>> TransferFunction([2.0], [1.0, 1.0], delay=0.05).text()
        '2/(s + 1) e^(-0.05 s)'
        """
        top = poly_text(self._num.tolist(), digits)
        top = f"({top})" if " " in top else top
        text = f"{top}/({poly_text(self._den.tolist(), digits)})"
        return text + (f" e^(-{self._delay:g} s)" if self._delay else "")

    def __str__(self) -> str:
        return self.text()

    def __json__(self) -> dict[str, object]:
        """The JSON form (:mod:`aodi.report.serialize`): coefficients and delay."""
        return {"num": self._num, "den": self._den, "delay": self._delay}

    def __repr__(self) -> str:
        tail = f", delay={self._delay!r}" if self._delay else ""
        return f"TransferFunction(num={self._num.tolist()!r}, den={self._den.tolist()!r}{tail})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TransferFunction):
            return NotImplemented
        return (
            np.array_equal(self._num, other._num)
            and np.array_equal(self._den, other._den)
            and self._delay == other._delay
        )

    def __hash__(self) -> int:
        return hash((self._num.tobytes(), self._den.tobytes(), self._delay))


def _relative_degree(sys: StateSpace, rtol: float = 1e-10) -> int:
    """Relative degree of a SISO realisation from its Markov parameters.

    The first of ``D, C B, C A B, ...`` that is not negligible (relative to
    ``||C|| ||A||^(k-1) ||B||``) gives it; ``ss2tf`` leaves rounding-level
    leading numerator terms that would otherwise become spurious huge zeros.
    """
    a, b, c = sys.A, sys.B[:, 0], sys.C[0]
    scale_b, scale_c = float(np.linalg.norm(b)), float(np.linalg.norm(c))
    if abs(sys.D[0, 0]) > rtol * scale_b * scale_c:
        return 0
    norm_a = max(float(np.linalg.norm(a, 2)), 1e-300)
    v = b.copy()
    for k in range(1, sys.n_states + 1):
        markov = float(c @ v)
        if abs(markov) > rtol * scale_c * float(np.linalg.norm(b)) * norm_a ** (k - 1):
            return k
        v = a @ v
    return sys.n_states + 1  # identically zero


def _real_poly(roots: ArrayLike, what: str) -> FloatArray:
    r = np.atleast_1d(np.asarray(roots, dtype=np.complex128))
    if r.ndim != 1:
        raise ModelError(f"{what} must be a one-dimensional list")
    if not np.all(np.isfinite(r)):
        raise ModelError(f"{what} must be finite, got {roots!r}")
    if r.size == 0:
        return np.ones(1)
    pos = np.sort_complex(r[r.imag > 0])
    neg = np.sort_complex(np.conj(r[r.imag < 0]))
    if pos.size != neg.size or not np.allclose(pos, neg, rtol=1e-10, atol=1e-12):
        raise ModelError(f"complex {what} must come in conjugate pairs, got {roots!r}")
    return np.asarray(np.real(np.poly(r)), dtype=np.float64)
