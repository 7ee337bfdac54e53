"""Robust tuning: the widest filter whose loop is certified stable over a whole box.

As :func:`aodi.tuning.tune` for a finite set of plants, with the constraint made a
certificate: the AOD-DI filter ``Q = 1/(eps s + 1)^N`` is feasible when the family of
the box, with that filter, is certified stable on the box scaled by ``required``
(:func:`~aodi.robust.margin.certify`, from a stable nominal loop) and, if asked, keeps a
certified worst-case delay margin of at least ``delay`` seconds. ``eps`` is scanned on a
logarithmic grid and the smallest feasible point is refined by bisection against its
infeasible neighbour; the answer is certified feasible (its margins are in the result),
and the widest of the scan's resolution, not a proof that no smaller isolated feasible
``eps`` exists.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ..controller import AODIDesign, minimum_filter_order
from ..errors import AssumptionError, ConfigError, ModelError
from ..tuning import filter_bandwidth
from .delay import RobustDelayMargin, with_extra_delay, worst_delay_margin
from .family import Family
from .margin import RobustMargin, certify, stability_margin, stable

__all__ = ["RobustTuneResult", "robust_tune"]


@dataclass(frozen=True, kw_only=True)
class RobustTuneResult:
    """The widest filter certified over the box.

    Attributes
    ----------
    eps : float
        The filter's time constant.
    N : int
        Its order.
    bandwidth : float
        Its -3 dB frequency (rad/s).
    required : float
        The scaling of the box every plant of which must be stable.
    required_delay : float or None
        The worst-case delay margin asked for (s).
    margin : RobustMargin
        The certified robust stability margin at ``eps``.
    delay_margin : RobustDelayMargin or None
        The certified worst-case delay margin at ``eps`` (with *required_delay*).
    scanned : tuple of (float, bool)
        Each ``eps`` tried and whether it was feasible.
    """

    eps: float
    N: int
    bandwidth: float
    required: float
    required_delay: float | None
    margin: RobustMargin
    delay_margin: RobustDelayMargin | None
    scanned: tuple[tuple[float, bool], ...]


def _with_design(family: Family, design: AODIDesign) -> Family:
    return family.derived(K=design)


def _feasible(family: Family, required: float, delay: float | None) -> bool:
    """Certified: stable on the box scaled by *required*, and under any extra input delay
    up to *delay* there (the extra delay one more parameter of the box)."""
    if not stable(family, family.box.nominal):
        return False
    # the extra delay's range is scaled with the box: (0, 0, delay / required) reaches delay
    target = family if delay is None else with_extra_delay(family, delay / required)
    return certify(target, required).certified


def _smallest_feasible(
    feasible: Callable[[float], bool], grid: np.ndarray, rtol: float, progress: bool
) -> float | None:
    """The first feasible point of *grid*, bisected (geometrically) against the infeasible
    one before it to relative width *rtol*; None if no point is feasible."""
    with tqdm(total=grid.size, desc="robust tune", unit="eps", disable=not progress,
              file=sys.stderr) as bar:  # fmt: skip
        first = None
        for k, eps in enumerate(grid):
            bar.update(1)
            if feasible(float(eps)):
                first = k
                break
    if first is None:
        return None
    good, bad = float(grid[first]), float(grid[first - 1]) if first > 0 else None
    while bad is not None and good - bad > rtol * good:
        mid = math.sqrt(good * bad)
        good, bad = (mid, bad) if feasible(mid) else (good, mid)
    return good


def robust_tune(
    family: Family,
    *,
    order: int | None = None,
    required: float = 1.0,
    delay: float | None = None,
    eps_range: tuple[float, float] = (1e-3, 10.0),
    points: int = 24,
    rtol: float = 1e-2,
    progress: bool = False,
) -> RobustTuneResult:
    """The smallest ``eps`` (widest bandwidth) certified over the box of *family*.

    Parameters
    ----------
    family : Family
        An AOD-DI family; its design's ``Gp`` is kept and its filter replaced.
    order : int, optional
        The filter order ``N`` (default: the smallest that makes ``Gp^-1 Q`` proper).
    required : float, optional
        The scaling of the box that must be certified stable (1: the box as given).
    delay : float, optional
        A worst-case delay margin (s) every plant of the box must also keep.
    eps_range : (float, float), optional
        The range of ``eps`` scanned (log-spaced) before bisection.
    points : int, optional
        Points of the scan.
    rtol : float, optional
        Relative width of the bisection on ``eps``.
    progress : bool, optional
        Show a progress bar on stderr.

    Returns
    -------
    RobustTuneResult
        The filter and its certified margins.

    Raises
    ------
    ConfigError
        If *family* is not an AOD-DI family, the options are out of range, or no ``eps``
        of the range is feasible.
    """
    if family.design is None:
        raise ConfigError("robust tuning takes an AOD-DI family (its Gp is kept, its filter "
                          "chosen)")  # fmt: skip
    lo, hi = eps_range
    if not (0 < lo < hi and math.isfinite(hi) and required > 0 and points >= 2):
        raise ConfigError(f"need 0 < eps_min < eps_max, required > 0 and points >= 2; got "
                          f"{eps_range}, {required}, {points}")  # fmt: skip
    gp = family.design.Gp
    n = minimum_filter_order(gp) if order is None else int(order)
    scanned: list[tuple[float, bool]] = []

    def feasible(eps: float) -> bool:
        try:
            ok = _feasible(_with_design(family, AODIDesign.from_eps(gp, eps, n)), required, delay)
        except (AssumptionError, ModelError):
            ok = False
        scanned.append((eps, ok))
        return ok

    good = _smallest_feasible(feasible, np.geomspace(lo, hi, points), rtol, progress)
    if good is None:
        raise ConfigError(f"no eps in [{lo:g}, {hi:g}] keeps the box certified stable at "
                          f"scaling {required:g}" + (f" with a {delay:g} s delay margin"
                                                     if delay is not None else ""))  # fmt: skip
    best = _with_design(family, AODIDesign.from_eps(gp, good, n))
    return RobustTuneResult(
        eps=good, N=n, bandwidth=filter_bandwidth(good, n), required=required,
        required_delay=delay, margin=stability_margin(best, rtol=1e-3),
        delay_margin=None if delay is None else worst_delay_margin(best, rtol=1e-3),
        scanned=tuple(scanned),
    )  # fmt: skip
