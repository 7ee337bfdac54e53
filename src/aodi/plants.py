"""Plant builders shared by the configuration files and the examples.

:func:`state_feedback_plant` builds a plant whose actuator force ``v = K x + u``
acts through an (optionally delayed) actuator: ``x' = A x + b v(t - tau)
[+ b_d w]``, ``y = c x``. With ``tau = 0`` it is the rational
``G(s) = c (sI - A - b K)^-1 b`` (a transfer function, or a state-space model
when a load input ``w`` is wanted); with ``tau > 0`` the delay acts inside
the state feedback, as a physical actuator's does
(:meth:`aodi.delay.DelayedSystem.delayed_state_feedback`).

>>> G = state_feedback_plant([[0.0]], [1.0], [1.0], [-2.0])   # x' = -2 x + u
>>> G.den.tolist(), G.num.tolist()
([1.0, 2.0], [1.0])
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .delay import DelayedSystem
from .errors import ModelError
from .models import TransferFunction
from .statespace import StateSpace
from .system import System

__all__ = [
    "STATE_FEEDBACK_FORM",
    "call_factory",
    "factory_parameters",
    "load_factory",
    "rational_state_feedback_plant",
    "state_feedback_form",
    "state_feedback_plant",
    "with_state_feedback_form",
]

#: The attribute by which a plant factory declares its plain-arithmetic state feedback.
STATE_FEEDBACK_FORM = "state_feedback_form"

StateFeedbackForm = Callable[..., tuple[Any, Any, Any, Any]]


def state_feedback_plant(
    A: ArrayLike,
    b: ArrayLike,
    c: ArrayLike,
    K: ArrayLike,
    *,
    delay: float = 0.0,
    disturbance: ArrayLike | None = None,
) -> TransferFunction | StateSpace | DelayedSystem:
    """The plant from ``u`` to ``y`` with the state feedback acting through the actuator.

    Parameters
    ----------
    A : array_like
        ``n x n`` state matrix.
    b, c, K : array_like
        Input, output and feedback vectors of length ``n``.
    delay : float, optional
        Actuator delay (s), finite and ``>= 0``.
    disturbance : array_like, optional
        Input vector of a load disturbance ``w`` (a second plant input).

    Returns
    -------
    TransferFunction, StateSpace or DelayedSystem
        A transfer function (no delay, no load), a state-space model (no delay,
        with a load) or a delayed system.

    Raises
    ------
    ModelError
        For a delay that is not finite and non-negative, or shapes that do not fit.
    """
    if not (isinstance(delay, int | float) and math.isfinite(delay) and delay >= 0):
        raise ModelError(f"the actuator delay must be finite and >= 0, got {delay!r}")
    a, bb, cc, kk = _shaped(A, b, c, K)
    if delay > 0:
        return DelayedSystem.delayed_state_feedback(a, bb, cc, kk, float(delay),
                                                    disturbance=disturbance)  # fmt: skip
    if disturbance is not None:
        bd = np.asarray(disturbance, dtype=np.float64).reshape(a.shape[0], 1)
        return StateSpace(a + bb @ kk, np.hstack([bb, bd]), cc, [[0.0, 0.0]])
    return rational_state_feedback_plant(a, bb, cc, kk)


def rational_state_feedback_plant(
    A: ArrayLike, b: ArrayLike, c: ArrayLike, K: ArrayLike
) -> TransferFunction:
    """``G(s) = c (sI - A - b K)^-1 b``: :func:`state_feedback_plant` without delay or load.

    Parameters
    ----------
    A, b, c, K : array_like
        As for :func:`state_feedback_plant`.

    Returns
    -------
    TransferFunction
        The delay-free plant from ``u`` to ``y``.

    Raises
    ------
    ModelError
        For shapes that do not fit.
    """
    a, bb, cc, kk = _shaped(A, b, c, K)
    return TransferFunction.from_ss(StateSpace(a + bb @ kk, bb, cc, [[0.0]]))


def _shaped(
    A: ArrayLike, b: ArrayLike, c: ArrayLike, K: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``A`` as ``n x n``, ``b`` a column, ``c`` and ``K`` rows; ModelError if they do not fit."""
    a = np.atleast_2d(np.asarray(A, dtype=np.float64))
    n = a.shape[0]
    if a.shape != (n, n):
        raise ModelError(f"A must be square, got shape {a.shape}")
    try:
        bb = np.asarray(b, dtype=np.float64).reshape(n, 1)
        cc = np.asarray(c, dtype=np.float64).reshape(1, n)
        kk = np.asarray(K, dtype=np.float64).reshape(1, n)
    except ValueError as exc:
        raise ModelError(f"b, c and K must each have {n} entries, like A's size") from exc
    return a, bb, cc, kk


def load_factory(path: str) -> Callable[..., Any]:
    """The plant factory ``"module:function"``: a function of named parameters and ``delay``.

    Parameters
    ----------
    path : str
        ``"package.module:function"``.

    Returns
    -------
    callable
        The function.

    Raises
    ------
    ModelError
        If the text is not ``module:function``, the module cannot be imported, the
        function does not exist or has no ``delay`` parameter.
    """
    mod_name, sep, func_name = str(path).partition(":")
    if not sep or not mod_name or not func_name.isidentifier():
        raise ModelError(f"a plant factory is written 'module:function', got {path!r}")
    try:
        module = importlib.import_module(mod_name)
    except ImportError as exc:
        raise ModelError(
            f"the plant factory's module {mod_name!r} cannot be imported: {exc}"
        ) from None
    func = getattr(module, func_name, None)
    if not callable(func):
        raise ModelError(f"{mod_name} has no function {func_name!r}")
    if "delay" not in inspect.signature(func).parameters:
        raise ModelError(f"the plant factory {path} must take a 'delay' parameter")
    return func


def with_state_feedback_form(
    form: StateFeedbackForm,
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare that a plant factory is a state feedback through its delayed actuator.

    *form* takes the factory's named parameters (``delay`` apart) and returns
    ``(A, b, c, K)`` of :func:`state_feedback_plant` in plain arithmetic (``+ - * /``, no
    numpy or math calls), so that it evaluates on intervals: :mod:`aodi.robust` then
    certifies a campaign over the factory's parameters.

    Parameters
    ----------
    form : callable
        ``(**parameters) -> (A, b, c, K)``, the factory's own parameters and defaults.

    Returns
    -------
    callable
        A decorator that marks the factory and returns it unchanged.
    """

    def mark(factory: Callable[..., Any]) -> Callable[..., Any]:
        setattr(factory, STATE_FEEDBACK_FORM, form)
        return factory

    return mark


def state_feedback_form(path: str) -> StateFeedbackForm | None:
    """The plain-arithmetic ``(A, b, c, K)`` a factory declared, or None.

    Parameters
    ----------
    path : str
        The factory, ``"module:function"`` (imported by :func:`load_factory`).

    Returns
    -------
    callable or None
        What :func:`with_state_feedback_form` attached to the factory.
    """
    form: StateFeedbackForm | None = getattr(load_factory(path), STATE_FEEDBACK_FORM, None)
    return form


def factory_parameters(path: str) -> tuple[str, ...]:
    """The named parameters of a plant factory (``delay`` included).

    Parameters
    ----------
    path : str
        ``"module:function"``.

    Returns
    -------
    tuple of str
        The parameter names.
    """
    return tuple(inspect.signature(load_factory(path)).parameters)


def call_factory(path: str, parameters: Mapping[str, float], delay: float) -> Any:
    """Build a plant with the factory *path*.

    Parameters
    ----------
    path : str
        ``"module:function"``.
    parameters : mapping of str to float
        Its named parameters (``delay`` apart).
    delay : float
        The delay (s).

    Returns
    -------
    TransferFunction, StateSpace or DelayedSystem
        The plant.

    Raises
    ------
    ModelError
        For an unknown parameter name or a factory that does not return a plant.
    """
    func = load_factory(path)
    names = inspect.signature(func).parameters
    unknown = sorted(set(parameters) - set(names))
    if unknown:
        raise ModelError(
            f"the plant factory {path} has no parameter {unknown[0]!r}; it takes "
            f"{', '.join(n for n in names)}"
        )
    plant = func(**dict(parameters), delay=float(delay))
    if not isinstance(plant, System):
        raise ModelError(f"the plant factory {path} returned {type(plant).__name__}, not a plant")
    return plant
