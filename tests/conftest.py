"""Shared fixtures: the paper's Rohrs example (NOTES.md, Example A); examples/ left untouched."""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from aodi.controller import AODIDesign
from aodi.models import TransferFunction


@pytest.fixture
def rohrs_G() -> TransferFunction:
    """G(s) = 2/(s+1) * 229/(s^2+30s+229), poles -1 and -15 +- 2j (NOTES.md)."""
    return TransferFunction.from_zpk([], [-1.0, -15 + 2j, -15 - 2j], 458.0)


@pytest.fixture
def rohrs_design() -> AODIDesign:
    """Gp = 1.76/(s+0.8761), Q = 1/(0.1 s + 1) (NOTES.md)."""
    return AODIDesign.from_eps(TransferFunction([1.76], [1.0, 0.8761]), 0.1)


EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _tree(folder: Path) -> dict[str, str]:
    """Every file below *folder* and the hash of its bytes."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}  # fmt: skip


@pytest.fixture(scope="session", autouse=True)
def examples_untouched() -> Iterator[None]:
    """No test writes into examples/ (issue 28: a shipped file rewritten by a test goes stale)."""
    before = _tree(EXAMPLES)
    yield
    after = _tree(EXAMPLES)
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert not changed, f"the tests wrote into examples/: {', '.join(changed)}"
