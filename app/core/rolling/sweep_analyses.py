"""The rolling quadrupeds' sweep analyses: ``sqr`` and ``cqr`` (rigorous analyze) and
``sqr_control`` (the SQR's closed-loop path following), registered with
:mod:`app.core.sweeps.registry`."""

from __future__ import annotations

import math

import numpy as np

from app.core.designs import Design
from app.core.sweeps.registry import FLOAT, Analysis, register


def _rolling(d: Design, cache: dict) -> dict:
    from app.core.rolling import analyze

    return dict(analyze(d.rolling))


def _control(d: Design, cache: dict) -> dict:
    """The design's run set-up with its controller (the default one if it has none) closed
    loop, without the open-loop comparison: the path measures, the peak torque and the
    share of samples at the motor limit, the energy the motors deliver (NaN for a path not
    completed)."""
    from app.core.config import run_limits
    from app.core.control.sqr import run_controlled
    from app.core.control.sqr_setup import SqrController
    from app.core.control.sqr_tuning import motor_energy

    rolling = d.rolling if d.rolling.state == "closed" else d.rolling.closed()
    run = rolling.setup.run
    samples, budget = run_limits(None, None)
    res = run_controlled(
        rolling,
        run.controller or SqrController(),
        t_end=run.t_end,
        dt=run.dt,
        T_c=run.T_c,
        gamma_v=run.gamma_v,
        compare=False,
        max_samples=samples,
        timeout_s=budget,
    )
    m, tr = res.metrics, res.trajectory
    done = m.time_to_complete
    return {
        "path_error_max": m.path_error_max,
        "path_error_rms": m.path_error_rms,
        "corner_overshoot": m.corner_overshoot,
        "time_to_complete": math.nan if done is None else done,
        "end_error": m.end_error,
        "peak_torque": m.peak_torque,
        "energy": motor_energy(tr.t, tr.motor_speeds, tr.motor_torques),
        "saturated": float(np.mean(res.series.saturated)) if res.series.saturated else 0.0,
    }


_CONTROL_OUT = {
    k: FLOAT
    for k in (
        "path_error_max",
        "path_error_rms",
        "corner_overshoot",
        "time_to_complete",
        "end_error",
        "peak_torque",
        "energy",
        "saturated",
    )
}

_ROLLING_OUT = {
    k: FLOAT for k in ("I_ball", "I_legs", "I", "M_mc", "r_mc", "theta_mc", "phi_ddot", "max_slope")
}


register(
    Analysis(
        "sqr",
        ("sqr",),
        _ROLLING_OUT,
        _rolling,
        description="SQR analyze (rigorous).",
        chunk=256,
    ),
    Analysis(
        "sqr_control",
        ("sqr",),
        _CONTROL_OUT,
        _control,
        description="SQR closed-loop path following of the run set-up's controller (the "
        "default, the paper's square, if none) over the run's t_end: path error, corner "
        "overshoot, time to complete (NaN: not completed), peak motor torque, energy the "
        "motors deliver (J), share of commands at the motor limit. Sweep or optimise e.g. "
        "setup.run.controller.motor_limit, .swing_gain or (given explicitly) .position.kp.",
        chunk=1,
    ),
    Analysis(
        "cqr",
        ("cqr",),
        _ROLLING_OUT,
        _rolling,
        description="CQR analyze (rigorous).",
        chunk=256,
    ),
)
