"""Continuous-time state-space models and their interconnection.

:class:`StateSpace` is immutable (its arrays are read-only) and validated at
construction. Interconnections are formed here, in state space, by the two
operations every block diagram reduces to:

* :func:`append` puts systems side by side (block-diagonal), and
* :func:`close_loop` closes static connections ``u = M y + N w`` around the
  appended system, solving the algebraic loop through the direct
  feed-through once, with a clear error if it is singular.

No polynomial is multiplied on the way, so no spurious roots are bred.

>>> import numpy as np
>>> integrator = StateSpace([[0.0]], [[1.0]], [[1.0]], [[0.0]])
>>> loop = close_loop(integrator, M=[[-1.0]], N=[[1.0]])  # unity negative feedback
>>> loop.poles().real.tolist()
[-1.0]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from ._resolvent import HessenbergForm
from .errors import ModelError
from .limits import check_limit

__all__ = ["Canonical", "StateSpace", "append", "block_diagonal", "close_loop"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def _matrix(values: ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 2:
        raise ModelError(f"{name} must be a 2-D matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{name} has NaN or infinite entries; every entry must be finite")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


class Canonical(NamedTuple):
    """A system's canonical form: a rational part and its delay channels.

    The last ``len(delays)`` outputs of ``H`` feed back into its last
    ``len(delays)`` inputs, channel ``i`` delayed by ``delays[i]`` seconds;
    the other inputs and outputs are the system's own. A rational system has
    no channel. :class:`aodi.delay.DelayedSystem` is this form as a system.

    Attributes
    ----------
    H : StateSpace
        The delay-free part.
    delays : tuple of float
        The delay of each channel (s).
    """

    H: StateSpace
    delays: tuple[float, ...]


class StateSpace:
    """``x' = A x + B u(t - delay)``, ``y = C x + D u(t - delay)``.

    The delay, in seconds, acts on every input. Shapes are checked: ``A`` is
    ``n x n``, ``B`` is ``n x m``, ``C`` is ``p x n``, ``D`` is ``p x m``.

    Parameters
    ----------
    A, B, C, D : array_like
        The matrices (finite); stored as read-only float arrays.
    delay : float, optional
        Input delay in seconds (``>= 0``), kept exact.

    Raises
    ------
    ModelError
        For shapes that do not fit, non-finite entries or a negative delay.
    ResourceLimitError
        For more states than ``max_model_order`` of :mod:`aodi.limits`.

    Examples
    --------
    >>> StateSpace([[-1.0]], [[1.0]], [[2.0]], [[0.0]]).poles().real.tolist()
    [-1.0]
    """

    __slots__ = ("A", "B", "C", "D", "_corners", "_hessenberg", "delay")

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    delay: float
    _hessenberg: HessenbergForm
    _corners: FloatArray

    def __init__(
        self, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, *, delay: float = 0.0
    ) -> None:
        a, b, c, d = (_matrix(m, nm) for m, nm in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
        n = a.shape[0]
        if a.shape != (n, n):
            raise ModelError(f"A must be square, got shape {a.shape}")
        check_limit("max_model_order", n, "a state-space model's number of states")
        p, m = d.shape
        if b.shape != (n, m):
            raise ModelError(f"B has shape {b.shape} but should be {(n, m)} (states x inputs)")
        if c.shape != (p, n):
            raise ModelError(f"C has shape {c.shape} but should be {(p, n)} (outputs x states)")
        tau = float(delay)
        if not np.isfinite(tau) or tau < 0:
            raise ModelError(f"delay must be finite and >= 0, got {delay!r}")
        for name, value in (("A", a), ("B", b), ("C", c), ("D", d), ("delay", tau)):
            object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("StateSpace is immutable; build a new one instead")

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        """Pickle through the constructor (so that a model goes to a process or a Dask worker)."""
        return _rebuild, (self.A, self.B, self.C, self.D, self.delay)

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.D.shape[1])

    @property
    def n_outputs(self) -> int:
        return int(self.D.shape[0])

    def poles(self) -> ComplexArray:
        """Eigenvalues of ``A``."""
        if self.n_states == 0:
            return np.zeros(0, dtype=np.complex128)
        return np.asarray(scipy.linalg.eigvals(self.A), dtype=np.complex128)

    @property
    def is_stable(self) -> bool:
        """True if every eigenvalue of ``A`` has a strictly negative real part."""
        return bool(np.all(self.poles().real < 0.0))

    def hessenberg_form(self) -> HessenbergForm:
        """The Hessenberg form of ``(A, B, C)`` (:mod:`aodi._resolvent`), computed on first
        use and kept."""
        try:
            return self._hessenberg
        except AttributeError:
            form = HessenbergForm.of(self.A, self.B, self.C)
            object.__setattr__(self, "_hessenberg", form)
            return form

    def evaluate(self, s: ArrayLike) -> ComplexArray:
        """Transfer matrix at complex points *s*; shape ``s.shape + (p, m)``, delay included.

        Solved at each point in the Hessenberg form of ``A`` (:mod:`aodi._resolvent`);
        a point where ``s I - A`` is exactly singular goes to
        :func:`numpy.linalg.solve`, which raises ``LinAlgError`` for it.
        """
        s_arr = np.asarray(s, dtype=np.complex128)
        flat = s_arr.reshape(-1)
        n = self.n_states
        out = np.broadcast_to(self.D.astype(np.complex128), (flat.size, *self.D.shape)).copy()
        if n:
            g, bad = self.hessenberg_form().evaluate(flat)
            if np.any(bad):
                lhs = flat[bad, None, None] * np.eye(n)[None] - self.A[None]
                rhs = np.broadcast_to(self.B, (lhs.shape[0], *self.B.shape))
                g[bad] = self.C[None] @ np.linalg.solve(lhs, rhs)
            out += g
        if self.delay:
            out *= np.exp(-flat * self.delay)[:, None, None]
        return out.reshape(*s_arr.shape, *self.D.shape)

    def freqresp(self, omega: ArrayLike) -> ComplexArray:
        """Frequency response at *omega* (rad/s), shape ``omega.shape + (p, m)``."""
        return self.evaluate(1j * np.asarray(omega, dtype=np.float64))

    def to_ss(self) -> StateSpace:
        """This model (a :class:`~aodi.models.TransferFunction` realises itself by the same
        name): code that needs matrices calls ``to_ss()`` on either, without asking which.

        Returns
        -------
        StateSpace
            *self*.

        Examples
        --------
        >>> sys = StateSpace([[-1.0]], [[1.0]], [[1.0]], [[0.0]], delay=0.1)
        >>> sys.to_ss() is sys
        True
        """
        return self

    def canonical(self) -> Canonical:
        """The rational part and delay channels (the System protocol).

        Without a delay, the system itself and no channel. A SISO system's delay
        is realised at its **output**: ``H`` has inputs ``[u, w]`` and outputs
        ``[y, z]``, with ``x' = A x + B u``, ``z = C x + D u`` and ``y = w`` (``w = z``
        delayed). The delayed signal is then ``G0 u``, at least as smooth as ``u``:
        a high-gain controller (AOD-DI inverts Gp) makes ``u`` steep, and the time
        domain's interpolation of a delayed signal is only as accurate as that signal
        is smooth (:mod:`aodi.simulation`). With several inputs or outputs, one
        channel per input: inputs ``[u, u_del]``, outputs ``[y, z]``, ``z = u``,
        ``x' = A x + B u_del``, ``y = C x + D u_del``.

        Returns
        -------
        Canonical
            ``(H, delays)``.
        """
        if not self.delay:
            return Canonical(self, ())
        n, m, p = self.n_states, self.n_inputs, self.n_outputs
        if m == p == 1:
            H = StateSpace(
                self.A,
                np.hstack([self.B, np.zeros((n, 1))]),
                np.vstack([np.zeros((1, n)), self.C]),
                np.array([[0.0, 1.0], [float(self.D[0, 0]), 0.0]]),
            )
            return Canonical(H, (self.delay,))
        H = StateSpace(
            self.A,
            np.hstack([np.zeros((n, m)), self.B]),
            np.vstack([self.C, np.zeros((m, n))]),
            np.block([[np.zeros((p, m)), self.D], [np.eye(m), np.zeros((m, m))]]),
        )
        return Canonical(H, (self.delay,) * m)

    def corner_frequencies(self) -> FloatArray:
        """Moduli and imaginary parts of the poles (the System protocol's grid hint),
        computed on first use and kept."""
        try:
            return self._corners
        except AttributeError:
            p = self.poles()
            vals = np.concatenate([np.abs(p), np.abs(p.imag)])
            out = np.sort(vals[(vals > 0) & np.isfinite(vals)]).astype(np.float64)
            out.setflags(write=False)
            object.__setattr__(self, "_corners", out)
            return out

    def balanced(self) -> StateSpace:
        """A diagonally rescaled copy with better-conditioned matrices.

        The state scaling comes from :func:`scipy.linalg.matrix_balance` (no
        permutation) applied to ``[[A, B], [C, 0]]``, so that rows of ``[A B]``
        and columns of ``[A; C]`` end up of comparable size (the idea of
        MATLAB's ``ssbal``). Only the states are rescaled; the transfer
        function is unchanged.
        """
        n, m, p = self.n_states, self.n_inputs, self.n_outputs
        if n == 0:
            return self
        q = max(m, p)
        aug = np.zeros((n + q, n + q))
        aug[:n, :n] = self.A
        aug[:n, n : n + m] = self.B
        aug[n : n + p, :n] = self.C
        _, (scale, _perm) = scipy.linalg.matrix_balance(aug, permute=False, separate=True)
        t = scale[:n]
        a = self.A * (1.0 / t)[:, None] * t[None, :]
        b = self.B / t[:, None]
        c = self.C * t[None, :]
        return StateSpace(a, b, c, self.D, delay=self.delay)

    def select(self, outputs: Sequence[int], inputs: Sequence[int]) -> StateSpace:
        """The sub-system from the chosen inputs to the chosen outputs."""
        o = list(outputs)
        i = list(inputs)
        return StateSpace(
            self.A, self.B[:, i], self.C[o, :], self.D[np.ix_(o, i)], delay=self.delay
        )

    def __repr__(self) -> str:
        return (
            f"StateSpace(states={self.n_states}, inputs={self.n_inputs}, "
            f"outputs={self.n_outputs}, delay={self.delay})"
        )

    def __str__(self) -> str:
        delay = f", input delay {self.delay:g} s" if self.delay else ""
        return (
            f"state-space model with {self.n_states} state(s), {self.n_inputs} input(s), "
            f"{self.n_outputs} output(s){delay}"
        )

    def __json__(self) -> dict[str, object]:
        """The JSON form (:mod:`aodi.report.serialize`): matrices and delay."""
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D, "delay": self.delay}


def _rebuild(
    A: FloatArray, B: FloatArray, C: FloatArray, D: FloatArray, delay: float
) -> StateSpace:
    """A StateSpace from its pickled parts (see :meth:`StateSpace.__reduce__`)."""
    return StateSpace(A, B, C, D, delay=delay)


def block_diagonal(*blocks: FloatArray) -> FloatArray:
    """The block-diagonal matrix of 2-D float *blocks* (:func:`scipy.linalg.block_diag` for
    real matrices, without its array-API dispatch: a loop is built from a dozen of them, and
    there that dispatch cost more than the realisation's arithmetic).

    Parameters
    ----------
    *blocks : ndarray
        2-D matrices (empty ones allowed).

    Returns
    -------
    ndarray
        Rows and columns of the blocks in order, zeros elsewhere.

    Examples
    --------
    >>> block_diagonal(np.ones((1, 2)), np.zeros((0, 1)), 2.0 * np.ones((1, 1))).tolist()
    [[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0]]
    """
    rows = sum(b.shape[0] for b in blocks)
    cols = sum(b.shape[1] for b in blocks)
    out = np.zeros((rows, cols))
    i = j = 0
    for b in blocks:
        out[i : i + b.shape[0], j : j + b.shape[1]] = b
        i, j = i + b.shape[0], j + b.shape[1]
    return out


def append(*systems: StateSpace) -> StateSpace:
    """Block-diagonal union: inputs, outputs and states stacked in order.

    Delays are not allowed here (they would differ per block); a loop with a
    delay is simulated or analysed with the delay kept outside the rational
    interconnection.

    Returns
    -------
    StateSpace
        The block-diagonal system: inputs and outputs of *systems* stacked in order.
    """
    if any(sys.delay for sys in systems):
        raise ModelError(
            "append() takes delay-free systems; aodi.delay.stack() puts delayed systems side "
            "by side with their delays exact"
        )
    return StateSpace(
        block_diagonal(*(s.A for s in systems)),
        block_diagonal(*(s.B for s in systems)),
        block_diagonal(*(s.C for s in systems)),
        block_diagonal(*(s.D for s in systems)),
    )


def close_loop(
    sys: StateSpace,
    *,
    M: ArrayLike,
    N: ArrayLike,
    outputs: ArrayLike | None = None,
    feedthrough: ArrayLike | None = None,
) -> StateSpace:
    """Close static connections around *sys*.

    The inputs of *sys* become ``u = M y + N w``, where ``y`` are its outputs
    and ``w`` the new external inputs. The new outputs are
    ``z = outputs @ y + feedthrough @ w`` (all of ``y`` if *outputs* is
    omitted). Raises ModelError if ``I - M D`` is singular (an ill-posed
    algebraic loop).

    Parameters
    ----------
    sys : StateSpace
        The open interconnection.
    M : array_like
        Feedback: ``inputs = M outputs + N external``.
    N : array_like
        Where the external inputs enter.
    outputs : array_like, optional
        Selection of the loop's outputs from *sys*'s outputs.
    feedthrough : array_like, optional
        Direct terms from the external inputs to the selected outputs.

    Returns
    -------
    StateSpace
        The closed loop.

    Raises
    ------
    ModelError
        If the loop is algebraically ill-posed (``I - M D`` singular), shapes do not
        fit, or *sys* has a delay (close it in canonical form with
        :func:`aodi.delay.connect`, which keeps the delay exact).
    """
    if sys.delay:
        raise ModelError(
            f"close_loop() is the rational interconnection and this system has a {sys.delay:g} s "
            "input delay; use aodi.delay.connect(sys, ...), which keeps it exact"
        )
    m_mat = np.asarray(M, dtype=np.float64)
    n_mat = np.asarray(N, dtype=np.float64)
    p, m = sys.n_outputs, sys.n_inputs
    if m_mat.shape != (m, p):
        raise ModelError(f"M has shape {m_mat.shape} but should be {(m, p)} (inputs x outputs)")
    if n_mat.ndim != 2 or n_mat.shape[0] != m:
        raise ModelError(f"N has shape {n_mat.shape} but should have {m} rows")
    sel = np.eye(p) if outputs is None else np.asarray(outputs, dtype=np.float64)
    ff = (
        np.zeros((sel.shape[0], n_mat.shape[1]))
        if feedthrough is None
        else np.asarray(feedthrough, dtype=np.float64)
    )
    md = m_mat @ sys.D
    loop = np.eye(m) - md
    # Ill-posed when M D has an eigenvalue at 1 (I - M D singular). Eigenvalues, not a
    # condition number: a triangular loop with a large feed-through (an inverted model
    # in series with a strictly proper one) is nilpotent and perfectly well posed.
    lam = np.linalg.eigvals(md) if m else np.zeros(0)
    if np.any(np.abs(1.0 - lam) <= 1e-10 * np.maximum(1.0, np.abs(lam))):
        raise ModelError(
            "the interconnection is ill-posed: I - M D is singular (an algebraic loop "
            "through direct feed-through); make one block strictly proper"
        )
    # u = (I - M D)^-1 (M C x + N w)
    ku = np.linalg.solve(loop, np.hstack([m_mat @ sys.C, n_mat]))
    kx, kw = ku[:, : sys.n_states], ku[:, sys.n_states :]
    a = sys.A + sys.B @ kx
    b = sys.B @ kw
    # y = C x + D u
    cy = sys.C + sys.D @ kx
    dy = sys.D @ kw
    return StateSpace(a, b, sel @ cy, sel @ dy + ff)
