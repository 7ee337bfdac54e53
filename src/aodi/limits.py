"""Limits on the work one call may attempt, checked before anything is allocated.

A simulation of ``1e9`` s at ``1e-12`` s steps, a filter of order ``1e18`` or
a 700 000-coefficient polynomial cannot finish on any machine; without a
check they end in a memory error after seconds, or in a hang. Every such
request is refused up front with a :class:`~aodi.errors.ResourceLimitError`
that names the limit, the estimate and the knob.

The limits are a frozen :class:`Limits`; the ones in force come from
:func:`current_limits` and can be changed for a block of code (and only
there; the change is local to the thread or task) with :func:`override`:

>>> from aodi.limits import current_limits, override
>>> current_limits().max_samples
20000000
>>> with override(max_samples=10**8):
...     current_limits().max_samples
100000000
>>> current_limits().max_samples
20000000

The defaults suit a machine with a few GB of memory: a simulation keeps
about ``8 (n_states + 8)`` bytes per time point, so the default
``max_samples`` (2e7: 20 000 s at the default 1 ms step) needs at most a few
GB for the loops aodi builds.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator
from dataclasses import dataclass, fields, replace

from ._validate import as_int
from .errors import ModelError, ResourceLimitError

__all__ = ["Limits", "check_limit", "current_limits", "override"]


@dataclass(frozen=True)
class Limits:
    """Upper bounds on the size of one computation.

    Parameters
    ----------
    max_samples
        Time points of one simulation (``t_final / dt + 1``), and of one time grid.
    max_memory_bytes
        Estimated memory of one simulation's arrays.
    max_model_order
        Degree of a transfer function's denominator (and states of a model).
        Polynomials beyond a few dozen are numerically meaningless anyway;
        interconnect in state space instead.
    max_filter_order
        ``N`` of the filter ``Q = 1 / (eps s + 1)^N``.
    max_frequency_points
        Points of one frequency grid (a long delay needs a fine linear grid).
    max_l1_steps
        Time steps of one L1-norm integration (Theorem 3).
    """

    max_samples: int = 20_000_000
    max_memory_bytes: int = 4 * 1024**3
    max_model_order: int = 300
    max_filter_order: int = 40
    max_frequency_points: int = 2_000_000
    max_l1_steps: int = 20_000_000

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, as_int(getattr(self, f.name), f"limit {f.name}",
                                                    minimum=1))  # fmt: skip


_DEFAULT = Limits()
_CURRENT: contextvars.ContextVar[Limits] = contextvars.ContextVar("aodi_limits")


def current_limits() -> Limits:
    """The limits in force here (the defaults unless inside :func:`override`).

    Returns
    -------
    Limits
        The limits of the current context (thread or task).
    """
    return _CURRENT.get(_DEFAULT)


@contextlib.contextmanager
def override(**changes: int) -> Iterator[Limits]:
    """Raise (or lower) limits inside a ``with`` block: ``with override(max_samples=10**8):``.

    Parameters
    ----------
    **changes : int
        New values of :class:`Limits` fields; the others keep their values.

    Returns
    -------
    contextmanager
        Yields the limits in force inside the block; they are restored after it.

    Raises
    ------
    ModelError
        For an unknown limit name or a value that is not a positive integer.
    """
    known = {f.name for f in fields(Limits)}
    unknown = sorted(set(changes) - known)
    if unknown:
        raise ModelError(f"unknown limit(s) {unknown}; the limits are {sorted(known)}")
    token = _CURRENT.set(replace(current_limits(), **changes))
    try:
        yield current_limits()
    finally:
        _CURRENT.reset(token)


def _above(needed: float, limit: float) -> str:
    """*needed* in the fewest significant digits (4 at least) that still read above *limit*
    (20 000 512 against a limit of 2e7 is ``2.0001e+07``, not ``2e+07``)."""
    for digits in range(4, 18):
        text = f"{needed:.{digits}g}"
        if not float(text) <= limit:
            return text
    return repr(needed)


def check_limit(name: str, needed: float, what: str) -> None:
    """Raise ResourceLimitError if *needed* exceeds the limit *name*, naming the knob.

    Parameters
    ----------
    name : str
        A field of :class:`Limits`.
    needed : float
        What the computation needs.
    what : str
        What it is, for the message.

    Returns
    -------
    None
        Returns only when *needed* is within the limit.

    Raises
    ------
    ResourceLimitError
        If *needed* exceeds the limit.

    Examples
    --------
    >>> check_limit("max_filter_order", 4, "the filter order N")   # within the limit: silent
    >>> try:
    ...     check_limit("max_filter_order", 1e18, "the filter order N")
    ... except ResourceLimitError as exc:
    ...     print(str(exc)[:61])
    the filter order N needs 1e+18 but the limit max_filter_order
    """
    limit = getattr(current_limits(), name)
    if not needed <= limit:  # also refuses NaN
        raise ResourceLimitError(
            f"{what} needs {_above(needed, limit)} but the limit {name} is {limit}; reduce the "
            "request, "
            f"or raise the limit: aodi.limits.override({name}=...) in Python, "
            f"'{name} = ...' under [limits] in an analysis file"
        )
