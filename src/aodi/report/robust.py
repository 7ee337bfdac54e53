"""The report of ``aodi robust --out``: the certified boundary, the bracket, robust.json.

Every number comes from the :class:`~aodi.report.schema.RobustDocument` and the
:class:`~aodi.robust.boundary.Boundary` (computed once); nothing here certifies anything.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..robust.boundary import Boundary
from . import plotting
from .document import Document
from .files import write_report
from .schema import RobustDocument
from .text import robust_lines

__all__ = ["robust_document", "write_robust_report"]


def robust_document(document: RobustDocument, boundary: Boundary) -> Document:
    """The report's content: the box, the bracket, the destabilising plant, the boundary.

    Parameters
    ----------
    document : RobustDocument
        The certified margin and its box.
    boundary : Boundary
        The rays' brackets over two parameters.

    Returns
    -------
    Document
        The report.
    """
    m = document.margin
    doc = Document(f"Robust stability of {Path(document.config).name}")
    doc.paragraph(" ".join(robust_lines(document)))
    doc.heading("The box")
    doc.table(["parameter", "low", "nominal", "high"],
              [[n, f"{lo:.6g}", f"{nom:.6g}", f"{hi:.6g}"]
               for n, (lo, nom, hi) in document.parameters.items()])  # fmt: skip
    doc.heading("The margin")
    upper = "inf" if math.isinf(m.upper) else f"{m.upper:.6g}"
    doc.table(["quantity", "value"], [
        ["certified lower bound (every plant of the box scaled by it is stable)", f"{m.lower:.6g}"],
        ["upper bound (a plant of the box scaled by it is unstable)", upper],
        ["critical frequency", "-" if m.omega is None else f"{m.omega:.6g} rad/s"],
        ["sub-boxes evaluated", str(m.boxes)],
    ])  # fmt: skip
    doc.paragraph("How it is certified: the family's characteristic function is bounded on "
                  "every sub-box of the scaled box and every frequency interval with "
                  "outward-rounded ball arithmetic (python-flint); a scaling is certified when "
                  "every piece's bound leaves out 0, so that no mode can cross the imaginary "
                  "axis (or arrive from infinity) as the plant moves from the stable nominal "
                  "one. The upper bound is a plant the exact verdict finds unstable.")  # fmt: skip
    x, y = boundary.names
    doc.heading("Figures")
    doc.figure("boundary.png", f"The stability boundary over {x} and {y}, the other parameters "
               f"at their nominal values: along {len(boundary.angles)} rays from the nominal "
               "point, each marked point certified stable (between rays, a chord); the box and "
               "the box scaled by the certified margin")  # fmt: skip
    return doc


def write_robust_report(
    document: RobustDocument, boundary: Boundary, out: Path, *, worst: str | None = None
) -> list[Path]:
    """Write ``boundary.png``/``.svg``, ``report.md``, ``report.html`` and ``robust.json``.

    Parameters
    ----------
    document : RobustDocument
        What ``robust.json`` holds: the file, the box and the certified margin.
    boundary : Boundary
        The boundary drawn in ``boundary.png``.
    out : Path
        The folder.
    worst : str, optional
        The destabilising plant as an analysis file (``worst.toml``: ``aodi analyze``
        reproduces its verdict).

    Returns
    -------
    list of Path
        The files written.
    """
    fig = plotting.plot_robust_boundary(boundary, document.parameters, document.margin)
    return write_report(out, figures={"boundary": fig},
                        document=robust_document(document, boundary),
                        data=("robust.json", document),
                        texts=None if worst is None else {"worst.toml": worst})  # fmt: skip
