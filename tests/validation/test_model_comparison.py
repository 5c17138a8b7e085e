"""validation/model_comparison.py: a comparison's result as it reads (JSON without
non-finite numbers, one line per item, Markdown cells), names from files escaped."""

from __future__ import annotations

import json
import math

from mtr_dyn.validation.model_comparison import escaped, jsonable, markdown_cell


def test_jsonable_writes_no_non_finite_number():
    doc = jsonable({"a": [1.0, math.inf, -math.inf], "b": {"c": math.nan}, "d": "x"})
    assert doc == {"a": [1.0, "inf", "-inf"], "b": {"c": "nan"}, "d": "x"}
    json.dumps(doc, allow_nan=False)  # raises on any inf or nan left


def test_a_name_cannot_start_a_line_or_markup():
    name = "j1\n\x1b[31mFAIL | **x**"
    assert "\n" not in escaped(name) and "\x1b" not in escaped(name)
    cell = markdown_cell(name)
    assert "\n" not in cell and " | " not in cell and "**" not in cell
    assert cell.startswith("j1\\\\n")  # the line break shown as its escape, then escaped
