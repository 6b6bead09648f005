from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel

from app.core.tracked.params import PRESET_DESCRIPTIONS, PRESETS, TrackedParams

router = APIRouter(tags=["presets"])


class TrackedPreset(BaseModel):
    name: str
    description: str
    params: TrackedParams


class Presets(BaseModel):
    tracked: list[TrackedPreset]


@router.get("/presets", response_model=Presets)
def list_presets() -> Presets:
    """Every preset with its values (SI units; see the parameter schema for symbols and units)."""
    return Presets(
        tracked=[
            TrackedPreset(name=name, description=PRESET_DESCRIPTIONS.get(name, ""), params=params)
            for name, params in PRESETS.items()
        ]
    )
