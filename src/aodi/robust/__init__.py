"""Certified robust analysis over an uncertainty box (issue 29; the stability margin so far).

:class:`Box` names the uncertain parameters and their ranges, :class:`Family` a fixed
controller around the plants of the box, and :func:`stability_margin` brackets the
smallest scaling of the box that holds an unstable plant: the lower bound from
outward-rounded ball arithmetic (python-flint), never from samples; the upper bound from
a plant the exact verdict finds unstable. :func:`worst_delay_margin` brackets the
smallest exact delay margin over the box the same way, and :func:`worst_gain` the peak of a
closed-loop gain over frequency and the box.
"""

from .box import Box
from .delay import RobustDelayMargin, worst_delay_margin
from .family import Family
from .gain import RobustPeak, worst_gain, worst_small_gain
from .margin import RobustMargin, stability_margin

__all__ = [
    "Box",
    "Family",
    "RobustDelayMargin",
    "RobustMargin",
    "RobustPeak",
    "stability_margin",
    "worst_delay_margin",
    "worst_gain",
    "worst_small_gain",
]
