"""Feedback signals: what a controller can measure, named after the simulation state.

A :class:`Signal` reads one number from a family's ODE state. The tracked robot's state is
that of :func:`app.core.tracked.simulate.simulate`, ``y = (x_C, y_C, z_C, β, α1, α2, α̇1,
α̇2, s_C)`` in the plane of the pipe (x_C across the axis, s_C along it); the rates follow
eq. 3.2 with the plant's own slips (the signal is the true value; a loop's
:class:`~app.core.control.pid.Sensor` adds noise and resolution).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal, get_args

from app.core.tracked.params import TrackedParams

__all__ = [
    "TRACKED_SIGNALS",
    "Signal",
    "TrackedSignal",
    "tracked_signal",
]

TrackedSignal = Literal["beta", "beta_dot", "V_C", "v_s", "s_C", "lateral", "y_C"]
"""Names of the tracked robot's feedback signals (:data:`TRACKED_SIGNALS`)."""


@dataclass(frozen=True)
class Signal:
    """A measurable quantity: its name, unit, meaning and how to read it from a state."""

    name: str
    unit: str
    description: str
    read: Callable[[Sequence[float], TrackedParams], float]


def _speeds(y: Sequence[float], p: TrackedParams) -> tuple[float, float]:
    """Track ground speeds ``v_i = r (1 − s_i) α̇_i`` (eq. 3.2)."""
    return p.r * (1 - p.s1) * y[6], p.r * (1 - p.s2) * y[7]


def _V(y: Sequence[float], p: TrackedParams) -> float:
    v1, v2 = _speeds(y, p)
    return 0.5 * (v1 + v2)


def _beta_dot(y: Sequence[float], p: TrackedParams) -> float:
    v1, v2 = _speeds(y, p)
    return (v2 - v1) / p.H


TRACKED_SIGNALS: dict[str, Signal] = {
    s.name: s
    for s in (
        Signal(
            "beta", "rad", "Heading β from the pipe axis (positive towards x).", lambda y, p: y[3]
        ),
        Signal("beta_dot", "rad/s", "Turning rate β̇ (eq. 3.2), a gyro's reading.", _beta_dot),
        Signal(
            "V_C",
            "m/s",
            "Speed of C along its heading, (v1 + v2)/2 (eq. 3.2), signed: the magnitude of "
            "eq. 3.1 with the sign of the motion.",
            _V,
        ),
        Signal(
            "v_s",
            "m/s",
            "Velocity of C along the pipe axis, V cos β.",
            lambda y, p: _V(y, p) * math.cos(y[3]),
        ),
        Signal("s_C", "m", "Displacement of C along the pipe axis.", lambda y, p: y[8]),
        Signal(
            "lateral",
            "m",
            "Lateral offset of C from the pipe axis: x_C, across the axis in the plane of motion "
            "(towards track 1, the right track).",
            lambda y, p: y[0],
        ),
        Signal("y_C", "m", "y coordinate of C (eq. 3.2).", lambda y, p: y[1]),
    )
}
assert tuple(TRACKED_SIGNALS) == get_args(TrackedSignal)


def tracked_signal(name: str, y: Sequence[float], params: TrackedParams) -> float:
    """The value of signal ``name`` in the tracked state ``y``."""
    return float(TRACKED_SIGNALS[name].read(y, params))
