"""``?format=csv`` for the analysis routes: the tables of :mod:`app.core.tables` as downloads.

A CSV response is ``text/csv; charset=utf-8`` with ``Content-Disposition: attachment;
filename="<analysis>.csv"``; the result's texts that belong to no row (warnings, notes,
reasons) travel in the ``X-Studio-Warnings`` header as a JSON list (ASCII-escaped).
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from fastapi import Query
from fastapi.responses import Response

from app.core.tables import Table

FormatQuery = Annotated[
    Literal["json", "csv"],
    Query(description="Response format: json, or csv (the analysis' table, see the description)."),
]

CSV_MEDIA_TYPE = "text/csv; charset=utf-8"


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


def csv_response(table: Table, name: str) -> Response:
    return Response(
        table.csv(),
        media_type=CSV_MEDIA_TYPE,
        headers={
            "Content-Disposition": f'attachment; filename="{name}.csv"',
            "X-Studio-Warnings": json.dumps([str(t) for t in table.texts], ensure_ascii=True),
        },
    )
