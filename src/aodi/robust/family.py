"""A family of loops: a fixed controller around the plants of an uncertainty box.

``G(p) = num(p)/den(p) e^(-delay(p) s)`` for every point ``p`` of a
:class:`~aodi.robust.box.Box`, around a controller ``K`` with a rational
unity-feedback form ``C = Nc/Dc`` (an AOD-DI design whose ``Gp`` has no dead
time, a PID, any :class:`~aodi.controller.Controller` built by
``Controller.error_feedback``). ``num``, ``den`` and ``delay`` are functions of
the parameter dict written in plain arithmetic (``+ - * /`` and integer powers),
so that they evaluate on floats (one plant, judged exactly by
:func:`aodi.analysis.closed_loop_stability`) and on python-flint's balls (every
plant of a sub-box at once, outward rounded).

The closed loop's modes, other than the controller's fixed modes (the poles of
``Gp`` for AOD-DI, stable and the same for every plant), are the zeros of

    chi(s, p) = den(p)(s) Dc(s) + num(p)(s) Nc(s) e^(-delay(p) s),

which :meth:`Family.enclose` bounds over a sub-box and a frequency interval.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..campaign.spec import CampaignSpec
from ..controller import AODIDesign, Controller
from ..errors import ConfigError, ModelError
from ..loop import ClosedLoop, Loop
from ..models import TransferFunction
from ._pieces import horner
from .box import Box
from .campaign import campaign_parts

__all__ = ["Family"]

Coefficients = Callable[[Mapping[str, Any]], Sequence[Any]]


def _listed(value: Any) -> list[Any]:
    """A coefficient list, a matrix's entries, or a delay as a list of one."""
    if isinstance(value, list | tuple):
        return [x for v in value for x in _listed(v)]
    return [value]


@dataclass(frozen=True, init=False)
class Family:
    """A controller ``K`` around the plants ``num(p)/den(p) e^(-delay(p) s)``, ``p`` in *box*.

    Parameters
    ----------
    K : Controller or AODIDesign
        The fixed controller; it must have a rational unity-feedback form
        (``Controller.feedback``; for AOD-DI, a ``Gp`` without dead time).
    num, den : callable
        ``p -> coefficients`` of the plant's numerator and denominator, highest power
        first, in plain arithmetic of the parameter dict's values.
    delay : callable, optional
        ``p -> the plant's input delay (s)``; none without it.
    box : Box
        The parameters' ranges.

    Raises
    ------
    ModelError
        If *K* has no rational unity-feedback form, or the nominal plant is not a valid
        transfer function.
    ConfigError
        If the loop is not strictly proper at the nominal point (a neutral family is
        not certified), the functions name a parameter the box does not have, or do not
        evaluate on intervals (not plain arithmetic: ``math.exp``, numpy, a branch).

    Attributes
    ----------
    design : AODIDesign or None
        The AOD-DI design *K* was, if it was one (its loops are built as ``ClosedLoop``).
    parts : tuple of list of float
        ``Nc`` and ``Dc`` of ``C`` (highest power first).
    """

    K: Controller
    design: AODIDesign | None
    parts: tuple[list[float], list[float]]
    num: Coefficients
    den: Coefficients
    delay: Callable[[Mapping[str, Any]], Any] | None
    box: Box

    def __init__(
        self,
        K: Controller | AODIDesign,
        *,
        num: Coefficients,
        den: Coefficients,
        delay: Callable[[Mapping[str, Any]], Any] | None = None,
        box: Box,
    ) -> None:
        design = K if isinstance(K, AODIDesign) else None
        controller = K.controller if isinstance(K, AODIDesign) else K
        if controller.feedback is None:
            raise ModelError("the robust analysis needs a controller with a rational "
                             "unity-feedback form u = C (r - y) (for AOD-DI: a Gp without "
                             "dead time)")  # fmt: skip
        C = controller.feedback
        for name, value in (("K", controller), ("box", box), ("design", design),
                            ("parts", (C.num.tolist(), C.den.tolist()))):  # fmt: skip
            object.__setattr__(self, name, value)
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)
        object.__setattr__(self, "delay", delay)
        try:
            G = self.plant(box.nominal)
        except KeyError as exc:
            raise ConfigError(f"the plant's functions use the parameter {exc}, which the box "
                              f"does not have (it has {', '.join(box)})") from None  # fmt: skip
        self._check_balls()
        if G.relative_degree + C.relative_degree < 1:
            raise ConfigError("the loop C G is not strictly proper at the nominal plant: a "
                              "neutral family, which aodi.robust does not certify")  # fmt: skip

    @classmethod
    def from_campaign(cls, source: str | Path | CampaignSpec) -> Family:
        """The family of a campaign file (:func:`aodi.robust.campaign.campaign_parts`).

        Parameters
        ----------
        source : str, Path or CampaignSpec
            The campaign file, or its specification: its design, its plant as the nominal
            point and its ``[uncertain.*]`` tables as the box.

        Returns
        -------
        Family
            The family.

        Raises
        ------
        ConfigError
            For a plant or a distribution that cannot be bounded (see
            :mod:`aodi.robust.campaign`).
        """
        parts = campaign_parts(source)
        return cls(parts.design, num=parts.num, den=parts.den, delay=parts.delay, box=parts.box)

    def _check_balls(self, functions: Sequence[tuple[str, Any]] | None = None) -> None:
        """Refuse, by name, functions that do not evaluate faithfully on balls: each value
        on the whole box's balls must hold the values at its vertices and centre (a
        ``math.exp`` or numpy call turns a ball into one number; a branch picks one side)."""
        from flint import arb

        named = functions or (("num", self.num), ("den", self.den), ("delay", self.delay))
        ranges = self.box.ranges
        balls = {n: arb(lo).union(arb(hi)) for n, (lo, _, hi) in ranges.items()}
        sides = [(lo, hi) for lo, _, hi in ranges.values()]
        corners = itertools.islice(itertools.product(*sides), 16)
        points = [{n: 0.5 * (lo + hi) for n, (lo, _, hi) in ranges.items()}]
        points += [dict(zip(ranges, c, strict=True)) for c in corners]
        for name, f in named:
            if f is None:
                continue
            try:
                enclosure = [arb(c) for c in _listed(f(balls))]
                faithful = all(
                    len(values) == len(enclosure)
                    and all(e.contains(arb(v)) for e, v in zip(enclosure, values, strict=True))
                    for values in (_listed(f(q)) for q in points)
                )
            except (TypeError, ValueError, AttributeError) as exc:
                faithful, why = False, f"{type(exc).__name__}: {exc}"
            else:
                why = "its value over the box misses its value at a corner"
            if not faithful:
                raise ConfigError(
                    f"{name}(p) does not evaluate on intervals ({why}); write it in plain "
                    "arithmetic of the parameters (+ - * / and integer powers), without math "
                    "or numpy functions or branches, so that it can be bounded over the box"
                )

    def plant(self, p: Mapping[str, float]) -> TransferFunction:
        """The plant at the point *p*.

        Parameters
        ----------
        p : mapping of str to float
            A value for each parameter.

        Returns
        -------
        TransferFunction
            ``num(p)/den(p) e^(-delay(p) s)``.
        """
        tau = 0.0 if self.delay is None else float(self.delay(p))
        return TransferFunction([float(c) for c in self.num(p)],
                                [float(c) for c in self.den(p)], delay=tau)  # fmt: skip

    def loop(self, p: Mapping[str, float]) -> Loop:
        """The loop at the point *p* (an AOD-DI design's own :class:`ClosedLoop`).

        Parameters
        ----------
        p : mapping of str to float
            A point of the box, one value per parameter (floats, not balls).

        Returns
        -------
        Loop
            ``K`` around :meth:`plant`.
        """
        G = self.plant(p)
        return ClosedLoop(self.design, G) if self.design is not None else Loop(self.K, G)

    def leading(self, p: Mapping[str, Any]) -> Any:
        """The leading coefficient of ``den(p) Dc`` in ``s`` (a ball on balls): where it
        vanishes, a mode goes through infinity.

        Parameters
        ----------
        p : mapping of str to flint.arb
            The parameters' balls.

        Returns
        -------
        flint.arb
            The coefficient's ball.
        """
        from flint import arb

        return arb(self.den(p)[0] * self.parts[1][0])

    def tail_frequency(self, p: Mapping[str, Any]) -> float:
        """``W`` with ``|den Dc (j w)| > |num Nc (j w)|`` for ``w >= W`` and every plant of the
        balls *p*: ``|a_n| w > sum_{k<n} (|a_k| + |b_k|)`` for ``w >= 1`` suffices.

        Parameters
        ----------
        p : mapping of str to flint.arb
            The parameters' balls (a sub-box whose leading coefficient keeps off 0).

        Returns
        -------
        float
            The frequency (rad/s).

        Raises
        ------
        ConfigError
            If ``num Nc`` can reach the degree of ``den Dc`` (a neutral loop).
        """
        from flint import arb, arb_poly

        nc, dc = self.parts
        ca = (arb_poly(list(reversed(self.den(p)))) * arb_poly(list(reversed(dc)))).coeffs()
        cb = (arb_poly(list(reversed(self.num(p)))) * arb_poly(list(reversed(nc)))).coeffs()
        n = len(ca) - 1
        if len(cb) > n:
            raise ConfigError("num(p) Nc can reach the degree of den(p) Dc in the box: the loop "
                              "is not strictly proper there (a neutral family), which "
                              "aodi.robust does not certify")  # fmt: skip
        rest = arb(0)
        for k in range(n):
            rest += abs(ca[k]) + (abs(cb[k]) if k < len(cb) else 0)  # |b_k| = 0 from deg B on
        return max(1.0, float((rest / abs(ca[n]).lower()).upper()) * (1 + 1e-12))

    def enclose_centred(self, ranges: Mapping[str, tuple[float, float]], w_lo: float,
                        w_hi: float) -> Any:  # fmt: skip
        """``chi`` over a sub-box and ``s`` in ``j [w_lo, w_hi]`` by the mean value form.

        ``chi(p, s)`` lies in ``chi(c, s_c) + sum_i d_i chi (p_i - c_i) + d_s chi (s - s_c)``
        with the derivatives enclosed over the whole piece (forward-mode duals on balls,
        :mod:`aodi.robust._dual`): a ball that shrinks with the square of the piece, where
        the plain one (:meth:`enclose`) only shrinks with it.

        Parameters
        ----------
        ranges : mapping of str to (float, float)
            The sub-box.
        w_lo, w_hi : float
            The frequency interval (rad/s).

        Returns
        -------
        flint.acb
            A ball that holds ``chi`` over the piece.
        """
        from flint import acb, arb

        from ._dual import Dual, gradient_of

        names = list(ranges)
        k = len(names)
        whole = {n: arb(lo).union(arb(hi)) for n, (lo, hi) in ranges.items()}
        centre = {n: 0.5 * (lo + hi) for n, (lo, hi) in ranges.items()}
        seeded = {n: Dual(whole[n], tuple(arb(1) if j == i else arb(0) for j in range(k)))
                  for i, n in enumerate(names)}  # fmt: skip
        s = acb(0, arb(w_lo).union(arb(w_hi)))
        s_c = acb(0, arb(0.5 * (w_lo + w_hi)))
        num = [gradient_of(c, k) for c in self.num(seeded)]
        den = [gradient_of(c, k) for c in self.den(seeded)]
        tau, dtau = gradient_of(0.0 if self.delay is None else self.delay(seeded), k)
        nc, dc = self.parts

        def at(coefficients: list[Any]) -> Any:
            return horner(coefficients, s)

        def slope(coefficients: list[Any]) -> Any:  # d/ds of the polynomial, at s
            n = len(coefficients) - 1
            return horner([c * (n - j) for j, c in enumerate(coefficients[:-1])], s) if n else 0

        e = (-tau * s).exp()
        n_s, d_s = at([v for v, _ in num]), at([v for v, _ in den])
        nc_s, dc_s = at(nc), at(dc)
        d_num = slope([v for v, _ in num]) * nc_s + n_s * slope(nc) - tau * n_s * nc_s
        d_chi_s = slope([v for v, _ in den]) * dc_s + d_s * slope(dc) + d_num * e
        out = self.enclose({n: arb(v) for n, v in centre.items()}, s_c) + d_chi_s * (s - s_c)
        for i, name in enumerate(names):
            d_i = (at([g[i] for _, g in den]) * dc_s + at([g[i] for _, g in num]) * nc_s * e
                   - dtau[i] * s * n_s * nc_s * e)  # fmt: skip
            out += d_i * (whole[name] - arb(centre[name]))
        return out

    def enclose(self, p: Mapping[str, Any], s: Any) -> Any:
        """``chi(s, p)`` for balls *p* (a sub-box) and *s* (a frequency interval, ``j w``).

        Parameters
        ----------
        p : mapping of str to flint.arb
            The parameters' balls.
        s : flint.acb
            The points ``s``.

        Returns
        -------
        flint.acb
            A ball that holds ``chi(s, p)`` for every point of the balls.
        """
        from flint import acb

        nc, dc = self.parts
        e = acb(1) if self.delay is None else (-(self.delay(p)) * s).exp()
        return (horner(self.den(p), s) * horner(dc, s)
                + horner(self.num(p), s) * horner(nc, s) * e)  # fmt: skip
