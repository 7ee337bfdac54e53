"""A sphinx-gallery image scraper for aodi's figures.

``aodi.report.plotting`` builds :class:`matplotlib.figure.Figure` objects without pyplot (no
global state), which sphinx-gallery's own matplotlib scraper does not see. This scraper
saves every Figure that a code block of an example left in a variable and that no earlier
block has shown; pyplot figures are left to the matplotlib scraper.

It runs before the matplotlib scraper (``conf.py``): that one closes the pyplot figures it
saves, after which a closed pyplot figure has no manager and looked like one of aodi's, so
that each was shown twice. A figure with a manager is now marked as seen, and never saved
here, in this block or a later one.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure
from sphinx_gallery.scrapers import figure_rst


def figure_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Save the new :class:`~matplotlib.figure.Figure` objects of the example's globals."""
    shown = block_vars.setdefault("aodi_shown", set())
    images = []
    for value in list(block_vars["example_globals"].values()):
        if not isinstance(value, Figure) or id(value) in shown:
            continue
        shown.add(id(value))  # a pyplot figure (it has a manager) is the matplotlib scraper's
        if value.canvas.manager is None:
            path = next(block_vars["image_path_iterator"])
            value.savefig(path, dpi=90)
            images.append(path)
    return figure_rst(images, gallery_conf["src_dir"])
