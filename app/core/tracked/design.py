"""The tracked robot's design model: the single source of truth the API, viewer and exports read.

The dynamics of sections 3–4 (parameters, equation variant, a simulation set-up), the
positioning mechanism and its configuration, the pipe and the elbow it is checked in, and the
drive-sizing set-up (:class:`DriveSetup`: load case, payload, servo, rated fraction, traction
safety factor) that the drive-margin colours of the viewer and the sweeps read.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from app.core.control.tracked import TrackedController, TrackedDisturbance
from app.core.errors import FieldError
from app.core.fields import si_field
from app.core.tracked.drives import DriveTorqueResult, PaperLoadCase, Trajectory, drive_torques
from app.core.tracked.environment import Environment
from app.core.tracked.load_placement import Placement
from app.core.tracked.mechanism import SIDES, Joints, Mechanism, check_joints, link_transforms
from app.core.tracked.params import Slope, SlopeForm, TrackedParams, Variant
from app.core.tracked.pipe_run import ContactPolicy
from app.core.tracked.pipes import BendPlane, Pipe
from app.core.tracked.profiles import Profile
from app.core.tracked.servos import DEFAULT_SERVO, RATED_FRACTION, SERVOS, RatedFraction
from app.core.tracked.simulate import MIN_T_END
from app.core.tracked.traction import DEFAULT_SAFETY_FACTOR, SafetyFactor

TorqueValue = Annotated[
    float | Annotated[str, Field(min_length=1, max_length=4000)],
    Field(description="Constant sprocket torque (N·m) or a motion function of `time` (N·m)."),
]


SimulationMode = Literal["torques", "profile", "hold"]
"""How a run is driven (:class:`SimulationSetup`'s ``mode``)."""

Payload = Annotated[float, Field(ge=0, le=1e5, allow_inf_nan=False)]
"""A pressing force per track (N), wherever one is accepted (drive set-up, drive torques, a
run's press force)."""


class SimulationSetup(BaseModel):
    """What a forward run or a profile run needs beyond the parameters."""

    model_config = ConfigDict(extra="forbid")

    mode: SimulationMode = Field(
        "torques",
        description="`torques`: forward dynamics under given sprocket torques; "
        "`profile`: a motion profile whose torques come from inverse dynamics; "
        "`hold`: the sprocket torques that hold the robot at rest on the pipe's slope.",
    )
    torques: tuple[TorqueValue, TorqueValue] = Field(
        (0.2, 0.2), description="Sprocket torques M_n1, M_n2 (numbers or motion functions)."
    )
    profile: Profile | None = Field(None, description="Motion profile, used when mode = profile.")
    t_end: float = si_field(
        5.0, "Duration (s), ≥ 1 µs.", "s", symbol="t_{end}", ge=MIN_T_END, le=3600
    )
    dt: float = si_field(
        0.01, "Output step (s), ≥ 1 µs.", "s", symbol="\\Delta t", ge=MIN_T_END, le=10
    )
    gamma: Slope | None = Field(
        None,
        description="Slope γ of the dynamics (rad); empty: the pipe axis' inclination "
        "(horizontal 0, vertical π/2). Given, the pipe is taken tilted to match.",
        json_schema_extra={"symbol": "\\gamma", "unit": "rad"},
    )
    contacts: ContactPolicy = Field(
        "stop",
        description="What a wall contact does: `stop` the run at the first one, or "
        "`continue` and report every contact.",
    )
    controller: TrackedController | None = Field(
        None,
        description="Closed-loop control of a torque or hold run: speed control and heading "
        'hold along the pipe axis (shortest form `{"heading_hold": true}`, gains derived '
        "from the design); empty: open loop.",
    )
    disturbance: TrackedDisturbance | None = Field(
        None,
        description="What the plant does differently from the design (unequal slip, a step "
        "in the pull force): the controller is tuned for the design, the run meets this.",
    )

    @model_validator(mode="after")
    def _finite_torques(self) -> SimulationSetup:
        # A design is stored and sent as JSON, which has no NaN or ±inf; the error names the
        # item (``torques.<i>``), which a field validator of the tuple could not.
        errors = [
            InitErrorDetails(
                type=PydanticCustomError("finite_number", "Input should be a finite number"),
                loc=("torques", i),
                input=v,
            )
            for i, v in enumerate(self.torques)
            if isinstance(v, float) and not math.isfinite(v)
        ]
        if errors:
            raise ValidationError.from_exception_data("SimulationSetup", errors)
        return self

    @model_validator(mode="after")
    def _profile_given(self) -> SimulationSetup:
        if self.mode == "profile" and self.profile is None:
            raise ValueError("mode 'profile' needs a profile")
        return self


class ElbowSetup(BaseModel):
    """The elbow the design is checked against (its section is the design's pipe)."""

    model_config = ConfigDict(extra="forbid")

    bend_radius: float = si_field(
        0.5, "Centreline bend radius (m).", "m", symbol="R_b", gt=0, le=100
    )
    plane: BendPlane = Field("horizontal", description="Plane the elbow turns in.")


class DriveSetup(BaseModel):
    """How the six positioning drives are sized: the paper's load case at the
    design's configuration, the servo and what "rated" means for it.

    ``payload`` (N per track) is used by ``vertical_press`` and ``axial_gravity`` only;
    ``None`` takes the robot's weight (``drives.default_payload``: the paper gives no
    figure).  ``rated_fraction``: Hitec publishes stall torque only, so the studio rates a
    servo at this fraction of stall (default ``servos.RATED_FRACTION`` = 0.5, a common
    continuous-duty rule); it is an editable assumption, not a datasheet value.
    ``safety_factor`` is the traction check's (friction force ≥ SF × what it carries)."""

    model_config = ConfigDict(extra="forbid")

    load_case: PaperLoadCase = Field(
        "lift_track", description="The paper's load case (section 5, simulations 1-3)."
    )
    payload: Payload | None = Field(
        None, description="Pressing force per track (N); empty: the robot's weight."
    )
    placement: Placement = Field(
        "centre",
        description="Where on the running surface the payload / wall force acts "
        "(load_placement.PLACEMENTS): the centre (below the pivot axis), an end, spread along "
        "the track, or an edge.",
    )
    servo: str = Field(DEFAULT_SERVO, description="Servo of all six drives (catalog key).")
    rated_fraction: RatedFraction = Field(
        RATED_FRACTION, description="Rated torque as a fraction of stall torque (assumption)."
    )
    safety_factor: SafetyFactor = Field(
        DEFAULT_SAFETY_FACTOR, description="Traction safety factor."
    )

    @model_validator(mode="after")
    def _known_servo(self) -> DriveSetup:
        if self.servo not in SERVOS:
            raise FieldError(
                ("servo",), f"servo: unknown servo {self.servo!r}; known: {', '.join(SERVOS)}"
            )
        return self

    @staticmethod
    def uses_payload(load_case: str) -> bool:
        """Whether a load case presses the tracks (all but ``lift_track``: tracks in the air)."""
        return load_case != "lift_track"

    @property
    def case_payload(self) -> float | None:
        """``payload`` for the load cases that use it, ``None`` for ``lift_track``."""
        return self.payload if self.uses_payload(self.load_case) else None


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
    drives: DriveSetup = Field(default_factory=DriveSetup)
    environment: Environment | None = Field(
        None,
        description="The physical inputs (fluid, volume, drag, rolling and transverse "
        "resistance) the studio last computed the params' F_w, F_D, W_t1, W_t2 and M_p from "
        "(apply_environment); the params hold the forces in use.",
    )

    @model_validator(mode="after")
    def _joints_within_limits(self) -> TrackedDesign:
        check_joints(self.mechanism, self.joints)
        return self


def drive_torques_for(
    mech: Mechanism,
    joints: Joints,
    setup: DriveSetup,
    *,
    trajectory: Trajectory | None = None,
    max_samples: int | None = None,
) -> DriveTorqueResult:
    """Holding torques and servo ratings of a configuration under ``setup``, along
    ``trajectory`` if given (``drives.drive_torques``; the payload is passed only to the load
    cases that use it).  The one call of the viewer's margins, the CLI and the sweeps."""
    return drive_torques(
        mech,
        joints,
        setup.load_case,
        payload=setup.case_payload,
        servo=setup.servo,
        rated_fraction=setup.rated_fraction,
        placement=setup.placement,
        trajectory=trajectory,
        max_samples=max_samples,
    )


def design_drive_torques(design: TrackedDesign) -> DriveTorqueResult:
    """:func:`drive_torques_for` the design's own mechanism, joints and drive set-up."""
    return drive_torques_for(design.mechanism, design.joints, design.drives)


def track_spacing(mech: Mechanism, joints: Joints) -> float:
    """Lateral distance (m) between the two tracks' running-surface centres at ``joints``.

    The dynamics (sections 3-4) treat the robot as a planar two-track vehicle whose track
    centres F and G are H apart; the mechanism sets where the tracks actually are. The two
    are separate fields of the design (H is the planar model's parameter); this is the
    mechanism's value, which the studio offers as H."""
    check_joints(mech, joints)
    poses = link_transforms(mech, joints)
    centre = np.array([0.0, 0.0, -mech.pivot_height, 1.0])  # running-surface centre, track frame
    left, right = (poses[f"{side}_track"] @ centre for side in SIDES)
    return float(abs(left[1] - right[1]))
