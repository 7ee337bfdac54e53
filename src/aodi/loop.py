"""The closed loop of an AOD-DI controller around a true plant ``G``.

Signals: reference ``r``, output disturbance ``d`` (``y = G u + d``),
tracking error ``e = r - y``, control ``u`` and the observer's estimate
``d_l_hat = y - Gp u``.

The exact closed-loop maps, valid with a delay in ``G``, follow from (15) and
(17) of the paper. With ``D_c = (1 - Q) Gp + Q G``::

    e/r = P = (1 - Q) Gp / D_c = (1 - Q) / (1 - (1 - G Gp^-1) Q)
    u/r = Q / D_c,    y/r = G Q / D_c
    e/d = -P, u/d = -u/r, y/d = P, d_l_hat = y - Gp u

These never divide by ``1 - Q`` (which vanishes at ``s = 0``). The state-space
form (:meth:`ClosedLoop.state_space`) is built from the observer realisation
and used where the loop is rational; tests check one against the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .controller import AODIDesign
from .errors import DelayError, ModelError
from .models import TransferFunction
from .statespace import StateSpace, append, close_loop

__all__ = ["INPUTS", "OUTPUTS", "ClosedLoop"]

#: Names of the closed-loop inputs, in the order used by the state-space form.
INPUTS = ("r", "d")
#: Names of the closed-loop outputs, in the order used by the state-space form.
OUTPUTS = ("e", "u", "y", "d_l_hat")

ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class ClosedLoop:
    """The loop ``u = C (r - y)``, ``y = G u + d`` with ``C`` the AOD-DI controller.

    >>> from aodi.controller import AODIDesign
    >>> Gp = TransferFunction([1.0], [1.0, 1.0])
    >>> loop = ClosedLoop(AODIDesign.from_eps(Gp, 0.1), Gp)   # G == Gp
    >>> P = loop.frequency_response([0.0, 1.0])["e", "r"]
    >>> bool(abs(P[0]) < 1e-15)   # Q(0) = 1: no steady-state error
    True
    >>> Q1 = 1 / (0.1j + 1)
    >>> bool(np.isclose(P[1], 1 - Q1))   # G == Gp gives P = 1 - Q exactly
    True
    """

    design: AODIDesign
    G: TransferFunction

    def __post_init__(self) -> None:
        if not isinstance(self.design, AODIDesign):
            raise ModelError("design must be an AODIDesign")
        if not isinstance(self.G, TransferFunction):
            raise ModelError("G must be an aodi.models.TransferFunction")

    @property
    def delay(self) -> float:
        """The plant's input delay (seconds)."""
        return self.G.delay

    # -- exact frequency responses ------------------------------------------
    def frequency_response(self, omega: ArrayLike) -> dict[tuple[str, str], ComplexArray]:
        """All closed-loop maps at *omega*, keyed ``(output, input)``, delay exact."""
        w = np.asarray(omega, dtype=np.float64)
        gp = self.design.Gp.freqresp(w)
        q = self.design.Q.freqresp(w)
        g = self.G.freqresp(w)
        dc = (1.0 - q) * gp + q * g
        p = (1.0 - q) * gp / dc
        u_r = q / dc
        y_r = g * q / dc
        return {
            ("e", "r"): p,
            ("e", "d"): -p,
            ("u", "r"): u_r,
            ("u", "d"): -u_r,
            ("y", "r"): y_r,
            ("y", "d"): p,
            ("d_l_hat", "r"): y_r - gp * u_r,
            ("d_l_hat", "d"): p + gp * u_r,
        }

    def sensitivity(self, omega: ArrayLike) -> ComplexArray:
        """``P(j omega)``, the map from ``r - d`` to ``e`` (eq. 17)."""
        return self.frequency_response(omega)["e", "r"]

    def loop_gain(self, omega: ArrayLike) -> ComplexArray:
        """``L(j omega) = C(j omega) G(j omega)``, delay exact (infinite at omega = 0)."""
        w = np.asarray(omega, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.design.controller_frequency_response(w) * self.G.freqresp(w)

    # -- characteristic quasi-polynomial ------------------------------------
    @cached_property
    def characteristic_degree(self) -> int:
        """Degree ``n`` of ``den_C den_G``, the principal part of the characteristic function."""
        gp, q = self.design.Gp, self.design.Q
        return (gp.num.size - 1) + (q.den.size - 1) + self.G.order

    @cached_property
    def is_neutral(self) -> bool:
        """True if the loop gain is biproper and delayed: a neutral-type delay loop."""
        c = self.design.equivalent_controller
        return bool(self.G.delay > 0 and c.relative_degree + self.G.relative_degree == 0)

    def characteristic(self, s: ArrayLike) -> ComplexArray:
        """``den_C den_G + num_C num_G exp(-s tau)``; closed-loop poles are its zeros.

        Evaluated factor by factor. Besides these, the loop has the poles of
        ``Gp`` as fixed (stable) modes of the observer realisation.
        """
        z = np.asarray(s, dtype=np.complex128)
        gp, q, g = self.design.Gp, self.design.Q, self.G
        den_c = np.polyval(gp.num, z) * np.polyval(self.design.one_minus_q_den, z)
        num_c = np.polyval(gp.den, z) * np.polyval(q.num, z)
        term = num_c * np.polyval(g.num, z)
        if g.delay:
            term = term * np.exp(-z * g.delay)
        return np.asarray(den_c * np.polyval(g.den, z) + term, dtype=np.complex128)

    # -- state space ----------------------------------------------------------
    @cached_property
    def open_state_space(self) -> StateSpace:
        """The loop cut at the plant input.

        Inputs ``[r, d, u_delayed]``, outputs ``[e, u, y, d_l_hat]``: the plant
        is driven by the external ``u_delayed``; closing ``u_delayed = u(t -
        tau)`` gives the loop. States: controller (observer form), then plant.
        """
        k = self.design.observer_ss  # in [r, y], out [u, d_l_hat]
        g0 = self.G.rational().to_ss()  # in u_g, out y0
        blocks = append(k, g0)  # in [r_k, y_k, u_g], out [u, dl, y0]
        return close_loop(
            blocks,
            M=[[0, 0, 0], [0, 0, 1], [0, 0, 0]],
            N=[[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            outputs=[[0, 0, -1], [1, 0, 0], [0, 0, 1], [0, 1, 0]],
            feedthrough=[[1, -1, 0], [0, 0, 0], [0, 1, 0], [0, 0, 0]],
        ).balanced()

    @cached_property
    def state_space(self) -> StateSpace:
        """The closed loop, inputs ``[r, d]``, outputs ``[e, u, y, d_l_hat]``.

        Only for a delay-free ``G``; with a delay the loop is not rational
        (use the frequency response, :mod:`aodi.analysis` or
        :mod:`aodi.simulation`, or ``G.pade(order)`` explicitly).
        """
        if self.G.delay:
            raise DelayError(
                f"the loop has a {self.G.delay} s delay and no finite state-space form; use "
                "frequency_response(), the delay-aware analysis, or ClosedLoop(design, "
                "G.pade(order)) for an explicit rational approximation"
            )
        return close_loop(
            self.open_state_space,
            M=[[0, 0, 0, 0], [0, 0, 0, 0], [0, 1, 0, 0]],
            N=[[1, 0], [0, 1], [0, 0]],
        ).balanced()

    def poles(self) -> NDArray[np.complex128]:
        """Closed-loop poles (eigenvalues of the state-space form); delay-free loops only."""
        return self.state_space.poles()
