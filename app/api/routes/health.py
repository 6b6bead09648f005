"""``GET /api/health``: the cheapest route, answered from bytes made once.

It is what load balancers and container health checks poll, so it does no per-request work:
an ``async`` route (no hop to the thread pool, which heavy requests may keep busy) returning
a body rendered at import.
"""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import Response
from pydantic import BaseModel

from app import __version__

router = APIRouter(tags=["health"])


class Health(BaseModel):
    status: str
    version: str


_BODY = Health(status="ok", version=__version__).model_dump_json().encode()


@router.get("/health", response_model=Health)
async def health() -> Response:
    return Response(_BODY, media_type="application/json")
