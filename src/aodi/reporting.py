"""Claims and text helpers shared by the reproductions and the reports.

A :class:`Claim` records one statement of the paper, the tool's verdict
(``confirmed``, ``contradicted`` or ``not-checkable``) and the evidence.
JSON lives in :mod:`aodi.report.serialize`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

__all__ = ["Claim", "Verdict", "markdown_table", "poly_text", "tf_text"]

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
