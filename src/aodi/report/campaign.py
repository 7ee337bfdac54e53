"""The report of a campaign: summary.json, report.md, report.html, figures, worst.toml.

Every number comes from the :class:`~aodi.campaign.summary.CampaignSummary`
and the table; nothing here evaluates a sample.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pyarrow as pa

from ..campaign.evaluate import METRICS
from ..campaign.spec import CampaignSpec
from ..campaign.summary import CampaignSummary, worst_analysis_file
from . import plotting
from .document import Document
from .files import write_report
from .text import number_text

__all__ = ["campaign_document", "write_campaign_report"]


def _column(table: pa.Table, name: str) -> list[Any]:
    return list(table.column(name).to_pylist())


def campaign_document(spec: CampaignSpec, s: CampaignSummary) -> Document:
    """The report's content.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    s : CampaignSummary
        Its findings.

    Returns
    -------
    Document
        Ready for Markdown and HTML.
    """
    doc = Document(f"Campaign {spec.source}")
    lo, hi = s.p_stable_ci95
    doc.paragraph(
        f"{s.n_done} of {s.n_samples} samples (seed {spec.options.seed}); "
        f"{s.n_stable} stable, {s.n_without_verdict} without a verdict. P(stable) = "
        f"{number_text(s.p_stable)} (95 % Wilson interval [{lo:.4f}, {hi:.4f}])."
    )
    doc.heading("Uncertain parameters")
    doc.table(["name", "target", "distribution"],
              [[n, u.target or n, _dist(u)] for n, u in spec.uncertain.items()])  # fmt: skip
    doc.heading("Metrics (quantiles over the samples that have them)")
    rows = []
    for m in METRICS:
        q = s.quantiles.get(m)
        if q is not None:
            rows.append([m, *(f"{q[k]:.4g}" for k in ("q00", "q05", "q50", "q95", "q100"))])
    doc.table(["metric", "min", "5 %", "median", "95 %", "max"], rows)
    doc.heading("Worst sample")
    w = s.worst
    values = ", ".join(f"{n} = {v:.6g}" for n, v in w.parameters.items())
    doc.paragraph(f"sample {w.sample}: {values}; stable = {w.stable}. worst.toml "
                  "reproduces it: aodi analyze worst.toml.")  # fmt: skip
    doc.heading("Influence on the verdict")
    doc.table(["parameter", "|corr(parameter, stable)|"],
              [[n, f"{c:.3f}"] for n, c in s.influence])  # fmt: skip
    doc.heading("Figures")
    doc.figure("spaghetti.png", "Sine-tracking error of up to 30 stable samples; nominal in black")
    doc.figure("histograms.png", "Histograms of the metrics (dashed: Theorem 2's bound 1 on "
                                 "the small-gain peak)")  # fmt: skip
    doc.figure("scatter.png", "Stable and unstable samples over the two most influential "
                              "parameters")  # fmt: skip
    return doc


def _dist(u: Any) -> str:
    if u.uniform is not None:
        return f"uniform {u.uniform}"
    if u.loguniform is not None:
        return f"log-uniform {u.loguniform}"
    if u.normal is not None:
        return f"normal, mean {u.normal.mean}, std {u.normal.std}"
    return f"values {u.values}"


def write_campaign_report(
    spec: CampaignSpec, table: pa.Table, s: CampaignSummary, out: Path
) -> list[Path]:
    """Write ``summary.json``, ``report.md``, ``report.html``, the figures and ``worst.toml``.

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    table : pyarrow.Table
        Its rows.
    s : CampaignSummary
        Its findings.
    out : Path
        The campaign folder.

    Returns
    -------
    list of Path
        The files written.
    """
    names = [n for n, _ in s.influence][:2]

    cols = {m: [v for v in _column(table, m) if v is not None] for m in METRICS}
    x, y = [*names, "sample", "sample"][:2]
    figures = {
        "spaghetti": plotting.plot_spaghetti(s.sine_runs, s.nominal_sine),
        "histograms": plotting.plot_histograms({k: v for k, v in cols.items() if v},
                                               marks={"small_gain_peak": 1.0}),
        "scatter": plotting.plot_stability_scatter(_column(table, x), _column(table, y),
                                                   _column(table, "stable"), (x, y)),
    }  # fmt: skip
    return write_report(out, figures=figures, document=campaign_document(spec, s),
                        data=("summary.json", s), svg=False,
                        texts={"worst.toml": worst_analysis_file(spec, s.worst)})  # fmt: skip
