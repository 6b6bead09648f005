"""The tracked robot's design model: the single source of truth the API, viewer and exports read.

This issue's scope is the dynamics of sections 3–4 (parameters, equation variant, a simulation
set-up). The positioning mechanism and the pipe join this model in later work.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.core.tracked.mechanism import Joints, Mechanism, check_joints
from app.core.tracked.params import SlopeForm, TrackedParams, Variant
from app.core.tracked.pipes import BendPlane, Pipe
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


class ElbowSetup(BaseModel):
    """The elbow the design is checked against (its section is the design's pipe)."""

    model_config = ConfigDict(extra="forbid")

    bend_radius: float = Field(
        0.5, gt=0, le=100, allow_inf_nan=False, description="Centreline bend radius (m)."
    )
    plane: BendPlane = Field("horizontal", description="Plane the elbow turns in.")


def _default_pipe() -> Pipe:
    return Pipe(shape="circular", diameter=0.25, orientation="horizontal")


class TrackedDesign(BaseModel):
    model_config = ConfigDict(extra="forbid")

    preset: str = Field("paper-section-8", description="Preset the parameters started from.")
    params: TrackedParams = Field(default_factory=TrackedParams)
    variant: Variant = "consistent"
    slope_form: SlopeForm = "printed"
    simulation: SimulationSetup = Field(default_factory=SimulationSetup)
    mechanism: Mechanism = Field(
        default_factory=Mechanism, description="Positioning mechanism dimensions and masses."
    )
    joints: Joints = Field(default_factory=Joints, description="The six positioning drives (rad).")
    pipe: Pipe = Field(default_factory=_default_pipe, description="The pipe the robot is in.")
    elbow: ElbowSetup = Field(default_factory=ElbowSetup)

    @model_validator(mode="after")
    def _joints_within_limits(self) -> TrackedDesign:
        check_joints(self.mechanism, self.joints)
        return self
