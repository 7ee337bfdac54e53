"""Certified robust analysis over an uncertainty box (issue 29; the stability margin so far).

:class:`Box` names the uncertain parameters and their ranges, :class:`Family` a fixed
controller around the plants of the box, and :func:`stability_margin` brackets the
smallest scaling of the box that holds an unstable plant: the lower bound from
outward-rounded ball arithmetic (python-flint), never from samples; the upper bound from
a plant the exact verdict finds unstable.
"""

from .box import Box
from .family import Family
from .margin import RobustMargin, stability_margin

__all__ = ["Box", "Family", "RobustMargin", "stability_margin"]
