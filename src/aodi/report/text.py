"""Numbers as text, for every report (one formatting rule each); a system's text is its
``str()`` (:meth:`aodi.models.TransferFunction.text`).

>>> number_text(None), number_text(float("inf")), number_text(0.123456, " s")
('none', 'infinite', '0.1235 s')
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analysis import StabilityVerdict
from ..deploy.export import ExportResult
from ..deploy.fmu import FMUExport
from ..summary import LoopSummary

if TYPE_CHECKING:
    from .schema import RobustDocument

__all__ = [
    "export_lines",
    "fmu_lines",
    "number_text",
    "robust_lines",
    "stability_word",
    "verdict_lines",
]


def number_text(x: float | None, unit: str = "", digits: int = 4) -> str:
    """``x`` to *digits* significant digits with *unit*; ``none`` for None, ``infinite`` for inf.

    Parameters
    ----------
    x : float or None
        The number.
    unit : str, optional
        Appended unit.
    digits : int, optional
        Significant digits.

    Returns
    -------
    str
        The text.
    """
    if x is None:
        return "none"
    return f"{x:.{digits}g}{unit}" if np.isfinite(x) else "infinite"


def stability_word(v: StabilityVerdict) -> str:
    """``stable``, ``marginal`` (a pole on the axis: not asymptotically stable) or ``UNSTABLE``.

    Parameters
    ----------
    v : StabilityVerdict
        Theorem 1's verdict (its ``stable`` and ``marginal`` flags decide).

    Returns
    -------
    str
        The word.
    """
    return "stable" if v.stable else "marginal" if v.marginal else "UNSTABLE"


def _at(w: float | None, kind: str) -> str:
    return f"at {w:.4g} rad/s" if w is not None else f"(no {kind} crossover)"


def verdict_lines(s: LoopSummary) -> list[str]:
    """The verdicts of one loop as lines of text (what ``aodi analyze`` prints).

    Parameters
    ----------
    s : LoopSummary
        The loop.

    Returns
    -------
    list of str
        One line per verdict.
    """
    sg, st, m, b = s.small_gain, s.stability, s.margins, s.bound
    dm = f"{s.delay_margin:.4g} s" + ("" if st.stable else " (the loop is already unstable)")
    f = s.design.factorisation
    lines = [] if f.is_trivial else [
        f"IMC factorisation Gp = Gp_i A e^(-theta s), only Gp_i inverted: {f.text()}"
    ]  # fmt: skip
    lines += [
        f"Theorem 2 (small gain): {sg.reason}",
        f"Theorem 1 (exact, {st.method}): {stability_word(st).upper()}: {st.reason}",
        f"  margins: gain {m.gain_margin:.4g} {_at(m.phase_crossover, 'phase')} "
        f"({m.gain_margin_db:.3g} dB), phase {m.phase_margin:.4g} deg "
        f"{_at(m.gain_crossover, 'gain')}, delay margin {dm}",
    ]
    if b is None:
        lines.append("Theorem 3: no bound (the loop is unstable, ||P||_L1 is infinite)")
    else:
        zero = "e -> 0" if b.constant_error_vanishes else f"e -> {b.P_dc:.3g} (r - d)"
        lines.append(
            f"Theorem 3: ||P||_L1 = {b.P_L1:.6g}, so ||e||_inf <= {b.P_L1:.4g} ||r - d||_inf; "
            f"constant r - d: {zero}"
        )
    for name, sim in (("step", s.step), ("sine", s.sine)):
        if sim.diverged:
            lines.append(f"{name} response: DIVERGED at t = {sim.t[-1]:.3g} s")
        else:
            lines.append(
                f"{name} response: max |e| = {sim.max_abs():.4g}, final |e| = {sim.final_abs():.3g}"
            )
    return lines


def export_lines(res: ExportResult, files: Sequence[Path]) -> list[str]:
    """What ``aodi export`` prints: the controller, the sampled-data verdict, the files.

    Parameters
    ----------
    res : ExportResult
        The export.
    files : sequence of Path
        The files written.

    Returns
    -------
    list of str
        One line per item.
    """
    c, v = res.controller, res.verdict
    delay = ", one sample computation delay" if c.computation_delay else ""
    line = (f" and a delay line of {c.line_length} samples (the internal model's dead time)"
            if c.line_length else "")  # fmt: skip
    lines = [f"controller: {c.n_states} states{line}, Ts = {c.ts:g} s, method {c.method}{delay}"]
    if v is None:
        lines.append("sampled-data verdict: not available (" + "; ".join(res.notes[:1]) + ")")
    else:
        best = res.max_stable_ts
        lo, hi = res.ts_range
        span = "none" if best is None else f"{best:.4g} s"
        lines.append(f"sampled loop with the file's plant: {'STABLE' if v.stable else 'UNSTABLE'}"
                     f", spectral radius {v.spectral_radius:.6f}; largest stable Ts in "
                     f"[{lo:g}, {hi:g}] s: {span}")  # fmt: skip
    if res.verification is not None:
        lines.append("C verified: " + res.verification.summary())
    lines += [f"note: {n}" for n in res.notes if v is not None or n != res.notes[0]]
    lines.append("wrote " + ", ".join(str(f) for f in files))
    return lines


def fmu_lines(res: FMUExport) -> list[str]:
    """What ``aodi export --fmu`` prints: the export's lines, FMPy's verdicts, the file.

    Parameters
    ----------
    res : FMUExport
        The FMU export.

    Returns
    -------
    list of str
        One line per item.
    """
    lines = export_lines(res.export, [])[:-1]  # without the C files' "wrote"
    for name, v in (("Ts", res.at_ts), ("2.5 Ts", res.at_non_integer)):
        problems = "; ".join(v.problems) if v.problems else "no problem"
        same = ("equal to RuntimeController to the bit" if v.max_abs_diff == 0.0
                else f"DIFFERS from RuntimeController by {v.max_abs_diff:.3g}")  # fmt: skip
        lines.append(f"FMU (FMI {res.version}.0) at a communication step of {name}: FMPy "
                     f"validate_fmu: {problems}; simulate_fmu over {v.steps} steps ({v.saturated} "
                     f"samples saturated, {v.held} NaN inputs held): {same}")  # fmt: skip
    lines.append(f"wrote {res.path}")
    return lines


def robust_lines(document: RobustDocument) -> list[str]:
    """What ``aodi robust`` prints: the bracket, the verdict on the box, the worst plant.

    Parameters
    ----------
    document : RobustDocument
        The certified margin and its box.

    Returns
    -------
    list of str
        The lines.
    """
    m = document.margin
    upper = "inf" if math.isinf(m.upper) else f"{m.upper:.6g}"
    lines = [
        f"robust stability margin in [{m.lower:.6g}, {upper}] "
        f"({'certified' if m.certified else 'not certified to rtol'}, rtol {m.rtol:g})",
        (
            "every plant of the box is stable (margin > 1)"
            if m.robustly_stable
            else "the box holds unstable plants (margin < 1)"
            if m.upper < 1
            else "the box is at its limit (the margin brackets 1)"
        ),
        m.reason,
    ]
    if m.worst is not None:
        omega = "infinity" if m.omega is None or math.isinf(m.omega) else f"{m.omega:.6g} rad/s"
        worst = ", ".join(f"{k} = {v:.6g}" for k, v in m.worst.items())
        lines.append(f"destabilising plant: {worst} (a mode on the axis at {omega})")
    return lines
