"""The round trip every JSON document must survive (issue 28): load it, write it again, same
text."""

from __future__ import annotations

import json
from typing import Any

from aodi.report.schema import KINDS
from aodi.report.serialize import dumps, load


def assert_round_trip(text: str, kind: str) -> Any:
    """Load the document *text* of *kind* and check that writing it again gives *text*.

    Returns the loaded (typed) result.
    """
    data = json.loads(text)
    assert next(iter(data)) == "schema" and data["schema"] == KINDS[kind].id, data.get("schema")
    obj = load(data)
    assert type(obj) is KINDS[kind].root
    assert dumps(obj) == text.strip(), f"{kind}: writing the loaded document changed it"
    return obj
