"""The report of ``aodi compare``: ``comparison.json``, ``report.md``/``report.html``, figures.

Every number comes from the :class:`~aodi.baselines.compare.Comparison`.
"""

from __future__ import annotations

from pathlib import Path

from ..baselines.compare import THRESHOLD, Comparison
from . import plotting
from .document import Document
from .files import write_report

__all__ = ["write_comparison_report"]


def _document(c: Comparison) -> Document:
    doc = Document(f"AOD-DI against the baselines: {c.example}")
    doc.paragraph(
        "AOD-DI is the internal-model-control (IMC) structure of Garcia and Morari (1982); "
        "MRAC is the adaptive law of Rohrs et al. (1985), the paper's motivation. A run whose "
        f"|y| passes {THRESHOLD:g} counts as diverged and stops there."
    )
    doc.heading("Parameters")
    doc.table(["controller", "parameters"],
              [[n, ", ".join(f"{k} = {v}" for k, v in p.items())] for n, p in
               c.parameters.items()])  # fmt: skip
    if c.left_out:
        doc.heading("Not applicable here")
        doc.bullets([f"{n}: {e['reason']}" for n, e in c.left_out.items()])
    doc.heading("Delay margins (the example's plant; the nominal carts)")
    doc.table(["controller", "extra input delay tolerated (s)", "how"],
              [[n, "not computed" if m is None else f"{m:.4g}",
                str(c.parameters.get(n, {}).get("delay_margin_method", "exact"))]
               for n, m in c.delay_margins.items()])  # fmt: skip
    doc.heading("Results")
    rows = []
    for name, runs in c.runs.items():
        for s, run in runs.items():
            m = run.metrics()
            rows.append([name, s, "yes" if m.bounded else f"no, at {m.diverged_at:.2f} s",
                         *(f"{v:.4g}" if v is not None else "-"
                           for v in (m.max_abs_error, m.rms_error, m.rms_u))])  # fmt: skip
    doc.table(["controller", "scenario", "bounded", "max |e|", "RMS e", "RMS u"], rows)
    doc.heading("Figures")
    for s in next(iter(c.runs.values())):
        doc.figure(f"{s}.png", f"Scenario {s}: r and y, one panel per controller")
    doc.figure("rms_error.png", "RMS tracking error per scenario (no bar: diverged)")
    return doc


def write_comparison_report(c: Comparison, out: Path) -> list[Path]:
    """Write the comparison's files into *out* (all at once).

    Parameters
    ----------
    c : Comparison
        The runs, computed once.
    out : Path
        The folder: report.md, report.html, comparison.json and a figure per scenario.

    Returns
    -------
    list of Path
        The files written.
    """

    scenarios = list(next(iter(c.runs.values())))
    figures = {s: plotting.plot_comparison({n: runs[s] for n, runs in c.runs.items()}, s)
               for s in scenarios}  # fmt: skip
    bars = {n: {s: r.metrics().rms_error for s, r in runs.items()}
            for n, runs in c.runs.items()}  # fmt: skip
    figures["rms_error"] = plotting.plot_metric_bars(bars, "RMS of e = r - y")
    return write_report(out, figures=figures, document=_document(c),
                        data=("comparison.json", c), svg=False)  # fmt: skip
