"""Ranking candidate model orders (and delays) for SRIVC."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ConvergenceWarning, IdentificationError
from .srivc import SRIVC, fit_percent

__all__ = ["Candidate", "select_order"]

Criterion = Literal["aic", "bic", "validation"]


@dataclass(frozen=True)
class Candidate:
    """One ranked candidate: orders, delay, score (lower is better) and fit."""

    n: int
    m: int
    delay: float
    score: float
    fit_percent: float
    converged: bool


def select_order(
    t: ArrayLike,
    u: ArrayLike,
    y: ArrayLike,
    candidates: Iterable[tuple[int, int] | tuple[int, int, float]],
    *,
    criterion: Criterion = "bic",
    validation_fraction: float = 0.3,
    hold: Literal["zoh", "foh"] = "zoh",
) -> list[Candidate]:
    """Fit every candidate ``(n, m[, delay])`` and rank them, best first.

    * ``"aic"``: ``N log(sigma^2) + 2 p``; ``"bic"``: ``N log(sigma^2) + p log N``
      (``sigma^2`` the simulation-residual variance, ``p = n + m + 1``);
    * ``"validation"``: fit on the first ``1 - validation_fraction`` of the
      record, score ``-fit %`` of the model's simulation on the rest.

    Candidates that cannot be fitted are left out; if none can, the first
    error is raised.

    Parameters
    ----------
    t, u, y : array_like
        Uniformly sampled time, input and output.
    candidates : iterable of (n, m) or (n, m, delay)
        Orders (and optionally a known delay in seconds) to try.
    criterion : {"aic", "bic", "validation"}, optional
        How to rank the fitted candidates (see above).
    validation_fraction : float, optional
        Share of the record kept for validation with ``criterion="validation"``.
    hold : {"zoh", "foh"}, optional
        Inter-sample behaviour of ``u``.

    Returns
    -------
    list of Candidate
        The fitted candidates with their scores, best first.

    Raises
    ------
    IdentificationError
        For an unknown criterion, a bad validation fraction, or when no candidate
        can be fitted.
    """
    tt = np.asarray(t, dtype=np.float64)
    uu = np.asarray(u, dtype=np.float64)
    yy = np.asarray(y, dtype=np.float64)
    if criterion not in ("aic", "bic", "validation"):
        raise IdentificationError(f"criterion must be aic, bic or validation, got {criterion!r}")
    if not 0.05 <= validation_fraction <= 0.8:
        raise IdentificationError("validation_fraction must lie in [0.05, 0.8]")
    out: list[Candidate] = []
    first_error: Exception | None = None
    for cand in candidates:
        n, m = int(cand[0]), int(cand[1])
        delay = float(cand[2]) if len(cand) > 2 else 0.0  # type: ignore[misc]
        est = SRIVC(n, m, delay=delay, hold=hold)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                if criterion == "validation":
                    cut = int((1 - validation_fraction) * tt.size)
                    est.fit(tt[:cut], uu[:cut], yy[:cut])
                    with np.errstate(over="ignore", invalid="ignore"):
                        pred = est.predict(tt, uu)
                    if not np.all(np.isfinite(pred)):
                        continue  # an unstable candidate diverges on the validation data
                    fit = fit_percent(yy[cut:], pred[cut:])
                    score = -fit
                else:
                    est.fit(tt, uu, yy)
                    p = n + m + 1
                    N = tt.size
                    penalty = 2 * p if criterion == "aic" else p * math.log(N)
                    score = N * math.log(max(est.residual_variance_, 1e-300)) + penalty
                    fit = est.fit_percent_
        except (IdentificationError, np.linalg.LinAlgError) as exc:
            first_error = first_error or exc
            continue
        out.append(Candidate(n, m, delay, float(score), float(fit), bool(est.converged_)))
    if not out:
        assert first_error is not None
        raise first_error
    return sorted(out, key=lambda c: c.score)
