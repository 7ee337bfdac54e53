"""The documentation: every Python block of its pages runs, and the API reference covers every
public name.

The site itself is built by ``.ci/run`` (``python -m sphinx -W --keep-going``: a broken
internal link, a page outside every table of contents or a docstring that does not parse
fails it); here are the checks that need no build.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
from pathlib import Path

import pytest

import aodi

DOCS = Path(__file__).resolve().parents[1] / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
import aodi_api  # noqa: E402

PAGES = sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts
               and p.relative_to(DOCS).as_posix() != "reference/formats.md")  # fmt: skip


def _blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), re.S)


def test_the_pages_have_code_to_run():
    assert sum(len(_blocks(p)) for p in PAGES) >= 10
    assert len(list((DOCS / "examples").glob("plot_*.py"))) >= 8  # the gallery


@pytest.mark.parametrize("page", [p for p in PAGES if _blocks(p)],
                         ids=lambda p: p.relative_to(DOCS).as_posix())  # fmt: skip
def test_every_python_block_of_a_page_runs(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if page.name == "digital.md":  # its FMPy example loads the FMU its command writes
        from aodi.cli import main

        rohrs = str(DOCS.parent / "examples" / "rohrs.toml")
        assert main(["export", rohrs, "--ts", "0.001", "--fmu", "--out", "build/fmu"]) == 0
    if page.name == "library.md":  # its load() example reads what its command writes
        from aodi.cli import main

        rohrs = str(DOCS.parent / "examples" / "rohrs.toml")
        assert main(["analyze", rohrs, "-o", "rohrs.analysis.json"]) == 0
    namespace: dict[str, object] = {}  # the blocks of one page share it, as a reader would
    for i, block in enumerate(_blocks(page)):
        exec(compile(block, f"{page.name} (python block {i + 1})", "exec"), namespace)
    if page.name == "library.md":
        assert (tmp_path / "step.png").stat().st_size > 0
        assert namespace["pi_loop"].outputs == ("e", "u", "y")


def _public_modules() -> dict[str, list[str]]:
    """Every public module with an ``__all__`` and its names, found independently."""
    out = {"aodi": list(aodi.__all__)}
    for info in pkgutil.walk_packages(aodi.__path__, "aodi."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        mod = importlib.import_module(info.name)
        if getattr(mod, "__all__", None):
            out[info.name] = list(mod.__all__)
    return out


def test_the_reference_covers_every_public_name():
    pages = aodi_api.reference()
    modules = _public_modules()
    assert set(pages) == set(modules)
    documented = {f"{m}.{n}" for m, p in pages.items() for n in p.documented}
    for mod, names in modules.items():
        page = pages[mod]
        for name in names:
            if name in page.documented:
                continue
            if name in page.reexported:  # a link to where it is documented
                assert page.reexported[name] in documented, f"{mod}.{name}"
                continue
            obj = getattr(importlib.import_module(mod), name)
            assert getattr(obj, "__file__", None), f"{mod}.{name} has no reference page"
    # each class or function is documented once (autodoc would warn of duplicates)
    objects = [getattr(importlib.import_module(m), n) for m, p in pages.items()
               for n in p.documented]  # fmt: skip
    callables = [id(o) for o in objects if callable(o)]
    assert len(callables) == len(set(callables))


def test_the_gallery_saves_each_figure_once(tmp_path):
    # issue 28: the matplotlib scraper and aodi's both saved a pyplot figure; run the scrapers
    # as conf.py orders them on a block that leaves one pyplot and one pyplot-free figure, then
    # on a next block that makes none
    pytest.importorskip("sphinx_gallery")
    import aodi_gallery
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import ImagePathIterator, matplotlib_scraper

    conf_text = (DOCS / "conf.py").read_text()
    order = re.search(r'"image_scrapers": \((.*?)\)', conf_text).group(1)
    names = [n.strip().strip('"') for n in order.split(",") if n.strip()]
    scrapers = {"matplotlib": matplotlib_scraper,
                "aodi_gallery.figure_scraper": aodi_gallery.figure_scraper}  # fmt: skip
    images = ImagePathIterator(str(tmp_path / "sphx_glr_x_{0:03}.png"))
    fig, ax = plt.subplots()
    ax.plot([0, 1])
    own = Figure()
    own.add_subplot().plot([1, 0])
    block_vars = {"image_path_iterator": images, "example_globals": {"fig": fig, "own": own}}
    conf = {"src_dir": str(tmp_path), "matplotlib_animations": (False, None),
            "image_srcset": [], "builder_name": "html", "compress_images": ()}  # fmt: skip
    for _ in range(2):  # a second block: nothing new to show
        for name in names:
            scrapers[name](None, block_vars, conf)
    plt.close("all")
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "sphx_glr_x_001.png", "sphx_glr_x_002.png"]  # fmt: skip
