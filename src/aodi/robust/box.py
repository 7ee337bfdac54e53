"""An uncertainty box: named real parameters, each with a range around its nominal value.

Each parameter is ``(low, nominal, high)`` with ``low <= nominal <= high``. The box
*scaled by* ``alpha`` keeps the nominal point and stretches each side on its own::

    nominal - alpha (nominal - low)  ..  nominal + alpha (high - nominal)

so that an asymmetric range scales asymmetrically, and ``alpha = 1`` is the box as
given. MATLAB's ``ureal`` normalises a range to ``[-1, 1]`` about a nominal value in
the same way for a symmetric range; for an asymmetric one its normalisation maps the
two sides through one bilinear map instead. The robust stability margin of
:mod:`aodi.robust` is the smallest ``alpha`` whose box holds an unstable plant: above
1, every plant of the given box is stable.

>>> box = Box({"g": (0.5, 1.0, 3.0), "tau": (0.0, 0.1, 0.2)})
>>> box.scaled(0.5)["g"], box.scaled(0.5)["tau"]
((0.75, 2.0), (0.05, 0.15000000000000002))
>>> round(box.distance({"g": 2.0, "tau": 0.1}), 12)   # halfway up g's upper side
0.5
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ..errors import ConfigError

__all__ = ["Box"]


@dataclass(frozen=True, init=False)
class Box:
    """Named real parameters, each ``(low, nominal, high)`` (see the module docstring).

    Parameters
    ----------
    ranges : mapping of str to (float, float, float)
        Each parameter's ``low <= nominal <= high``, finite; a parameter with
        ``low == high`` is fixed.

    Raises
    ------
    ConfigError
        For an empty box, a range that is not three finite numbers in order, or a
        nominal value outside its range (named).
    """

    ranges: Mapping[str, tuple[float, float, float]]

    def __init__(self, ranges: Mapping[str, tuple[float, float, float]]) -> None:
        if not ranges:
            raise ConfigError("the uncertainty box has no parameter; name at least one")
        checked = {}
        for name, r in ranges.items():
            try:
                low, nominal, high = (float(v) for v in r)
            except (TypeError, ValueError):
                raise ConfigError(f"parameter {name!r}: give (low, nominal, high), got {r!r}") \
                    from None  # fmt: skip
            if not all(math.isfinite(v) for v in (low, nominal, high)):
                raise ConfigError(f"parameter {name!r}: (low, nominal, high) must be finite, "
                                  f"got {(low, nominal, high)}")  # fmt: skip
            if low > high:
                raise ConfigError(f"parameter {name!r}: the range {low:g} .. {high:g} is empty "
                                  "(low > high)")  # fmt: skip
            if not low <= nominal <= high:
                raise ConfigError(f"parameter {name!r}: the nominal value {nominal:g} lies "
                                  f"outside its range {low:g} .. {high:g}")  # fmt: skip
            checked[str(name)] = (low, nominal, high)
        object.__setattr__(self, "ranges", MappingProxyType(checked))

    def __iter__(self) -> Iterator[str]:
        return iter(self.ranges)

    def __len__(self) -> int:
        return len(self.ranges)

    @property
    def nominal(self) -> dict[str, float]:
        """The nominal point."""
        return {n: r[1] for n, r in self.ranges.items()}

    def scaled(self, alpha: float) -> dict[str, tuple[float, float]]:
        """Each parameter's range in the box scaled by *alpha* (``alpha >= 0``).

        Parameters
        ----------
        alpha : float
            The scaling (1: the box as given).

        Returns
        -------
        dict of str to (float, float)
            ``(low, high)`` of each parameter.
        """
        return {n: (nom - alpha * (nom - lo), nom + alpha * (hi - nom))
                for n, (lo, nom, hi) in self.ranges.items()}  # fmt: skip

    def distance(self, point: Mapping[str, float]) -> float:
        """The smallest scaling whose box holds *point* (``inf`` outside every scaling).

        Parameters
        ----------
        point : mapping of str to float
            A value for each parameter.

        Returns
        -------
        float
            ``max_i`` of the parameter's distance from its nominal value over the side
            it lies on.
        """
        out = 0.0
        for n, (lo, nom, hi) in self.ranges.items():
            d = float(point[n]) - nom
            side = hi - nom if d > 0 else nom - lo
            if d != 0.0:
                out = max(out, abs(d) / side if side > 0 else math.inf)
        return out
