"""Presets and the vocabulary: the word lists the pages offer, from the core's declarations."""

from __future__ import annotations

from fastapi import APIRouter
from pydantic import BaseModel

from app.api.requests import StudioRoute
from app.core.rolling.design import PRESET_DESCRIPTIONS as ROLLING_DESCRIPTIONS
from app.core.rolling.design import PRESETS as ROLLING_PRESETS
from app.core.rolling.design import RollingDesign
from app.core.tracked.params import PRESET_DESCRIPTIONS, PRESETS, TrackedParams
from app.core.vocabulary import Vocabulary, vocabulary

router = APIRouter(tags=["presets"], route_class=StudioRoute)


class TrackedPreset(BaseModel):
    name: str
    description: str
    params: TrackedParams


class RollingPreset(BaseModel):
    name: str
    description: str
    design: RollingDesign


class Presets(BaseModel):
    tracked: list[TrackedPreset]
    rolling: list[RollingPreset]


@router.get("/presets", response_model=Presets)
def list_presets() -> Presets:
    """Every preset with its values (SI units; see the parameter schema for symbols and units)."""
    return Presets(
        tracked=[
            TrackedPreset(name=name, description=PRESET_DESCRIPTIONS.get(name, ""), params=params)
            for name, params in PRESETS.items()
        ],
        rolling=[
            RollingPreset(name=name, description=ROLLING_DESCRIPTIONS.get(name, ""), design=design)
            for name, design in ROLLING_PRESETS.items()
        ],
    )


@router.get("/vocabulary", response_model=Vocabulary, tags=["vocabulary"])
def get_vocabulary() -> Vocabulary:
    """The word lists the pages offer (families and what each offers, presets, drives, load
    cases, surfaces, orientations, servos, export formats, analyses), from the core's
    declarations: a page never keeps its own copy."""
    return vocabulary()
