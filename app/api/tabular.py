"""``?format=csv`` for the analysis routes: the tables of :mod:`app.core.tables` as downloads.

A CSV response is ``text/csv; charset=utf-8`` with ``Content-Disposition: attachment;
filename="<design name> - <analysis>.csv"`` (made safe; ``"<analysis>.csv"`` when no design
is known: the stored design of the request's ``design_id``, or the ``name`` query); the result's texts that belong to no row (warnings, notes,
reasons) travel in the ``X-Studio-Warnings`` header as a JSON list (ASCII-escaped).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Mapping
from typing import Annotated, Any, Literal

from fastapi import Query
from fastapi.responses import Response
from pydantic import BaseModel

from app.api.downloads import DownloadName, result_attachment
from app.core.tables import Table

FormatQuery = Annotated[
    Literal["json", "csv"],
    Query(description="Response format: json, or csv (the analysis' table, see the description)."),
]

CSV_MEDIA_TYPE = "text/csv; charset=utf-8"
ResultName = DownloadName
"""The ``name`` query of an analysis route: the CSV is named after this design name."""


def table_query(names: tuple[str, ...], default: str) -> Any:
    """The ``table`` query parameter of a route whose CSV has several tables."""
    return Annotated[
        Literal[names] | None,  # type: ignore[valid-type]
        Query(description=f"CSV: which table ({', '.join(names)}; default {default})."),
    ]


def csv_responses(rows: str) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI ``responses`` of a route that also answers in CSV (``rows``: what a row is)."""
    return {
        200: {
            "description": f"JSON, or with format=csv a CSV file: {rows}. Texts that belong "
            "to no row are in the X-Studio-Warnings header (a JSON list).",
            "content": {"text/csv": {"schema": {"type": "string"}}},
            "headers": {
                "X-Studio-Warnings": {
                    "description": "CSV only: warnings, notes, reasons as a JSON list",
                    "schema": {"type": "string"},
                }
            },
        }
    }


def csv_text_response(
    text: str, name: str, texts: Iterable[Any] = (), design: str | None = None
) -> Response:
    """The CSV ``text`` as the download ``<design> - <name>.csv`` (``<name>.csv`` without a
    design name), ``texts`` in ``X-Studio-Warnings``."""
    return Response(
        text,
        media_type=CSV_MEDIA_TYPE,
        headers={
            "Content-Disposition": result_attachment(design, name, ".csv"),
            "X-Studio-Warnings": json.dumps([str(t) for t in texts], ensure_ascii=True),
        },
    )


def csv_response(table: Table, name: str, design: str | None = None) -> Response:
    return csv_text_response(table.csv(), name, table.texts, design)


def json_or_csv(
    result: BaseModel | dict[str, Any],
    format: str,
    table: Callable[[Mapping[str, Any]], Table],
    name: str,
    design: str | None = None,
) -> Any:
    """``result`` as it is (JSON), or with ``format`` csv its ``table`` as ``<name>.csv``
    (after the ``design`` name when one is known): the table of the JSON's own values (a
    response model is dumped first)."""
    if format != "csv":
        return result
    data = result.model_dump() if isinstance(result, BaseModel) else result
    return csv_response(table(data), name, design)
