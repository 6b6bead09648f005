"""Request/response schemas of the tracked robot's kinematics and dynamics endpoints (SI, rad)."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from app.core.errors import FieldError
from app.core.tracked.design import Payload, SimulationSetup
from app.core.tracked.environment import FORCES, Environment, EnvironmentUsed
from app.core.tracked.kinematics import AccelPair, Angle, SpeedPair
from app.core.tracked.mechanism import Joints, Mechanism
from app.core.tracked.params import Slope, SlopeForm, TrackedParams, Variant
from app.core.tracked.pipes import Pipe
from app.core.tracked.simulate import InitialState
from app.core.tracked.simulation_run import SimulationReport
from app.core.tracked.traction import SprocketTorqueLimit

_PARAMS = Field(
    default_factory=TrackedParams,
    description="Robot parameters; any omitted field takes the `paper-section-8` value.",
)
_GAMMA = Field(None, description="Slope angle γ (rad); defaults to params.gamma.")


_ENVIRONMENT = Field(
    None,
    description="Physical surroundings (fluid, displaced volume, drag, rolling and transverse "
    "resistance): the forces F_w, F_D, W_t1, W_t2, M_p computed from them replace those of "
    "`params` before the model is built (a force whose inputs are incomplete keeps the "
    "params' value; an explicit force in the environment wins). The response's "
    "`environment` says which forces were used and how.",
)

#: The force fields of the parameters an environment sets (eq. 4.19).
ENVIRONMENT_FORCES = FORCES  # the names of EnvironmentForces


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid")


class EnvironmentRequest(_Request):
    params: TrackedParams = _PARAMS
    environment: Environment = Field(
        description="Physical surroundings; every force can also be given as a number "
        "(`F_w`, `F_D`, `W_t1`, `W_t2`, `M_p`), which wins over the computed one."
    )


class EnvironmentResponse(EnvironmentUsed):
    params: TrackedParams = Field(description="`params` with the environment's forces.")


class KinematicsRequest(_Request):
    params: TrackedParams = _PARAMS
    alpha_dot: SpeedPair = Field(description="Sprocket angular velocities [α̇1, α̇2] (rad/s).")
    beta: Angle = Field(0.0, description="Heading angle β (rad), positive towards x.")
    gamma: Slope | None = _GAMMA
    slope_form: SlopeForm = Field(
        "printed", description="Eq. 3.2 as printed (default) or corrected."
    )


class KinematicsResponse(BaseModel):
    x_dot: float
    y_dot: float
    z_dot: float
    beta_dot: float
    V_C: float
    V_F: float
    V_G: float


class TorquesRequest(_Request):
    params: TrackedParams = _PARAMS
    variant: Variant = "consistent"
    slope_form: SlopeForm = "printed"
    alpha_dot: SpeedPair = Field(description="[α̇1, α̇2] (rad/s).")
    alpha_ddot: AccelPair = Field(description="[α̈1, α̈2] (rad/s²).")
    beta: Angle = 0.0
    gamma: Slope | None = _GAMMA
    environment: Environment | None = _ENVIRONMENT


class TorquesResponse(BaseModel):
    M_n: list[float] = Field(description="Sprocket torques [M_n1, M_n2] (N·m).")
    mass_matrix: list[list[float]]
    velocity_terms: list[float]
    generalized_forces: list[float] = Field(description="θ of eq. 4.19 at M_n = 0.")
    environment: EnvironmentUsed | None = Field(
        None, description="With a request's `environment`: the forces used and how."
    )


class TrackedSimulateRequest(SimulationSetup):
    """The design's simulation set-up (``mode``, ``torques``, ``profile``, ``t_end``, ``dt``,
    ``gamma``, ``contacts``: the fields, bounds and defaults a design stores) and the robot
    it runs.  With a ``design_id`` every field the request leaves out is the design's.

    Without a ``mode`` the fields given say it: ``profile`` a profile run, ``hold: true``
    (kept for older clients) hold mode, else ``torques``."""

    params: TrackedParams = _PARAMS
    variant: Variant = "consistent"
    slope_form: SlopeForm = "printed"
    initial: InitialState | None = None
    environment: Environment | None = _ENVIRONMENT
    hold: bool = Field(
        False, description="Older clients' `mode: hold` (`true` without a `mode`: hold mode)."
    )
    pipe: Pipe | None = Field(
        None,
        description="The pipe the robot runs in (the object of `/api/tracked/fit`): the slope γ "
        "comes from its axis, every output sample is checked against its wall, and the "
        "traction verdict uses its surface. Omitted (and no `design_id`): a plane at "
        "`params.gamma` (`gamma` overrides it), no wall check.",
    )
    design_id: str | None = Field(
        None,
        min_length=1,
        max_length=100,
        description="A stored tracked design: every field this request leaves out (params, "
        "variant, slope_form, pipe, mechanism, joints, the set-up's mode, torques, profile, "
        "t_end, dt, gamma, contacts, press_force) is the design's.",
    )
    mechanism: Mechanism | None = Field(
        None, description="Mechanism for the wall check; default: the design's or the default."
    )
    joints: Joints | None = Field(
        None, description="Positioning drives (rad) for the wall check; default as mechanism."
    )
    press_force: Payload | None = Field(
        None,
        description="Press force per track of a pressing robot (N); default: the design's "
        "drive payload, else the robot's weight.",
    )
    sprocket_torque_limit: SprocketTorqueLimit | None = Field(
        None, description="Track motor torque limit (N·m) the verdict checks; omitted: not checked."
    )

    @model_validator(mode="before")
    @classmethod
    def _mode_of_the_fields(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        data = {k: v for k, v in data.items() if not (k == "torques" and v is None)}
        given = _drives_given(data)
        return {**data, "mode": given[0]} if "mode" not in data and len(given) == 1 else data

    @model_validator(mode="after")
    def _profile_given(self) -> TrackedSimulateRequest:
        # A design's profile may fill it in: checked on the set-up as run (setup_over).
        own = {"torques": self.torques} if "torques" in self.model_fields_set else {}
        own.update(profile=self.profile, hold=self.hold)
        if "mode" not in self.model_fields_set and len(_drives_given(own)) > 1:
            raise FieldError(
                ("torques",), "give exactly one of 'torques', 'profile' or 'hold' (or a 'mode')"
            )
        return self

    def setup_over(self, base: SimulationSetup) -> SimulationSetup:
        """The set-up this request runs: its own set-up fields over ``base`` (the stored
        design's set-up, or the defaults)."""
        own = self.model_dump(include=SETUP_FIELDS & self.model_fields_set)
        return SimulationSetup.model_validate({**base.model_dump(), **own})


def _drives_given(data: dict) -> list[str]:
    """Which of ``torques``, ``profile`` and ``hold`` a request gives."""
    on = (
        data.get("torques") is not None,
        data.get("profile") is not None,
        data.get("hold") is True,
    )
    return [name for name, given in zip(("torques", "profile", "hold"), on, strict=True) if given]


#: The request fields that are the simulation set-up's.
SETUP_FIELDS = frozenset(SimulationSetup.model_fields)


TrackedSimulateResponse = SimulationReport  # the core's result model
