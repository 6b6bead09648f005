"""What a closed-loop tracked run reports: set-point vs measured, torque asked vs limit.

:class:`ControlTrace` holds the run's series as arrays (the core's result of
:func:`.tracked_run.simulate_controlled`); :class:`ControlReport` is the same as JSON
values, the ``control`` of the API's ``/api/tracked/simulate`` response, with the open-loop
run of the comparison beside it when asked for.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

import numpy as np
from pydantic import BaseModel, Field

from app.core.control.pid import PIDConfig
from app.core.control.tracked import LoopGains

__all__ = [
    "ControlReport",
    "ControlTrace",
    "OpenLoopRun",
    "SaturationEvent",
    "control_report",
    "saturation_events",
]


class SaturationEvent(BaseModel):
    """A stretch of control samples where a motor was asked for more than its limit."""

    motor: Literal["M_n1", "M_n2"] = Field(description="The sprocket whose torque saturated.")
    start: float = Field(description="First sample asking beyond the limit (s).")
    end: float = Field(description="Last such sample of the stretch (s).")
    peak: float = Field(description="Largest torque asked for in the stretch (N·m, signed).")
    limit: float = Field(description="The motor's torque limit (N·m).")
    text: str = Field(description="The event in words.")


@dataclass(frozen=True)
class ControlTrace:
    """Set-point vs measured per active loop and torque asked vs applied, on the output grid.

    A loop that is off has ``None`` series. ``saturated`` marks output samples where the
    held torque is at its limit."""

    t: np.ndarray
    speed_ref: np.ndarray | None
    speed: np.ndarray | None
    beta_ref: np.ndarray | None
    beta: np.ndarray | None
    lateral_ref: np.ndarray | None
    lateral: np.ndarray | None
    M_n1_asked: np.ndarray
    M_n2_asked: np.ndarray
    saturated: np.ndarray
    torque_limit: float
    saturation: tuple[SaturationEvent, ...]
    gains: LoopGains
    feedback: bool
    samples: int  # control samples taken (all loops)

    def cut(self, n: int) -> ControlTrace:
        """The first ``n`` output samples (a run stopped at a wall contact)."""
        end = float(self.t[n - 1])
        arrays = {
            f.name: getattr(self, f.name)[:n]
            for f in fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        kept = tuple(
            e if e.end <= end else e.model_copy(update={"end": end})
            for e in self.saturation
            if e.start <= end
        )
        return replace(self, **arrays, saturation=kept)

    def series(self) -> dict[str, list[float] | list[bool]]:
        """The per-sample series as lists (the loops that are on)."""
        out: dict[str, list] = {}
        for name in (
            "speed_ref",
            "speed",
            "beta_ref",
            "beta",
            "lateral_ref",
            "lateral",
            "M_n1_asked",
            "M_n2_asked",
        ):
            value = getattr(self, name)
            if value is not None:
                out[name] = np.asarray(value, float).tolist()
        out["saturated"] = [bool(x) for x in self.saturated]
        return out


def saturation_events(t, asked, limit: float) -> tuple[SaturationEvent, ...]:
    """Stretches of control samples ``t`` where a motor's asked torque ``asked[:, i]`` is
    beyond ``limit``."""
    out = []
    for i, motor in enumerate(("M_n1", "M_n2")):
        a = asked[:, i]
        over = np.abs(a) > limit * (1 + 1e-12)
        if not over.any():
            continue
        edges = np.flatnonzero(np.diff(np.concatenate([[0], over.astype(int), [0]])))
        for lo, hi in zip(edges[::2], edges[1::2], strict=True):
            seg = a[lo:hi]
            peak = float(seg[np.argmax(np.abs(seg))])
            out.append(
                SaturationEvent(
                    motor=motor,
                    start=float(t[lo]),
                    end=float(t[hi - 1]),
                    peak=peak,
                    limit=limit,
                    text=f"{motor} saturates from t = {t[lo]:.4g} s to {t[hi - 1]:.4g} s: "
                    f"asked up to {peak:.3g} N·m, limit ±{limit:.3g} N·m",
                )
            )
    return tuple(sorted(out, key=lambda e: e.start))


class OpenLoopRun(BaseModel):
    """The comparison's open loop: the same command without feedback on the same plant."""

    x_C: list[float] = Field(description="Lateral offset of C from the pipe axis (m).")
    beta: list[float] = Field(description="Heading β (rad).")
    V_C: list[float] = Field(description="Speed of C (m/s, eq. 3.1).")
    M_n1: list[float] = Field(description="Sprocket torque M_n1 played back (N·m).")
    M_n2: list[float] = Field(description="Sprocket torque M_n2 played back (N·m).")
    max_lateral: float = Field(description="Largest |x_C| of the run (m).")
    first_contact: float | None = Field(
        None, description="Time of the first wall contact (s); none: no contact or no pipe."
    )
    verdict: str | None = Field(None, description="What happened in the pipe, in words.")


class ControlReport(BaseModel):
    """The controller's side of a run: per output sample the set-point and the measured
    value of each loop that is on, the torques asked for against the motor limit, and the
    saturation events."""

    feedback: bool = Field(description="Closed loop (false: the command played back).")
    torque_limit: float = Field(description="Track motor torque limit per sprocket (N·m).")
    speed_ref: list[float] | None = Field(None, description="Speed set-point (m/s).")
    speed: list[float] | None = Field(None, description="Speed measured (m/s).")
    beta_ref: list[float] | None = Field(None, description="Heading set-point β_ref (rad).")
    beta: list[float] | None = Field(None, description="Heading β measured (rad).")
    lateral_ref: list[float] | None = Field(None, description="Lateral set-point (m).")
    lateral: list[float] | None = Field(None, description="Lateral offset x_C measured (m).")
    M_n1_asked: list[float] = Field(description="Torque the controller asks of motor 1 (N·m).")
    M_n2_asked: list[float] = Field(description="Torque the controller asks of motor 2 (N·m).")
    saturated: list[bool] = Field(description="Per sample: a held torque is at its limit.")
    saturation: list[SaturationEvent] = Field(description="Stretches beyond the limit.")
    summary: str = Field(description="The saturation in words.")
    peak_torque: float = Field(description="Largest |torque| applied (N·m).")
    gains: dict[str, PIDConfig] = Field(description="The loops as run (given or derived).")
    samples: int = Field(description="Control samples taken (all loops).")
    open_loop: OpenLoopRun | None = Field(
        None, description="The open loop on the same disturbance, when compared."
    )


def _summary(trace: ControlTrace) -> str:
    events = trace.saturation
    if not events:
        return f"The torques stay within the motor limit of ±{trace.torque_limit:.3g} N·m."
    first = events[0]
    return (
        f"The controller asks for more than the motor limit of ±{trace.torque_limit:.3g} N·m "
        f"{len(events)} time(s); first: {first.text}."
    )


def control_report(
    trace: ControlTrace,
    applied: np.ndarray,
    *,
    open_loop: OpenLoopRun | None = None,
) -> ControlReport:
    """``trace`` as JSON values; ``applied`` (n, 2) the torques held."""
    data = trace.series()
    g = trace.gains
    on = {"speed": trace.speed_ref, "heading": trace.beta_ref, "lateral": trace.lateral_ref}
    loops = [name for name, series in on.items() if series is not None]
    return ControlReport(
        feedback=trace.feedback,
        torque_limit=trace.torque_limit,
        **data,
        saturation=list(trace.saturation),
        summary=_summary(trace),
        peak_torque=float(np.max(np.abs(applied))) if applied.size else 0.0,
        gains={name: getattr(g, name) for name in loops},
        samples=trace.samples,
        open_loop=open_loop,
    )
