"""A family from a campaign file: its ``[uncertain.*]`` tables as the box, its plant as the nominal.

The targets of :mod:`aodi.campaign.spec` become plain-arithmetic functions of the
parameters (so that they evaluate on intervals): a coefficient (``num[i]``,
``den[i]``), a real root (``zeros[i]``, ``poles[i]``), a complex root's real or
imaginary part (``poles[i].re``, ``poles[i].im``; its conjugate entry follows, so the
pair enters as ``s^2 - 2 re s + re^2 + im^2``), the ``gain`` of a zero/pole/gain
plant and the ``delay``. A uniform or log-uniform table gives the range, a list of
values its smallest and largest; a normal distribution has unbounded support and is
refused by name. A plant factory that declares its plain-arithmetic state feedback
(:func:`aodi.plants.with_state_feedback_form`, as the two carts' ``cart_plant`` does)
gives a family of :meth:`aodi.robust.Family.from_state_feedback` over its parameters and
its ``delay``; another factory, or a ``[plant.state_feedback]`` table, is refused by name.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

from ..campaign.spec import CampaignSpec, Uncertain, load_campaign
from ..config import PlantSpec
from ..controller import AODIDesign
from ..errors import ConfigError
from ..plants import load_factory, state_feedback_form
from .box import Box

__all__ = ["CampaignParts", "campaign_parts"]


class CampaignParts(NamedTuple):
    """What a family of a campaign file is made of (:meth:`aodi.robust.Family.from_campaign`).

    Attributes
    ----------
    design : AODIDesign
        The file's design.
    num, den : callable or None
        ``p -> coefficients`` of the plant, in plain arithmetic (None for a state
        feedback).
    delay : callable or None
        ``p -> the plant's delay`` (the actuator's for a state feedback).
    box : Box
        The ``[uncertain.*]`` ranges around the file's plant.
    state_feedback : callable or None
        ``p -> (A, b, c, K)`` of a factory's declared state feedback.
    """

    design: AODIDesign
    num: Callable[[Mapping[str, Any]], list[Any]] | None
    den: Callable[[Mapping[str, Any]], list[Any]] | None
    delay: Callable[[Mapping[str, Any]], Any] | None
    box: Box
    state_feedback: Callable[[Mapping[str, Any]], tuple[Any, Any, Any, Any]] | None = None


_TARGET = re.compile(r"^(num|den|zeros|poles)\[(\d+)\](?:\.(re|im))?$")


def _range(name: str, u: Uncertain) -> tuple[float, float]:
    if u.uniform is not None:
        return float(u.uniform[0]), float(u.uniform[1])
    if u.loguniform is not None:
        return float(u.loguniform[0]), float(u.loguniform[1])
    if u.values is not None:
        return float(min(u.values)), float(max(u.values))
    raise ConfigError(f"[uncertain.{name}]: a normal distribution has unbounded support, so no "
                      "box holds it; give uniform = [lo, hi] (or values) to certify over a "
                      "range")  # fmt: skip


def _poly_mul(a: list[Any], b: list[Any]) -> list[Any]:
    """The product of two polynomials (highest power first), in plain arithmetic."""
    out: list[Any] = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] = out[i + j] + x * y
    return out


def _conjugate(items: list[Any], j: int) -> int | None:
    """The entry that is the conjugate of the complex entry *j* (None if none)."""
    v = items[j]
    if not isinstance(v, list) or v[1] == 0:
        return None
    return next((k for k, w in enumerate(items) if k != j and w == [v[0], -v[1]]), None)


def _parts(items: list[Any], key: str, targets: Mapping[str, str]) -> list[dict[str, str]]:
    """For each root entry, the parameters that set its real and imaginary parts (a part of
    a complex root sets its conjugate's too; the sign of an imaginary part does not matter
    to the pair's quadratic)."""
    parts: list[dict[str, str]] = [{} for _ in items]
    for name, t in targets.items():
        m = _TARGET.match(t)
        if m is None or m.group(1) != key:
            continue
        i, part = int(m.group(2)), m.group(3) or "re"
        parts[i][part] = name
        k = _conjugate(items, i)
        if k is not None:
            parts[k][part] = name
    return parts


def _zpk_polynomial(
    items: list[Any], key: str, targets: Mapping[str, str]
) -> Callable[[Mapping[str, Any]], list[Any]]:
    """``p -> prod (s - r)`` over the roots, a complex pair as one real quadratic."""
    parts = _parts(items, key, targets)
    factors, used = [], set()
    for j, v in enumerate(items):
        if j in used:
            continue
        k = _conjugate(items, j)
        if isinstance(v, list) and v[1] != 0 and k is None:
            raise ConfigError(f"{key}[{j}] = {v} has no conjugate entry in the file; a real "
                              "plant needs both")  # fmt: skip
        used |= {j} if k is None else {j, k}
        re0, im0 = (float(v[0]), float(v[1])) if isinstance(v, list) else (float(v), 0.0)
        factors.append((parts[j], re0, im0, k is not None))

    def poly(p: Mapping[str, Any]) -> list[Any]:
        out: list[Any] = [1.0]
        for named, re0, im0, pair in factors:
            re_ = p[named["re"]] if "re" in named else re0
            im_ = p[named["im"]] if "im" in named else im0
            factor = [1.0, -2.0 * re_, re_ * re_ + im_ * im_] if pair else [1.0, -re_]
            out = _poly_mul(out, factor)
        return out

    return poly


def _nominal(plant: PlantSpec, target: str) -> float:
    if target in ("gain", "delay"):
        value = getattr(plant, target)
        if value is None:
            raise ConfigError(f"uncertain target {target!r}: the plant has no {target}")
        return float(value)
    m = _TARGET.match(target)
    if m is None:
        raise ConfigError(f"uncertain target {target!r} is not one aodi.robust can bound: use "
                          "gain, delay, num[i], den[i], zeros[i], poles[i], poles[i].re or "
                          "poles[i].im")  # fmt: skip
    items = getattr(plant, m.group(1)) or []
    i, part = int(m.group(2)), m.group(3)
    if i >= len(items):
        raise ConfigError(f"uncertain target {target!r}: the plant has no {m.group(1)}[{i}]")
    v = items[i]
    if part is None:
        return float(v if not isinstance(v, list) else v[0])
    return float(v[0] if part == "re" else v[1])


def campaign_parts(source: str | Path | CampaignSpec) -> CampaignParts:
    """The parts of a campaign file's family: its design and the plants of its box.

    Parameters
    ----------
    source : str, Path or CampaignSpec
        The campaign file, or its specification.

    Returns
    -------
    CampaignParts
        The file's design, the plant's functions, the box around the file's plant.

    Raises
    ------
    ConfigError
        For a factory or state-feedback plant, a normal distribution, a target that is not
        plain arithmetic of the plant's form, or a nominal value outside its range.
    """
    spec = source if isinstance(source, CampaignSpec) else load_campaign(source)
    plant = spec.analysis.config.plant
    if plant.factory is not None:
        return _factory_parts(spec, plant.factory)
    if plant.state_feedback is not None:
        raise ConfigError("the campaign's plant is a [plant.state_feedback] table: aodi.robust "
                          "certifies a state feedback given by a factory that declares its "
                          "plain-arithmetic form (aodi.plants.with_state_feedback_form), or a "
                          "plant given by coefficients or by zeros, poles and gain")  # fmt: skip
    targets = {n: u.target or n for n, u in spec.uncertain.items()}
    ranges = {}
    for name, u in spec.uncertain.items():
        lo, hi = _range(name, u)
        ranges[name] = (lo, _nominal(plant, targets[name]), hi)
    box = Box(ranges)
    if plant.num is not None and plant.den is not None:
        num = _coefficients(plant.num, "num", targets)
        den = _coefficients(plant.den, "den", targets)
    else:
        zeros = _zpk_polynomial(list(plant.zeros or []), "zeros", targets)
        poles = _zpk_polynomial(list(plant.poles or []), "poles", targets)
        gain = next((n for n, t in targets.items() if t == "gain"), None)
        k0 = float(plant.gain or 0.0)

        def num(p: Mapping[str, Any]) -> list[Any]:
            k = p[gain] if gain is not None else k0
            return [k * c for c in zeros(p)]

        den = poles
    delay_name = next((n for n, t in targets.items() if t == "delay"), None)
    fixed_delay = float(plant.delay)
    delay: Callable[[Mapping[str, Any]], Any] | None
    if delay_name is not None:
        delay = lambda p: p[delay_name]  # noqa: E731
    else:
        delay = None if fixed_delay == 0.0 else (lambda p: fixed_delay)
    return CampaignParts(spec.analysis.design, num, den, delay, box)


def _factory_parts(spec: CampaignSpec, path: str) -> CampaignParts:
    """The parts of a campaign over a factory's parameters (and its delay), from the
    plain-arithmetic state feedback it declares."""
    form = state_feedback_form(path)
    if form is None:
        raise ConfigError(f"the campaign's plant is the factory {path!r}, which does not declare "
                          "a plain-arithmetic form (aodi.plants.with_state_feedback_form), so "
                          "aodi.robust cannot bound it over the box")  # fmt: skip
    plant = spec.analysis.config.plant
    signature = inspect.signature(load_factory(path)).parameters
    fixed = {n: float(v.default) for n, v in signature.items()
             if n != "delay" and v.default is not inspect.Parameter.empty}  # fmt: skip
    fixed.update(plant.parameters or {})
    targets = {n: u.target or n for n, u in spec.uncertain.items()}
    ranges = {}
    for name, u in spec.uncertain.items():
        t = targets[name]
        if t != "delay" and t not in fixed:
            raise ConfigError(f"uncertain target {t!r} is not a parameter of the factory {path} "
                              f"(it takes {', '.join(signature)})")  # fmt: skip
        lo, hi = _range(name, u)
        ranges[name] = (lo, float(plant.delay) if t == "delay" else fixed[t], hi)
    by_target = {t: n for n, t in targets.items()}
    delay_name = by_target.get("delay")
    fixed_delay = float(plant.delay)

    def matrices(p: Mapping[str, Any]) -> tuple[Any, Any, Any, Any]:
        values = {n: p[by_target[n]] if n in by_target else v for n, v in fixed.items()}
        return form(**values)

    def delay(p: Mapping[str, Any]) -> Any:
        return p[delay_name] if delay_name is not None else fixed_delay

    return CampaignParts(spec.analysis.design, None, None, delay, Box(ranges), matrices)


def _coefficients(
    base: list[float], key: str, targets: Mapping[str, str]
) -> Callable[[Mapping[str, Any]], list[Any]]:
    """``p -> base`` with the coefficients the targets name replaced by their parameters."""
    at = {}
    for name, t in targets.items():
        m = _TARGET.match(t)
        if m is not None and m.group(1) == key:
            at[int(m.group(2))] = name

    def coefficients(p: Mapping[str, Any]) -> list[Any]:
        return [p[at[i]] if i in at else c for i, c in enumerate(base)]

    return coefficients
