"""The two-cart mass-spring-damper benchmark (paper Sec. IV.B; ``NOTES.md``, Example B).

Carts of masses ``m1``, ``m2``; spring ``k1`` and damper ``b1`` couple them,
spring ``k2`` and damper ``b2`` tie cart 2 to the wall. States
``x = [x1, x2, x1', x2']``, output ``y = x2``, control force ``v`` on cart 1,
disturbance force ``xi`` on cart 2. Newton's law gives::

    m1 x1'' = -k1 (x1 - x2) - b1 (x1' - x2') + v
    m2 x2'' =  k1 (x1 - x2) + b1 (x1' - x2') - k2 x2 - b2 x2' + xi

The paper stabilises the carts with ``v = K x + u``,
``K = [-0.6784, 5.761, -1.75, 7.733]``, and the actuator delays the force by
``tau = 0.05`` s. A physical actuator delays everything it applies, so the
state feedback acts through the delay too::

    x' = A x + b v(t - tau) + b_xi xi,    v = K x + u

which makes the plant ``u -> y`` a :class:`~aodi.delay.DelayedSystem`
(not ``G0 exp(-s tau)``).

**Parameters.** The paper prints ``m1 = m2 = 1, k1 = 0.15, k2 = 0.15,
b1 = b2 = 0.1``, but with ``k2 = 0.15`` neither its open-loop margin
(largest real part of eig(A) = -0.0369) nor its closed-loop ``G(s)`` can be
reproduced. With ``k2 = 1.0`` both are, to the printed digits, so
:data:`NOMINAL` uses ``k2 = 1.0`` (:data:`PRINTED` keeps the printed list for
the record).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...delay import DelayedSystem
from ...errors import ModelError
from ...loop import Plant
from ...models import TransferFunction
from ...plants import (
    rational_state_feedback_plant,
    state_feedback_plant,
    with_state_feedback_form,
)
from ...statespace import StateSpace

__all__ = [
    "APPROX_BAND",
    "CASES",
    "EPS",
    "GAIN",
    "NOISE_SEED",
    "NOISE_SKIP",
    "NOISE_T",
    "NOMINAL",
    "PADE_CHECK_ORDER",
    "PAPER_G",
    "PERTURBED",
    "PRINTED",
    "REFERENCE_START",
    "TAU",
    "TUNE_EPS_RANGE",
    "TUNE_MARGIN",
    "TUNE_ORDERS",
    "TUNE_POINTS",
    "T_FINAL",
    "XI_GAIN",
    "XI_POLE",
    "CartParameters",
    "N",
    "cart_plant",
    "disturbance_path",
    "matrices",
    "open_loop_tf",
    "plant",
    "primary_model",
    "rational_plant",
]

#: The paper's stabilising state feedback v = K x + u.
GAIN = (-0.6784, 5.761, -1.75, 7.733)
#: Actuator delay (s).
TAU = 0.05


@dataclass(frozen=True, kw_only=True)
class CartParameters:
    """Masses (kg), springs (N/m) and dampers (N s/m); validated at construction.

    Attributes
    ----------
    m1, m2 : float
        Masses (kg), > 0.
    k1, k2 : float
        Springs (N/m), >= 0.
    b1, b2 : float
        Dampers (N s/m), >= 0.

    Raises
    ------
    ModelError
        For a non-finite, non-positive mass or negative spring or damper.
    """

    m1: float
    m2: float
    k1: float
    k2: float
    b1: float
    b2: float

    def __post_init__(self) -> None:
        for name in ("m1", "m2", "k1", "k2", "b1", "b2"):
            v = getattr(self, name)
            if not isinstance(v, int | float) or not math.isfinite(v):
                raise ModelError(f"{name} must be a finite number, got {v!r}")
        for name in ("m1", "m2"):
            if getattr(self, name) <= 0:
                raise ModelError(f"mass {name} must be > 0, got {getattr(self, name)}")
        for name in ("k1", "k2", "b1", "b2"):
            if getattr(self, name) < 0:
                raise ModelError(
                    f"{name} must be >= 0 (a negative spring or damper is not physical), "
                    f"got {getattr(self, name)}"
                )


#: The nominal carts: the paper's list with k2 = 1.0 (see the module docstring).
NOMINAL = CartParameters(m1=1.0, m2=1.0, k1=0.15, k2=1.0, b1=0.1, b2=0.1)
#: The list as printed in the paper (k2 = 0.15); inconsistent with its own figures.
PRINTED = CartParameters(m1=1.0, m2=1.0, k1=0.15, k2=0.15, b1=0.1, b2=0.1)
#: The paper's perturbed carts.
PERTURBED = CartParameters(m1=1.0, m2=1.0, k1=0.1, k2=0.5, b1=0.2, b2=0.15)


def matrices(
    p: CartParameters,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(A, b, b_xi, c)`` from Newton's law (see the module docstring).

    Parameters
    ----------
    p : CartParameters
        The masses, springs and dampers.

    Returns
    -------
    A, b, b_xi, c : ndarray
        State, input, disturbance-input and output matrices.
    """
    m1, m2, k1, k2, b1, b2 = p.m1, p.m2, p.k1, p.k2, p.b1, p.b2
    A = np.array(
        [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k1 / m1, k1 / m1, -b1 / m1, b1 / m1],
            [k1 / m2, -(k1 + k2) / m2, b1 / m2, -(b1 + b2) / m2],
        ]
    )
    b = np.array([[0.0], [0.0], [1.0 / m1], [0.0]])
    b_xi = np.array([[0.0], [0.0], [0.0], [1.0 / m2]])
    c = np.array([[0.0, 1.0, 0.0, 0.0]])
    return A, b, b_xi, c


def open_loop_tf(p: CartParameters) -> TransferFunction:
    """``F(s)``: force ``v`` to position ``x2`` without state feedback (Fig. 5).

    Parameters
    ----------
    p : CartParameters
        The carts.

    Returns
    -------
    TransferFunction
        F(s).
    """
    A, b, _, c = matrices(p)
    return TransferFunction.from_ss(StateSpace(A, b, c, [[0.0]]))


def rational_plant(
    p: CartParameters = NOMINAL, *, gain: tuple[float, ...] = GAIN
) -> TransferFunction:
    """``G(s) = c (sI - A - b K)^-1 b`` without the actuator delay, as a transfer function.

    Parameters
    ----------
    p : CartParameters, optional
        The carts (default the nominal ones).
    gain : tuple of float, optional
        ``K`` of ``u_applied = u + K x`` (default the paper's).

    Returns
    -------
    TransferFunction
        G(s) without the delay.
    """
    A, b, _, c = matrices(p)
    return rational_state_feedback_plant(A, b, c, gain)


def plant(
    p: CartParameters = NOMINAL,
    *,
    gain: tuple[float, ...] = GAIN,
    tau: float = TAU,
    with_load: bool = False,
) -> Plant:
    """``G``: from ``u`` to ``y`` with the state feedback acting through the delayed actuator.

    ``tau = 0`` gives the rational ``G(s) = c (sI - A - b K)^-1 b``. With
    *with_load* the plant has a second input, the disturbance force ``xi`` on
    cart 2 (a :class:`StateSpace` when ``tau = 0``), for simulations that
    inject it where it acts.

    Parameters
    ----------
    p : CartParameters, optional
        Masses, springs and dampers (default :data:`NOMINAL`).
    gain : tuple of float, optional
        The state feedback K, acting through the delayed actuator.
    tau : float, optional
        The actuator delay (s), exact.
    with_load : bool, optional
        Add ``xi`` as a second input.

    Returns
    -------
    TransferFunction, StateSpace or DelayedSystem
        The plant.
    """
    A, b, b_xi, c = matrices(p)
    return state_feedback_plant(
        A, b, c, gain, delay=float(tau), disturbance=b_xi if with_load else None
    )


def disturbance_path(
    p: CartParameters = NOMINAL, *, gain: tuple[float, ...] = GAIN, tau: float = TAU
) -> DelayedSystem:
    """From the disturbance force ``xi`` on cart 2 to ``y`` with ``u = 0``.

    The output disturbance ``d`` of ``y = G u + d`` is this system driven by
    ``xi``. (Simulate a loop by injecting ``xi`` as a load, ``plant(...,
    with_load=True)``: for an unstable ``G`` this ``d`` grows without bound.)

    Parameters
    ----------
    p : CartParameters, optional
        The carts.
    gain : tuple of float, optional
        The state feedback K.
    tau : float, optional
        The actuator delay (s).

    Returns
    -------
    DelayedSystem
        From ``xi`` to ``y`` (no delay channel when ``tau = 0``).
    """
    return DelayedSystem.of(plant(p, gain=gain, tau=tau, with_load=True)).select([0], [1])


# -- the example's controller, signals and experiments -----------------------------------

#: The paper's filter Q = 1/(EPS s + 1)^N.
EPS = 0.02
N = 4
#: Simulation horizon (s) of Fig. 6; the references start at REFERENCE_START s.
T_FINAL = 60.0
REFERENCE_START = 1.0
#: Disturbance xi = XI_GAIN/(s + XI_POLE) eps, eps unit-intensity white noise.
XI_GAIN = 0.1
XI_POLE = 0.1
#: Noise runs: length (s), discarded start (s), seed.
NOISE_T = 600.0
NOISE_SKIP = 50.0
NOISE_SEED = 20121210
#: Tuning (Remark 5): a delay margin of at least TUNE_MARGIN s on every plant of the set,
#: eps scanned over TUNE_EPS_RANGE (TUNE_POINTS log-spaced points before bisection).
TUNE_MARGIN = 0.02
TUNE_EPS_RANGE = (0.005, 2.0)
TUNE_POINTS = 25
TUNE_ORDERS = (3, 4)
#: Band (rad/s) of the third-order approximation of G: where (1 - G/Gp) Q peaks (Fig. 5).
APPROX_BAND = 2.0
#: Order of the Pade approximation used to cross-check the delayed verdicts.
PADE_CHECK_ORDER = 10
#: G(s) as printed in the paper: (num, den), descending powers of s.
PAPER_G = ((0.1, 0.15), (1.0, 2.05, 1.565, 0.527, 0.066))

#: The four cases of the paper: parameters and actuator delay.
CASES: dict[str, tuple[CartParameters, float]] = {
    "nominal_no_delay": (NOMINAL, 0.0),
    "nominal_delay": (NOMINAL, TAU),
    "perturbed_no_delay": (PERTURBED, 0.0),
    "perturbed_delay": (PERTURBED, TAU),
}


def primary_model() -> TransferFunction:
    """The paper's ``Gp(s) = 0.1089/(s^3 + 0.869 s^2 + 0.3558 s + 0.04784)``.

    Returns
    -------
    TransferFunction
        The paper's Gp.
    """
    return TransferFunction([0.1089], [1.0, 0.869, 0.3558, 0.04784])


def cart_state_feedback(
    m1: Any = 1.0,
    m2: Any = 1.0,
    k1: Any = NOMINAL.k1,
    k2: Any = NOMINAL.k2,
    b1: Any = NOMINAL.b1,
    b2: Any = NOMINAL.b2,
) -> tuple[list[list[Any]], list[Any], list[Any], list[Any]]:
    """:func:`cart_plant`'s ``(A, b, c, K)`` in plain arithmetic of the parameters.

    The same matrices as :func:`matrices`, as lists, so that they evaluate on intervals:
    :mod:`aodi.robust` bounds a campaign over the carts' springs and dampers with them
    (declared on :func:`cart_plant` by :func:`aodi.plants.with_state_feedback_form`; the
    actuator delay is the factory's ``delay``).

    Parameters
    ----------
    m1, m2, k1, k2, b1, b2 : float or ball
        Masses (kg), springs (N/m), dampers (N s/m).

    Returns
    -------
    A, b, c, K : list
        The state matrix (rows), the actuator, output and feedback vectors.

    Examples
    --------
    >>> A, b, c, K = cart_state_feedback()
    >>> bool(np.allclose(A, matrices(NOMINAL)[0])), b, c
    (True, [0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0])
    """
    A = [
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-k1 / m1, k1 / m1, -b1 / m1, b1 / m1],
        [k1 / m2, -(k1 + k2) / m2, b1 / m2, -(b1 + b2) / m2],
    ]
    return A, [0.0, 0.0, 1.0 / m1, 0.0], [0.0, 1.0, 0.0, 0.0], list(GAIN)


@with_state_feedback_form(cart_state_feedback)
def cart_plant(
    m1: float = 1.0,
    m2: float = 1.0,
    k1: float = NOMINAL.k1,
    k2: float = NOMINAL.k2,
    b1: float = NOMINAL.b1,
    b2: float = NOMINAL.b2,
    delay: float = TAU,
) -> Plant:
    """:func:`plant` by named physical parameters: a plant factory for analysis files.

    ``factory = "aodi.examples.two_cart.model:cart_plant"`` in ``[plant]``, the
    parameters under ``[plant.parameters]`` or ``[uncertain]``.

    Parameters
    ----------
    m1, m2 : float, optional
        Masses (kg).
    k1, k2 : float, optional
        Springs (N/m).
    b1, b2 : float, optional
        Dampers (N s/m).
    delay : float, optional
        The actuator delay (s), inside the state feedback.

    Returns
    -------
    TransferFunction or DelayedSystem
        The plant from ``u`` to ``y`` with the paper's state feedback.
    """
    return plant(CartParameters(m1=m1, m2=m2, k1=k1, k2=k2, b1=b1, b2=b2), tau=delay)
