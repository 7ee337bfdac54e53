"""Shared fixtures: the paper's Rohrs example (NOTES.md, Example A)."""

from __future__ import annotations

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
