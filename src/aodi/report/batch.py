"""The report of ``aodi compare batch``: ``comparison.json``, ``report.md``/``.html``, figures.

Every number comes from the :class:`~aodi.baselines.batch.BatchComparison`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..baselines.batch import BatchComparison, BatchRow
from . import plotting
from .document import Document
from .files import write_report

__all__ = ["batch_summary", "batch_table", "write_batch_report"]


def _num(x: float | None, settled: bool = True) -> str:
    if x is None:
        return "-"
    return f"{x:.3g}" if settled else f"{x:.3g}*"


def batch_table(c: BatchComparison) -> tuple[list[str], list[list[str]]]:
    """The batch's table: one row per plant and controller.

    Parameters
    ----------
    c : BatchComparison
        The batch, every plant and controller.

    Returns
    -------
    (list of str, list of list of str)
        The header and the rows (``*``: the run had not settled at the horizon).
    """
    header = ["plant", "controller", "tuned by", "eps or tau_c", "Ms", "delay margin (s)",
              "IAE setpoint", "IAE load"]  # fmt: skip
    rows = []
    for r in c.rows:
        if not r.applicable:
            rows.append([r.plant, r.controller, "not applicable", "-", "-", "-", "-", "-"])
            continue
        rows.append([r.plant, r.controller, r.tuned_by, _num(r.parameter), _num(r.ms),
                     _num(r.delay_margin), _num(r.iae_setpoint, r.settled_setpoint),
                     _num(r.iae_load, r.settled_load)])  # fmt: skip
    return header, rows


def _families(c: BatchComparison) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for plant in c.runs:
        out.setdefault(plant.split()[0], []).append(plant)
    return out


def _notes(rows: tuple[BatchRow, ...]) -> list[str]:
    seen: dict[str, list[str]] = {}
    for r in rows:
        if r.reason:
            seen.setdefault(r.reason, []).append(f"{r.plant} {r.controller}")
    return [f"{', '.join(who)}: {why}" for why, who in seen.items()]


def batch_summary(c: BatchComparison) -> list[str]:
    """What the table shows, counted: per AOD-DI variant, on how many plants its IAE beats
    SIMC's (setpoint and load), and the median ratio.

    Parameters
    ----------
    c : BatchComparison
        The batch (its rows' IAE against SIMC's).

    Returns
    -------
    list of str
        One sentence per variant.
    """
    out = []
    for name in ("aodi_imc", "aodi_paper"):
        sp, ld, names = [], [], []
        for plant in c.plants:
            try:
                mine, ref = c.row(plant, name), c.row(plant, "simc")
            except KeyError:
                continue
            if mine.applicable and ref.applicable and ref.iae_setpoint and ref.iae_load:
                sp.append((mine.iae_setpoint or 0.0) / ref.iae_setpoint)
                ld.append((mine.iae_load or 0.0) / ref.iae_load)
                names.append(plant)
        if not sp:
            continue
        better_sp = sum(r < 0.99 for r in sp)
        better_ld = sum(r < 0.99 for r in ld)
        out.append(
            f"{name}: setpoint IAE below SIMC's (by more than 1 %) on {better_sp} of {len(sp)} "
            f"plants, median ratio {float(np.median(sp)):.2f}; load IAE below SIMC's on "
            f"{better_ld} of {len(ld)}, median ratio {float(np.median(ld)):.2f}, worst "
            f"{max(ld):.1f}x on {names[int(np.argmax(ld))]}."
        )
    return out


def _document(c: BatchComparison) -> Document:
    doc = Document("AOD-DI against SIMC on the Åström-Hägglund test batch")
    doc.paragraph(
        "The process test batch of Åström and Hägglund (IFAC PID'00, 2000), a subset of its "
        "parameter values. Every loop is tuned to the same maximum sensitivity Ms = "
        f"{c.target_ms:g} (the exact modulus margin, delays exact) by Brent's method on eps "
        "(AOD-DI) or tau_c (SIMC, Skogestad 2003), then measured on a unit setpoint step and a "
        "unit load step at the plant input (IAE), with the exact delay margin. aodi_imc keeps "
        "the dead time and the right-half-plane zeros in its internal model (the IMC "
        "generalisation); aodi_paper uses the minimum-phase, delay-free Gp_i the paper allows."
    )
    doc.heading("What it shows")
    doc.bullets(batch_summary(c))
    doc.heading("Plants")
    doc.table(["plant", "G"], [[p, g] for p, g in c.plants.items()])
    doc.heading("Results")
    header, rows = batch_table(c)
    doc.table(header, rows)
    doc.paragraph("* the run had not settled (|e| >= 1e-3 over the last tenth of the horizon): "
                  "its IAE is over the horizon only.")  # fmt: skip
    notes = _notes(c.rows)
    if notes:
        doc.heading("Notes")
        doc.bullets(notes)
    doc.heading("Left out of the batch")
    doc.bullets([f"{k}: {v}" for k, v in c.left_out.items()])
    doc.heading("Figures")
    doc.figure("iae.png", "IAE relative to SIMC at the same Ms, setpoint and load")
    for fam in _families(c):
        doc.figure(f"responses_{fam}.png", f"Family {fam}: setpoint and load responses")
    return doc


def write_batch_report(c: BatchComparison, out: Path) -> list[Path]:
    """Write the batch's files into *out* (all at once).

    Parameters
    ----------
    c : BatchComparison
        The batch, computed once.
    out : Path
        The folder: report.md, report.html, comparison.json and the figures.

    Returns
    -------
    list of Path
        The files written.
    """

    iae = {p: {} for p in c.runs}  # type: dict[str, dict[str, tuple[float | None, float | None]]]
    for r in c.rows:
        iae.setdefault(r.plant, {})[r.controller] = (r.iae_setpoint, r.iae_load)
    figures = {"iae": plotting.plot_batch_iae(iae)}
    for fam, plants in _families(c).items():
        figures[f"responses_{fam}"] = plotting.plot_batch_responses(
            {p: c.runs[p] for p in plants}, fam
        )
    return write_report(out, figures=figures, document=_document(c),
                        data=("comparison.json", c), svg=False)  # fmt: skip
