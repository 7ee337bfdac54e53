"""Sphinx configuration of the aodi documentation.

Build:  python -m sphinx -W --keep-going -b html docs docs/_build/html
(``pip install -e ".[docs]"``). The API pages are written from the modules'
``__all__`` at the start of the build (``_ext/aodi_api.py``), the CLI page from
the parser, the file formats from the schemas, the gallery by running its scripts.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import aodi  # noqa: E402

project = "aodi"
author = "the aodi developers"
copyright = "2026, the aodi developers"
release = version = aodi.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "sphinx-mathjax-offline",
    "aodi_api",
    "aodi_formats",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "examples/README.txt", "**/GALLERY_HEADER.rst"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# numpydoc: the docstrings' own sections; members are listed by autodoc
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections say the types, in words
autodoc_default_options = {"exclude-members": "__init__, __new__, model_config"}

sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    # aodi's scraper first: it leaves pyplot figures to the matplotlib scraper (which closes them)
    "image_scrapers": ("aodi_gallery.figure_scraper", "matplotlib"),
    "capture_repr": (),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "abort_on_example_error": True,
}

html_theme = "pydata_sphinx_theme"
html_title = f"aodi {release}"
html_static_path = ["_static"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
