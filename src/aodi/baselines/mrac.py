"""Model-reference adaptive control in the setting of Rohrs et al. (1985).

Rohrs, Valavani, Athans and Stein, "Robustness of continuous-time adaptive
control algorithms in the presence of unmodeled dynamics", IEEE TAC 30(9),
1985: the designer believes the plant is ``2/(s + 1)`` and adapts

    u = k_r r + k_y y,   y_m = 3/(s + 3) r,   e = y - y_m,
    k_r' = -gamma e r,   k_y' = -gamma e y,

with ``gamma = 1``, ``k_r(0) = 1.14``, ``k_y(0) = -0.65``. The true plant has
the unmodelled pair ``229/(s^2 + 30 s + 229)``. The adaptive gains are states,
so the loop is nonlinear; :func:`simulate_mrac` integrates it as such
(:func:`scipy.integrate.solve_ivp`, DOP853). With the gains frozen the loop
``s^3 + 31 s^2 + 259 s + 229 (1 - 2 k_y)`` is stable only for
``k_y > -17.03`` (Routh: ``31 * 259 > 229 (1 - 2 k_y)``), where its poles
cross the axis at ``+-j 16.09``; Rohrs' excitation ``r = 0.3 + 1.85 sin(16.1 t)``
drives ``k_y`` through that boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..errors import ModelError
from ..models import TransferFunction
from ..response import TimeResponse
from ..signals import Signal
from ._delay import ExceedsLimit, integrate_delayed, scalar

__all__ = ["MRAC", "frozen_gain_limit", "simulate_mrac"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class MRAC:
    """The adaptive law and its parameters (Rohrs et al. 1985 by default).

    Attributes
    ----------
    model_pole : float
        The reference model ``a_m / (s + a_m)``.
    gamma : float
        Adaptation gain.
    k_r0, k_y0 : float
        Initial feed-forward and feedback gains.
    rule : {"lyapunov", "mit"}
        ``lyapunov``: ``k' = -gamma e (r, y)``; ``mit``: the MIT rule, the gradient of
        ``e^2/2`` with the sensitivities approximated by ``r`` and ``y`` filtered through
        the reference model, ``k' = -gamma e M(s) (r, y)``.
    """

    model_pole: float = 3.0
    gamma: float = 1.0
    k_r0: float = 1.14
    k_y0: float = -0.65
    rule: Literal["lyapunov", "mit"] = "lyapunov"

    def __post_init__(self) -> None:
        if self.rule not in ("lyapunov", "mit"):
            raise ModelError(f"rule must be 'lyapunov' or 'mit', got {self.rule!r}")

    def parameters(self) -> dict[str, float | str]:
        """The reference model's pole, the adaptation gain, the initial gains and the rule.

        Returns
        -------
        dict of str to float or str
            For the reports' parameter tables.
        """
        return {"reference_model_pole": self.model_pole, "gamma": self.gamma,
                "k_r0": self.k_r0, "k_y0": self.k_y0, "rule": self.rule}  # fmt: skip


def frozen_gain_limit(G: TransferFunction) -> float:
    """The ``k_y`` below which the frozen loop ``u = k_y y`` around *G* is unstable.

    Parameters
    ----------
    G : TransferFunction
        A third-order plant without zeros, ``b / (s^3 + a1 s^2 + a2 s + a3)``.

    Returns
    -------
    float
        ``(a3 - a1 a2) / b`` (Routh: the loop is stable for ``k_y`` above it).

    Raises
    ------
    ModelError
        For another structure.
    """
    if G.order != 3 or G.num.size != 1:
        raise ModelError("the closed form is for a third-order plant without zeros")
    _, a1, a2, a3 = G.den
    return float((a3 - a1 * a2) / G.num[0])


def simulate_mrac(
    law: MRAC,
    G: TransferFunction,
    t: FloatArray,
    r: Signal,
    d: Signal | None = None,
    *,
    limit: float = 1e3,
) -> TimeResponse:
    """Integrate the adaptive loop around the plant *G* (an input delay by the method of steps).

    Parameters
    ----------
    law : MRAC
        The adaptive law.
    G : TransferFunction
        The true plant; an input delay is integrated by the method of steps.
    t : ndarray
        Output times (s), increasing from 0.
    r : Signal
        The reference ``r(t)`` (vectorised, as every signal of :mod:`aodi.signals`).
    d : Signal, optional
        An output disturbance ``d(t)`` added to the measured ``y``.
    limit : float, optional
        The run stops when ``|y|`` passes this.

    Returns
    -------
    TimeResponse
        ``r``, ``d``, ``y``, ``u``, the model output ``y_m`` and the gains ``k_r``,
        ``k_y``, up to the end or to the divergence.

    """
    ss = G.rational().to_ss()  # the delay acts on the plant's input (method of steps)
    n = ss.n_states
    A, B, C = ss.A, ss.B[:, 0], ss.C[0]
    rs, ds = scalar(r), scalar(d)
    am, mit = law.model_pole, law.rule == "mit"

    def u_of(tt: float, z: FloatArray) -> float:
        return float(z[n + 1] * rs(tt) + z[n + 2] * (float(C @ z[:n]) + ds(tt)))

    def rhs(tt: float, z: FloatArray, u_in: float) -> FloatArray:
        x, ym, fr, fy = z[:n], z[n], z[n + 3], z[n + 4]
        y = float(C @ x) + ds(tt)
        rr = rs(tt)
        e = y - ym
        sr, sy = (fr, fy) if mit else (rr, y)  # the regressors of the adaptation
        return np.concatenate([A @ x + B * u_in,
                               [am * (rr - ym), -law.gamma * e * sr, -law.gamma * e * sy,
                                am * (rr - fr), am * (y - fy)]])  # fmt: skip

    z0 = np.concatenate([np.zeros(n), [0.0, law.k_r0, law.k_y0, 0.0, 0.0]])
    tt, z, stopped = integrate_delayed(rhs, u_of, z0, t, G.delay, ExceedsLimit(C, limit),
                                       method="DOP853", rtol=1e-8, atol=1e-10)  # fmt: skip
    dd = np.zeros_like(tt) if d is None else np.asarray(d(tt), dtype=np.float64)
    y = C @ z[:n] + dd
    kr, ky = z[n + 1], z[n + 2]
    rr = np.asarray(r(tt), dtype=np.float64)
    diverged = stopped or not math.isclose(float(tt[-1]), float(t[-1]))
    signals = {"r": rr, "d": dd, "y": y, "u": kr * rr + ky * y, "y_m": z[n], "k_r": kr, "k_y": ky}
    return TimeResponse(t=tt, signals=signals, diverged=diverged)
