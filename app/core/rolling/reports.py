"""Typed results of the rolling quadrupeds' analyses (SI units, radians): the analysis, the
CQR leg torque and the crawl gait, the response models of the API and the CLI's JSON."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .walking import Gait

__all__ = ["AnalysisReport", "GaitReport", "GaitStepReport", "LegTorqueReport"]


class AnalysisReport(BaseModel):
    """Mass properties, rolling acceleration and slope limit (:func:`~app.core.rolling.analyze`)."""

    I_ball: float = Field(description="Shell inertia, eq. 28 (kg·m²).")
    I_legs: float = Field(description="Legs' inertia: eq. 29 (paper) / about the axis (kg·m²).")
    I: float = Field(description="Inertia of the φ̈ equation (kg·m²).")  # noqa: E741
    M_mc: float = Field(description="Legs' mass, eq. 21 (kg).")
    r_mc: float = Field(description="Legs' mass-centre distance (m): eq. 27 / from the axis.")
    theta_mc: float = Field(description="Tilt from the downward vertical towards +x (rad).")
    phi_ddot: float = Field(description="Rolling acceleration (rad/s²).")
    max_slope: float = Field(description="Steepest slope (rad): eq. 39 / rigorous.")


class LegTorqueReport(BaseModel):
    """The CQR's leg-1 motor torque in every form (:func:`.cqr.leg_torque_of`)."""

    params: dict[str, float]
    eq15: float = Field(description="Eq. 15 as printed (N·m).")
    eq15_corrected: float = Field(description="Eq. 15 with Sβ Cβ → Sβ² (= eq. 18).")
    eq18: float = Field(description="Eq. 18 as printed (N·m).")
    complete: float = Field(description="Complete derivation, with the leg's own inertia J.")
    complete_point_mass: float = Field(description="Complete derivation with J = 0.")


# ---------------------------------------------------------------------- gait
class GaitStepReport(BaseModel):
    """One phase of the gait: a body shift or a leg's swing."""

    model_config = ConfigDict(from_attributes=True)

    kind: str
    t0: float
    t1: float
    leg: int | None
    x0: float
    x1: float


class GaitReport(BaseModel):
    """A statically stable crawl gait (:func:`.runs.run_gait`): feet, joints, mass centre,
    stability margin."""

    state: str
    leg_names: list[str]
    t: list[float]
    body: list[list[float]] = Field(description="Shell centre [x, y, z] (m).")
    hips: list[list[list[float]]]
    knees: list[list[list[float]]]
    feet: list[list[list[float]]] = Field(description="Per sample, per leg [x, y, z] (m).")
    joint_angles: list[list[list[float]]] = Field(description="Per sample, per leg [q_h, q_k].")
    stance: list[list[bool]]
    cm: list[list[float]] = Field(description="Whole-robot mass centre [x, y, z] (m).")
    margin: list[float] = Field(description="Stability margin (m), > 0: statically stable.")
    min_margin: float
    t_min_margin: float
    mass: float
    steps: list[GaitStepReport]
    params: dict[str, float | int | str] = Field(
        description="The gait's inputs as used (stride, body_height, ... in m and s)."
    )

    @classmethod
    def of(cls, gait: Gait, leg_names: list[str]) -> GaitReport:
        """The report of a core gait (arrays as lists, the smallest margin and when)."""
        i = int(np.argmin(gait.margin))
        arrays = ("t", "body", "hips", "knees", "feet", "joint_angles", "stance", "cm", "margin")
        return cls(
            state=gait.state,
            leg_names=leg_names,
            **{name: np.asarray(getattr(gait, name)).tolist() for name in arrays},
            min_margin=float(gait.margin[i]),
            t_min_margin=float(gait.t[i]),
            mass=gait.mass,
            steps=[GaitStepReport.model_validate(s) for s in gait.steps],
            params=gait.params,
        )
