"""The tracked robot's design model: the single source of truth the API, viewer and exports read.

This issue's scope is the dynamics of sections 3–4 (parameters, equation variant, a simulation
set-up). The positioning mechanism and the pipe join this model in later work.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.core.tracked.params import SlopeForm, TrackedParams, Variant
from app.core.tracked.profiles import Profile

TorqueValue = Annotated[
    float | Annotated[str, Field(min_length=1, max_length=4000)],
    Field(description="Constant sprocket torque (N·m) or a motion function of `time` (N·m)."),
]


class SimulationSetup(BaseModel):
    """What a forward run or a profile run needs beyond the parameters."""

    model_config = ConfigDict(extra="forbid")

    mode: str = Field(
        "torques",
        pattern="^(torques|profile)$",
        description="`torques`: forward dynamics under given sprocket torques; "
        "`profile`: a motion profile whose torques come from inverse dynamics.",
    )
    torques: tuple[TorqueValue, TorqueValue] = Field(
        (0.2, 0.2), description="Sprocket torques M_n1, M_n2 (numbers or motion functions)."
    )
    profile: Profile | None = Field(None, description="Motion profile, used when mode = profile.")
    t_end: float = Field(5.0, gt=0, le=3600, allow_inf_nan=False, description="Duration (s).")
    dt: float = Field(0.01, gt=0, le=10, allow_inf_nan=False, description="Output step (s).")

    @model_validator(mode="after")
    def _profile_given(self) -> SimulationSetup:
        if self.mode == "profile" and self.profile is None:
            raise ValueError("mode 'profile' needs a profile")
        return self


class TrackedDesign(BaseModel):
    model_config = ConfigDict(extra="forbid")

    preset: str = Field("paper-section-8", description="Preset the parameters started from.")
    params: TrackedParams = Field(default_factory=TrackedParams)
    variant: Variant = "consistent"
    slope_form: SlopeForm = "printed"
    simulation: SimulationSetup = Field(default_factory=SimulationSetup)
