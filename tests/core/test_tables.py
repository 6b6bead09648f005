"""Result tables (app/core/tables.py): shapes and cells, by hand."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from app.core.tables import cell, flatten, item_table, scalar_table, series_table


def _read(table) -> list[list[str]]:
    return list(csv.reader(io.StringIO(table.csv())))


def test_cells():
    assert [cell(v) for v in (None, "a,b", True, np.bool_(False), 3, 0.1, math.nan)] == [
        "",
        "a,b",
        "True",
        "False",
        "3",
        "0.1",
        "nan",
    ]
    assert cell(np.float64(1 / 3)) == repr(1 / 3) and float(cell(1e-17)) == 1e-17
    assert cell(-math.inf) == "-inf"


def test_series_of_scalars_vectors_and_lists_of_vectors():
    table = series_table(
        {
            "t": [0.0, 0.5],
            "com": [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
            "feet": [[[1, 2], [3, 4]], [[5, 6], [7, 8]]],
            "stance": [[True, None], [False, True]],
        }
    )
    assert table.columns == [
        "t",
        "com[0]",
        "com[1]",
        "com[2]",
        "feet[0][0]",
        "feet[0][1]",
        "feet[1][0]",
        "feet[1][1]",
        "stance[0]",
        "stance[1]",
    ]
    assert _read(table)[1:] == [
        ["0.0", "1.0", "2.0", "3.0", "1", "2", "3", "4", "True", ""],
        ["0.5", "4.0", "5.0", "6.0", "5", "6", "7", "8", "False", "True"],
    ]


def test_series_of_dicts_and_empty_and_unequal():
    table = series_table({"t": [0.0, 1.0], "p": [[{"x": 1, "y": 2}], [{"x": 3, "y": 4}]]})
    assert table.columns == ["t", "p[0].x", "p[0].y"]
    assert table.rows == [[0.0, 1, 2], [1.0, 3, 4]]
    assert series_table({"t": [], "x": []}).columns == ["t", "x"]
    with pytest.raises(ValueError, match="different lengths"):
        series_table({"t": [0.0], "x": [1.0, 2.0]})


def test_scalar_and_item_tables():
    result = {"a": 1.5, "paper": {"d": 0.2}, "M_n": [1, 2], "warnings": ["w"]}
    assert scalar_table(result, skip=("warnings",)).rows == [
        ["a", 1.5],
        ["paper.d", 0.2],
        ["M_n[0]", 1],
        ["M_n[1]", 2],
    ]
    assert flatten({"a": [{"b": 1}]}) == {"a[0].b": 1}
    items = item_table([{"name": "x", "c": 1}, {"name": "y", "d": [2, 3]}])
    assert items.columns == ["name", "c", "d[0]", "d[1]"]
    assert items.rows == [["x", 1, None, None], ["y", None, 2, 3]]
    assert item_table([], empty=("side",)).columns == ["side"]
