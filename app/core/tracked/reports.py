"""Typed results of the pipe analyses (fit check, auto-fit, envelope, elbow passage,
traction, drive torques), SI units.

Each model reads the core's result object directly (``FitReport.model_validate(result)``,
from its attributes), so a field is declared once here - with its unit - and the API
(``response_model``), the CLI and the tables all get the same JSON; no hand-written copy.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from .mechanism import Joints

__all__ = [
    "AutofitReport",
    "ElbowReport",
    "EnvelopeFigures",
    "EnvelopeReport",
    "FitReport",
    "DriveTorquesReport",
    "TractionReport",
]


def _plain(value: Any) -> Any:
    return np.asarray(value, dtype=float).tolist() if isinstance(value, np.ndarray) else value


Matrix4 = Annotated[
    list[list[float]],
    BeforeValidator(_plain),
    Field(description="4×4 homogeneous pose in the world frame (m)."),
]
Point = tuple[float, float, float]


class _Report(BaseModel):
    model_config = ConfigDict(from_attributes=True)


class PartClearance(_Report):
    name: str
    clearance: float = Field(description="Smallest distance to the wall (m); < 0: interference.")


class PartVerdict(_Report):
    name: str
    clearance: float = Field(description="Smallest clearance over all it is checked against (m).")
    against: str = Field(description="What the clearance is to: a wall, a part, the treads.")
    interferes: bool


class TrackContact(_Report):
    side: str = Field(description="`left` or `right`.")
    gap: float = Field(description="Running surface to the wall it faces (m).")
    angle_error: float = Field(description="Tilt of the running surface against the wall (rad).")
    wall: str
    in_contact: bool


class ContactPoint(BaseModel):
    side: str
    point: Point = Field(description="World point [x, y, z] (m) of the touching tread edge.")


def _contact_points(value: Any) -> Any:
    return [
        {"side": p[0], "point": tuple(map(float, p[1]))} if isinstance(p, tuple | list) else p
        for p in value or ()
    ]


class FitReport(_Report):
    """Does the robot fit the pipe at these joints, with both tracks on the wall."""

    fits: bool
    min_clearance: float = Field(description="Smallest part-to-wall clearance (m).")
    parts: list[PartClearance]
    tracks: list[TrackContact]
    reasons: list[str] = Field(description="Why it does not fit (empty when it fits).")
    stable: bool = Field(description="Both tracks bear on the wall (resting) or press it.")
    mode: str = Field(description="`resting` or `pressing`.")
    self_clearance: list[PartClearance] = Field(
        description="Per pair of parts: their clearance (m)."
    )
    verdicts: list[PartVerdict] = Field(description="Per part: what the colours show.")
    cause: str = Field(description="Why it does not fit, in a few words (empty when it fits).")
    headline: str = Field(description="The verdict in one line.")
    contact_points: Annotated[list[ContactPoint], BeforeValidator(_contact_points)]
    body_transform: Matrix4
    centre_of_mass: Point = Field(description="Robot's mass centre in the world (m).")


class AutofitReport(_Report):
    """The pose auto-fit found (the fit check's fields of it) or why there is none."""

    fits: bool
    reasons: list[str]
    joints: Joints | None = Field(description="The pose found (rad); null: none.")
    message: str
    stance: float | None = Field(
        description="Stance parameter of the pose: θ (rad), Y (m) or the extension E (m)."
    )
    slack: float | None = Field(description="Smallest margin of the pose (m).")
    min_clearance: float | None = Field(None, description="Smallest clearance (m).")
    parts: list[PartClearance] | None = None
    tracks: list[TrackContact] | None = None
    stable: bool | None = None
    mode: str | None = None
    self_clearance: list[PartClearance] | None = None
    verdicts: list[PartVerdict] | None = None
    cause: str | None = None
    headline: str | None = None
    contact_points: Annotated[list[ContactPoint], BeforeValidator(_contact_points)] | None = None
    body_transform: Matrix4 | None = None
    centre_of_mass: Point | None = None

    @model_validator(mode="before")
    @classmethod
    def _flatten(cls, value: Any) -> Any:
        """An ``AutofitResult``: its fit's fields beside the pose's."""
        if isinstance(value, dict) or not hasattr(value, "fit"):
            return value
        fit = value.fit
        out = FitReport.model_validate(fit).model_dump() if fit is not None else {"fits": False}
        out.setdefault("reasons", [])
        out.update(
            joints=value.joints, message=value.message, stance=value.stance, slack=value.slack
        )
        return out


Range = tuple[float, float]


class EnvelopeFigures(_Report):
    round_min_diameter: float | None = Field(description="Smallest round pipe (m).")
    duct_min_width: float | None = Field(description="Narrowest square duct (m).")
    vertical_diameter_range: Range | None = Field(
        description="Vertical pipes it can press in: [smallest, largest] diameter (m)."
    )
    parallel_extension_range: Range | None = Field(
        description="Track extension range with the tracks parallel: [lo, hi] (m)."
    )


class EnvelopeReport(EnvelopeFigures):
    """The smallest pipe and duct, the vertical-pipe range, with the paper's and the
    difference studio − paper."""

    duct_aspect: float = Field(description="Duct height / width.")
    paper: EnvelopeFigures = Field(description="The paper's figures (section 6).")
    deviation: EnvelopeFigures = Field(description="Studio − paper (m).")

    @model_validator(mode="before")
    @classmethod
    def _with_deviation(cls, value: Any) -> Any:
        """An ``Envelope``: its figures, the paper's and ``deviations()``."""
        if isinstance(value, dict) or not hasattr(value, "deviations"):
            return value
        out = {k: getattr(value, k) for k in EnvelopeFigures.model_fields}
        out.update(duct_aspect=value.duct_aspect, paper=value.paper, deviation=value.deviations())
        return out


class ElbowWhere(_Report):
    description: str
    part: str
    arc_position: float = Field(description="Body centre along the centreline from the arc (m).")
    angle: float = Field(description="Angle turned at that point, 0…π/2 (rad).")
    fraction: float = Field(description="0 before … 1 after the arc.")
    wall: str
    stance: int | None = Field(None, description="Index of the stance tried there.")


def _finite_or_none(value: Any) -> Any:
    return value if value is None or math.isfinite(value) else None


class ElbowReport(_Report):
    """Can the robot pass the 90° elbow: the worst clearance, where, the smallest radius."""

    passes: bool
    worst_clearance: Annotated[float | None, BeforeValidator(_finite_or_none)] = Field(
        description="Smallest clearance along the passage (m); null: none computed."
    )
    where: ElbowWhere | None = Field(description="Where the worst clearance is.")
    min_bend_radius: float | None = Field(description="Smallest bend radius it passes (m).")
    adaptive: bool = Field(description="Auto-fit re-run along the bend (no fixed joints).")
    message: str
    worst_transform: Matrix4
    joints: Joints | None = Field(description="The joints at the worst sample (rad).")


class TractionReport(_Report):
    """Can the robot hold / climb its pipe (:func:`.traction.traction`): the press force,
    drive and sprocket torques it needs, and what limits it."""

    can_hold: bool
    can_climb: bool
    required_press_force: float | None = Field(description="Press force to climb (N).")
    required_drive_torque: float | None = Field(
        description="Positioning-drive torque that produces it (N·m)."
    )
    sprocket_torque: float | None = Field(description="Sprocket torque to climb (N·m).")
    limited_by: str | None = Field(description="What stops the climb; null: nothing.")
    hold_limited_by: str | None = Field(description="What stops the hold; null: nothing.")
    press_force_hold: float | None = Field(description="Press force to hold (N).")
    press_force_climb: float | None = Field(description="Press force to climb (N).")
    drive_torques: dict[str, float] | None = Field(
        description="Per positioning drive: its torque at the press force (N·m)."
    )
    mu: float = Field(description="Friction coefficient used.")
    mu_source: str = Field(description="Where μ came from (a surface preset or given).")
    safety_factor: float
    mode: str = Field(description="`resting` or `pressing`.")
    joints: Joints | None = Field(description="The configuration checked (rad).")
    weight: float = Field(description="Robot weight (N).")
    axial_load_hold: float = Field(description="Load along the axis to hold (N).")
    axial_load_climb: float | None = Field(description="Load along the axis to climb (N).")
    normal_forces: dict[str, float] | None = Field(
        description="Per track: the wall's normal force (N)."
    )
    max_press_force: float | None = Field(
        description="Largest press force the positioning drives make (N)."
    )
    sprocket_torque_limit: float | None = Field(description="Track motor limit checked (N·m).")
    servo: str
    gamma: float = Field(description="Slope of the pipe axis (rad).")
    notes: list[str]


class DriveEntry(BaseModel):
    """One positioning drive: its holding and peak torque, its servo's rating and margin."""

    name: str
    kind: str
    torque: float = Field(description="Static holding torque at `joints` (N·m, signed).")
    peak_torque: float = Field(description="Max |torque| over the trajectory (N·m).")
    rated_torque: float
    stall_torque: float
    margin: float = Field(description="1 − peak/rated.")
    ok: bool
    servo: str


class ServoInfo(BaseModel):
    """A catalogue servo (Hitec publishes stall torque only; rated is the studio's fraction)."""

    key: str
    name: str
    voltage: float = Field(description="Supply voltage (V).")
    stall_torque: float = Field(description="Stall torque (N·m).")
    rated_torque: float = Field(description="Rated torque (N·m).")
    speed: float = Field(description="No-load speed (rad/s).")
    mass: float = Field(description="Mass (kg).")
    source: str
    rated_source: str


class PaperPeak(BaseModel):
    """The paper's reported peak torque beside the studio's, per drive kind."""

    kind: str
    label: str
    paper_peak: float | None = Field(description="Paper's peak torque (N·m).")
    studio_peak: float = Field(description="Studio's peak torque (N·m).")
    load_case: str
    payload: float | None = Field(description="Force per track (N).")
    note: str


class TorqueSeriesReport(BaseModel):
    """The drive torques along a trajectory."""

    t: list[float] = Field(description="Times (s).")
    torques: dict[str, list[float]] = Field(description="Per drive: its torque (N·m).")
    positions: dict[str, list[float]] = Field(description="Per drive: its angle (rad).")
    peak_time: dict[str, float] = Field(description="Per drive: when |torque| peaks (s).")
    warnings: list[str]


class DriveTorquesReport(BaseModel):
    """The positioning drives' torques of a load case (:func:`.drives.drive_torques`): per
    drive its torque, peak and servo margin, the limiting drive, the paper's peaks beside the
    studio's, and along a trajectory the time series."""

    drives: list[DriveEntry]
    total_mass: float = Field(description="Robot mass (kg).")
    load_case: str
    payload: float | None = Field(description="Force per track (N).")
    gravity: list[float] = Field(description="Gravity in the body frame (m/s²).")
    limiting_drive: str
    servo: ServoInfo
    paper: list[PaperPeak]
    assumptions: list[str]
    time_series: TorqueSeriesReport | None = None
