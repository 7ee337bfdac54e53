"""Claims, JSON output and Markdown helpers shared by the reproductions and the CLI.

A :class:`Claim` records one statement of the paper, the tool's verdict
(``confirmed``, ``contradicted`` or ``not-checkable``) and the evidence.

JSON output is strict: ``inf`` becomes ``null`` (JSON has no infinity) and a
NaN anywhere raises :class:`ValueError` rather than being written.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .analysis import Margins, SmallGainResult, StabilityVerdict

__all__ = [
    "Claim",
    "Verdict",
    "finite_or_none",
    "markdown_table",
    "poles_json",
    "poly_text",
    "small_gain_json",
    "stability_json",
    "tf_text",
    "to_jsonable",
    "write_json",
]

Verdict = Literal["confirmed", "contradicted", "not-checkable"]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper with the tool's verdict and its evidence."""

    id: str
    statement: str
    verdict: Verdict
    evidence: str

    def __post_init__(self) -> None:
        if self.verdict not in ("confirmed", "contradicted", "not-checkable"):
            raise ValueError(f"unknown verdict {self.verdict!r}")


def finite_or_none(x: float) -> float | None:
    """``x`` as a float, or None where it is infinite (JSON has no infinity)."""
    return float(x) if math.isfinite(x) else None


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, dataclasses and tuples to JSON types; inf -> None."""
    if isinstance(obj, Claim):
        return asdict(obj)
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        v = float(obj)
        if math.isnan(v):
            raise ValueError("refusing to write NaN to JSON; a computation went wrong upstream")
        return finite_or_none(v)
    return obj


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write *data* as indented, strict JSON."""
    path.write_text(json.dumps(to_jsonable(data), indent=2, allow_nan=False) + "\n")


def poles_json(poles: Iterable[complex]) -> list[list[float]]:
    """Poles as ``[[re, im], ...]`` sorted by real part, then imaginary part."""
    ps = sorted((complex(p) for p in poles), key=lambda p: (p.real, p.imag))
    return [[p.real, p.imag] for p in ps]


def small_gain_json(res: SmallGainResult) -> dict[str, Any]:
    """The ``small_gain`` section of a metrics file."""
    return {
        "peak": res.peak if res.bounded else None,  # JSON has no infinity
        "unbounded": not res.bounded,
        "omega": res.omega,
        "holds": res.holds,
        "applicable": res.applicable,
        "rtol": res.rtol,
        "reason": res.reason,
    }


def stability_json(verdict: StabilityVerdict, margins: Margins) -> dict[str, Any]:
    """The ``closed_loop`` section: verdict, poles where rational, and margins."""
    return {
        "stable": verdict.stable,
        "method": verdict.method,
        "unstable_poles": verdict.unstable_poles,
        "poles": poles_json(verdict.poles) if verdict.poles is not None else None,
        "max_real_part": verdict.max_real_part,
        "max_real_part_error": verdict.max_real_part_error,
        "rightmost": None if verdict.rightmost is None else poles_json([verdict.rightmost])[0],
        "marginal": verdict.marginal,
        "count_exact": verdict.count_exact,
        "min_abs": verdict.min_abs,
        "fixed_modes": poles_json(verdict.fixed_modes),
        "reason": verdict.reason,
        "margins": {
            "gain_margin": margins.gain_margin,
            "gain_margin_db": margins.gain_margin_db,
            "phase_crossover": margins.phase_crossover,  # None: no crossover
            "phase_margin_deg": margins.phase_margin,
            "gain_crossover": margins.gain_crossover,
            # an unstable loop tolerates no extra delay; the crossing formula means nothing
            "delay_margin": margins.delay_margin if verdict.stable else 0.0,
            "modulus_margin": margins.modulus_margin,
            "modulus_frequency": margins.modulus_frequency,
        },
    }


def poly_text(coeffs: Sequence[float], digits: int = 4) -> str:
    """A polynomial in ``s`` from descending coefficients, e.g. ``s^2 + 0.8 s + 4``.

    >>> poly_text([1.0, -0.5, 2.0])
    's^2 - 0.5 s + 2'
    """
    n = len(coeffs) - 1
    terms: list[str] = []
    for k, c in enumerate(coeffs):
        c = float(c)
        if c == 0.0:
            continue
        power = n - k
        mag = abs(c)
        coef = "" if (mag == 1.0 and power > 0) else f"{mag:.{digits}g}"
        var = "" if power == 0 else ("s" if power == 1 else f"s^{power}")
        body = (coef + " " + var).strip() if coef and var else (coef or var)
        sign = "-" if c < 0 else "+"
        terms.append(
            body if not terms and sign == "+" else f"{sign} {body}" if terms else f"-{body}"
        )
    return " ".join(terms) or "0"


def tf_text(num: Sequence[float], den: Sequence[float], digits: int = 4) -> str:
    """``num(s)/(den(s))`` as text."""
    top = poly_text(num, digits)
    top = f"({top})" if " " in top else top
    return f"{top}/({poly_text(den, digits)})"


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub-flavoured Markdown table."""
    lines = [
        "| " + " | ".join(h.replace("|", "\\|") for h in header) + " |",
        "|" + "---|" * len(header),
    ]
    for row in rows:
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |")
    return "\n".join(lines)
