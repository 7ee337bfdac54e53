"""The worst-case delay margin of a family: the least extra input delay that destabilises
some plant of the box, certified.

Every plant of the box keeps a stable loop under every extra input delay up to ``d``
exactly when the family with one more parameter, the extra delay in ``[0, d]``, is
stable on its box (:func:`aodi.robust.margin.certify`, the same zero exclusion as the
stability margin). So the worst-case delay margin is bracketed by bisection on ``d``:
below, the largest ``d`` so certified; above, the exact delay margin
(:func:`aodi.analysis.delay_margin`) of a plant of the box, the smallest found at the
box's vertices, its centre and where the exclusion stops.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..analysis import delay_margin
from ..errors import ConfigError
from .box import Box
from .family import Family
from .margin import certify, stable

__all__ = ["RobustDelayMargin", "with_extra_delay", "worst_delay_margin"]

#: The extra delay's name in the augmented family's box.
EXTRA = "_extra_delay"


@dataclass(frozen=True, kw_only=True)
class RobustDelayMargin:
    """A certified bracket on the smallest delay margin over a box.

    Attributes
    ----------
    lower : float
        Every plant of the box stays stable under every extra input delay up to
        ``lower`` (s), certified.
    upper : float
        The exact delay margin of the plant :attr:`worst` (s); ``inf`` where no plant
        found has a finite one.
    worst : dict of str to float or None
        That plant's parameters.
    certified : bool
        ``upper - lower <= rtol * upper``.
    reason : str
        How the bracket was found, or which limit left it wider than asked.
    rtol : float
        The relative width of the bracket asked for.
    boxes : int
        Sub-boxes of parameters and delay evaluated in all.
    """

    lower: float
    upper: float
    worst: dict[str, float] | None
    certified: bool
    reason: str
    rtol: float
    boxes: int


def with_extra_delay(family: Family, d: float) -> Family:
    """*family* with one more parameter: an extra input delay in ``[0, d]``.

    Parameters
    ----------
    family : Family
        The family.
    d : float
        The largest extra delay (s).

    Returns
    -------
    Family
        The family whose box has the parameter ``_extra_delay``, ``(0, 0, d)``.
    """
    base = family.delay
    ranges = {**family.box.ranges, EXTRA: (0.0, 0.0, d)}

    def delay(p: Mapping[str, Any]) -> Any:
        return p[EXTRA] if base is None else base(p) + p[EXTRA]

    return family.derived(delay=delay, box=Box(ranges))


def _smallest_margin(
    family: Family, points: list[dict[str, float]]
) -> tuple[float, dict[str, float] | None]:
    """The smallest exact delay margin of the loops at *points*, and where."""
    best, where = math.inf, None
    for p in points:
        dm = delay_margin(family.loop(p))
        if dm < best:
            best, where = dm, dict(p)
    return best, where


def worst_delay_margin(family: Family, *, rtol: float = 1e-3) -> RobustDelayMargin:
    """The smallest exact delay margin over the box of *family*, as a certified bracket.

    See the module docstring for the method.

    Parameters
    ----------
    family : Family
        The controller and the plants of the box (each of them a stable loop).
    rtol : float, optional
        The relative width of the bracket asked for.

    Returns
    -------
    RobustDelayMargin
        ``lower <= min over the box of the delay margin <= upper``.

    Raises
    ------
    ConfigError
        If *rtol* is not in (0, 1), or the box holds an unstable plant (its delay margin is 0:
        see :func:`~aodi.robust.margin.stability_margin`).
    """
    if not 0 < rtol < 1:
        raise ConfigError(f"rtol must be in (0, 1), got {rtol!r}")
    first = certify(family, 1.0)
    if not (first.certified and stable(family, family.box.nominal)):
        raise ConfigError("the box is not certified stable (its worst delay margin is 0 or "
                          f"unknown: {first.why}); see aodi.robust.stability_margin")  # fmt: skip
    ranges = family.box.scaled(1.0)
    points = [family.box.nominal, *(dict(zip(ranges, v, strict=True))
                                    for v in itertools.islice(itertools.product(*ranges.values()),
                                                              256))]  # fmt: skip
    upper, worst = _smallest_margin(family, points)
    boxes, lower, why = first.boxes, 0.0, ""
    while math.isfinite(upper) and upper - lower > rtol * upper:
        mid = 0.5 * (lower + upper)
        out = certify(with_extra_delay(family, mid), 1.0)
        boxes += out.boxes
        if out.certified:
            lower = mid
            continue
        found = None
        if out.candidate is not None:
            plant = {n: v for n, v in out.candidate.items() if n != EXTRA}
            found = _smallest_margin(family, [plant])
        if found is None or found[0] >= upper:
            why = f"stopped at {mid:.6g} s: not certified ({out.why}) and no smaller margin found"
            break
        upper, worst = found
    certified = math.isfinite(upper) and upper - lower <= rtol * upper
    reason = (f"certified: every plant of the box keeps a stable loop under any extra input "
              f"delay up to {lower:.6g} s; the plant found with the smallest exact delay margin "
              f"has {upper:.6g} s")  # fmt: skip
    if not certified:
        reason += f"; {why or 'no finite margin found'}"
    return RobustDelayMargin(lower=lower, upper=upper, worst=worst, certified=certified,
                             reason=reason, rtol=rtol, boxes=boxes)  # fmt: skip
