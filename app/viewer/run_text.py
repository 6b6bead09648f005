"""A run's numbers in the Results text, to the digits that mean something.

A straight run ends with ``x_C = 1.2e-17 m`` and ``β = 3e-15°``: rounding noise of the
integration, not a result. Each number is measured against the scale of its quantity
(:func:`app.viewer.plot_scales.meaningful`): the robot's track spacing ``H`` for the
positions (or the distance travelled, if larger), ``H`` per second for the speed, a full
turn for the heading; ``g / R1`` (the shell's own angular acceleration under gravity) for
the rolling robot's φ̈, a turn for its angles and ``R1`` for its lengths.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from app.core.rolling.dynamics import G_STD
from app.core.tracked.simulate import SimulationResult
from app.viewer.plot_scales import meaningful, noise_free

DEG = 180.0 / math.pi
TURN_DEG = 360.0  # the scale of a heading in degrees


def end_state(r: SimulationResult, H: float) -> str:
    """Where the run ends: ``s_C``, ``x_C``, ``β`` and ``v_s`` at its last sample."""
    travel = max(float(np.max(np.abs(r.s_C))), float(np.max(np.abs(r.x_C))), H)
    speed = max(float(np.max(np.abs(r.v_s))), H)  # H per second
    return (
        f"s_C = {meaningful(r.s_C[-1], travel)} m along the axis, "
        f"x_C = {meaningful(r.x_C[-1], travel)} m, "
        f"β = {meaningful(r.beta[-1] * DEG, TURN_DEG)}°, "
        f"v_s = {meaningful(r.v_s[-1], speed)} m/s."
    )


def analysis_without_noise(figures: Mapping[str, Any], R1: float) -> dict[str, Any]:
    """A rolling analysis' figures with its noise as 0: ``phi_ddot`` against ``g / R1``, the
    angles ``theta_mc`` and ``max_slope`` against a turn, ``r_mc`` against ``R1`` (a
    balanced robot's are 8.97e-16 rad/s², 3e-15°)."""
    scales = {"phi_ddot": G_STD / R1, "theta_mc": 2 * math.pi, "max_slope": 2 * math.pi}
    scales["r_mc"] = R1
    out = dict(figures)
    for key, scale in scales.items():
        if key in out and out[key] is not None:
            out[key] = float(noise_free([out[key]], scale)[0])
    return out
