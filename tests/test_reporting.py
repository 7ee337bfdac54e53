import math

import numpy as np
import pytest

from aodi.report.serialize import poles_json, to_jsonable
from aodi.reporting import Claim, markdown_table


def test_json_is_strict():
    assert to_jsonable({"a": np.float64(1.5), "b": math.inf, "c": np.array([1, 2])}) == {
        "a": 1.5,
        "b": None,
        "c": [1, 2],
    }
    with pytest.raises(ValueError, match="NaN"):
        to_jsonable({"x": [1.0, math.nan]})


def test_claims_and_tables():
    with pytest.raises(ValueError):
        Claim("X", "s", "maybe", "e")  # type: ignore[arg-type]
    table = markdown_table(["a|b", "c"], [("1", "2|3")])
    assert table.splitlines()[0] == "| a\\|b | c |"
    assert "2\\|3" in table
    assert poles_json([-1 + 2j, -3, -1 - 2j]) == [[-3.0, 0.0], [-1.0, -2.0], [-1.0, 2.0]]
