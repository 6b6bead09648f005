"""Pages: ``GET /`` is the landing page (robot families, presets, existing designs).

A page rendered on the server carries the vocabulary (``GET /api/vocabulary``) as JSON in a
``<script type="application/json" id="vocabulary">``: its modules have the word lists without
waiting for a request (``vocabulary()`` in ``static/js/common.js``).
"""

from __future__ import annotations

from functools import lru_cache

from fastapi import APIRouter
from fastapi.responses import FileResponse, Response

from app.api.paths import STATIC_DIR
from app.core.vocabulary import vocabulary

router = APIRouter(include_in_schema=False)


@router.get("/")
def landing_page() -> FileResponse:
    return FileResponse(
        STATIC_DIR / "index.html", media_type="text/html", headers={"Cache-Control": "no-cache"}
    )


@router.get("/favicon.ico")
def favicon() -> Response:
    return FileResponse(STATIC_DIR / "favicon.svg", media_type="image/svg+xml")


@lru_cache(maxsize=1)
def vocabulary_json() -> str:
    """The vocabulary as JSON that is safe inside an HTML ``<script>`` element."""
    text = vocabulary().model_dump_json()
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
