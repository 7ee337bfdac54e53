"""Results in a notebook: compact HTML tables (``_repr_html_``), the key figure inline.

A view like the others of this package: it reads the result types and renders
them; the results themselves know nothing of HTML. :func:`install` gives each
type its ``_repr_html_`` (Jupyter's display hook) and runs when :mod:`aodi`
is imported; matplotlib is imported only when a figure is drawn.

* :class:`~aodi.summary.LoopSummary`: every verdict, and its Bode plot (SVG);
* :class:`~aodi.analysis.StabilityVerdict`, :class:`~aodi.analysis.SmallGainResult`,
  :class:`~aodi.analysis.Margins`, :class:`~aodi.analysis.TrackingBound`: their numbers;
* :class:`~aodi.controller.AODIDesign`: Gp, Q and Gp's factorisation.

>>> from aodi.models import TransferFunction
>>> from aodi.controller import AODIDesign
>>> html = design_html(AODIDesign.from_eps(TransferFunction([1.0], [1.0, 1.0]), 0.1))
>>> html.startswith("<table") and "Q(s)" in html
True
"""

from __future__ import annotations

import html
import io
from collections.abc import Callable, Sequence
from typing import Any

from ..analysis import Margins, SmallGainResult, StabilityVerdict, TrackingBound
from ..controller import AODIDesign
from ..summary import LoopSummary

__all__ = [
    "bound_html",
    "design_html",
    "install",
    "margins_html",
    "small_gain_html",
    "stability_html",
    "summary_html",
]

_STYLE = "border-collapse:collapse;font-size:90%"
_GOOD, _BAD, _WARN = "#2e7d32", "#c62828", "#ef6c00"


def _num(x: float | None, unit: str = "", digits: int = 4) -> str:
    from .text import number_text

    return number_text(x, unit, digits)


def _table(title: str, rows: Sequence[tuple[str, str, str]]) -> str:
    """A two-column table under a caption; each row ``(name, value, colour or "")``."""
    out = [f'<table style="{_STYLE}"><caption style="text-align:left;font-weight:bold">'
           f"{html.escape(title)}</caption>"]  # fmt: skip
    for name, value, colour in rows:
        style = f' style="color:{colour};font-weight:bold"' if colour else ""
        cell = '<td style="text-align:left;padding-right:1em">'
        value_cell = f'<td style="text-align:left"{style}>{html.escape(value)}</td>'
        out.append(f"<tr>{cell}{html.escape(name)}</td>{value_cell}</tr>")
    out.append("</table>")
    return "".join(out)


def _stability_rows(v: StabilityVerdict) -> list[tuple[str, str, str]]:
    from .text import stability_word

    word = stability_word(v)
    rows = [("Theorem 1 (exact)", word, _GOOD if v.stable else _BAD),
            ("method", v.method, "")]  # fmt: skip
    if v.rightmost is not None:
        err = f" +- {_num(v.max_real_part_error, digits=2)}" if v.max_real_part_error else ""
        z = complex(v.rightmost)
        rows.append(("rightmost pole", f"{z.real:.6g}{z.imag:+.6g}j{err}", ""))
    if v.unstable_poles:
        rows.append(("unstable poles", str(v.unstable_poles), _BAD))
    rows.append(("why", v.reason, ""))
    return rows


def stability_html(v: StabilityVerdict) -> str:
    """Theorem 1's verdict as an HTML table.

    Parameters
    ----------
    v : StabilityVerdict
        The verdict.

    Returns
    -------
    str
        The table.
    """
    return _table("closed-loop stability", _stability_rows(v))


def _small_gain_rows(r: SmallGainResult) -> list[tuple[str, str, str]]:
    colour = (_GOOD if r.holds else _WARN) if r.applicable else _WARN
    return [("Theorem 2 peak", f"{_num(r.peak)} at w = {_num(r.omega, ' rad/s')}", colour),
            ("holds (< 1)", str(bool(r.holds)), ""),
            ("applies (G stable)", str(bool(r.applicable)), ""),
            ("why", r.reason, "")]  # fmt: skip


def small_gain_html(r: SmallGainResult) -> str:
    """Theorem 2's peak as an HTML table.

    Parameters
    ----------
    r : SmallGainResult
        The small-gain result.

    Returns
    -------
    str
        The table.
    """
    return _table("small gain (Theorem 2)", _small_gain_rows(r))


def _at(w: float | None) -> str:
    return "" if w is None else f" at {_num(w, ' rad/s')}"


def _margin_rows(m: Margins, delay_margin: float | None = None) -> list[tuple[str, str, str]]:
    dm = m.delay_margin if delay_margin is None else delay_margin
    return [("gain margin", f"{_num(m.gain_margin_db, ' dB')}{_at(m.phase_crossover)}", ""),
            ("phase margin", f"{_num(m.phase_margin, ' deg')}{_at(m.gain_crossover)}", ""),
            ("delay margin", _num(dm, " s"), ""),
            ("modulus margin", f"{_num(m.modulus_margin)}{_at(m.modulus_frequency)}",
             "")]  # fmt: skip


def margins_html(m: Margins) -> str:
    """The margins as an HTML table.

    Parameters
    ----------
    m : Margins
        The margins.

    Returns
    -------
    str
        The table.
    """
    return _table("margins of L = C G", _margin_rows(m))


def _bound_rows(b: TrackingBound | None) -> list[tuple[str, str, str]]:
    if b is None:
        return [("Theorem 3 bound", "none (the loop is unstable)", _BAD)]
    text = f"||e|| <= {_num(b.P_L1)} ||r - d|| (+- {_num(b.tail_bound, digits=2)})"
    return [("Theorem 3 bound", text, _GOOD), ("|P(0)|", _num(b.P_dc), "")]


def bound_html(b: TrackingBound) -> str:
    """Theorem 3's bound as an HTML table.

    Parameters
    ----------
    b : TrackingBound
        The bound.

    Returns
    -------
    str
        The table.
    """
    return _table("tracking-error bound (Theorem 3)", _bound_rows(b))


def design_html(d: AODIDesign) -> str:
    """The design (Gp, Q and Gp's factorisation where it is not trivial) as an HTML table.

    Parameters
    ----------
    d : AODIDesign
        The design.

    Returns
    -------
    str
        The table.
    """
    rows = [("Gp(s)", str(d.Gp), ""), ("Q(s)", str(d.Q), "")]
    f = d.factorisation
    if not f.is_trivial:
        rows += [("inverted part Gp_i", str(f.invertible), ""), ("all-pass A", str(f.allpass), ""),
                 ("dead time theta", _num(f.delay, " s"), "")]  # fmt: skip
    return _table("AOD-DI design", rows)


def _svg(fig: Any) -> str:
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    with plt.rc_context({"svg.hashsalt": "aodi"}):  # the same SVG for the same figure
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = buf.getvalue()
    return text[text.index("<svg") :]


def summary_html(s: LoopSummary, *, figure: bool = True) -> str:
    """Every verdict of a loop as one HTML table, and its Bode plot with the margins (SVG).

    Parameters
    ----------
    s : LoopSummary
        The loop's summary.
    figure : bool, optional
        Include the Bode plot.

    Returns
    -------
    str
        The HTML.
    """
    rows = [("G(s)", str(s.G), ""), ("Gp(s)", str(s.design.Gp), ""), ("Q(s)", str(s.design.Q), "")]
    rows += _stability_rows(s.stability) + _small_gain_rows(s.small_gain)
    rows += _bound_rows(s.bound) + _margin_rows(s.margins, s.delay_margin)
    for name, res in (("step", s.step), ("sine", s.sine)):
        value = "diverges" if res.diverged else _num(res.max_abs())
        rows.append((f"{name} response: max |e|", value, _BAD if res.diverged else ""))
    table = _table("AOD-DI loop", rows)
    if not figure:
        return table
    from .plotting import plot_bode

    bode = _svg(plot_bode(s.curves, s.margins, title="Bode of L = C G"))
    box = '<div style="display:flex;gap:1em;align-items:flex-start">'
    return f'{box}{table}<div style="max-width:34em">{bode}</div></div>'


_RENDERERS: tuple[tuple[type[Any], Callable[[Any], str]], ...] = (
    (LoopSummary, summary_html),
    (StabilityVerdict, stability_html),
    (SmallGainResult, small_gain_html),
    (Margins, margins_html),
    (TrackingBound, bound_html),
    (AODIDesign, design_html),
)


def install() -> None:
    """Give each result type its ``_repr_html_`` (what Jupyter displays).

    Returns
    -------
    None
        The types are changed in place.
    """
    for cls, render in _RENDERERS:
        cls._repr_html_ = render
