"""Dependencies shared by the routers (settings and the design store live on ``app.state``).

They are ``async``: FastAPI runs a plain ``def`` dependency in the thread pool, a thread hop
per request for reading an attribute."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from app.core.config import Settings
from app.core.designs import DesignRepository


async def get_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_designs(request: Request) -> DesignRepository:
    return request.app.state.designs


SettingsDep = Annotated[Settings, Depends(get_settings)]
DesignsDep = Annotated[DesignRepository, Depends(get_designs)]
