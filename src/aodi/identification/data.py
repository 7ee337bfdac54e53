"""Reading identification data: CSV files with columns ``t, u, y``."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import SignalError

__all__ = ["read_csv"]


def read_csv(
    path: str | Path,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(t, u, y)`` from a CSV file whose header names the columns ``t``, ``u`` and ``y``.

    Other columns are ignored. Raises SignalError (one line, with the row
    number) for a missing column, a non-numeric or empty cell, NaN or
    infinity, or time that is not strictly increasing.
    """
    p = Path(path)
    if not p.is_file():
        raise SignalError(f"{p}: no such file")
    with p.open(newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise SignalError(f"{p}: the file is empty; it needs a header row t,u,y") from None
        missing = [c for c in ("t", "u", "y") if c not in header]
        if missing:
            raise SignalError(
                f"{p}: missing column(s) {', '.join(missing)}; the header must name t, u and y "
                f"(found {', '.join(header) or 'nothing'})"
            )
        idx = [header.index(c) for c in ("t", "u", "y")]
        rows: list[list[float]] = []
        for line, row in enumerate(reader, start=2):
            if not row or all(not cell.strip() for cell in row):
                continue
            try:
                values = [float(row[i]) for i in idx]
            except (ValueError, IndexError):
                raise SignalError(f"{p}: row {line} has a missing or non-numeric value") from None
            if not all(np.isfinite(values)):
                raise SignalError(f"{p}: row {line} has NaN or infinity")
            rows.append(values)
    if len(rows) < 2:
        raise SignalError(f"{p}: fewer than two data rows")
    data = np.asarray(rows, dtype=np.float64)
    t = data[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise SignalError(f"{p}: time is not increasing at row {int(bad[0]) + 3}")
    return t, data[:, 1], data[:, 2]
