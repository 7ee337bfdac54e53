"""The files of a report: figures and documents, in a folder written all at once.

:func:`write_folder` lets a writer fill a temporary folder beside the target
and moves the files into place only when the writer has finished, so an
error never leaves a half-written folder behind. Every folder aodi writes
(reports, reproductions, campaign reports, exported C) goes through it.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .document import Document
from .serialize import write_json

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["save_figure", "write_document", "write_files", "write_folder", "write_report"]


def write_folder(out: Path, fill: Callable[[Path], None]) -> list[Path]:
    """Run ``fill(tmp)`` on a fresh temporary folder, then move its files into *out*.

    Parameters
    ----------
    out : Path
        The report folder; created if missing. Files already in it and not
        written by *fill* are left alone.
    fill : callable
        Writes every file of the report into the folder it is given.

    Returns
    -------
    list of Path
        The files written into *out*, sorted.

    Raises
    ------
    NotADirectoryError
        If *out* exists and is not a folder (nothing is written).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(20, "exists and is not a folder", str(out))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    try:
        fill(tmp)
        out.mkdir(exist_ok=True)
        written = []
        for f in sorted(tmp.iterdir()):
            target = out / f.name
            f.replace(target)
            written.append(target)
        return written
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_files(out: Path, files: Mapping[str, str]) -> list[Path]:
    """Write text files (name and content) into *out*, all at once (:func:`write_folder`).

    Parameters
    ----------
    out : Path
        The folder.
    files : mapping of str to str
        File name and text.

    Returns
    -------
    list of Path
        The files written, sorted.
    """

    def fill(folder: Path) -> None:
        for name, text in files.items():
            (folder / name).write_text(text)

    return write_folder(out, fill)


def save_figure(fig: Figure, folder: Path, stem: str, *, dpi: int = 110, svg: bool = True) -> None:
    """Save *fig* as ``stem.png`` (for the reports) and ``stem.svg`` (for print) in *folder*.

    The layout is computed once, for the PNG, and kept for the SVG.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    folder : Path
        Where to write.
    stem : str
        File name without extension.
    dpi : int, optional
        Resolution of the PNG.
    svg : bool, optional
        Also write the SVG.

    Returns
    -------
    None
        The files are written.
    """
    fig.savefig(folder / f"{stem}.png", dpi=dpi)
    if svg:
        fig.set_layout_engine("none")  # the positions found for the PNG stay
        fig.savefig(folder / f"{stem}.svg")


def write_document(folder: Path, doc: Document, stem: str = "report") -> None:
    """Write ``stem.md`` and the self-contained ``stem.html`` (figures read from *folder*).

    Parameters
    ----------
    folder : Path
        Where to write (the figures must be there already).
    doc : Document
        The content.
    stem : str, optional
        File name without extension.

    Returns
    -------
    None
        The files are written.
    """
    (folder / f"{stem}.md").write_text(doc.markdown())
    (folder / f"{stem}.html").write_text(doc.html(folder))


def write_report(
    out: Path,
    *,
    figures: Mapping[str, Figure],
    document: Document,
    data: tuple[str, Any],
    svg: bool = True,
    dpi: int = 110,
    texts: Mapping[str, str] | None = None,
) -> list[Path]:
    """A report's folder, all at once: its figures, ``report.md``/``report.html``, its JSON.

    Every report aodi writes (an analysis, a campaign, a comparison, a batch, a
    reproduction) is this: the figures first (the HTML embeds them), then the
    document, the JSON document and any other text files.

    Parameters
    ----------
    out : Path
        The folder (refused if it exists and is not a folder).
    figures : mapping of str to Figure
        File stem and figure (:func:`save_figure`).
    document : Document
        The report.
    data : tuple of (str, object)
        The JSON document's file name and the document (:func:`~aodi.report.serialize.write_json`).
    svg : bool, optional
        Also write each figure as SVG.
    dpi : int, optional
        Resolution of the PNGs.
    texts : mapping of str to str, optional
        Further files (name and text), such as a campaign's ``worst.toml``.

    Returns
    -------
    list of Path
        The files written.
    """

    def fill(folder: Path) -> None:
        for stem, fig in figures.items():
            save_figure(fig, folder, stem, dpi=dpi, svg=svg)
        write_document(folder, document)
        write_json(folder / data[0], data[1])
        for name, text in (texts or {}).items():
            (folder / name).write_text(text)

    return write_folder(out, fill)
