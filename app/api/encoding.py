"""Compact run results: ``?encoding=binary`` sends each float array as base64 of little-endian
float64 (exact: the same numbers as the JSON, 10.7 characters a number instead of up to 24,
no float printing or parsing).

The response is JSON of media type :data:`ARRAYS_MEDIA_TYPE`: the same object as the plain
response, where every top-level list of numbers became ``{"dtype": "<f8", "shape": [n],
"data": "<base64>"}`` (decode: ``numpy.frombuffer(base64.b64decode(data), "<f8")``; in a
browser ``new Float64Array(Uint8Array.from(atob(data), c => c.charCodeAt(0)).buffer)``).
CSV and Parquet stay exact text/columns; this is for the JSON that the pages and scripts read.
"""

from __future__ import annotations

import base64
import json
from typing import Annotated, Any, Literal

import numpy as np
from fastapi import Query
from fastapi.responses import Response
from pydantic import BaseModel

ARRAYS_MEDIA_TYPE = "application/vnd.locomotion-studio.arrays+json"

EncodingQuery = Annotated[
    Literal["json", "binary"],
    Query(
        description="json (default): arrays as JSON numbers; binary: every float array as "
        "base64 of little-endian float64 (`{dtype: '<f8', shape: [n], data}`), the response "
        f"of media type {ARRAYS_MEDIA_TYPE}."
    ),
]


def arrays_response_doc() -> dict[str, Any]:
    """The OpenAPI content entry of the binary encoding (merged into a route's 200)."""
    return {ARRAYS_MEDIA_TYPE: {"schema": {"type": "object", "additionalProperties": True}}}


def with_arrays_doc(responses: dict[int | str, dict[str, Any]]) -> dict[int | str, dict[str, Any]]:
    """``responses`` whose 200 also lists the binary encoding's media type."""
    ok = dict(responses.get(200, {}))
    ok["content"] = {**ok.get("content", {}), **arrays_response_doc()}
    ok["description"] = (
        ok.get("description", "") + " With encoding=binary: float arrays as base64 float64."
    ).strip()
    return {**responses, 200: ok}


def encode_arrays(out: BaseModel, encoding: str) -> BaseModel | Response:
    """``out`` itself for ``json``; for ``binary`` its JSON with float arrays packed."""
    if encoding != "binary":
        return out
    data = out.model_dump(mode="json", exclude_none=True)
    packed = {k: _pack(v) if _is_numbers(v) else v for k, v in data.items()}
    return Response(json.dumps(packed, allow_nan=False).encode(), media_type=ARRAYS_MEDIA_TYPE)


def decode_arrays(data: dict[str, Any]) -> dict[str, Any]:
    """Inverse of the binary encoding (for clients in Python and the tests)."""
    return {
        k: np.frombuffer(base64.b64decode(v["data"]), "<f8").reshape(v["shape"]).tolist()
        if isinstance(v, dict) and v.get("dtype") == "<f8"
        else v
        for k, v in data.items()
    }


def _is_numbers(value: Any) -> bool:
    return (
        isinstance(value, list)
        and bool(value)
        and all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)
    )


def _pack(values: list[float]) -> dict[str, Any]:
    raw = np.asarray(values, dtype="<f8").tobytes()
    return {"dtype": "<f8", "shape": [len(values)], "data": base64.b64encode(raw).decode("ascii")}
