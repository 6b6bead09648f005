"""Dependencies shared by the routers (settings and the design store live on ``app.state``)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from app.core.config import Settings
from app.core.designs import DesignRepository


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_designs(request: Request) -> DesignRepository:
    return request.app.state.designs


SettingsDep = Annotated[Settings, Depends(get_settings)]
DesignsDep = Annotated[DesignRepository, Depends(get_designs)]
