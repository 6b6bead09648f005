"""Strict JSON text (app/core/jsontext.py): what it refuses, and where it says the fault is."""

from __future__ import annotations

import json
import math

import pytest

from app.core.jsontext import JSONTextError, loads


def test_values_as_json_loads():
    text = '{"a": [1, 2.5, "\\u00e9\\ud83d\\ude00", true, null], "b": {"c": -1e-3}}'
    assert loads(text) == json.loads(text)
    assert loads(text.encode()) == json.loads(text)
    assert math.isnan(loads(b"NaN")) and loads(b"[1e999]") == [math.inf]


@pytest.mark.parametrize(
    "raw, kind, text",
    [
        (b'{"a": "\\ud800"}', "json_invalid", "surrogate"),  # lone surrogate escape
        ('"\ud800"', "json_invalid", "not UTF-8 text"),  # lone surrogate character
        (b'{"a": "\xff\xfe"}', "json_invalid", "not UTF-8 text"),
        (b"\xff\xfe{}", "json_invalid", "not UTF-8 text"),  # outside a string too
        (b"[" * 300 + b"]" * 300, "too_deep", "nested too deeply"),
        (b'{"a": 1,}', "json_invalid", "trailing comma"),
        (b"", "json_invalid", "EOF"),
    ],
)
def test_refused(raw, kind, text):
    with pytest.raises(JSONTextError, match=text) as err:
        loads(raw)
    assert err.value.kind == kind


@pytest.mark.parametrize(
    "raw",
    ['{"é": x}', '{"é": x}'.encode(), '[1,\n "ü", x]', b'{"a":\n "\xc3"}'],
)
def test_position_counts_characters_as_json_loads_does(raw):
    # json.loads (on the text decoded by hand) says where the fault is in characters
    text = raw.decode("utf-8", "replace") if isinstance(raw, bytes) else raw
    with pytest.raises(JSONTextError) as err:
        loads(raw)
    if "\ufffd" in text:  # not UTF-8: the first undecodable byte, by hand
        pos = text.index("\ufffd")
    else:
        with pytest.raises(json.JSONDecodeError) as ref:
            json.loads(text)
        pos = ref.value.pos
    line = text.count("\n", 0, pos) + 1
    column = pos - (text.rfind("\n", 0, pos) + 1) + 1
    assert (err.value.pos, err.value.line, err.value.column) == (pos, line, column)
