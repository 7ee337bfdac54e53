"""L1 adaptive output-feedback control (Cao and Hovakimyan; *L1 Adaptive Control Theory*,
SIAM 2010, Sec. 4.1), for a first-order reference system.

The plant ``y = A(s)(u + d)`` is written ``y = M(s)(u + sigma)`` with the desired
``M(s) = m/(s + m)`` and ``sigma`` lumping every mismatch; then::

    output predictor   yh' = -m yh + m (u + sigma_h),        yh(0) = 0
    adaptive law       sigma_h' = Gamma Proj(sigma_h, -(yh - y)),  |sigma_h| <= bound
    control law        u = C(s) (r - sigma_h),  C(s) = omega/(s + omega)

``Proj`` stops ``sigma_h`` at ``+-bound`` (it passes a change that points inwards). Here
``m = 3`` (Rohrs' reference model, as for MRAC), ``omega`` AOD-DI's bandwidth, ``Gamma =
1e4`` and ``bound = 100``. With fast adaptation the loop approaches the reference system
``y = M C r`` where the L1 condition holds; the loop is nonlinear (the projection) and is
integrated as such (:func:`scipy.integrate.solve_ivp`, DOP853, rtol 1e-8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..delay import DelayedSystem
from ..errors import ModelError
from ..models import TransferFunction
from ..response import TimeResponse
from ..signals import Signal
from ..system import System
from ._delay import ExceedsLimit, integrate_delayed, scalar

__all__ = ["L1Adaptive", "simulate_l1"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, kw_only=True)
class L1Adaptive:
    """The L1 output-feedback law's parameters (module docstring).

    Attributes
    ----------
    m : float
        The reference system ``m/(s + m)``.
    omega : float
        The low-pass filter ``omega/(s + omega)``.
    gamma : float
        Adaptation gain.
    bound : float
        Projection bound on ``sigma_h``.
    """

    m: float = 3.0
    omega: float = 10.0
    gamma: float = 1e4
    bound: float = 100.0

    def parameters(self) -> dict[str, float | str]:
        """The reference system, the filter, the adaptation gain and the bound, for reports.

        Returns
        -------
        dict of str to float or str
            Name and value, as the comparison's tables print them.
        """
        return {"reference_system": f"{self.m:g}/(s + {self.m:g})",
                "filter": f"{self.omega:g}/(s + {self.omega:g})", "gamma": self.gamma,
                "projection_bound": self.bound}  # fmt: skip


def _plant_parts(plant: System) -> tuple[Any, ...]:
    """``A, B_u, B_w, C_y, D_yu, C_z, D_zu, tau`` of ``x' = A x + B_u u + B_w w``,
    ``y = C_y x + D_yu u``, ``z = C_z x + D_zu u``, ``w = z(t - tau)``: an input delay
    (``z = u``) for a transfer function, the one delay channel of a delayed system (a
    delay inside a state feedback, ``z = K x + u``)."""
    if isinstance(plant, TransferFunction):
        ss = plant.rational().to_ss()
        if ss.D[0, 0] != 0.0:
            raise ModelError("L1 here takes a strictly proper plant")
        n = ss.n_states
        if plant.delay == 0.0:  # no channel: u acts directly
            return (ss.A, ss.B[:, 0], np.zeros(n), ss.C[0], 0.0, np.zeros(n), 0.0, 0.0)
        return (ss.A, np.zeros(n), ss.B[:, 0], ss.C[0], 0.0, np.zeros(n), 1.0, plant.delay)
    G = DelayedSystem.of(plant)
    if G.n_inputs != 1 or G.n_outputs != 1 or G.n_delay > 1 or G.is_neutral:
        raise ModelError("L1 here takes a SISO plant with at most one delay channel")
    H = G.H
    if G.n_delay == 0:
        return (H.A, H.B[:, 0], np.zeros(H.n_states), H.C[0], float(H.D[0, 0]),
                np.zeros(H.n_states), 0.0, 0.0)  # fmt: skip
    if H.D[0, 1] != 0.0 or H.D[1, 1] != 0.0:
        raise ModelError("L1 here needs a plant whose output does not see its delayed signal "
                         "directly (write a transfer function's delay at its input)")  # fmt: skip
    return (H.A, H.B[:, 0], H.B[:, 1], H.C[0], float(H.D[0, 0]), H.C[1], float(H.D[1, 0]),
            G.delays[0])  # fmt: skip


def simulate_l1(
    law: L1Adaptive,
    G: System,
    t: FloatArray,
    r: Signal,
    d: Signal | None = None,
    *,
    limit: float = 1e3,
) -> TimeResponse:
    """Integrate the L1 loop around the plant *G* (an input delay by the method of steps).

    Parameters
    ----------
    law : L1Adaptive
        The parameters.
    G : System
        The true plant: a transfer function (its delay at the input), or a delayed
        system with one delay channel (a delay inside a state feedback, as the two
        carts have); the delay is integrated by the method of steps.
    t : ndarray
        Output times (s), increasing from 0.
    r : Signal
        The reference ``r(t)`` (vectorised).
    d : Signal, optional
        An output disturbance added to the measured ``y``.
    limit : float, optional
        The run stops when ``|y|`` passes this.

    Returns
    -------
    TimeResponse
        ``r``, ``d``, ``y``, ``u`` and the estimate ``sigma_h``, up to the end or to
        the divergence.

    """
    A, B_u, B_w, C, D_yu, C_z, D_zu, tau = _plant_parts(G)
    n = A.shape[0]
    rs, ds = scalar(r), scalar(d)

    def u_of(_t: float, z: FloatArray) -> float:  # the delayed signal (u, or K x + u)
        return float(C_z @ z[:n] + D_zu * z[n + 2])

    def rhs(tt: float, z: FloatArray, w: float) -> FloatArray:
        x, yh, sh, u = z[:n], z[n], z[n + 1], z[n + 2]
        y = float(C @ x + D_yu * u) + ds(tt)
        grad = -(yh - y)
        if abs(sh) >= law.bound and sh * grad > 0:
            grad = 0.0  # projection: no step outwards at the bound
        return np.concatenate([A @ x + B_u * u + B_w * w,
                               [-law.m * yh + law.m * (u + sh), law.gamma * grad,
                                law.omega * (rs(tt) - sh - u)]])  # fmt: skip

    z0 = np.zeros(n + 3)
    tt, z, stopped = integrate_delayed(rhs, u_of, z0, t, tau, ExceedsLimit(C, limit),
                                       method="DOP853", rtol=1e-8, atol=1e-10)  # fmt: skip
    dd = np.zeros_like(tt) if d is None else np.asarray(d(tt), dtype=np.float64)
    y = C @ z[:n] + D_yu * z[n + 2] + dd
    diverged = stopped or not math.isclose(float(tt[-1]), float(t[-1]))
    signals = {"r": np.asarray(r(tt), dtype=np.float64), "d": dd, "y": y, "u": z[n + 2],
               "sigma_h": z[n + 1]}  # fmt: skip
    return TimeResponse(t=tt, signals=signals, diverged=diverged)
