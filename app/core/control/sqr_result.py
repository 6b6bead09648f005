"""Result model of a closed-loop SQR run (the ``control`` block of a rolling run's result):
the controller's set-point and measured series, the gains it used and the path measures of
the closed loop and of its open-loop comparison.  Built by
:meth:`app.core.control.sqr.ControlledRun.as_dict`; the API returns it as is."""

from __future__ import annotations

from pydantic import BaseModel, Field

from app.core.control.pid import PIDConfig

__all__ = ["ControlRecord", "ControlSeriesOut", "GainsOut", "PathMeasures"]


class ControlSeriesOut(BaseModel):
    """Per controller sample (every period): set-point and measured (estimated from the
    four encoders) x, y (m), heading (rad, unwrapped) and speed (m/s); the motor speeds set
    (rad/s, per motor), whether a command hit the motor limit, the observer's leg tilt per
    motor pair (rad)."""

    t: list[float]
    x_set: list[float]
    y_set: list[float]
    heading_set: list[float]
    speed_set: list[float]
    x: list[float]
    y: list[float]
    heading: list[float]
    speed: list[float]
    commands: list[list[float]] = Field(description="Per motor (4): the speed set (rad/s).")
    saturated: list[bool]
    tilt: list[list[float]] = Field(description="Per motor pair (1/3, 2/4): tilt (rad).")


class GainsOut(BaseModel):
    """The gains used: the position loops' PID block (period and limits included), the swing
    and rate gains, and whether any was derived from the design."""

    position: PIDConfig
    swing_gain: float
    rate_gain: float
    derived: bool


class PathMeasures(BaseModel):
    """How a run follows its path (m, s; docs/control_sqr.md, "Measures")."""

    path_error_max: float | None
    path_error_rms: float | None
    corner_errors: list[float | None]
    corner_overshoot: float | None
    time_to_complete: float | None = Field(description="None: not completed within the run.")
    tol: float | None = Field(description="Completion tolerance (m).")
    end_error: float | None
    peak_torque: float | None = Field(None, description="Largest motor torque (N·m).")


class ControlRecord(BaseModel):
    """The closed loop's record and the comparison's measures (``open_loop``: the same path
    with the feed-forward motor speeds alone — for the paper's square its motor functions;
    ``open_loop_lambda``: a circle by the paper's lateral tilt λ = atan(R1/R))."""

    series: ControlSeriesOut
    gains: GainsOut
    metrics: PathMeasures
    open_loop: PathMeasures | None
    open_loop_lambda: PathMeasures | None
    corners: list[float] = Field(description="Times (s) of the path's corners.")
    compute_s: float = Field(description="Wall-clock time of the closed and open runs (s).")
