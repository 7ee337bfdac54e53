"""Every public name of ``aodi`` has a numpydoc docstring (parsed by numpydoc itself)."""

from __future__ import annotations

import inspect

import pytest
from numpydoc.docscrape import NumpyDocString

import aodi

PUBLIC = [n for n in aodi.__all__ if n != "__version__"]


def _documented(doc: NumpyDocString) -> set[str]:
    names: set[str] = set()
    for p in doc["Parameters"]:
        names.update(x.strip().lstrip("*") for x in p.name.split(","))
    return names


@pytest.mark.parametrize("name", PUBLIC)
def test_public_name_has_numpydoc_sections(name):
    obj = getattr(aodi, name)
    text = inspect.getdoc(obj)
    assert text, f"{name} has no docstring"
    doc = NumpyDocString(text)
    assert doc["Summary"], f"{name}: no summary line"
    if inspect.isclass(obj) and issubclass(obj, BaseException | Warning):
        return  # an exception: its summary says when it is raised
    params = [
        p.name
        for p in inspect.signature(obj).parameters.values()
        if p.name != "self" and p.kind is not inspect.Parameter.VAR_POSITIONAL
    ]
    missing = [p for p in params if p not in _documented(doc)]
    assert not missing, f"{name}: parameters without a Parameters entry: {missing}"
    if not inspect.isclass(obj):
        assert doc["Returns"] or doc["Yields"], f"{name}: no Returns section"


def test_every_public_name_is_exported():
    assert sorted(set(aodi.__all__)) == sorted(aodi.__all__)
    for name in aodi.__all__:
        assert hasattr(aodi, name)
