"""Schemas of the tracked robot's fit endpoints: SI units, radians."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from app.core.tracked.design import ElbowSetup
from app.core.tracked.fit import FitMode
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.pipes import Pipe

_MECH = Field(default_factory=Mechanism, description="Mechanism; omitted fields take the defaults.")
_MODE = Field(
    "auto",
    description="`resting` on the lower wall, `pressing` opposite walls, `auto`: pressing in "
    "vertical pipes, resting otherwise.",
)


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FitRequest(_Request):
    mechanism: Mechanism = _MECH
    joints: Joints = Field(default_factory=Joints, description="The six positioning drives (rad).")
    pipe: Pipe
    mode: FitMode = _MODE


class AutofitRequest(_Request):
    mechanism: Mechanism = _MECH
    pipe: Pipe
    mode: FitMode = _MODE


class EnvelopeRequest(_Request):
    mechanism: Mechanism = _MECH


class ElbowRequest(ElbowSetup):
    """The design's elbow set-up (bend radius, plane: the fields, bounds and defaults a
    design stores) with the robot and the pipe section."""

    mechanism: Mechanism = _MECH
    joints: Joints | None = Field(
        None, description="Fixed configuration; omitted: auto-fit re-run along the bend."
    )
    pipe: Pipe
    mode: FitMode = _MODE
