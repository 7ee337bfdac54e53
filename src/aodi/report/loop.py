"""The report of one loop: figures (PNG and SVG), ``report.md``, ``report.html``, the JSON.

Every number comes from the :class:`~aodi.summary.LoopSummary` (computed once);
nothing here runs a theorem or a simulation. The folder is written all at
once (:func:`aodi.report.files.write_folder`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..summary import LoopSummary
from . import plotting
from .document import Document
from .files import write_report
from .schema import AnalysisDocument
from .text import number_text as _fmt
from .text import stability_word

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIGURES", "loop_document", "write_loop_report"]

#: The figures of a loop report: file stem, caption and how it is drawn from the summary.
FIGURES: list[tuple[str, str, Callable[[LoopSummary], Figure]]] = [
    ("bode", "Bode plot of L = C G, S and T, with the gain, phase and modulus margins",
     lambda s: plotting.plot_bode(s.curves, s.margins)),
    ("nyquist", "Nyquist plot of L near -1, with the unit circle and the modulus-margin circle",
     lambda s: plotting.plot_nyquist(s.curves, s.margins)),
    ("theorem2", "Theorem 2: |(1 - G Gp^-1) Q| (with Gp_n: |(G - Gp) Gp_i^-1 Q|) against 1",
     lambda s: plotting.plot_theorem2(s.curves, s.small_gain)),
    ("responses", "Step and sine responses to r = yd/(s+1): output, control effort, error",
     lambda s: plotting.plot_loop_responses(s.step, s.sine)),
    ("error_bound", "Theorem 3: the bound ||P||_L1 ||r||_inf beside the error reached",
     lambda s: plotting.plot_error_bound(s.bound, [("step", s.step), ("sine", s.sine)])),
]  # fmt: skip


def _model_text(s: LoopSummary) -> list[list[str]]:
    d = s.design
    f = d.factorisation
    rows = [["G (true plant)", str(s.G)], ["Gp (primary model)", str(d.Gp)]]
    if not f.is_trivial:
        rows.append(["Gp_i (inverted part of Gp)", str(f.invertible)])
        if f.zeros.size:
            zs = ", ".join(f"{complex(z):.4g}" for z in f.zeros)
            rows.append(
                ["A (all-pass of the right-half-plane zeros)", f"{f.allpass}  (zeros {zs})"]
            )
        if f.delay:
            rows.append(["theta (dead time of Gp)", f"{f.delay:g} s"])
    rows.append(["Q (filter)", str(d.Q)])
    if d.delay:
        rows.append(["C = Q/((1 - Q A e^(-theta s)) Gp_i)", "not rational (the dead time): K is "
                     "realised with its delay, in the observer form"])  # fmt: skip
    elif f.is_trivial:
        rows.append(["C = Q/((1 - Q) Gp)", str(d.equivalent_controller)])
    else:
        rows.append(["C = Q/((1 - Q A) Gp_i)", str(d.equivalent_controller)])
    return rows


def _verdict_rows(s: LoopSummary) -> list[list[str]]:
    st, m, sg, b = s.stability, s.margins, s.small_gain, s.bound
    dm = _fmt(s.delay_margin, " s") + ("" if st.stable else " (the loop is unstable)")
    rows = [
        ["Theorem 1 (exact)", stability_word(st), st.reason],
        ["rightmost pole", _fmt(st.max_real_part, digits=6) + " (real part)",
         f"+- {_fmt(st.max_real_part_error, digits=2)}; {st.method}"],
        ["gain margin", _fmt(m.gain_margin) + f" ({_fmt(m.gain_margin_db, ' dB', 3)})",
         f"at {_fmt(m.phase_crossover, ' rad/s')}"],
        ["phase margin", _fmt(m.phase_margin, " deg"), f"at {_fmt(m.gain_crossover, ' rad/s')}"],
        ["delay margin", dm, "extra input delay that destabilises the loop"],
        ["modulus margin", _fmt(m.modulus_margin),
         f"min |1 + L|, at {_fmt(m.modulus_frequency, ' rad/s')}"],
        ["Theorem 2 (small gain)", "holds" if sg.proves_stability else "does not prove",
         sg.reason],
    ]  # fmt: skip
    if b is None:
        rows.append(["Theorem 3", "no bound", "the loop is unstable: ||P||_L1 is infinite"])
    else:
        zero = "yes" if b.constant_error_vanishes else f"no, P(0) = {b.P_dc:.3g}"
        rows.append(["Theorem 3", f"||P||_L1 = {b.P_L1:.6g}",
                     f"+- {b.tail_bound:.1e}; constant r - d leaves no error: {zero}"])  # fmt: skip
    for name, run in (("step", s.step), ("sine", s.sine)):
        if run.diverged:
            rows.append([f"{name} response", "DIVERGED", f"at t = {run.t[-1]:.3g} s"])
        else:
            rows.append([f"{name} response", f"max |e| = {run.max_abs():.4g}",
                         f"final |e| = {run.final_abs():.3g}"])  # fmt: skip
    return rows


def loop_document(s: LoopSummary, title: str) -> Document:
    """The report's content (numbers from *s* only), ready for Markdown and HTML.

    Parameters
    ----------
    s : LoopSummary
        The loop.
    title : str
        The title.

    Returns
    -------
    Document
        The report's content.
    """
    doc = Document(title)
    doc.heading("The loop")
    doc.table(["model", "transfer function"], _model_text(s))
    doc.paragraph(
        "AOD-DI is the internal-model-control (IMC) structure of Garcia and Morari (1982): "
        "u = Gp^-1 Q (r - y + Gp u). Theorem 1 is the exact closed-loop verdict; Theorem 2 "
        "(Corollary 1) is IMC's robust-stability test; Theorem 3 bounds the tracking error."
    )
    if not s.design.factorisation.is_trivial:
        doc.paragraph(
            "Gp has a dead time or right-half-plane zeros, which cannot be inverted. Beyond "
            "the paper (which asks for a minimum-phase, delay-free Gp), aodi factors it as "
            "Gp = Gp_i A e^(-theta s) (Morari and Zafiriou 1989, ch. 4), keeps the whole Gp in "
            "the internal model and inverts only Gp_i: u = Gp_i^-1 Q (r - y + Gp u). With "
            "G = Gp the output is y = A e^(-theta s) Q r. Theorems 1-3 below are their IMC "
            "generalisation: the characteristic equation 1 + Q Gp_i^-1 (G - Gp) = 0, the "
            "small-gain test sup |(G - Gp) Gp_i^-1 Q| < 1 and e = P (r - d) with "
            "P = (1 - Q A e^(-theta s)) / (1 + Q Gp_i^-1 (G - Gp))."
        )
    doc.heading("Verdicts")
    doc.table(["what", "result", "detail"], _verdict_rows(s))
    doc.heading("Figures")
    for stem, caption, _ in FIGURES:
        doc.figure(f"{stem}.png", caption)
    return doc


def write_loop_report(document: AnalysisDocument, out: Path, *, title: str) -> list[Path]:
    """Write the figures (PNG, SVG), ``report.md``, ``report.html`` and ``analysis.json``.

    Parameters
    ----------
    document : AnalysisDocument
        The file's name and the loop's summary, computed once (``analysis.json``).
    out : Path
        The report folder.
    title : str
        The report's title.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    NotADirectoryError
        If *out* exists and is not a folder (nothing is written).
    """
    s = document.summary
    return write_report(out, figures={stem: draw(s) for stem, _, draw in FIGURES},
                        document=loop_document(s, title),
                        data=("analysis.json", document))  # fmt: skip
