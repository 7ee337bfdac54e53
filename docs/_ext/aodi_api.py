"""The API reference, generated from every module's ``__all__`` (nothing typed by hand).

:func:`reference` maps each public module to the names it documents: a class or
function on the page of the module that defines it (its ``__module__``, when that
module lists it), a constant on the page of each module that lists it; a name a
module only re-exports is listed there as a link to its page. The Sphinx hook
writes one page a module under ``reference/api/`` before the build reads them;
``tests/test_docs.py`` checks that every name of every ``__all__`` is covered.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class ModulePage:
    """What one module's reference page holds."""

    name: str
    documented: list[str] = field(default_factory=list)  # autodoc'ed here
    reexported: dict[str, str] = field(default_factory=dict)  # name -> canonical "mod.name"


def _modules() -> list[Any]:
    import aodi

    mods = [aodi]
    for info in pkgutil.walk_packages(aodi.__path__, "aodi."):
        if info.name.split(".")[-1].startswith("_"):
            continue  # private modules (the compiled cores) are described in their users
        mods.append(importlib.import_module(info.name))
    return [m for m in mods if getattr(m, "__all__", None)]


def reference() -> dict[str, ModulePage]:
    """Every public module (with an ``__all__``) and what its page documents.

    Returns
    -------
    dict of str to ModulePage
        By module name, in package order.
    """
    mods = _modules()
    listed = {m.__name__: set(m.__all__) for m in mods}
    canonical: dict[int, str] = {}
    for m in mods:  # a class or function: its defining module if that one lists it
        for name in m.__all__:
            obj = getattr(m, name)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                home = obj.__module__
                if name in listed.get(home, set()):
                    canonical.setdefault(id(obj), f"{home}.{name}")
    for m in mods:  # else the first module (in package order) that lists it
        for name in m.__all__:
            obj = getattr(m, name)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                canonical.setdefault(id(obj), f"{m.__name__}.{name}")
    pages = {}
    for m in mods:
        page = ModulePage(m.__name__)
        for name in sorted(m.__all__):
            obj = getattr(m, name)
            if inspect.ismodule(obj):
                continue  # a submodule listed in __all__ has its own page
            if inspect.isclass(obj) or inspect.isfunction(obj):
                target = canonical[id(obj)]
                if target == f"{m.__name__}.{name}":
                    page.documented.append(name)
                else:
                    page.reexported[name] = target
            else:
                page.documented.append(name)
        pages[m.__name__] = page
    return pages


def _kind(obj: Any) -> str:
    if inspect.isclass(obj):
        return "autoclass"
    if inspect.isfunction(obj):
        return "autofunction"
    return "autodata"


def write_pages(folder: Path) -> list[str]:
    """Write ``folder/MODULE.rst`` for every public module; returns the module names."""
    folder.mkdir(parents=True, exist_ok=True)
    pages = reference()
    for name, page in pages.items():
        mod = importlib.import_module(name)
        lines = [name, "=" * len(name), "", f".. automodule:: {name}", "   :no-members:", ""]
        if page.reexported:
            lines += ["Also available here (documented where they are defined):", ""]
            lines += [f"- ``{n}``: :py:obj:`{t}`" for n, t in sorted(page.reexported.items())]
            lines.append("")
        for member in page.documented:
            obj = getattr(mod, member)
            lines.append(f".. {_kind(obj)}:: {name}.{member}")
            if inspect.isclass(obj):
                lines.append("   :members:")
            lines.append("")
        text = "\n".join(lines)
        path = folder / f"{name}.rst"
        if not path.exists() or path.read_text() != text:  # unchanged pages keep their mtime
            path.write_text(text)
    return list(pages)


def setup(app: Any) -> dict[str, Any]:
    """Sphinx extension: write the API pages when the builder starts."""

    def generate(app: Any) -> None:
        write_pages(Path(app.srcdir) / "reference" / "api")

    app.connect("builder-inited", generate)
    return {"parallel_read_safe": True, "version": "1"}
