"""The SI unit of every per-sample column of a run, for files a person opens (a CSV whose
header says ``s_C [m]``).

One mapping per run result: the tracked robot's (``DesignRun.columns()``: the
``SimulationResult`` columns and, in a pipe, ``clearance``) and the rolling robot's
(``Trajectory``: its scalar series and the per-motor ones, whose CSV columns are
``motor_speeds[k]``). :func:`with_units` names a table's columns with them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

TRACKED_RUN_UNITS: Mapping[str, str] = {
    "t": "s",
    "x_C": "m",
    "y_C": "m",
    "z_C": "m",
    "beta": "rad",
    "alpha1": "rad",
    "alpha2": "rad",
    "alpha_dot1": "rad/s",
    "alpha_dot2": "rad/s",
    "V_C": "m/s",
    "M_n1": "N·m",
    "M_n2": "N·m",
    "s_C": "m",
    "v_s": "m/s",
    "a_s": "m/s²",
    "clearance": "m",
}

ROLLING_RUN_UNITS: Mapping[str, str] = {
    "t": "s",
    "x": "m",
    "y": "m",
    "heading": "rad",
    "speed": "m/s",
    "omega": "rad/s",
    "omega_shell": "rad/s",
    "quat": "1",
    "com": "m",
    "motor_speeds": "rad/s",
    "motor_angles": "rad",
    "motor_torques": "N·m",
}


def with_units(columns: Iterable[str], units: Mapping[str, str]) -> list[str]:
    """``name [unit]`` for each column (``motor_speeds[2]`` takes ``motor_speeds``' unit);
    ``KeyError`` for a column without a declared unit."""
    return [f"{c} [{units[c.split('[', 1)[0]]}]" for c in columns]
