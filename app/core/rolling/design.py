"""Design model of the rolling quadrupeds SQR and CQR (paper: Mahboubi et al., *Two
bioinspired mobile manipulators with rolling locomotion*, sections 1–2).

Both robots have a shell of two halves — hemispheres (SQR) or hemi-cylinders (CQR) —
joined by a motorised revolute joint, and four legs of two links each, with a motor at the
hip (leg to frame) and one at the knee (between the links).  Closing the robot joins the
halves and folds the second link of every leg onto the first (paper Fig. 12); only the
closed robot rolls.  The prototype's four pendulums (DC motors with end weights, stators on
the shell, Fig. 4b) are a configuration of the same model: a first link (the pendulum arm)
with an end weight, no second link and no knee motor.

Frame ("shell frame", the paper's o'x'y'z' of Fig. 8): origin at the geometric centre,
axes parallel to the world — it does *not* rotate with the shell.  ``x`` forward (the
rolling direction, horizontal), ``y`` along the rolling axis, ``z`` up (against gravity).
The design describes the robot in its *design pose* (rolling angle φ = 0).  Angles about
axes parallel to ``y`` are measured like θ_mc: from the downward vertical (−z) towards +x.

Mapping to the paper's Fig. 8 / eq. 31 ``θ_mc = tan⁻¹(x'/y')``: the paper's ``y'`` is the
vertical axis and its ``z'`` the rolling axis; the studio reads ``y'`` as pointing *down*
(``x' = x``, ``y' = −z``, ``z' = y``), the only reading for which eq. 31 gives the tilt of a
mass centre hanging below the centre towards the front as a positive angle from the
downward vertical.  See ``docs/derivations.md`` (section "Rolling quadrupeds SQR and CQR").

Leg kinematics (planar, hip and knee axes parallel to ``y``): link 1 points along
``u1 = (sin q_h, 0, −cos q_h)`` from the hip, link 2 along ``u2 = (sin(q_h + q_k), 0,
−cos(q_h + q_k))`` from the knee; ``q_k = 0`` is a straight leg, ``q_k = π`` a leg folded
back onto link 1 (closed state).  Links are uniform slender rods, the knee motor sits at
the knee, the end weight at the end of link 2 (the foot).  The hip motor's stator belongs
to the frame, so its mass is part of ``M_ball``.

Shell halves: split by the plane ``z = 0`` of the design pose into a lower half (the frame
carrying the hips) and an upper half (the lid) that the shell motor turns about a hinge
line parallel to ``y`` through ``(−R1, ·, 0)`` (rear edge), so that the front opens (the
manipulators sit at the front).  The paper gives no drawing dimensions for this; the
geometry only matters for the open state's mass distribution.

The paper gives no numbers for the robots (its Tables 1–2 are not in the text), so every
default below is a studio choice, explained in the field descriptions.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from app.core.control.sqr_setup import SqrController
from app.core.errors import FieldError
from app.core.fields import si_field

__all__ = [
    "DEFAULT_PRESET",
    "Family",
    "Leg",
    "LegMass",
    "PRESETS",
    "PRESET_DESCRIPTIONS",
    "RUN_DEFAULTS",
    "AnalysisSetup",
    "GaitSetup",
    "RollingDesign",
    "RollingSetup",
    "RunDefaults",
    "RunKind",
    "RunSetup",
    "Shell",
    "State",
    "get_preset",
    "leg_joint_positions",
]

Family = Literal["sqr", "cqr"]
"""``sqr``: spherical quadruped robot (hemispheres); ``cqr``: cylindrical (hemi-cylinders)."""

State = Literal["open", "closed"]
"""``closed``: halves joined, second links folded onto the first (rolling); ``open``:
lid opened by ``Shell.open_angle``, knees at ``Leg.knee_angle`` (walking)."""

LEG_NAMES = ("front-left", "front-right", "rear-left", "rear-right")
_PI = math.pi
#: Tolerance (m) of the "inside the shell" check (round-off of user input).
INSIDE_TOL = 1e-9


FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
Vec3 = tuple[FiniteFloat, FiniteFloat, FiniteFloat]


class Shell(BaseModel):
    """The two shell halves (eq. 28 for the SQR's inertia)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    R1: float = si_field(
        0.12,
        "Outer radius of the shell (rolling radius). Default 0.12 m: a 24 cm ball, the size "
        "of a lab spherical robot that can carry four folded two-link legs inside.",
        "m",
        symbol="R_1",
        gt=0,
        le=10,
    )
    R2: float = si_field(
        0.117,
        "Inner radius of the shell; must be smaller than R1. Default 0.117 m: a 3 mm wall "
        "(a 3-D printed ABS/PLA shell).",
        "m",
        symbol="R_2",
        ge=0,
        le=10,
        validate_default=True,  # the default must also be checked against a smaller R1
    )
    M_ball: float = si_field(
        0.6,
        "Mass of the shell (both halves, hinge, shell motor, hip motor stators, battery and "
        "board). Default 0.6 kg: a 3 mm ABS sphere of R1 = 0.12 m weighs 0.56 kg "
        "(1050 kg/m³), rounded up for the fittings.",
        "kg",
        symbol="M_{ball}",
        ge=0,
        le=1e4,
    )
    length: float = si_field(
        0.2,
        "Axial length of the CQR's hemi-cylinders (ignored for the SQR). Default 0.2 m: "
        "room for the four hips at y = ±0.06 m with the legs' width.",
        "m",
        symbol="L",
        gt=0,
        le=20,
    )
    open_angle: float = si_field(
        math.radians(60.0),
        "Angle by which the shell motor turns the upper half (lid) about the rear hinge in "
        "the open state (0 = closed). Default 60°: wide enough for the legs and a front "
        "manipulator to pass.",
        "rad",
        symbol="\\delta_{open}",
        ge=0,
        le=_PI,
    )

    @field_validator("R2")
    @classmethod
    def _r2_below_r1(cls, v: float, info) -> float:
        r1 = info.data.get("R1")
        if r1 is not None and v >= r1:
            raise ValueError(f"R2 ({v} m) must be smaller than R1 ({r1} m)")
        return v


class Leg(BaseModel):
    """One two-link leg: hip motor (leg to frame), knee motor (between the links)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    name: str = Field("leg", min_length=1, max_length=40, description="Label of the leg.")
    hip: Vec3 = Field(
        (0.03, 0.04, -0.02),
        description="Hip joint position in the shell frame (design pose, m). Default "
        "(±0.03, ±0.04, −0.02) m: close to the centre so that the folded legs stay inside "
        "R2 = 0.117 m for every hip angle, slightly low so that the legs' mass centre hangs "
        "below the centre.",
        json_schema_extra={"symbol": "p_h", "unit": "m"},
    )
    l1: float = si_field(
        0.07,
        "Length of link 1 (hip to knee). Default 0.07 m: the longest link whose folded leg "
        "fits inside the default shell at every hip angle.",
        "m",
        symbol="l_1",
        ge=0,
        le=10,
    )
    l2: float = si_field(
        0.06,
        "Length of link 2 (knee to foot). Default 0.06 m: shorter than link 1, so the folded "
        "link lies along link 1 (Fig. 12).",
        "m",
        symbol="l_2",
        ge=0,
        le=10,
    )
    m1: float = si_field(
        0.04,
        "Mass of link 1 (uniform rod). Default 0.04 kg (printed link).",
        "kg",
        symbol="m_1",
        ge=0,
    )
    m2: float = si_field(
        0.03,
        "Mass of link 2 (uniform rod). Default 0.03 kg (printed link).",
        "kg",
        symbol="m_2",
        ge=0,
    )
    m_knee: float = si_field(
        0.03,
        "Mass of the knee motor, at the knee. Default 0.03 kg (a micro servo).",
        "kg",
        symbol="m_k",
        ge=0,
    )
    m_end: float = si_field(
        0.05,
        "End weight at the end of link 2 (foot); the paper adds end weights to increase the "
        "driving moment. Default 0.05 kg.",
        "kg",
        symbol="m_e",
        ge=0,
    )
    hip_angle: float = si_field(
        math.radians(30.0),
        "Hip motor angle: direction of link 1 from the downward vertical towards +x (about "
        "an axis parallel to y). Default 30°: the drive pose — all legs turned forwards "
        "(front links outwards, rear links inwards, paper section 2), which moves the legs' "
        "mass centre ahead of the contact point.",
        "rad",
        symbol="q_h",
        ge=-4 * _PI,
        le=4 * _PI,
    )
    knee_angle: float = si_field(
        math.radians(-60.0),
        "Knee motor angle of the open state: link 2 relative to link 1 (0 = straight, "
        "π = folded). The closed state folds the leg (π) whatever this value. Default −60°.",
        "rad",
        symbol="q_k",
        ge=-4 * _PI,
        le=4 * _PI,
    )

    @property
    def mass(self) -> float:
        return self.m1 + self.m2 + self.m_knee + self.m_end


class LegMass(BaseModel):
    """An explicit leg mass centre (instead of joint angles)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)

    mass: float = si_field(
        0.15, "Mass of the leg and its components (eq. 20).", "kg", symbol="m_n", ge=0
    )
    position: Vec3 = Field(
        (0.0, 0.0, -0.05),
        description="Mass centre of the leg in the shell frame (x forward, y rolling axis, "
        "z up; m), the paper's (x'_n, y'_n, z'_n) of eq. 26 (see the frame mapping).",
        json_schema_extra={"symbol": "p_n", "unit": "m"},
    )


# ------------------------------------------------------------------ set-up
RunKind = Literal["constant", "square", "circle", "functions"]
"""``constant``: constant motor speed (planar, Fig. 13); ``square``: the paper's square
path (four motor functions, 3-D model); ``circle``: a circular path at a lateral tilt λ
(Fig. 15a); ``functions``: four motor functions of ``time`` (3-D model)."""

#: The paper's four motor functions of the square path (section 3), as printed; the same
#: strings as ``app.core.rolling.trajectories.PAPER_SQUARE_MOTORS`` (which imports this
#: module, so they cannot be imported from there).
_PAPER_SQUARE_MOTORS = (
    "IF( time-19 : 1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : 1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : -1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )",
    "IF( time-19 : -1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )",
)
MotorFunction = Annotated[
    str,
    Field(
        min_length=1,
        max_length=4000,
        description="Leg motor speed (rad/s, relative to the shell) as a motion function of "
        "`time` (docs/motion-language.md).",
    ),
]


class AnalysisSetup(BaseModel):
    """The inputs of the rolling analysis (the studio's *Rolling* tab; ``analyze``)."""

    model_config = ConfigDict(extra="forbid")

    gamma: float = si_field(
        0.0,
        "Incline of the ground (> 0 uphill towards +x). Bounded by ±45° (π/4), the range "
        "of the studio's slider. Default 0 (level ground).",
        "rad",
        symbol="\\gamma",
        ge=-_PI / 4,
        le=_PI / 4,
    )
    T_c: float = si_field(
        0.0, "Coulomb rolling-friction torque. Default 0.", "N·m", symbol="T_c", ge=0, le=100
    )
    gamma_v: float = si_field(
        0.0,
        "Viscous rolling-friction coefficient. Default 0.",
        "N·m·s",
        symbol="\\gamma_v",
        ge=0,
        le=100,
    )
    omega: float = si_field(
        0.0,
        "Shell rolling speed at which the viscous friction is evaluated. Default 0.",
        "rad/s",
        symbol="\\omega",
        ge=-1e3,
        le=1e3,
    )


class RunDefaults(NamedTuple):
    """What a run of one kind starts with: its duration and output step (s)."""

    t_end: float
    dt: float


#: Duration and output step of each run kind, the one default of every layer (the studio
#: sets them when a kind is picked; the API and the core's run functions default to the
#: durations): the paper's square takes 80 s, a circle settles in 30 s, a constant-speed
#: run in 20 s; motor functions start with the constant run's 20 s.
RUN_DEFAULTS: dict[RunKind, RunDefaults] = {
    "constant": RunDefaults(20.0, 0.02),
    "square": RunDefaults(80.0, 0.05),
    "circle": RunDefaults(30.0, 0.05),
    "functions": RunDefaults(20.0, 0.05),
}


class RunSetup(BaseModel):
    """A run of the studio's *Runs* tab (``app.core.rolling.trajectories``)."""

    model_config = ConfigDict(extra="forbid")

    kind: RunKind = Field(
        "constant",
        description="Which run: `constant` motor speed, the paper's `square` path, a "
        "`circle` at the tilt `lam`, or the four motor `functions` (the CQR: `constant` only).",
    )
    omega: float = si_field(
        2.0,
        "Constant-speed run: speed of the leg motors relative to the shell. Default 2 rad/s "
        "(the `medium` level).",
        "rad/s",
        symbol="\\omega",
        ge=-1e3,
        le=1e3,
    )
    lam: float = si_field(
        math.radians(15.3),
        "Circular path: lateral tilt λ of the legs' assembly. Default 15.3°, the first of the "
        "paper's tilts (Fig. 15a: 15.3°, 12.1°, 8.3°, 5.7°); bounded by ±80° as the core.",
        "rad",
        symbol="\\lambda",
        ge=-math.radians(80.0),
        le=math.radians(80.0),
    )
    drive: float = si_field(
        2.0,
        "Circular path: drive motor speed relative to the shell. Default 2 rad/s.",
        "rad/s",
        symbol="\\dot\\alpha",
        ge=-1e3,
        le=1e3,
    )
    functions: tuple[MotorFunction, MotorFunction, MotorFunction, MotorFunction] = Field(
        _PAPER_SQUARE_MOTORS,
        description="Motor-function run: the four leg motors' speeds as motion functions of "
        "`time` (rad/s). Default the paper's square path.",
    )
    t_end: float = si_field(
        RUN_DEFAULTS["constant"].t_end,
        "Duration of the run (at most 600 s, the core's bound). Default 20 s (a constant "
        "run's; picking a kind in the studio sets the kind's: `RUN_DEFAULTS`).",
        "s",
        symbol="t_{end}",
        gt=0,
        le=600,
    )
    dt: float = si_field(
        RUN_DEFAULTS["constant"].dt,
        "Output step of the run. Default 0.02 s (a constant run's).",
        "s",
        symbol="\\Delta t",
        ge=1e-4,
        le=10,
    )
    T_c: float = si_field(
        0.0,
        "Coulomb rolling-friction torque of the run. Default 0.",
        "N·m",
        symbol="T_c",
        ge=0,
        le=100,
    )
    gamma_v: float = si_field(
        0.01,
        "Viscous rolling resistance of the run. Default 0.01 N·m·s (the core's "
        "`DEFAULT_GAMMA_V`: the legs' swing dies out in ~10 s on the default SQR).",
        "N·m·s",
        symbol="\\gamma_v",
        ge=0,
        le=100,
    )
    controller: SqrController | None = Field(
        None,
        description="Closed-loop path following (SQR): the controller that sets the four leg "
        "motors' speeds from their encoders to follow a square schedule or a circle. Null: "
        "open loop (the run's motor laws).",
    )


class GaitSetup(BaseModel):
    """The crawl gait of the studio's *Walk* tab (``app.core.rolling.walking.crawl_gait``)."""

    model_config = ConfigDict(extra="forbid")

    state: State = Field("open", description="State the robot walks in. Default `open`.")
    stride: float = si_field(0.06, "Stride of a step. Default 0.06 m.", "m", symbol="s", gt=0, le=1)
    step_height: float = si_field(
        0.02, "Height a swinging foot is lifted. Default 0.02 m.", "m", symbol="h", gt=0, le=0.5
    )
    t_shift: float = si_field(
        0.5, "Duration of a body-shift phase. Default 0.5 s.", "s", symbol="t_{shift}", gt=0, le=60
    )
    t_swing: float = si_field(
        0.5, "Duration of a swing phase. Default 0.5 s.", "s", symbol="t_{swing}", gt=0, le=60
    )
    cycles: int = Field(2, ge=1, le=50, description="Gait cycles planned (1-50). Default 2.")


class RollingSetup(BaseModel):
    """What the studio's *Rolling*, *Runs* and *Walk* tabs are set to, stored with the
    design so that a reload shows them again. Not part of the robot: presets leave it
    alone and ``matching_preset`` ignores it."""

    model_config = ConfigDict(extra="forbid")

    analysis: AnalysisSetup = Field(default_factory=AnalysisSetup)
    run: RunSetup = Field(default_factory=RunSetup)
    gait: GaitSetup = Field(default_factory=GaitSetup)


def _default_legs() -> list[Leg]:
    """The default legged SQR: hips at (±0.03, ±0.04, −0.02) m, all in the drive pose."""
    legs = []
    for name in LEG_NAMES:
        sx = 1.0 if name.startswith("front") else -1.0
        sy = 1.0 if name.endswith("left") else -1.0
        legs.append(Leg(name=name, hip=(0.03 * sx, 0.04 * sy, -0.02)))
    return legs


def leg_joint_positions(
    hip: Any, l1: Any, l2: Any, hip_angle: Any, knee_angle: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hip, knee and foot positions (…, 3) of planar two-link legs (vectorized).

    ``knee = hip + l1 u(q_h)``, ``foot = knee + l2 u(q_h + q_k)`` with
    ``u(q) = (sin q, 0, −cos q)``.  All arguments broadcast (``hip`` has a last axis of 3).
    """
    hip = np.asarray(hip, dtype=float)
    qh = np.asarray(hip_angle, dtype=float)
    q2 = qh + np.asarray(knee_angle, dtype=float)
    l1 = np.asarray(l1, dtype=float)[..., None]
    l2 = np.asarray(l2, dtype=float)[..., None]
    u1 = np.stack([np.sin(qh), np.zeros_like(qh), -np.cos(qh)], axis=-1)
    u2 = np.stack([np.sin(q2), np.zeros_like(q2), -np.cos(q2)], axis=-1)
    knee = hip + l1 * u1
    foot = knee + l2 * u2
    hip_b = np.broadcast_to(hip, knee.shape).copy()
    return hip_b, knee, foot


class RollingDesign(BaseModel):
    """A rolling quadruped: family, shell, four legs (joint angles) or four leg masses.

    Assigning a field validates the whole design first and leaves it unchanged if that fails
    (pydantic's ``validate_assignment`` would keep the new value when a model validator
    raises).  Mutating a nested model (``design.shell.R2 = …``) validates only that model;
    re-validate with ``RollingDesign.model_validate(design.model_dump())``.
    """

    model_config = ConfigDict(extra="forbid")

    def __setattr__(self, name: str, value: Any) -> None:
        if name in type(self).model_fields:
            checked = type(self).model_validate(self.model_dump() | {name: value})
            value = getattr(checked, name)
        super().__setattr__(name, value)

    family: Family = Field(
        "sqr",
        description="Robot family: `sqr` (hemispherical shell, eq. 28) or `cqr` "
        "(hemi-cylindrical shell).",
    )
    state: State = Field(
        "closed",
        description="`closed`: halves joined and second links folded onto the first (the "
        "rolling state, Fig. 12); `open`: lid opened by `shell.open_angle`, knees at their "
        "`knee_angle` (walking).",
    )
    shell: Shell = Field(default_factory=Shell)
    legs: list[Leg] | None = Field(
        None,
        min_length=4,
        max_length=4,
        description="The four legs (front-left, front-right, rear-left, rear-right) with "
        "their joint angles. Filled with the default legs when neither `legs` nor "
        "`leg_masses` is given.",
    )
    leg_masses: list[LegMass] | None = Field(
        None,
        min_length=4,
        max_length=4,
        description="Explicit leg mass centres instead of `legs` (give one of the two).",
    )
    setup: RollingSetup = Field(
        default_factory=RollingSetup,
        description="The studio's analysis, run and gait set-up (stored designs from before "
        "it existed get the defaults).",
    )

    @model_validator(mode="before")
    @classmethod
    def _one_leg_description(cls, data: Any) -> Any:
        if isinstance(data, dict):
            has_legs = data.get("legs") is not None
            has_masses = data.get("leg_masses") is not None
            if has_legs and has_masses:
                raise ValueError("legs, leg_masses: give either legs (joint angles) or leg_masses")
            if not has_legs and not has_masses:
                data = {**data, "legs": _default_legs()}
        return data

    @model_validator(mode="after")
    def _check(self) -> RollingDesign:
        if (self.legs is None) == (self.leg_masses is None):
            raise ValueError("legs, leg_masses: give either legs (joint angles) or leg_masses")
        if self.legs is not None:
            total = sum(leg.mass for leg in self.legs)
            field = "legs"
        else:
            total = sum(lm.mass for lm in self.leg_masses)
            field = "leg_masses"
        if not total > 0:
            raise FieldError(
                (field,), f"{field}: the total leg mass must be positive (got {total} kg)"
            )
        if self.family == "cqr" and self.setup.run.kind != "constant":
            raise FieldError(
                ("setup", "run", "kind"),
                f"setup.run.kind: the CQR runs only at constant motor speed, not "
                f"{self.setup.run.kind!r}",
            )
        if self.state == "closed":
            self._check_inside()
        return self

    # ---------------------------------------------------------------- geometry
    def inside_distance(self, points: Any) -> np.ndarray:
        """Signed clearance (m) of points (…, 3) from the inner shell surface (≥ 0: inside).

        SQR: ``R2 − |p|``; CQR: ``min(R2 − √(x² + z²), L/2 − |y|)``.
        """
        p = np.asarray(points, dtype=float)
        R2 = self.shell.R2
        if self.family == "sqr":
            return R2 - np.linalg.norm(p, axis=-1)
        radial = R2 - np.hypot(p[..., 0], p[..., 2])
        axial = self.shell.length / 2 - np.abs(p[..., 1])
        return np.minimum(radial, axial)

    def _check_inside(self) -> None:
        extra = "" if self.family == "sqr" else f", half length {self.shell.length / 2:g} m"
        where = f"the inner shell surface (R2 = {self.shell.R2:g} m{extra})"
        if self.legs is not None:
            joints = self.joint_positions()
            for i, leg in enumerate(self.legs):
                for label, p in zip(("hip", "knee", "foot"), joints[i], strict=True):
                    clearance = float(self.inside_distance(p))
                    if clearance < -INSIDE_TOL:
                        raise FieldError(
                            ("legs", i),
                            f"legs[{i}] ({leg.name}): the {label} at "
                            f"({p[0]:.4g}, {p[1]:.4g}, {p[2]:.4g}) m lies {-clearance:.4g} m "
                            f"outside {where} in the closed state",
                        )
        else:
            for i, lm in enumerate(self.leg_masses):
                clearance = float(self.inside_distance(lm.position))
                if clearance < -INSIDE_TOL:
                    raise FieldError(
                        ("leg_masses", i, "position"),
                        f"leg_masses[{i}].position: {tuple(lm.position)} m lies "
                        f"{-clearance:.4g} m outside {where} in the closed state",
                    )

    def effective_knee_angles(self) -> np.ndarray:
        """Knee angles used by the kinematics: π in the closed state (folded)."""
        assert self.legs is not None
        if self.state == "closed":
            return np.full(len(self.legs), _PI)
        return np.array([leg.knee_angle for leg in self.legs])

    def joint_positions(self) -> np.ndarray:
        """(4, 3, 3) array: per leg the hip, knee and foot positions (shell frame, m)."""
        if self.legs is None:
            raise FieldError(("legs",), "legs: this design gives leg_masses, not joint angles")
        legs = self.legs
        hip, knee, foot = leg_joint_positions(
            [leg.hip for leg in legs],
            [leg.l1 for leg in legs],
            [leg.l2 for leg in legs],
            [leg.hip_angle for leg in legs],
            self.effective_knee_angles(),
        )
        return np.stack([hip, knee, foot], axis=1)

    def same_robot(self, other: RollingDesign) -> bool:
        """Whether ``other`` is the same robot (family, shell, legs, state): the studio
        set-up (``setup``) is not part of it."""
        return self.model_dump(exclude={"setup"}) == other.model_dump(exclude={"setup"})

    def with_state(self, state: State) -> RollingDesign:
        """A copy in the given state (validated: closing checks that the legs fit)."""
        return RollingDesign.model_validate(self.model_dump() | {"state": state})

    def closed(self) -> RollingDesign:
        return self.with_state("closed")

    def opened(self) -> RollingDesign:
        return self.with_state("open")

    def with_hip_angles(self, angles: Any) -> RollingDesign:
        """A copy with the four hip angles replaced (rad; scalar or four values)."""
        if self.legs is None:
            raise FieldError(("legs",), "legs: this design gives leg_masses, not joint angles")
        a = np.broadcast_to(np.asarray(angles, dtype=float), (4,))
        data = self.model_dump()
        for leg, q in zip(data["legs"], a, strict=True):
            leg["hip_angle"] = float(q)
        return RollingDesign.model_validate(data)


# --------------------------------------------------------------------- presets
def _prototype() -> RollingDesign:
    pend = []
    for i, y in enumerate((0.06, 0.025, -0.025, -0.06)):
        pend.append(
            Leg(
                name=f"pendulum-{i + 1}",
                hip=(0.0, y, 0.0),
                l1=0.06,
                l2=0.0,
                m1=0.01,
                m2=0.0,
                m_knee=0.0,
                m_end=0.08,
                hip_angle=math.radians(30.0),
                knee_angle=_PI,
            )
        )
    return RollingDesign(
        family="sqr",
        shell=Shell(R1=0.1, R2=0.097, M_ball=0.5),
        legs=pend,
    )


def _cqr() -> RollingDesign:
    return RollingDesign(family="cqr", shell=Shell(M_ball=0.5))


PRESETS: dict[str, RollingDesign] = {
    "sqr-default": RollingDesign(),
    "sqr-prototype": _prototype(),
    "cqr-default": _cqr(),
}

PRESET_DESCRIPTIONS: dict[str, str] = {
    "sqr-default": (
        "Legged SQR, closed, in the drive pose (all hips 30° forward). Shell R1 = 0.12 m, "
        "R2 = 0.117 m (3 mm wall), M_ball = 0.6 kg; legs l1 = 0.07 m, l2 = 0.06 m, "
        "m1 = 0.04, m2 = 0.03, knee motor 0.03, end weight 0.05 kg (0.15 kg per leg); hips at "
        "(±0.03, ±0.04, −0.02) m. The paper gives no dimensions: these are studio choices "
        "(the folded legs fit inside the shell at every hip angle)."
    ),
    "sqr-prototype": (
        "The prototype of Fig. 4: four pendulums (DC motors with stators on the shell, end "
        "weights on the arms) turning about the rolling axis, modelled as legs with link 1 = "
        "arm (0.06 m, 0.01 kg), no link 2 and no knee motor, end weight 0.08 kg; motor shafts "
        "on the rolling axis at y = ±0.025 and ±0.06 m; shell R1 = 0.1 m, R2 = 0.097 m, "
        "M_ball = 0.5 kg (3 mm ABS ≈ 0.38 kg plus motors, servo, battery and board). "
        "Dimensions are studio choices (the paper's Table 2 is not in the text)."
    ),
    "cqr-default": (
        "Legged CQR, closed, drive pose: the sqr-default legs in two hemi-cylinders of "
        "R1 = 0.12 m, R2 = 0.117 m, length 0.2 m, M_ball = 0.5 kg (3 mm ABS ≈ 0.47 kg)."
    ),
}

DEFAULT_PRESET = "sqr-default"


def get_preset(name: str) -> RollingDesign:
    """A copy of the preset called *name*; ``KeyError`` listing the known names otherwise."""
    try:
        return PRESETS[name].model_copy(deep=True)
    except KeyError:
        known = ", ".join(sorted(PRESETS))
        raise KeyError(f"unknown rolling preset {name!r}; known presets: {known}") from None
