"""Schemas of the positioning-drive, traction and export endpoints: SI units, rad."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from app.core.tracked.design import DriveSetup, Payload
from app.core.tracked.drives import LoadCase, Loads, Trajectory
from app.core.tracked.environment import Environment
from app.core.tracked.export import PipeFormat, PipeLength
from app.core.tracked.fit import FitMode
from app.core.tracked.load_placement import Placement
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.params import TrackedParams
from app.core.tracked.pipes import Pipe, Surface
from app.core.tracked.reports import DriveTorquesReport, TractionReport
from app.core.tracked.servos import DEFAULT_SERVO, SERVOS, RatedFraction
from app.core.tracked.traction import FrictionCoefficient, SafetyFactor, SprocketTorqueLimit

_MECH = Field(default_factory=Mechanism, description="Mechanism; omitted fields take the defaults.")
_SERVO = Field(
    DEFAULT_SERVO, description="Servo of every drive (catalog key): " + ", ".join(SERVOS) + "."
)
_FRACTION = Field(
    None, description="Rated torque as a fraction of the stall torque (default: the studio's 0.5)."
)
_SETUP = DriveSetup.model_fields


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid")


class DriveTorquesRequest(_Request):
    mechanism: Mechanism = _MECH
    joints: Joints = Field(default_factory=Joints, description="The six positioning drives (rad).")
    load_case: LoadCase = Field(
        "lift_track",
        description="`lift_track` (body horizontal, tracks in the air), `vertical_press` (body "
        "vertical, tracks pressing the wall with the payload), `axial_gravity` (gravity along "
        "the body axis, payload on the tracks), `custom` (give `loads`).",
    )
    payload: Payload | None = Field(
        None,
        description="Force per track (N) of vertical_press / axial_gravity; default the robot's "
        "weight.",
    )
    placement: Placement = Field(
        _SETUP["placement"].default, description=_SETUP["placement"].description
    )
    loads: Loads | None = Field(None, description="Gravity and track forces of a custom case.")
    trajectory: Trajectory | None = Field(None, description="Imposed drive motions.")
    servo: str = _SERVO
    servos: dict[str, str] | None = Field(None, description="Servo per drive name (overrides).")
    rated_fraction: RatedFraction | None = _FRACTION
    include_series: bool = Field(True, description="Return the time series of a trajectory.")


DriveTorquesResponse = DriveTorquesReport  # the core's result model


class TractionRequest(_Request):
    mechanism: Mechanism = _MECH
    joints: Joints | None = Field(None, description="Configuration; omitted: auto-fit's pose.")
    pipe: Pipe
    surface: Surface | None = Field(
        None, description="Wall surface preset; omitted (and no mu): the pipe's surface."
    )
    mu: FrictionCoefficient | None = Field(None, description="Friction coefficient (wins).")
    safety_factor: SafetyFactor = Field(
        _SETUP["safety_factor"].default, description="Multiplies the loads."
    )
    params: TrackedParams | None = Field(
        None, description="Dynamics parameters; omitted: the design's masses, dry, no tether."
    )
    environment: Environment | None = None
    servo: str = _SERVO
    rated_fraction: RatedFraction | None = _FRACTION
    sprocket_torque_limit: SprocketTorqueLimit | None = Field(
        None, description="Track motor torque (N·m)."
    )
    mode: FitMode = "auto"


TractionResponse = TractionReport  # the core's result model


class ExportRequest(_Request):
    mechanism: Mechanism = _MECH
    joints: Joints = Field(default_factory=Joints, description="The exported configuration.")
    pipe: Pipe | None = Field(
        None, description="STL/GLB: place the robot in this pipe (GLB: with the pipe)."
    )
    servo: str = _SERVO
    floating: bool = Field(False, description="MJCF: give the body a free joint.")


class PipeExportRequest(_Request):
    pipe: Pipe
    format: PipeFormat = "stl"
    length: PipeLength = Field(1.0, description="Length (m).")
